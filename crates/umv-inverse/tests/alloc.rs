//! The MIMO solve allocates nothing: 10,000 solves under a counting global allocator.
//!
//! Its own test binary, because it replaces the global allocator; stats_alloc counts without
//! unsafe code of ours.

use stats_alloc::{INSTRUMENTED_SYSTEM, Region, StatsAlloc};
use std::alloc::System;

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use umv_inverse::{Limits, Matrix, PolynomialModel, Solver, SolverSettings, Vector};

#[global_allocator]
static GLOBAL: &StatsAlloc<System> = &INSTRUMENTED_SYSTEM;

/// Number of heap allocations (and reallocations) made while `f` runs. The counter is
/// global, so the checks below run one after another on the only thread (see `main`).
fn allocations_in(f: impl FnOnce()) -> usize {
    let region = Region::new(GLOBAL);
    f();
    let change = region.change();
    change.allocations + change.reallocations
}

/// A model with a dominant diagonal linear term and small higher powers.
fn model(rng: &mut ChaCha8Rng, r: usize, n: usize, degree: usize) -> PolynomialModel {
    let mut model = PolynomialModel::new(r, n, degree).expect("valid dimensions");
    for j in 1..=degree {
        let b = Matrix::from_fn(|row, col| {
            let small: f64 = rng.random_range(-0.05..=0.05);
            if j == 1 && row == col {
                1.5 + small
            } else {
                small
            }
        });
        model.set_coefficient(j, &b).expect("finite");
    }
    model
}

/// The whole check, run by `main`: the counter is global, so nothing else may run at the
/// same time.
fn ten_thousand_solves_allocate_nothing() {
    // The counter works: an allocation inside the measured closure is seen.
    let seen = allocations_in(|| {
        let v: Vec<u8> = Vec::with_capacity(std::hint::black_box(64));
        std::hint::black_box(&v);
    });
    assert_eq!(seen, 1);

    let mut rng = ChaCha8Rng::seed_from_u64(5);
    // Square, tall (Gauss–Newton), wide (minimum norm), and a rank-deficient model with
    // tight limits (damped steps, active limits): every branch of the solver.
    let mut rank_deficient = model(&mut rng, 3, 3, 3);
    let mut b1 = rank_deficient.coefficient(1).expect("N = 3");
    let first = b1.column(0).into_owned();
    b1.set_column(2, &first);
    rank_deficient.set_coefficient(1, &b1).expect("finite");
    let cases = [
        (
            model(&mut rng, 3, 3, 3),
            Limits::symmetric(3, 1.0).expect("valid"),
        ),
        (
            model(&mut rng, 6, 6, 5),
            Limits::unbounded(6).expect("valid"),
        ),
        (
            model(&mut rng, 5, 2, 3),
            Limits::symmetric(2, 1.0).expect("valid"),
        ),
        (
            model(&mut rng, 2, 5, 3),
            Limits::symmetric(5, 1.0).expect("valid"),
        ),
        (rank_deficient, Limits::symmetric(3, 0.2).expect("valid")),
    ];
    let targets: Vec<Vector> = (0..2_000)
        .map(|_| Vector::from_fn(|_, _| rng.random_range(-1.0..=1.0)))
        .collect();
    let solver = Solver::new(SolverSettings::default()).expect("valid settings");
    let mut solves = 0;
    let mut damped_or_limited = 0;
    let allocations = allocations_in(|| {
        for (model, limits) in &cases {
            let mut warm_start = Vector::zeros();
            for target in &targets {
                let (u, report) = solver
                    .solve(model, target, &warm_start, limits)
                    .expect("finite problem");
                warm_start = u;
                solves += 1;
                if !report.converged || report.residual_norm > 1e-10 {
                    damped_or_limited += 1;
                }
            }
        }
    });
    assert_eq!(solves, 10_000);
    // The hard cases really ran (the rank-deficient/limited problems cannot all be met).
    assert!(damped_or_limited > 0);
    assert_eq!(
        allocations, 0,
        "{allocations} allocations in {solves} solves"
    );
}

/// The binary has no test harness (`harness = false`): its only thread is this one, so the
/// global counter sees nothing but the code under test.
fn main() {
    ten_thousand_solves_allocate_nothing();
    println!("test result: ok. 1 passed; 0 failed; 0 ignored; 0 measured; 0 filtered out");
}
