//! The error type of umv-control.

use thiserror::Error;

/// What can go wrong when building or stepping a controller.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum ControlError {
    /// A slice or setting has the wrong length.
    #[error("{what}: expected length {expected}, got {got}")]
    Dimension {
        /// Which slice or setting.
        what: &'static str,
        /// The length the controller was built for.
        expected: usize,
        /// The length it was given.
        got: usize,
    },
    /// A setting whose fault is not one number (a structure, a combination of settings).
    #[error("invalid parameter `{what}`: {reason}")]
    Invalid {
        /// Which parameter.
        what: &'static str,
        /// Why it is invalid.
        reason: &'static str,
    },
    /// A numeric parameter is NaN, infinite or outside its valid range.
    #[error("parameter `{what}` = {value} is out of range: expected {expected}")]
    OutOfRange {
        /// Which parameter.
        what: &'static str,
        /// The value it was given.
        value: f64,
        /// The range it must lie in, e.g. `"finite and > 0"`.
        expected: &'static str,
    },
    /// The U-model could not be built or updated.
    #[error("U-model: {0}")]
    Model(#[from] umv_ident::IdentError),
    /// The Newton–Raphson inverse could not be built.
    #[error("inverse: {0}")]
    Inverse(#[from] umv_inverse::InverseError),
}
