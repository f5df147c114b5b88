//! Metrics tables: windowed MSE per channel, with the paper's printed figures and claims.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use crate::error::short;
use crate::field::{FieldError, refuse};

/// The cells of one table for one controller: `[window][channel]`.
pub type Cells = Vec<Vec<f64>>;

/// A table of windowed MSE per channel, with the paper's printed figures where it has them.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TableSpec {
    /// E.g. "Table 6".
    pub name: String,
    /// What the table shows.
    #[serde(default)]
    pub title: String,
    /// Tracked channels in the table.
    pub channels: Vec<usize>,
    /// Names of those channels (e.g. "x", "ψ").
    #[serde(default)]
    pub channel_names: Vec<String>,
    /// Time windows [start, end) in s.
    pub windows_s: Vec<[f64; 2]>,
    /// The paper's figures: controller role (`u-model`, `flc`, `smc`) → [`Cells`] as
    /// printed.
    #[serde(default)]
    pub paper: BTreeMap<String, Cells>,
    /// The paper's ranking claims about this table, checked against our runs.
    #[serde(default)]
    pub claims: Vec<ClaimSpec>,
}

/// A ranking claim of the paper: in every selected cell of a table, the controller of `role`
/// has the lowest MSE of the paper's three controllers.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ClaimSpec {
    /// The claim as the paper words it.
    pub text: String,
    /// The role claimed best: `u-model`, `flc` or `smc`.
    pub role: String,
    /// Indices into the table's channels (empty: all).
    #[serde(default)]
    pub channels: Vec<usize>,
    /// Indices into the table's windows (empty: all).
    #[serde(default)]
    pub windows: Vec<usize>,
}

impl TableSpec {
    /// The label of every cell, window after window and channel after channel within a
    /// window (the order of [`Cells`] flattened): "0–20 s, x".
    pub fn cell_labels(&self) -> Vec<String> {
        self.windows_s
            .iter()
            .flat_map(|window| {
                (0..self.channels.len()).map(move |c| {
                    format!("{}–{} s, {}", window[0], window[1], self.channel_name(c))
                })
            })
            .collect()
    }

    /// The name of the table's `c`-th channel ("channel 2" when the file names none).
    pub fn channel_name(&self, c: usize) -> String {
        self.channel_names
            .get(c)
            .cloned()
            .unwrap_or_else(|| format!("channel {}", self.channels.get(c).copied().unwrap_or(c)))
    }

    /// The cells a claim covers, as (window, channel) indices into the table.
    pub fn claim_cells(&self, claim: &ClaimSpec) -> Vec<(usize, usize)> {
        let pick = |chosen: &[usize], all: usize| -> Vec<usize> {
            if chosen.is_empty() {
                (0..all).collect()
            } else {
                chosen.to_vec()
            }
        };
        let windows = pick(&claim.windows, self.windows_s.len());
        let channels = pick(&claim.channels, self.channels.len());
        windows
            .iter()
            .flat_map(|&w| channels.iter().map(move |&c| (w, c)))
            .collect()
    }

    /// Checks the table against the plant's tracked outputs and the run's length; fields
    /// are relative to the table.
    ///
    /// # Errors
    ///
    /// The first refused field.
    pub fn validate(&self, tracked: usize, duration_s: f64) -> Result<(), FieldError> {
        if self.channels.is_empty() {
            return refuse("channels", "at least one channel");
        }
        if let Some(c) = self.channels.iter().find(|&&c| c >= tracked) {
            return refuse(
                "channels",
                format!("{c}: the plant tracks channels 0..{tracked}"),
            );
        }
        if !self.channel_names.is_empty() && self.channel_names.len() != self.channels.len() {
            return refuse(
                "channel_names",
                format!(
                    "{} names for {} channels: one name per channel",
                    self.channel_names.len(),
                    self.channels.len()
                ),
            );
        }
        if self.windows_s.is_empty() {
            return refuse("windows_s", "at least one window");
        }
        for (w, window) in self.windows_s.iter().enumerate() {
            if !(window[0].is_finite() && window[1] > window[0] && window[1] <= duration_s + 1e-9) {
                return refuse(
                    format!("windows_s[{w}]"),
                    format!(
                        "[{}, {}] must be [start, end) with start < end ≤ duration_s = {}",
                        short(window[0]),
                        short(window[1]),
                        short(duration_s)
                    ),
                );
            }
        }
        for (j, claim) in self.claims.iter().enumerate() {
            if claim.channels.iter().any(|&c| c >= self.channels.len())
                || claim.windows.iter().any(|&w| w >= self.windows_s.len())
            {
                return refuse(
                    format!("claims[{j}]"),
                    "channels and windows index the table's own lists",
                );
            }
        }
        for (controller, cells) in &self.paper {
            let field = format!("paper.{controller}");
            if cells.len() != self.windows_s.len()
                || cells.iter().any(|row| row.len() != self.channels.len())
            {
                return refuse(
                    field,
                    "must be [window][channel] like windows_s and channels",
                );
            }
            if let Some(mse) = cells
                .iter()
                .flatten()
                .find(|mse| !(mse.is_finite() && **mse >= 0.0))
            {
                return refuse(
                    field,
                    format!(
                        "{}: the paper's figures are MSEs, finite and ≥ 0",
                        short(*mse)
                    ),
                );
            }
        }
        Ok(())
    }
}
