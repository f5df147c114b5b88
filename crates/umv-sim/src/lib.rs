//! Closed-loop studies of marine-vehicle controllers: the harness that drives any plant of
//! umv-plant with any controller of umv-control on a scenario of umv-scenario, metrics,
//! physical floors, tuning, Monte Carlo sweeps and the runs of the U-model paper's
//! reproduction (Section IV-D, Tables 6–8). Nothing here writes a file: `umv_report` does.
//!
//! - [`simulate`]: one run → [`Record`] (struct-of-arrays, preallocated); [`observe`]: one
//!   run told to any [`Observer`] (recording is only one of them).
//! - [`metrics`]: windowed MSE, running MSE, IAE, ISE, effort, overshoot, settling.
//! - [`compare()`]: every controller of a scenario, in parallel.
//! - [`tuning`]: the documented pattern search every controller gets.
//! - [`sweep`]: the Monte Carlo runner (draws, shards, one row per run).
//! - [`reproduction`]: the paper's experiments and their floors.
//! - [`energy`]: the energy relations of Section III (Eq. 42) on a model with a known θ*.
//! - [`ablation`]: which part of our U-model design makes the paper's structure track.
//! - [`check`]: what a scenario's data checks cannot see (building its plant and
//!   controllers).

pub mod ablation;
mod check;
mod compare;
mod controllers;
pub mod energy;
mod error;
pub mod floor;
mod harness;
pub mod metrics;
mod observer;
mod record;
mod reference;
pub mod reproduction;
pub mod step_check;
pub mod sweep;
pub mod tuning;
mod vehicle;

pub use check::check;
pub use compare::{Comparison, RunResult, compare, evaluate, run_one, score};
pub use controllers::{
    BoxedController, MODEL_PERIOD_TOLERANCE, build, build_umodel, excite, model_file,
};
pub use error::SimError;
pub use harness::{RunOptions, observe, run_loop, simulate};
pub use observer::{Observer, Progress, RunShape, Sample};
pub use record::Record;
pub use reference::Reference;
pub use vehicle::{
    HEADING_CHANNEL, MAX_MEASURED, RovVehicle, SUPPORTED_THRUSTER_COUNTS, Vehicle, axis_reach_n,
    rov_demand_limits, wrap_angle,
};

/// The README's example, compiled and run as a doctest so it cannot rot.
#[doc = include_str!("../../../README.md")]
#[cfg(doctest)]
pub struct ReadmeDoctests;
