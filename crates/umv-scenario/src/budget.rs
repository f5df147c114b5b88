//! The effort budget of a scenario's tuning: the common bound on every tuned controller's
//! commands, so that a comparison in the paper's unlimited mode is one at equal effort and
//! not a gain race.

use serde::{Deserialize, Serialize};

use crate::error::short;
use crate::field::{FieldError, positive, refuse};

/// Bounds on the commands of a whole run, per command channel, which every tuned controller
/// of the scenario must respect: tuning minimises the MSE subject to them
/// (`umv_sim::tuning`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EffortBudget {
    /// Largest |u| per command channel.
    pub peak: Vec<f64>,
    /// Largest RMS of u over a run per command channel (empty: no RMS bound).
    #[serde(default)]
    pub rms: Vec<f64>,
    /// Where the figures come from, for the report (e.g. "the realistic mode's limits").
    pub source: String,
}

impl EffortBudget {
    /// How far a run's effort exceeds the budget: the sum over the channels of
    /// max(0, peak/peak bound − 1) and max(0, RMS/RMS bound − 1), so 0 exactly when the run
    /// is within the budget (+∞ for a non-finite effort). A sum rather than the largest
    /// excess, so that bringing any one channel closer to its bound counts. `peak` and
    /// `rms` hold the run's figures per command channel.
    pub fn excess(&self, peak: &[f64], rms: &[f64]) -> f64 {
        let over = |value: &f64, bound: &f64| {
            if value.is_finite() {
                (value / bound - 1.0).max(0.0)
            } else {
                f64::INFINITY
            }
        };
        let peaks = peak.iter().zip(&self.peak).map(|(v, b)| over(v, b));
        let rmss = rms.iter().zip(&self.rms).map(|(v, b)| over(v, b));
        peaks.chain(rmss).sum()
    }

    /// Checks that every bound is finite and positive and that the RMS bounds, when given,
    /// are one per peak bound.
    ///
    /// # Errors
    ///
    /// The refused field and the offending value.
    pub fn validate(&self) -> Result<(), FieldError> {
        if self.peak.is_empty() {
            return refuse("peak", "one bound per command channel");
        }
        if !self.rms.is_empty() && self.rms.len() != self.peak.len() {
            return refuse(
                "rms",
                format!(
                    "{} entries: must be empty or one per peak bound ({})",
                    self.rms.len(),
                    self.peak.len()
                ),
            );
        }
        for (field, values) in [("peak", &self.peak), ("rms", &self.rms)] {
            if let Some((i, v)) = values.iter().enumerate().find(|(_, v)| !positive(**v)) {
                return refuse(
                    format!("{field}[{i}]"),
                    format!("{} must be finite and positive", short(*v)),
                );
            }
        }
        Ok(())
    }
}
