//! Integration tests of umv-sim, one module per concept.

mod floor;
mod fuzz;
mod integration_step;
mod metrics;
mod reproduction;
mod support;
mod sweep;
mod usv3;
mod vehicle;
