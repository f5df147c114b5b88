//! Models linear in u (degree 1): `½‖x − c − B u‖²` is a convex quadratic on a convex box,
//! so every converged solve ends at its minimum, whatever the warm start. The U-model
//! controller relies on this to skip its restart from the centre of the limits for such a
//! model (umv-control, `UModelController::invert`). The minimum is found independently by
//! enumerating the active sets (KKT): each input at its lower limit, its upper limit or free,
//! the free ones by least squares (SVD), kept when they lie in the box.

use nalgebra::DMatrix;
use proptest::prelude::*;
use rand::RngExt;
use umv_inverse::{Limits, MAX_DIM, PolynomialModel, Solver, Vector};

use crate::common::{
    block, check_admissible, naive_residual_norm, random_vector, rng, well_conditioned,
};

/// The least residual `‖x − c − B u‖` over the box: some minimiser has free columns that are
/// linearly independent (moving along a null-space direction of the free columns keeps the
/// residual until a limit is met), so enumerating the 3ⁿ active sets and solving each free
/// set by least squares finds it.
fn minimum_residual(
    model: &PolynomialModel,
    r: usize,
    n: usize,
    target: &Vector,
    limits: &Limits,
) -> f64 {
    let b = block(&model.coefficient(1).expect("degree 1"), r, n);
    let rhs = DMatrix::from_fn(r, 1, |i, _| target[i] - model.constant()[i]);
    let mut best = f64::INFINITY;
    for code in 0..3_usize.pow(n as u32) {
        let mut u = Vector::zeros();
        let mut free = Vec::new();
        let mut rest = code;
        for i in 0..n {
            match rest % 3 {
                0 => u[i] = limits.lower()[i],
                1 => u[i] = limits.upper()[i],
                _ => free.push(i),
            }
            rest /= 3;
        }
        // The free inputs are still 0 here: only the held ones enter.
        let held = DMatrix::from_fn(n, 1, |i, _| u[i]);
        let remaining = &rhs - &b * &held;
        if !free.is_empty() {
            let columns = DMatrix::from_fn(r, free.len(), |row, k| b[(row, free[k])]);
            let Ok(solution) = columns.svd(true, true).solve(&remaining, 1e-12) else {
                continue;
            };
            for (k, &i) in free.iter().enumerate() {
                u[i] = solution[k];
            }
        }
        if limits.contains(&u) {
            best = best.min(naive_residual_norm(model, r, n, target, &u));
        }
    }
    best
}

proptest! {
    /// Well-conditioned linear models of every shape up to 3 × 3, random boxes and targets
    /// mostly out of their reach, random warm starts in the box: the solve converges, and
    /// to the minimum residual of the enumeration (to 1e-9 relative).
    #[test]
    fn a_converged_solve_of_a_linear_model_is_at_the_minimum(
        r in 1..=3_usize, n in 1..=3_usize, seed in any::<u64>(),
    ) {
        let mut rng = rng(seed);
        let model = well_conditioned(&mut rng, r, n, 1);
        let mut lower = [0.0; MAX_DIM];
        let mut upper = [0.0; MAX_DIM];
        for i in 0..n {
            lower[i] = rng.random_range(-1.5..=-0.1);
            upper[i] = rng.random_range(0.1..=1.5);
        }
        let limits = Limits::new(&lower[..n], &upper[..n]).expect("valid");
        let target = random_vector(&mut rng, r, 4.0);
        let mut warm_start = random_vector(&mut rng, n, 1.5);
        limits.project(&mut warm_start);
        let (u, report) = Solver::default()
            .solve(&model, &target, &warm_start, &limits)
            .expect("finite problem");
        check_admissible(&u, &limits).map_err(TestCaseError::fail)?;
        prop_assert!(report.converged, "{report:?}");
        let minimum = minimum_residual(&model, r, n, &target, &limits);
        let reached = naive_residual_norm(&model, r, n, &target, &u);
        prop_assert!(
            reached <= minimum * (1.0 + 1e-9) + 1e-12,
            "residual {reached:e} above the minimum {minimum:e} ({report:?})"
        );
    }
}
