//! The energy study of Section III (Eqs. 40–42) on a plant whose true parameter θ* is known.
//!
//! None of the paper's plants lies in the U-model's class, so none has a θ* and Eq. 42
//! cannot be evaluated on them. This study generates its data with a known U-model instead
//! (Eq. 12 with N = 1, r = n = 2, scaled units):
//!
//! ```text
//! y_{k+1} = θ* Φ_k + d_k,   Φ_ρ,k = [y_1,k, y_2,k, 1, u_1,k, u_2,k]
//! ```
//!
//! excited by fixed-seed random steps u_k ∈ [−1, 1]² (persistently exciting) and a bounded
//! disturbance d_k drawn uniformly from [−[`DISTURBANCE`], [`DISTURBANCE`]] with a fixed seed,
//! and learns it online with the library's [`OnlineLearner`] from the paper's θ_0 = 0.1,
//! once per step rule of [`EnergyStudy::RULES`]. An [`EnergyMonitor`] records every update,
//! so both sides of Eq. 42,
//!
//! ```text
//! LHS_M = ‖θ̃_{M+1}‖² + Σ_{k≤M} μ_k e_a,k²,   RHS_M = ‖θ̃_0‖² + Σ_{k≤M} μ_k d_k²
//! ```
//!
//! are known at every update (summed over the two rows: each row satisfies the relations
//! alone). For μ_k ≤ η_k = 1/‖Φ_k‖² the inequality LHS ≤ RHS holds at every M; above η each
//! step adds μ(e_a + d)²(μ/η − 1) > 0 to LHS − RHS (docs/DESIGN.md §5, item 2), so it fails.

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use umv_control::{CommandLimits, Excitation, ExcitationSignal};
use umv_ident::energy::{EnergyMonitor, RowEnergy};
use umv_ident::{
    Adaptation, FreeResponse, LearningRate, LinearTerms, OnlineLearner, RbfConfig,
    RobustAdaptation, UModel, UModelConfig,
};

use crate::SimError;

/// Samples of each run (one update per sample after the first).
pub const SAMPLES: usize = 2000;

/// Bound of the disturbance: d_k is uniform on [−0.02, 0.02] (scaled output units).
pub const DISTURBANCE: f64 = 0.02;

/// The paper's initial parameter θ_0 (every entry).
pub const INITIAL_PARAMETER: f64 = 0.1;

/// Seed of the input and of the disturbance.
const SEED: u64 = 42;

/// θ*, row by row: [A_ρ1, A_ρ2, b_ρ, B_ρ1, B_ρ2]. A = [[0.5, 0.2], [−0.1, 0.6]] has
/// eigenvalues 0.55 ± 0.13i (|λ| ≈ 0.57), so the data stay bounded; B is coupled and
/// non-singular.
pub const TRUTH: [f64; 10] = [0.5, 0.2, 0.1, 1.0, 0.4, -0.1, 0.6, -0.2, -0.3, 0.8];

/// The largest modulus of the eigenvalues of θ*'s free-response matrix A (the data model's
/// y_{k+1} = A y_k + b + B u_k + d_k is stable when it is below 1).
pub fn truth_spectral_radius() -> f64 {
    let (a, b, c, d) = (TRUTH[0], TRUTH[1], TRUTH[5], TRUTH[6]);
    let (half_trace, det) = ((a + d) / 2.0, a * d - b * c);
    let discriminant = half_trace * half_trace - det;
    if discriminant < 0.0 {
        det.sqrt()
    } else {
        half_trace.abs() + discriminant.sqrt()
    }
}

/// Number of output rows of the study's model.
pub const ROWS: usize = 2;

/// The structure of the data model and of the learner: 2 × 2, degree 1, a coupled linear
/// free response in y_k and a bias, H = 1, unit scales, θ_0 = 0.1.
pub fn model_config() -> UModelConfig {
    // The paper's structure (H = 1, unit scales, θ_0 = 0.1) with N = 1 and a linear free
    // response in place of the RBF network.
    UModelConfig {
        degree: 1,
        free_response: FreeResponse {
            rbf: None,
            linear: Some(LinearTerms {
                lags: 0,
                difference_scale: Vec::new(),
                coupled: true,
            }),
            bias: true,
        },
        initial_parameter: INITIAL_PARAMETER,
        ..UModelConfig::paper(ROWS, 2, RbfConfig::paper_usv())
    }
}

/// One update, summed over the rows.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EnergyPoint {
    /// The sample k whose measurement made the update.
    pub sample: usize,
    /// Eq. 42's left side after it, ‖θ̃_{M+1}‖² + Σ μ e_a².
    pub lhs: f64,
    /// Eq. 42's right side after it, ‖θ̃_0‖² + Σ μ d².
    pub rhs: f64,
    /// ‖θ̃_{M+1}‖².
    pub error_energy: f64,
    /// Whether Eq. 40 (the step inequality) failed at this update in some row.
    pub step_violated: bool,
}

/// One step rule's run.
#[derive(Debug, Clone, PartialEq)]
pub struct EnergyCase {
    /// The rule's short name (as the figure's legend shows it).
    pub name: &'static str,
    /// What the rule is.
    pub note: &'static str,
    /// The rule.
    pub learning_rate: LearningRate,
    /// ‖θ̃_0‖² (summed over rows).
    pub initial_error_energy: f64,
    /// Every update in order.
    pub points: Vec<EnergyPoint>,
    /// The per-row terms of every update, update after update ([`ROWS`] per update).
    pub terms: Vec<RowEnergy>,
    /// The smallest and largest μ_k‖Φ_k‖² of any row.
    pub step_range: (f64, f64),
    /// The final θ.
    pub final_parameters: Vec<f64>,
}

impl EnergyCase {
    /// The last update (None for a run without one).
    pub fn last(&self) -> Option<&EnergyPoint> {
        self.points.last()
    }

    /// Updates after which Eq. 42 failed, LHS > RHS.
    pub fn summed_violations(&self) -> usize {
        self.points.iter().filter(|p| p.lhs > p.rhs).count()
    }

    /// Updates at which Eq. 40 failed in some row.
    pub fn step_violations(&self) -> usize {
        self.points.iter().filter(|p| p.step_violated).count()
    }

    /// ‖θ̃_{M+1}‖² / ‖θ̃_0‖² at the end.
    pub fn final_error_ratio(&self) -> f64 {
        self.last().map_or(1.0, |p| p.error_energy) / self.initial_error_energy
    }

    /// The per-row terms of each update.
    pub fn updates(&self) -> impl Iterator<Item = &[RowEnergy]> {
        self.terms.chunks_exact(ROWS)
    }
}

/// The study: one [`EnergyCase`] per rule of [`EnergyStudy::RULES`].
#[derive(Debug, Clone, PartialEq)]
pub struct EnergyStudy {
    /// The runs, in [`EnergyStudy::RULES`] order.
    pub cases: Vec<EnergyCase>,
}

impl EnergyStudy {
    /// The step rules compared, each with a short name and what it is (ε = 10⁻⁶, the
    /// library's default):
    /// - the paper's fixed rate μ̄ = 0.3 (μ‖Φ‖² ≈ 0.3 < 1, μ < η);
    /// - μ̄ = 1, the largest step Eq. 42 covers (μ‖Φ‖² just below 1, μ ≈ η);
    /// - the paper's adaptive rate at κ = 0.9 of the Eq. 58 bound (μ‖Φ‖² ≈ 1.8: stable by
    ///   Eq. 58 but μ > η, outside Eq. 42).
    pub const RULES: [(&'static str, &'static str, LearningRate); 3] = [
        (
            "μ̄ = 0.3",
            "the paper's fixed rate",
            LearningRate::Normalised {
                rate: 0.3,
                epsilon: 1e-6,
            },
        ),
        (
            "μ̄ = 1",
            "μ ≈ η, the largest step Eq. 42 covers",
            LearningRate::Normalised {
                rate: 1.0,
                epsilon: 1e-6,
            },
        ),
        (
            "κ = 0.9",
            "the paper's adaptive rate, μ ≈ 1.8 η",
            LearningRate::Bounded {
                fraction: 0.9,
                epsilon: 1e-6,
            },
        ),
    ];
}

/// Runs every rule of [`EnergyStudy::RULES`] on the same data-generating model, input and
/// disturbance sequence.
///
/// # Errors
///
/// [`SimError::Ident`] or [`SimError::Control`] if the library refuses the study's model,
/// excitation or data (which would be a bug).
pub fn run() -> Result<EnergyStudy, SimError> {
    let cases = EnergyStudy::RULES
        .iter()
        .map(|&(name, note, learning_rate)| run_case(name, note, learning_rate))
        .collect::<Result<_, _>>()?;
    Ok(EnergyStudy { cases })
}

/// One rule's run: [`SAMPLES`] samples of the data model, learned from θ_0 = 0.1.
///
/// # Errors
///
/// As [`run`].
pub fn run_case(
    name: &'static str,
    note: &'static str,
    learning_rate: LearningRate,
) -> Result<EnergyCase, SimError> {
    let mut truth = UModel::new(model_config())?;
    truth.set_parameters(&TRUTH)?;
    let adaptation = Adaptation {
        learning_rate,
        // The plain update of Eqs. 15–16: the projection, always on, never binds at f64::MAX.
        robust: RobustAdaptation {
            projection_radius: Some(f64::MAX),
            ..RobustAdaptation::default()
        },
    };
    let mut learner = OnlineLearner::new(UModel::new(model_config())?, adaptation)?;
    let mut monitor = EnergyMonitor::new(learner.model(), &TRUTH)?;
    let initial_error_energy = (0..ROWS)
        .map(|row| monitor.error_energy(learner.model().parameters(), row))
        .sum::<f64>();
    let mut excitation = Excitation::new(
        ExcitationSignal::RandomSteps {
            amplitude: vec![1.0; 2],
            min_hold_s: 1.0,
            max_hold_s: 5.0,
        },
        CommandLimits::symmetric(2, 1.0)?,
        1.0,
        SEED,
    )?;
    let mut rng = ChaCha8Rng::seed_from_u64(SEED);
    let mut y = [0.0; ROWS];
    let mut u = [0.0; 2];
    // Φ_{k−1} and d_{k−1}: the pair the update at sample k learns from.
    let mut phi = truth.new_regressor();
    let mut d = [0.0; ROWS];
    let mut row_terms = [RowEnergy::default(); ROWS];
    let mut case = EnergyCase {
        name,
        note,
        learning_rate,
        initial_error_energy,
        points: Vec::with_capacity(SAMPLES),
        terms: Vec::with_capacity(SAMPLES * ROWS),
        step_range: (f64::INFINITY, f64::NEG_INFINITY),
        final_parameters: Vec::new(),
    };
    for sample in 0..SAMPLES {
        monitor.before_update(learner.model());
        let observation = *learner.observe(&y)?;
        if let Some(update) = observation.update {
            monitor.record(
                learner.model(),
                &phi,
                &d,
                &update.step[..ROWS],
                &mut row_terms,
            )?;
            let (mut lhs, mut rhs) = (0.0, 0.0);
            for row in 0..ROWS {
                let (l, r) = monitor.summed_sides(row);
                lhs += l;
                rhs += r;
                let product = update.step_times_norm(row);
                case.step_range = (
                    case.step_range.0.min(product),
                    case.step_range.1.max(product),
                );
            }
            case.points.push(EnergyPoint {
                sample,
                lhs,
                rhs,
                error_energy: row_terms.iter().map(|t| t.error_energy_after).sum(),
                step_violated: row_terms.iter().any(|t| {
                    let (l, r) = t.robustness_sides();
                    l > r
                }),
            });
            case.terms.extend_from_slice(&row_terms);
        }
        excitation.next(&mut u)?;
        learner.commit(&u)?;
        phi.copy_from_slice(learner.current_regressor());
        for value in &mut d {
            *value = rng.random_range(-DISTURBANCE..=DISTURBANCE);
        }
        truth.predict(&phi, &mut y)?;
        for (y, d) in y.iter_mut().zip(&d) {
            *y += d;
        }
    }
    case.final_parameters = learner.model().parameters().to_vec();
    Ok(case)
}
