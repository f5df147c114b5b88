//! What `umv identify` reads from a log and fits: the log's columns, the part held out for
//! scoring and the U-model structure, as a small TOML file.
//!
//! ```toml
//! held_out_fraction = 0.25
//!
//! [columns]
//! time = "t_s"
//! commands = ["rudder_rad", "thruster_cmd"]
//! outputs = ["psi_rad", "u_mps"]
//!
//! [model]
//! outputs = 2
//! inputs = 2
//! degree = 1
//! horizon = [20, 200]
//! free_response = { linear = { difference_scale = [0.001, 0.001] }, bias = true }
//! ```

use std::path::Path;

use serde::{Deserialize, Serialize};
use umv_ident::UModelConfig;

use crate::error::{ScenarioError, short};
use crate::field::{FieldError, refuse};

/// The held-out part of a log when a file does not say: the last quarter.
pub const DEFAULT_HELD_OUT_FRACTION: f64 = 0.25;

/// The columns of a log: a header row names them, one row per sample follows.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LogColumns {
    /// The time column, s (default `t_s`, what `umv run --log-csv` writes).
    #[serde(default = "default_time")]
    pub time: String,
    /// The command columns u_k, in the model's input order.
    #[serde(default)]
    pub commands: Vec<String>,
    /// The measured output columns y_k (measured before u_k acts), in the model's output
    /// order.
    #[serde(default)]
    pub outputs: Vec<String>,
}

fn default_time() -> String {
    "t_s".to_string()
}

impl Default for LogColumns {
    fn default() -> Self {
        Self {
            time: default_time(),
            commands: Vec::new(),
            outputs: Vec::new(),
        }
    }
}

impl LogColumns {
    /// Every column name, time first.
    pub fn names(&self) -> impl Iterator<Item = &str> {
        std::iter::once(self.time.as_str())
            .chain(self.commands.iter().map(String::as_str))
            .chain(self.outputs.iter().map(String::as_str))
    }
}

/// An identification: which columns of the log, how much of it to hold out, and the
/// structure to fit.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct IdentifySpec {
    /// The log's columns.
    #[serde(default)]
    pub columns: LogColumns,
    /// The fraction of the log's rows, at its end, held out from the fit and scored
    /// (0 < f < 1; default [`DEFAULT_HELD_OUT_FRACTION`]).
    #[serde(default = "default_held_out_fraction")]
    pub held_out_fraction: f64,
    /// The U-model structure (`None`: given another way, e.g. a scenario's controller).
    #[serde(default)]
    pub model: Option<UModelConfig>,
}

fn default_held_out_fraction() -> f64 {
    DEFAULT_HELD_OUT_FRACTION
}

impl Default for IdentifySpec {
    fn default() -> Self {
        Self {
            columns: LogColumns::default(),
            held_out_fraction: DEFAULT_HELD_OUT_FRACTION,
            model: None,
        }
    }
}

impl IdentifySpec {
    /// Reads an identification file; it is validated by [`IdentifySpec::validate`] once
    /// complete (a command line may add columns or the model).
    ///
    /// # Errors
    ///
    /// [`ScenarioError::Io`] if the file cannot be read, [`ScenarioError::Invalid`] naming
    /// the file, the field, its line and column if it cannot be parsed.
    pub fn from_file(path: &Path) -> Result<Self, ScenarioError> {
        let text = std::fs::read_to_string(path).map_err(|source| ScenarioError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        crate::parse::from_toml(&text, &path.display().to_string())
    }

    /// Checks the columns (named, distinct, one per model input and output), the fraction
    /// and the model.
    ///
    /// # Errors
    ///
    /// The first refused field.
    pub fn validate(&self) -> Result<(), FieldError> {
        let columns = &self.columns;
        let names: Vec<&str> = columns.names().collect();
        for (i, name) in names.iter().enumerate() {
            if name.trim().is_empty() {
                return refuse("columns", "a column name is empty");
            }
            if names[..i].contains(name) {
                return refuse("columns", format!("`{name}` is named twice"));
            }
        }
        if !(self.held_out_fraction > 0.0 && self.held_out_fraction < 1.0) {
            return refuse(
                "held_out_fraction",
                format!(
                    "{} must lie between 0 and 1, both excluded",
                    short(self.held_out_fraction)
                ),
            );
        }
        let Some(model) = &self.model else {
            return refuse("model", "no U-model structure given");
        };
        model
            .validate()
            .or_else(|err| refuse("model", err.to_string()))?;
        for (field, given, expected, what) in [
            (
                "columns.commands",
                columns.commands.len(),
                model.inputs,
                "inputs",
            ),
            (
                "columns.outputs",
                columns.outputs.len(),
                model.outputs,
                "outputs",
            ),
        ] {
            if given != expected {
                return refuse(
                    field,
                    format!("{given} columns named, the model has {expected} {what}"),
                );
            }
        }
        Ok(())
    }
}
