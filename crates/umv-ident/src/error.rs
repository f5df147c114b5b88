//! The error type of umv-ident.

use thiserror::Error;

/// What can go wrong when building, updating or fitting a U-model.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum IdentError {
    /// A configuration whose fault is not one number (a structure, a combination of
    /// fields).
    #[error("invalid U-model configuration `{what}`: {reason}")]
    Invalid {
        /// The offending field, as named in the configuration.
        what: &'static str,
        /// Why it is invalid.
        reason: &'static str,
    },
    /// One configuration or saved number is NaN, infinite or outside the range a model can
    /// work with (e.g. a degree of 7, an RBF centre of 1e308 or a scale of 1e-320).
    #[error("U-model `{what}` = {value:e} is out of range: expected {expected}")]
    OutOfRange {
        /// The offending field, as named in the configuration or saved model.
        what: &'static str,
        /// The value it had.
        value: f64,
        /// The range it must lie in.
        expected: &'static str,
    },
    /// A slice has the wrong length.
    #[error("{what}: expected length {expected}, got {got}")]
    Dimension {
        /// Which slice.
        what: &'static str,
        /// The length the model was built for.
        expected: usize,
        /// The length it was given.
        got: usize,
    },
    /// A signal or parameter is NaN or infinite; nothing was changed.
    #[error("{what} is not finite; the model was left untouched")]
    NonFinite {
        /// Which signal.
        what: &'static str,
    },
    /// A regressor row is zero while the normalised step has ε = 0 (μ would be infinite).
    #[error("regressor row {row} is zero and the normalised learning rate has ε = 0")]
    ZeroRegressor {
        /// The output row.
        row: usize,
    },
    /// A batch fit could not be made.
    #[error(
        "batch identification: {reason} ({samples} usable samples, {parameters} parameters per row)"
    )]
    Batch {
        /// Why the fit failed.
        reason: &'static str,
        /// Samples available after the horizon and lags are accounted for.
        samples: usize,
        /// Parameters per output row.
        parameters: usize,
    },
}
