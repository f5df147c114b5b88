//! SNAME 6-DOF marine-vehicle models for control studies.
//!
//! The crate is being built; see the workspace `README.md`.
