//! Placeholder so the workspace manifest parses; replaced by the solver benchmark.
fn main() {}
