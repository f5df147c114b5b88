//! `solves` warm-started Newton solves of the 3×3, N = 3 problem of `benches/solve.rs`
//! (`newton 3x3 N=3 warm`): a fixed workload for counting instructions. Instructions per
//! solve = the difference of two runs' counts over the difference of their solve counts
//! (docs/PERFORMANCE.md):
//!
//! ```text
//! cargo build --release -p umv-inverse --example warm_solves
//! valgrind --tool=callgrind target/release/examples/warm_solves 10000
//! ```

use std::hint::black_box;

use umv_inverse::{InverseError, Limits, Solver};

#[path = "../tests/common.rs"]
#[allow(dead_code)]
mod common;

use common::{naive_value, random_vector, rng, well_conditioned};

fn main() -> Result<(), InverseError> {
    let solves: usize = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(10_000);
    let mut rng = rng(2024);
    let model = well_conditioned(&mut rng, 3, 3, 3);
    let u_star = random_vector(&mut rng, 3, 0.8);
    let warm_start = u_star + random_vector(&mut rng, 3, 0.01);
    let target = naive_value(&model, 3, 3, &u_star);
    let limits = Limits::symmetric(3, 1.0)?;
    let solver = Solver::default();
    let mut iterations = 0;
    for _ in 0..solves {
        let (_, report) = solver.solve(
            black_box(&model),
            black_box(&target),
            black_box(&warm_start),
            black_box(&limits),
        )?;
        iterations += report.iterations;
    }
    println!("{iterations} iterations");
    Ok(())
}
