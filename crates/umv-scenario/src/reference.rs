//! The reference of a scenario: one schedule per tracked channel.

use serde::{Deserialize, Serialize};

use crate::error::short;
use crate::field::{FieldError, refuse};

/// The reference: one schedule per tracked channel.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ReferenceSpec {
    /// Schedules, in the order of the tracked outputs.
    pub channels: Vec<ChannelSchedule>,
}

/// A piecewise-constant (steps, waypoints) or piecewise-linear (ramps) schedule.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ChannelSchedule {
    /// Increasing times, s; the first must be 0.
    pub times_s: Vec<f64>,
    /// Value from each time on (steps) or at each time (linear).
    pub values: Vec<f64>,
    /// How values between the times are formed.
    #[serde(default)]
    pub interpolation: Interpolation,
    /// Unit of `values` in the file (converted to SI on reading).
    #[serde(default)]
    pub unit: Unit,
}

/// Interpolation of a schedule.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum Interpolation {
    /// Hold each value until the next time (steps, waypoints).
    #[default]
    Steps,
    /// Linear between the points, the last value held after the last time (ramps).
    Linear,
}

/// Unit of a schedule's values in the file.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum Unit {
    /// SI as the channel is (m, rad, m/s).
    #[default]
    Si,
    /// Degrees, converted to radians.
    Degrees,
}

impl Unit {
    /// The factor from the file's unit to SI.
    pub fn to_si(self) -> f64 {
        match self {
            Self::Si => 1.0,
            Self::Degrees => std::f64::consts::PI / 180.0,
        }
    }
}

impl ReferenceSpec {
    /// Checks one schedule per tracked output, each valid; fields are relative to
    /// `reference`.
    ///
    /// # Errors
    ///
    /// The first refused field.
    pub fn validate(&self, tracked: usize) -> Result<(), FieldError> {
        if self.channels.len() != tracked {
            return refuse(
                "channels",
                format!(
                    "{} schedules given; the plant tracks {tracked} outputs: give one each",
                    self.channels.len()
                ),
            );
        }
        for (i, channel) in self.channels.iter().enumerate() {
            channel
                .validate()
                .map_err(|err| err.within(&format!("channels[{i}]")))?;
        }
        Ok(())
    }
}

impl ChannelSchedule {
    /// Checks the times (from 0, strictly increasing, finite) and values (finite, one per
    /// time).
    ///
    /// # Errors
    ///
    /// The first refused field.
    pub fn validate(&self) -> Result<(), FieldError> {
        if self.times_s.is_empty() || self.times_s.len() != self.values.len() {
            return refuse(
                "",
                format!(
                    "times_s ({}) and values ({}) must be non-empty and equally long",
                    self.times_s.len(),
                    self.values.len()
                ),
            );
        }
        if let Some(v) = self.times_s.iter().find(|v| !v.is_finite()) {
            return refuse("times_s", format!("{} is not finite", short(*v)));
        }
        if let Some(v) = self.values.iter().find(|v| !v.is_finite()) {
            return refuse("values", format!("{} is not finite", short(*v)));
        }
        if self.times_s[0] != 0.0 {
            return refuse(
                "times_s",
                format!("must start at 0, starts at {}", short(self.times_s[0])),
            );
        }
        if let Some(w) = self.times_s.windows(2).find(|w| w[1] <= w[0]) {
            return refuse(
                "times_s",
                format!(
                    "must be strictly increasing ({} then {})",
                    short(w[0]),
                    short(w[1])
                ),
            );
        }
        Ok(())
    }
}
