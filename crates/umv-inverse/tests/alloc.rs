//! The MIMO solve allocates nothing: 10,000 solves under a counting global allocator.
//!
//! Its own test binary, because it replaces the global allocator. The counter is per
//! thread, so the test harness's own allocations on other threads do not count.

// The allocator wrapper needs `unsafe impl GlobalAlloc`; the library itself forbids unsafe
// code (`#![forbid(unsafe_code)]` in src/lib.rs).
#![allow(unsafe_code)]

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use umv_inverse::{Limits, Matrix, PolynomialModel, Solver, SolverSettings, Vector};

thread_local! {
    /// Allocations (alloc, alloc_zeroed, realloc) made by this thread.
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

/// The system allocator, counting calls per thread.
struct Counting;

fn count() {
    // `try_with`: the thread-local may be gone during thread teardown.
    let _ = ALLOCATIONS.try_with(|n| n.set(n.get() + 1));
}

// SAFETY: every method forwards to `System` with the caller's arguments unchanged.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count();
        // SAFETY: forwarded contract.
        unsafe { System.alloc(layout) }
    }

    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        count();
        // SAFETY: forwarded contract.
        unsafe { System.alloc_zeroed(layout) }
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        count();
        // SAFETY: forwarded contract.
        unsafe { System.realloc(ptr, layout, new_size) }
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: forwarded contract.
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// Allocations made by `f` on this thread.
fn allocations_in(f: impl FnOnce()) -> usize {
    let before = ALLOCATIONS.with(Cell::get);
    f();
    ALLOCATIONS.with(Cell::get) - before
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

#[test]
fn ten_thousand_solves_allocate_nothing() {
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

/// The counter works: an allocation inside the measured closure is seen.
#[test]
fn the_counter_sees_an_allocation() {
    let allocations = allocations_in(|| {
        let v: Vec<u8> = Vec::with_capacity(std::hint::black_box(64));
        std::hint::black_box(&v);
    });
    assert_eq!(allocations, 1);
}
