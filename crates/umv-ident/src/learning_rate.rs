//! The nLMS step size μ (Eqs. 15–16, 58) and the robust-adaptation options.

use serde::{Deserialize, Serialize};

use crate::IdentError;

/// How the step size μ_ρ of each output row is chosen from ‖Φ_ρ‖².
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "mode", rename_all = "snake_case", deny_unknown_fields)]
pub enum LearningRate {
    /// Plain LMS: μ = `rate` whatever the regressor.
    Fixed {
        /// The step μ > 0.
        rate: f64,
    },
    /// Normalised LMS: μ = μ̄ / (ε + ‖Φ‖²), stable for 0 < μ̄ < 2. The paper's "learning
    /// rate 0.3" is μ̄ = 0.3.
    Normalised {
        /// μ̄ in (0, 2).
        rate: f64,
        /// ε ≥ 0 regularises a small regressor.
        #[serde(default = "default_epsilon")]
        epsilon: f64,
    },
    /// The paper's adaptive rate at a fraction κ of the Eq. 58 bound:
    /// μ = κ · 2 / (Ẏ_m (ε + ‖Φ‖²)) with Ẏ_m = 1 for this linear-in-parameters model
    /// (Section V-C uses κ = 0.9).
    Bounded {
        /// κ in (0, 1).
        fraction: f64,
        /// ε ≥ 0 regularises a small regressor.
        #[serde(default = "default_epsilon")]
        epsilon: f64,
    },
}

fn default_epsilon() -> f64 {
    1e-6
}

impl LearningRate {
    /// The paper's fixed normalised rate, μ̄ = 0.3.
    pub fn paper() -> Self {
        Self::Normalised {
            rate: 0.3,
            epsilon: default_epsilon(),
        }
    }

    /// The paper's adaptive rate, κ = 0.9 of the Eq. 58 bound.
    pub fn paper_adaptive() -> Self {
        Self::Bounded {
            fraction: 0.9,
            epsilon: default_epsilon(),
        }
    }

    /// Checks the mode's constants.
    ///
    /// # Errors
    ///
    /// [`IdentError::OutOfRange`] naming a non-finite or out-of-range constant, with its
    /// value: the rate (or fraction) must be positive, ε non-negative. μ̄ ≥ 2 and κ ≥ 1 are
    /// accepted (they are what the property tests use to show the bound failing).
    pub fn validate(&self) -> Result<(), IdentError> {
        match *self {
            Self::Fixed { rate } => check_positive("learning_rate.rate", rate),
            Self::Normalised { rate, epsilon } => {
                check_positive("learning_rate.rate", rate)?;
                check_non_negative("learning_rate.epsilon", epsilon)
            }
            Self::Bounded { fraction, epsilon } => {
                check_positive("learning_rate.fraction", fraction)?;
                check_non_negative("learning_rate.epsilon", epsilon)
            }
        }
    }

    /// The step μ for a row with ‖Φ‖² = `norm_sq`.
    ///
    /// # Errors
    ///
    /// [`IdentError::ZeroRegressor`] (with row `row`) when a normalised mode meets a zero
    /// regressor with ε = 0.
    pub fn step(&self, norm_sq: f64, row: usize) -> Result<f64, IdentError> {
        let normalise = |numerator: f64, epsilon: f64| {
            let denominator = epsilon + norm_sq;
            if denominator > 0.0 {
                Ok(numerator / denominator)
            } else {
                Err(IdentError::ZeroRegressor { row })
            }
        };
        match *self {
            Self::Fixed { rate } => Ok(rate),
            Self::Normalised { rate, epsilon } => normalise(rate, epsilon),
            Self::Bounded { fraction, epsilon } => normalise(fraction * 2.0, epsilon),
        }
    }
}

/// Robust modifications of the nLMS update, each optional and off in the paper's preset.
///
/// The energy relations of Section III (see [`crate::energy`]) assume the plain update of
/// Eqs. 15–16. What each modification does to them:
/// - the dead zone skips rows whose |e| ≤ threshold: a skipped step changes nothing, so the
///   relations hold trivially for it and unchanged for the others;
/// - leakage (σ-modification) adds −μσ(θ − θ₀): it trades the lossless identity (Eq. 51) for
///   bounded parameters without excitation; the bound of Eq. 42 then holds only up to a term
///   in σ‖θ* − θ₀‖²;
/// - projection onto a ball around θ₀ never increases ‖θ̃‖ when θ* lies in the ball (the ball
///   is convex), so the step inequality of Eq. 40 still holds;
/// - excitation gating skips the whole update when the regressor has changed too little
///   since the previous sample, like the dead zone;
/// - hold-consistent learning skips pairs whose inputs moved during the horizon: skipped
///   steps change nothing, and the kept pairs satisfy the model's assumption, so the
///   disturbance d of Section III no longer carries the effect of unmodelled input moves.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct RobustAdaptation {
    /// No update of a row while its scaled prediction error |e_ρ| is at or below this.
    #[serde(default)]
    pub dead_zone: Option<f64>,
    /// σ of the σ-modification: θ ← θ + μ(eΦ − σ(θ − θ₀)).
    #[serde(default)]
    pub leakage: Option<f64>,
    /// Radius R of the projection that keeps ‖θ_ρ − θ₀,ρ‖ ≤ R for every row (`None`: the
    /// default radius of [`RobustAdaptation::radius`], which scales with the model).
    /// Projection is always on, so no single sample moves θ by more than 2R; a study of
    /// the plain update (Section III's energy relations) sets `f64::MAX`, which never binds.
    #[serde(default)]
    pub projection_radius: Option<f64>,
    /// No update while ‖Φ_ρ,k − Φ_ρ,k−1‖² of every row is below this.
    #[serde(default)]
    pub excitation_threshold: Option<f64>,
    /// Hold-consistent learning (used by [`crate::OnlineLearner`]): with a horizon H > 1 the
    /// model predicts y_{k+H} as if u_k were held for H samples, so a pair (Φ_k, y_{k+H})
    /// whose applied inputs left u_k by more than this (in scaled input units, any channel)
    /// during the horizon contradicts the model's own assumption and is not learned from.
    #[serde(default)]
    pub hold_tolerance: Option<f64>,
}

/// The default projection radius in multiples of max(‖θ₀,ρ‖, √P) (see
/// [`RobustAdaptation::radius`]).
pub const DEFAULT_PROJECTION_FACTOR: f64 = 10.0;

impl RobustAdaptation {
    /// The projection radius of a row whose anchor is `anchor_row` (P entries): the
    /// configured radius, or by default
    ///
    /// ```text
    /// R_ρ = 10 · max(‖θ₀,ρ‖, √P)
    /// ```
    ///
    /// ten times the anchor's size, or ten scaled units per parameter for an anchor near
    /// zero (the model works in scaled units, where a parameter of order one is ordinary).
    pub fn radius(&self, anchor_row: &[f64]) -> f64 {
        self.projection_radius.unwrap_or_else(|| {
            let norm = anchor_row.iter().map(|a| a * a).sum::<f64>();
            let p = anchor_row.len() as f64;
            DEFAULT_PROJECTION_FACTOR * num_traits::Float::sqrt(norm.max(p))
        })
    }

    /// Checks every threshold is finite and non-negative (radius positive).
    ///
    /// # Errors
    ///
    /// [`IdentError::OutOfRange`] naming the field, with its value.
    pub fn validate(&self) -> Result<(), IdentError> {
        let non_negative = [
            ("robust.dead_zone", self.dead_zone),
            ("robust.leakage", self.leakage),
            ("robust.excitation_threshold", self.excitation_threshold),
            ("robust.hold_tolerance", self.hold_tolerance),
        ];
        for (what, value) in non_negative {
            value.map_or(Ok(()), |v| check_non_negative(what, v))?;
        }
        self.projection_radius
            .map_or(Ok(()), |v| check_positive("robust.projection_radius", v))
    }
}

/// How a model adapts: the step-size rule and the robust modifications.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Adaptation {
    /// The step-size rule.
    #[serde(default = "LearningRate::paper")]
    pub learning_rate: LearningRate,
    /// The robust modifications (all off by default).
    #[serde(default)]
    pub robust: RobustAdaptation,
}

impl Default for Adaptation {
    fn default() -> Self {
        Self::paper()
    }
}

impl Adaptation {
    /// The paper's adaptation: normalised LMS with μ̄ = 0.3, no robust modification.
    pub fn paper() -> Self {
        Self {
            learning_rate: LearningRate::paper(),
            robust: RobustAdaptation::default(),
        }
    }

    /// Checks both parts.
    ///
    /// # Errors
    ///
    /// [`IdentError::OutOfRange`] naming the field, with its value.
    pub fn validate(&self) -> Result<(), IdentError> {
        self.learning_rate.validate()?;
        self.robust.validate()
    }
}

/// `Ok` for a finite `value` > 0, else [`IdentError::OutOfRange`] naming `what`.
fn check_positive(what: &'static str, value: f64) -> Result<(), IdentError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(IdentError::OutOfRange {
            what,
            value,
            expected: "finite and > 0",
        })
    }
}

/// `Ok` for a finite `value` ≥ 0, else [`IdentError::OutOfRange`] naming `what`.
fn check_non_negative(what: &'static str, value: f64) -> Result<(), IdentError> {
    if value.is_finite() && value >= 0.0 {
        Ok(())
    } else {
        Err(IdentError::OutOfRange {
            what,
            value,
            expected: "finite and ≥ 0",
        })
    }
}
