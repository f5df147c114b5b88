//! Command limits shared by every controller: the last line of defence between a control
//! law and an actuator.

use alloc::vec::Vec;

use serde::{Deserialize, Serialize};

use crate::ControlError;

/// The bound of an unlimited channel ([`CommandLimits::unlimited`]): the largest finite
/// `f64`, so that a clamped command is always finite.
pub const UNLIMITED_BOUND: f64 = f64::MAX;

/// Per-channel box limits `lower ≤ u ≤ upper` on a controller's command.
///
/// Every bound is finite and `lower ≤ upper`, so a clamped command is finite; an unlimited
/// channel (the paper's unlimited mode) has the bounds ±[`UNLIMITED_BOUND`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "LimitsRepr", into = "LimitsRepr")]
pub struct CommandLimits {
    lower: Vec<f64>,
    upper: Vec<f64>,
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct LimitsRepr {
    lower: Vec<f64>,
    upper: Vec<f64>,
}

impl TryFrom<LimitsRepr> for CommandLimits {
    type Error = ControlError;
    fn try_from(repr: LimitsRepr) -> Result<Self, Self::Error> {
        Self::new(repr.lower, repr.upper)
    }
}

impl From<CommandLimits> for LimitsRepr {
    fn from(limits: CommandLimits) -> Self {
        Self {
            lower: limits.lower,
            upper: limits.upper,
        }
    }
}

impl CommandLimits {
    /// Limits from per-channel lower and upper bounds.
    ///
    /// # Errors
    ///
    /// [`ControlError::Dimension`] when the lengths differ; [`ControlError::OutOfRange`]
    /// with the offending bound when a bound is not finite (NaN or ±∞: use
    /// ±[`UNLIMITED_BOUND`] for an open side) or a lower bound exceeds its upper bound.
    pub fn new(lower: Vec<f64>, upper: Vec<f64>) -> Result<Self, ControlError> {
        if lower.len() != upper.len() {
            return Err(ControlError::Dimension {
                what: "command limits (upper vs lower)",
                expected: lower.len(),
                got: upper.len(),
            });
        }
        for (&lo, &hi) in lower.iter().zip(&upper) {
            for (what, value) in [("command limits lower", lo), ("command limits upper", hi)] {
                if !value.is_finite() {
                    return Err(ControlError::OutOfRange {
                        what,
                        value,
                        expected: "finite (an open side is ±UNLIMITED_BOUND)",
                    });
                }
            }
            if lo > hi {
                return Err(ControlError::OutOfRange {
                    what: "command limits lower",
                    value: lo,
                    expected: "≤ its upper bound",
                });
            }
        }
        Ok(Self { lower, upper })
    }

    /// Symmetric limits `−bound ≤ u ≤ bound` on `channels` channels.
    ///
    /// # Errors
    ///
    /// [`ControlError::OutOfRange`] when `bound` is negative or not finite.
    pub fn symmetric(channels: usize, bound: f64) -> Result<Self, ControlError> {
        Self::new(alloc::vec![-bound; channels], alloc::vec![bound; channels])
    }

    /// No limits on `channels` channels (the paper's unlimited mode): the bounds
    /// ±[`UNLIMITED_BOUND`], so every command is still finite.
    pub fn unlimited(channels: usize) -> Self {
        Self {
            lower: alloc::vec![-UNLIMITED_BOUND; channels],
            upper: alloc::vec![UNLIMITED_BOUND; channels],
        }
    }

    /// Number of channels.
    pub fn len(&self) -> usize {
        self.lower.len()
    }

    /// Whether there are no channels.
    pub fn is_empty(&self) -> bool {
        self.lower.is_empty()
    }

    /// Lower bounds.
    pub fn lower(&self) -> &[f64] {
        &self.lower
    }

    /// Upper bounds.
    pub fn upper(&self) -> &[f64] {
        &self.upper
    }

    /// Clamps `value` to channel `i`'s limits. Returns the clamped value and whether it was
    /// clipped. A NaN value is returned as NaN: callers must guard NaN before (see
    /// [`CommandLimits::apply`]).
    pub fn clamp(&self, i: usize, value: f64) -> (f64, bool) {
        let clamped = value.clamp(self.lower[i], self.upper[i]);
        (clamped, clamped != value)
    }

    /// Writes `candidate` into `command`, clamped to the limits; any non-finite candidate
    /// entry is replaced by the matching entry of `fallback` (the last safe command).
    /// Returns whether any entry was clipped or replaced.
    ///
    /// `fallback` must itself be finite and inside the limits (controllers start it at the
    /// clamped zero command); the result then always is.
    pub fn apply(&self, candidate: &[f64], fallback: &[f64], command: &mut [f64]) -> bool {
        let mut clipped = false;
        for (i, ((out, &c), &f)) in command.iter_mut().zip(candidate).zip(fallback).enumerate() {
            if c.is_finite() {
                let (value, was_clipped) = self.clamp(i, c);
                *out = value;
                clipped |= was_clipped;
            } else {
                *out = f;
                clipped = true;
            }
        }
        clipped
    }

    /// The admissible command closest to zero on every channel (the safe initial command).
    pub fn zero_command(&self, command: &mut [f64]) {
        for (i, out) in command.iter_mut().enumerate() {
            *out = self.clamp(i, 0.0).0;
        }
    }
}
