//! Integration tests of umv-report, one module per concept.

mod integration_step;
mod log;
mod plots;
mod reproduction;
mod reproduction_runs;
mod scenario_report;
mod sweep;
// The scenario fixtures are umv-sim's (one file, shared); this binary uses some of them.
#[allow(dead_code)]
#[path = "../../umv-sim/tests/support.rs"]
mod support;
