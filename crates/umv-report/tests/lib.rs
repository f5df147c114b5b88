//! Integration tests of umv-report, one module per concept.

mod log;
mod plots;
mod reproduction;
mod scenario_report;
mod sweep;
