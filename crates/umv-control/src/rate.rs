//! Rate estimation shared by the baselines: ė by backward difference, with an optional
//! first-order low-pass.
//!
//! The raw rate of a sampled signal x is the backward difference
//! ẋ_k ≈ (x_k − x_{k−1}) / h. With a filter time constant T_f > 0 it passes through the
//! backward-Euler discretisation of 1/(T_f s + 1):
//!
//! ```text
//! d_k = (T_f d_{k−1} + (x_k − x_{k−1})) / (T_f + h)
//!     = (1 − α) d_{k−1} + α (x_k − x_{k−1}) / h,        α = h / (T_f + h)
//! ```
//!
//! i.e. the filtered derivative s/(T_f s + 1) (Åström and Hägglund 2006, ch. 3).
//! The first sample after construction or reset has no predecessor and gives rate 0, so a
//! controller does not kick when it starts.

use serde::{Deserialize, Serialize};

use crate::ControlError;
use crate::validate;

/// Which signal's rate feeds a controller's ė.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DerivativeSource {
    /// The rate of the error itself, ė = ṙ − ẏ (for e = r − y): the textbook definition.
    /// A reference step gives a one-sample spike of size Δr/h ("derivative kick").
    Error,
    /// The rate of the measurement only, ė = −ẏ (for e = r − y): the reference is treated
    /// as constant (ṙ = 0), so reference steps cause no kick.
    Measurement,
}

/// Checks a sample period and returns it.
///
/// # Errors
///
/// [`ControlError::OutOfRange`] unless `sample_period_s` is finite and > 0.
pub(crate) fn check_sample_period(sample_period_s: f64) -> Result<f64, ControlError> {
    validate::positive("sample_period_s", sample_period_s)
}

/// Clamps ±∞ to ±[`f64::MAX`], so that state built from finite inputs stays finite even
/// when a difference of huge values overflows. NaN is returned unchanged.
pub(crate) fn saturate_finite(x: f64) -> f64 {
    x.clamp(f64::MIN, f64::MAX)
}

/// Backward-difference differentiator with an optional first-order low-pass (module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Differentiator {
    inverse_period: f64,
    /// α = h / (T_f + h); 1 without filter.
    alpha: f64,
    previous: Option<f64>,
    rate: f64,
}

impl Differentiator {
    /// A differentiator at sample period `h` with filter time constant `t_f` (0 = no
    /// filter). Both must already be validated (h > 0, t_f ≥ 0, finite).
    fn new(sample_period_s: f64, filter_time_constant_s: f64) -> Self {
        Self {
            inverse_period: 1.0 / sample_period_s,
            alpha: sample_period_s / (filter_time_constant_s + sample_period_s),
            previous: None,
            rate: 0.0,
        }
    }

    /// Takes the next finite sample `x` and returns the (filtered) rate estimate, always
    /// finite.
    fn update(&mut self, x: f64) -> f64 {
        if let Some(previous) = self.previous {
            // Finite − finite is never NaN; an overflow to ±∞ saturates.
            let raw = saturate_finite((x - previous) * self.inverse_period);
            // A convex combination of two finite values: finite after saturation.
            self.rate = saturate_finite((1.0 - self.alpha) * self.rate + self.alpha * raw);
        }
        self.previous = Some(x);
        self.rate
    }

    fn reset(&mut self) {
        self.previous = None;
        self.rate = 0.0;
    }
}

/// The rates a controller needs at one sample: the measurement's ẏ and the reference's ṙ
/// (0 under [`DerivativeSource::Measurement`]). Both are finite.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Rates {
    /// ẏ, the measurement's rate.
    pub(crate) measurement: f64,
    /// ṙ, the reference's rate, or 0 when the derivative is taken on the measurement.
    pub(crate) reference: f64,
}

/// Rate estimator for one channel: differentiates the measurement, and the reference too
/// when the derivative is taken on the error.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct RateEstimator {
    source: DerivativeSource,
    measurement: Differentiator,
    reference: Differentiator,
}

impl RateEstimator {
    /// A rate estimator for sample period `sample_period_s` with low-pass time constant
    /// `filter_time_constant_s` (0 = pure backward difference).
    ///
    /// # Errors
    ///
    /// [`ControlError::OutOfRange`] when the sample period is not finite and > 0, or the
    /// time constant not finite and ≥ 0.
    pub(crate) fn new(
        source: DerivativeSource,
        sample_period_s: f64,
        filter_time_constant_s: f64,
    ) -> Result<Self, ControlError> {
        let h = check_sample_period(sample_period_s)?;
        let t_f = validate::non_negative("derivative_filter_s", filter_time_constant_s)?;
        let differentiator = Differentiator::new(h, t_f);
        Ok(Self {
            source,
            measurement: differentiator,
            reference: differentiator,
        })
    }

    /// Takes the next finite reference and measurement and returns their rates.
    pub(crate) fn update(&mut self, reference: f64, measurement: f64) -> Rates {
        let reference_rate = match self.source {
            DerivativeSource::Error => self.reference.update(reference),
            DerivativeSource::Measurement => 0.0,
        };
        Rates {
            measurement: self.measurement.update(measurement),
            reference: reference_rate,
        }
    }

    /// Forgets the past samples: the next rate is 0.
    pub(crate) fn reset(&mut self) {
        self.measurement.reset();
        self.reference.reset();
    }
}
