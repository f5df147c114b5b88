//! Integration tests of umv-sim, one module per concept.

mod floor;
mod fuzz;
mod metrics;
mod plots;
mod reproduce;
mod scenario;
mod sweep;
