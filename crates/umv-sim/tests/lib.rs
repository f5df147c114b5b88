//! Integration tests of umv-sim, one module per concept.

mod commands;
mod floor;
mod fuzz;
mod integration_step;
mod metrics;
mod reproduction;
mod support;
mod sweep;
mod vehicle;
