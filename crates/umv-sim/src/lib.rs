//! Closed-loop harness, scenarios and reports.
//!
//! The crate is being built; see the workspace `README.md`.
