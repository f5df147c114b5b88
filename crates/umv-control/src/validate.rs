//! Parameter checks shared by the controllers' constructors.

use crate::ControlError;

/// Requires `value` to be finite and strictly positive.
///
/// # Errors
///
/// [`ControlError::OutOfRange`] naming the parameter otherwise.
pub(crate) fn positive(what: &'static str, value: f64) -> Result<f64, ControlError> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(ControlError::OutOfRange {
            what,
            value,
            expected: "finite and > 0",
        })
    }
}

/// Requires `value` to be finite and non-negative.
///
/// # Errors
///
/// [`ControlError::OutOfRange`] naming the parameter otherwise.
pub(crate) fn non_negative(what: &'static str, value: f64) -> Result<f64, ControlError> {
    if value.is_finite() && value >= 0.0 {
        Ok(value)
    } else {
        Err(ControlError::OutOfRange {
            what,
            value,
            expected: "finite and ≥ 0",
        })
    }
}
