//! Closed-loop studies of marine-vehicle controllers: the harness that drives any plant of
//! umv-plant with any controller of umv-control, scenario files, metrics, tuning, sweeps and
//! the reproduction of the U-model paper's experiments (Section IV-D, Tables 6–8,
//! Figs. 6–11).
//!
//! - [`Scenario`]: a TOML study (plant, reference, events, tables, controllers).
//! - [`simulate`]: one run → [`Record`] (struct-of-arrays, preallocated).
//! - [`metrics`]: windowed MSE, running MSE, IAE, ISE, effort, overshoot, settling.
//! - [`compare()`]: every controller of a scenario, in parallel.

pub mod compare;
pub mod controllers;
mod error;
pub mod floor;
pub mod harness;
pub mod metrics;
pub mod output;
pub mod plots;
pub mod record;
pub mod reference;
pub mod report;
pub mod reproduce;
pub mod scenario;
pub mod sweep;
pub mod tuning;
pub mod vehicle;

pub use compare::{Comparison, RunResult, compare};
pub use error::SimError;
pub use harness::{RunOptions, simulate};
pub use record::Record;
pub use scenario::{ControllerSpec, Scenario};

/// The README's example, compiled and run as a doctest so it cannot rot.
#[doc = include_str!("../../../README.md")]
#[cfg(doctest)]
pub struct ReadmeDoctests;
