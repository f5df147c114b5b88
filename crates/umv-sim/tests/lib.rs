//! Integration tests of umv-sim, one module per concept.

mod commands;
mod energy;
mod floor;
mod fuzz;
mod metrics;
mod reference;
mod support;
mod sweep;
mod usv3;
mod vehicle;
