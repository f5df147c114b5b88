//! The error type of umv-sim.

use std::path::PathBuf;

use thiserror::Error;

/// What can go wrong in a simulation study.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum SimError {
    /// A scenario file is malformed or a field is out of range.
    #[error("{file}: `{field}`: {reason}")]
    Scenario {
        /// The scenario file (or `<inline>` for one parsed from a string).
        file: String,
        /// The offending field, as a dotted path.
        field: String,
        /// Why it was refused.
        reason: String,
    },
    /// A plant could not be built or stepped.
    #[error("plant: {0}")]
    Plant(#[from] umv_plant::PlantError),
    /// A controller could not be built or stepped.
    #[error("controller: {0}")]
    Control(#[from] umv_control::ControlError),
    /// A model could not be fitted.
    #[error("identification: {0}")]
    Ident(#[from] umv_ident::IdentError),
    /// A file could not be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The operating-system error.
        source: std::io::Error,
    },
    /// A result could not be encoded.
    #[error("{path}: {reason}")]
    Output {
        /// The file.
        path: PathBuf,
        /// Why.
        reason: String,
    },
    /// A results file read back (e.g. a sweep shard's CSV) is malformed or does not fit
    /// with the others.
    #[error("{path}: {reason}")]
    Results {
        /// The file.
        path: PathBuf,
        /// What is wrong with it.
        reason: String,
    },
    /// A named controller is not in the scenario.
    #[error("scenario `{scenario}` has no controller `{name}` (it has: {available})")]
    UnknownController {
        /// The scenario.
        scenario: String,
        /// The name asked for.
        name: String,
        /// The names it has, comma-separated.
        available: String,
    },
}

impl SimError {
    /// A scenario error for `field` of `file`.
    pub fn scenario(file: &str, field: impl Into<String>, reason: impl Into<String>) -> Self {
        Self::Scenario {
            file: file.to_string(),
            field: field.into(),
            reason: reason.into(),
        }
    }

    /// An I/O error on `path`.
    pub fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        Self::Io {
            path: path.into(),
            source,
        }
    }
}
