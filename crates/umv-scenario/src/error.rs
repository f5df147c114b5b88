//! The error type of umv-scenario.

use std::path::PathBuf;

use thiserror::Error;

/// What can be wrong with a scenario file.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum ScenarioError {
    /// A field is malformed or out of range.
    #[error("{file}{}: `{field}`: {reason}", at_line(*.line_column))]
    Invalid {
        /// The scenario file (or `<inline>` for one parsed from a string).
        file: String,
        /// The offending field, as a dotted path (`controllers[6].settings.model.degree`).
        field: String,
        /// Line and column (1-based) in the file, when the parser knows them.
        line_column: Option<(usize, usize)>,
        /// Why it was refused, with the offending value.
        reason: String,
    },
    /// The file could not be read.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The operating-system error.
        source: std::io::Error,
    },
    /// The scenario could not be written back as TOML.
    #[error("scenario `{name}`: cannot be written as TOML: {reason}")]
    Encode {
        /// The scenario's name.
        name: String,
        /// Why.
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

/// `:line:column` when known.
fn at_line(line_column: Option<(usize, usize)>) -> String {
    line_column.map_or_else(String::new, |(line, column)| format!(":{line}:{column}"))
}

impl ScenarioError {
    /// An invalid-field error for `field` of `file`, without a position.
    pub fn invalid(file: &str, field: impl Into<String>, reason: impl Into<String>) -> Self {
        Self::Invalid {
            file: file.to_string(),
            field: field.into(),
            line_column: None,
            reason: reason.into(),
        }
    }
}

/// A number in short form for messages: `1e300`, `0.25`, `-3.5e-7`, never 300 digits.
pub fn short(value: f64) -> String {
    if value == 0.0 || !value.is_finite() || (1e-3..1e6).contains(&value.abs()) {
        format!("{value}")
    } else {
        format!("{value:e}")
    }
}
