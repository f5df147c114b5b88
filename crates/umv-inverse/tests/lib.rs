//! Integration tests of umv-inverse (one binary; see each module).

mod common;
mod convex;
mod errors;
mod model;
mod mutants;
mod overdetermined;
mod robustness;
mod siso;
mod square;
mod underdetermined;
