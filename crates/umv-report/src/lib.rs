//! Reports of umv studies: CSV time series, JSON summaries, Markdown tables, SVG figures,
//! the reproduction report of the U-model paper and the tables of Monte Carlo sweeps.
//!
//! The simulator (`umv_sim`) computes and writes nothing; this crate turns its results
//! into files, every one written atomically (a temporary file renamed into place), so that
//! a reader never sees a half-written file. A user who embeds the simulator does not
//! compile plotters or csv.
//!
//! - [`output`]: a run's time series as CSV, JSON of any result, atomic writes.
//! - [`log`]: identification logs (time, commands, measured outputs) written and read back,
//!   every malformed row refused with its line and column.
//! - [`figures`]: a reproduction's files: CSVs, figures, `summary.json`, `REPORT.md`.
//! - [`ablation`]: the ablation of the paper's U-model structure against ours.
//! - [`report`]: the reproduction report (the paper's Tables 6–8 beside ours, every
//!   ranking claim checked).
//! - [`plots`]: the SVG figures.
//! - [`sweep`]: a sweep's rows as CSV (written and read back), shard merging, the
//!   aggregate per controller and per fault, its Markdown and box plots.

pub mod ablation;
mod error;
pub mod figures;
mod folder;
mod format;
pub mod log;
pub mod output;
pub mod plots;
mod quantile;
pub mod report;
pub mod sweep;
pub mod verdict;

pub use error::ReportError;
pub use folder::{HeldFolder, LOCK_FILE, TEMP_PREFIX};
pub use format::format_mse;
pub use quantile::quantile;
