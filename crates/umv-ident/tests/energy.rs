//! The energy relations of Section III (docs/DESIGN.md, §5 "Energy relations"), as properties of
//! the crate's nLMS update on data y = θ*Φ + d. `cargo xtask verify` reruns this module at
//! 4096 cases.

use proptest::prelude::*;
use proptest::strategy::ValueTree;
use umv_ident::energy::{EnergyMonitor, RowEnergy};
use umv_ident::{Adaptation, LearningRate, Nlms, RobustAdaptation, UModel};

use crate::support::{config, rng, uniform};

/// Relative tolerance of the identities (Eq. 51, and the exact gap of Eq. 40).
const IDENTITY_TOLERANCE: f64 = 1e-9;

/// A model of a random structure with random θ_0, a random θ* and a random regressor and
/// disturbance sequence (regressors of random direction and magnitude, so that η varies).
#[derive(Debug, Clone)]
struct Case {
    model: UModel,
    truth: Vec<f64>,
    regressors: Vec<Vec<f64>>,
    disturbances: Vec<Vec<f64>>,
}

fn case(seed: u64, length: usize, disturbance_scale: f64) -> impl Strategy<Value = Case> {
    config().prop_map(move |config| {
        let mut rng = rng(seed);
        let mut model = UModel::new(config).expect("valid random configuration");
        let len = model.parameters().len();
        model
            .set_parameters(&uniform(&mut rng, len, 1.0))
            .expect("finite");
        let truth = uniform(&mut rng, len, 1.0);
        let regressors = (0..length)
            .map(|k| {
                let magnitude = 10f64.powi((k % 5) as i32 - 2);
                uniform(&mut rng, len, magnitude)
            })
            .collect();
        let disturbances = (0..length)
            .map(|_| uniform(&mut rng, model.outputs(), disturbance_scale))
            .collect();
        Case {
            model,
            truth,
            regressors,
            disturbances,
        }
    })
}

/// Measurement y = θ*Φ + d of every row.
fn measurement(model: &UModel, truth: &[f64], phi: &[f64], d: &[f64]) -> Vec<f64> {
    let p = model.row_len();
    (0..model.outputs())
        .map(|row| {
            let range = row * p..(row + 1) * p;
            truth[range.clone()]
                .iter()
                .zip(&phi[range])
                .map(|(t, f)| t * f)
                .sum::<f64>()
                + d[row]
        })
        .collect()
}

/// Runs the case with the normalised rule μ_ρ = fraction/‖Φ_ρ‖² (ε = 0), i.e. μ = fraction·η,
/// and hands every step's energy terms to `check`. Returns the monitor at the end.
fn run(
    case: &mut Case,
    fraction: impl Fn(usize) -> f64,
    mut check: impl FnMut(&[RowEnergy]) -> Result<(), TestCaseError>,
) -> Result<EnergyMonitor, TestCaseError> {
    let mut monitor = EnergyMonitor::new(&case.model, &case.truth).expect("valid truth");
    prop_assert_eq!(monitor.truth(), &case.truth[..], "the monitor keeps θ*");
    let adaptation = Adaptation {
        learning_rate: LearningRate::Normalised {
            rate: fraction(0),
            epsilon: 0.0,
        },
        // The plain update of Eqs. 15–16: the projection, always on, is moved out of
        // reach (a radius of f64::MAX never binds).
        robust: RobustAdaptation {
            projection_radius: Some(f64::MAX),
            ..RobustAdaptation::default()
        },
    };
    let mut nlms = Nlms::new(adaptation, &case.model).expect("valid adaptation");
    let mut terms = vec![RowEnergy::default(); case.model.outputs()];
    for (k, (phi, d)) in case.regressors.iter().zip(&case.disturbances).enumerate() {
        nlms.set_learning_rate(LearningRate::Normalised {
            rate: fraction(k),
            epsilon: 0.0,
        })
        .expect("positive rate");
        let y = measurement(&case.model, &case.truth, phi, d);
        monitor.before_update(&case.model);
        let report = nlms.update(&mut case.model, phi, &y).expect("finite data");
        monitor
            .record(
                &case.model,
                phi,
                d,
                &report.step[..case.model.outputs()],
                &mut terms,
            )
            .expect("sizes");
        check(&terms)?;
    }
    Ok(monitor)
}

fn relative_gap(lhs: f64, rhs: f64) -> f64 {
    (lhs - rhs).abs() / lhs.abs().max(rhs.abs()).max(1e-12)
}

/// Eq. 51 holds to [`IDENTITY_TOLERANCE`].
fn lossless_holds(term: &RowEnergy) -> bool {
    let (lhs, rhs) = term.lossless_sides();
    relative_gap(lhs, rhs) <= IDENTITY_TOLERANCE
}

proptest! {
    /// Eq. 51 is lossless for any step size, far above the bound included.
    #[test]
    fn lossless_identity_for_any_step(
        mut case in any::<u64>().prop_flat_map(|seed| case(seed, 20, 1.0)),
        fraction in 1e-3f64..10.0,
    ) {
        run(&mut case, |_| fraction, |terms| {
            for term in terms {
                let (lhs, rhs) = term.lossless_sides();
                prop_assert!(lossless_holds(term), "Eq. 51: {lhs} vs {rhs}");
            }
            Ok(())
        })?;
    }

    /// Eqs. 40 and 42: for 0 < μ_k ≤ η_k the step and summed inequalities hold, the step
    /// gap equals μ(e_a + d)²(μ/η − 1) exactly, and the summed gap is the sum of the step
    /// gaps (the θ̃ energies telescope).
    #[test]
    fn robustness_bound_below_eta(
        (mut case, fractions) in (any::<u64>(), 1usize..=200).prop_flat_map(|(seed, length)| {
            (case(seed, length, 1.0), prop::collection::vec(1e-3f64..=1.0, length))
        }),
    ) {
        let rows = case.model.outputs();
        // Per row: Σ of the exact step gaps, and Σ of the step sides' magnitudes (the
        // scale of the summed rounding).
        let mut summed_gap = vec![0.0; rows];
        let mut summed_scale = vec![0.0; rows];
        let monitor = run(&mut case, |k| fractions[k], |terms| {
            for (row, term) in terms.iter().enumerate() {
                let (lhs, rhs) = term.robustness_sides();
                let exact = term.step * (term.a_priori + term.disturbance).powi(2)
                    * (term.step / term.eta - 1.0);
                summed_gap[row] += exact;
                summed_scale[row] += lhs.abs().max(rhs.abs());
                prop_assert!(lhs <= rhs + IDENTITY_TOLERANCE * rhs.abs().max(1e-12),
                    "Eq. 40 violated: {lhs} > {rhs}");
                prop_assert!((lhs - rhs - exact).abs() <= IDENTITY_TOLERANCE * lhs.abs().max(rhs.abs()).max(1e-12),
                    "Eq. 40 gap {} differs from μ(e_a+d)²(μ/η−1) = {exact}", lhs - rhs);
            }
            Ok(())
        })?;
        for row in 0..rows {
            let (lhs, rhs) = monitor.summed_sides(row);
            prop_assert!(lhs <= rhs * (1.0 + IDENTITY_TOLERANCE), "Eq. 42 violated: {lhs} > {rhs}");
            prop_assert!(
                (lhs - rhs - summed_gap[row]).abs() <= IDENTITY_TOLERANCE * summed_scale[row].max(1e-12),
                "Eq. 42 gap {} differs from the summed step gaps {}", lhs - rhs, summed_gap[row]
            );
        }
    }

    /// Above the bound (μ_k > η_k) the step inequality fails whenever e_a + d ≠ 0.
    #[test]
    fn robustness_bound_fails_above_eta(
        mut case in any::<u64>().prop_flat_map(|seed| case(seed, 20, 1.0)),
        fraction in 1.01f64..10.0,
    ) {
        run(&mut case, |_| fraction, |terms| {
            for term in terms {
                let (lhs, rhs) = term.robustness_sides();
                // The exact gap μ(e_a + d)²(μ/η − 1) > 0 whenever e_a + d ≠ 0; assert where it
                // stands above floating-point rounding of the two sides.
                let gap = term.step * (term.a_priori + term.disturbance).powi(2)
                    * (term.step / term.eta - 1.0);
                if gap > IDENTITY_TOLERANCE * lhs.abs().max(rhs.abs()) {
                    prop_assert!(lhs > rhs, "μ > η but Eq. 40 holds: {lhs} ≤ {rhs}");
                }
            }
            Ok(())
        })?;
    }

    /// Without disturbance and with 0 < μ‖Φ‖² < 2 the parameter error never grows (Eq. 58).
    #[test]
    fn noise_free_contraction(
        mut case in any::<u64>().prop_flat_map(|seed| case(seed, 50, 0.0)),
        fraction in 1e-3f64..1.999,
    ) {
        let truth_energy: f64 = case.truth.iter().map(|t| t * t).sum();
        let entries = case.truth.len() as f64;
        run(&mut case, |_| fraction, |terms| {
            for term in terms {
                // Rounding of θ̃ = θ* − θ is about ε‖θ*‖ per entry δ, so ‖θ̃ + δ‖² may exceed
                // ‖θ̃‖² by 2‖θ̃‖‖δ‖ + ‖δ‖²: near convergence the cross term dominates.
                let delta = 4.0 * f64::EPSILON * (entries * truth_energy).sqrt();
                let rounding = 2.0 * term.error_energy_before.sqrt() * delta + delta * delta;
                prop_assert!(
                    term.error_energy_after <= term.error_energy_before * (1.0 + 1e-12) + rounding,
                    "‖θ̃‖² grew from {} to {}", term.error_energy_before, term.error_energy_after
                );
            }
            Ok(())
        })?;
    }
}

/// The energy terms of one hand-made update θ ← θ + μ_ρ e_ρ v_ρ along directions `v` (the
/// correct update has v = Φ), with μ_ρ = `fraction`·η_ρ.
fn hand_update(
    case: &mut Case,
    phi: &[f64],
    d: &[f64],
    v: &[f64],
    fraction: f64,
    sign: f64,
) -> Vec<RowEnergy> {
    let y = measurement(&case.model, &case.truth, phi, d);
    let mut monitor = EnergyMonitor::new(&case.model, &case.truth).expect("truth");
    monitor.before_update(&case.model);
    let p = case.model.row_len();
    let mut theta = case.model.parameters().to_vec();
    let mut steps = vec![0.0; case.model.outputs()];
    for row in 0..case.model.outputs() {
        let range = row * p..(row + 1) * p;
        let phi_row = &phi[range.clone()];
        let norm_sq: f64 = phi_row.iter().map(|f| f * f).sum();
        let prediction: f64 = theta[range.clone()]
            .iter()
            .zip(phi_row)
            .map(|(t, f)| t * f)
            .sum();
        let error = y[row] - prediction;
        steps[row] = fraction / norm_sq;
        for (t, f) in theta[range.clone()].iter_mut().zip(&v[range]) {
            *t += sign * steps[row] * error * f;
        }
    }
    case.model.set_parameters(&theta).expect("finite");
    let mut terms = vec![RowEnergy::default(); case.model.outputs()];
    monitor
        .record(&case.model, phi, d, &steps, &mut terms)
        .expect("sizes");
    terms
}

/// The checks above can fail. Eq. 51 holds for any update along Φ, whatever its size or
/// sign, but not for one along another direction (here Φ with its first entry doubled, as a
/// stale regressor entry would make it); a sign-flipped update grows the noise-free parameter
/// error; and a step of 1.5 η violates Eq. 40.
#[test]
fn the_energy_checks_catch_a_wrong_update() {
    let mut runner = proptest::test_runner::TestRunner::deterministic();
    let fresh = |runner: &mut proptest::test_runner::TestRunner, d: f64| {
        case(7, 1, d).new_tree(runner).expect("strategy").current()
    };

    let mut case = fresh(&mut runner, 0.5);
    let phi = case.regressors[0].clone();
    let d = case.disturbances[0].clone();
    let terms = hand_update(&mut case.clone(), &phi, &d, &phi, 0.7, 1.0);
    assert!(
        terms.iter().all(lossless_holds),
        "the correct update must pass Eq. 51"
    );
    let mut skewed = phi.clone();
    let p = case.model.row_len();
    for row in 0..case.model.outputs() {
        skewed[row * p] *= 2.0;
    }
    let terms = hand_update(&mut case, &phi, &d, &skewed, 0.7, 1.0);
    assert!(
        terms.iter().any(|term| !lossless_holds(term)),
        "a skewed update passed Eq. 51"
    );

    let mut case = fresh(&mut runner, 0.0);
    let phi = case.regressors[0].clone();
    let d = vec![0.0; case.model.outputs()];
    let terms = hand_update(&mut case, &phi, &d, &phi, 0.7, -1.0);
    assert!(
        terms
            .iter()
            .any(|term| term.error_energy_after > term.error_energy_before),
        "a sign-flipped update passed the contraction check"
    );

    let mut case = fresh(&mut runner, 1.0);
    let mut violated = false;
    run(
        &mut case,
        |_| 1.5,
        |terms| {
            for term in terms {
                let (lhs, rhs) = term.robustness_sides();
                violated |= lhs > rhs;
            }
            Ok(())
        },
    )
    .expect("finite data");
    assert!(violated, "μ = 1.5 η never violated Eq. 40");
}
