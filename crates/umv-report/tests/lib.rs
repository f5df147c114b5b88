//! Integration tests of umv-report, one module per concept.

mod plots;
mod reproduction;
mod sweep;
