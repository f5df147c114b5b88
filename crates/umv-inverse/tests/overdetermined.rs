//! Over-determined models (`r > n`, Eq. 12's 2-input 3-output case): Gauss–Newton least
//! squares.

use nalgebra::DMatrix;
use proptest::prelude::*;
use umv_inverse::{Limits, MAX_DIM, Matrix, PolynomialModel, Solver, SolverSettings, Vector};

use crate::common::{
    block, check_admissible, check_least_squares_optimality, check_padding, least_squares_solution,
    naive_value, random_vector, rng, well_conditioned,
};

/// Enough iterations for Gauss–Newton's linear convergence on non-zero-residual problems.
fn patient_solver() -> Solver {
    Solver::new(SolverSettings {
        max_iterations: 200,
        ..SolverSettings::default()
    })
    .expect("valid settings")
}

proptest! {
    /// With a random (generally unreachable) target and random box limits inside the unit
    /// box, the returned `u` satisfies the least-squares optimality conditions
    /// `Jᵀ(x − G(u)) ≈ 0`, or sits on a limit that holds it against the descent direction.
    #[test]
    fn satisfies_least_squares_optimality(
        n in 1..MAX_DIM, extra in 1..MAX_DIM, degree in 1..=3_usize, seed in any::<u64>(),
        boxed in any::<bool>(),
    ) {
        let r = (n + extra).min(MAX_DIM);
        let mut rng = rng(seed);
        let model = well_conditioned(&mut rng, r, n, degree);
        let target = random_vector(&mut rng, r, 2.0);
        let limits = if boxed {
            let a = random_vector(&mut rng, n, 1.0);
            let b = random_vector(&mut rng, n, 1.0);
            let lower: Vec<f64> = (0..n).map(|i| a[i].min(b[i])).collect();
            let upper: Vec<f64> = (0..n).map(|i| a[i].max(b[i])).collect();
            Limits::new(&lower, &upper).expect("valid")
        } else {
            Limits::symmetric(n, 1.0).expect("valid")
        };
        let warm_start = random_vector(&mut rng, n, 1.0);
        let (u, report) = patient_solver()
            .solve(&model, &target, &warm_start, &limits)
            .expect("finite problem");
        prop_assert!(report.converged, "{report:?}");
        check_admissible(&u, &limits).map_err(TestCaseError::fail)?;
        check_padding(&u, n).map_err(TestCaseError::fail)?;
        check_least_squares_optimality(&model, r, n, &target, &u, &limits, 1e-8)
            .map_err(TestCaseError::fail)?;
    }

    /// A linear model (`N = 1`) without limits: the solution is the least-squares solution
    /// `u = B_1⁺ (x − c)`, from nalgebra's Householder QR.
    #[test]
    fn linear_model_gives_the_qr_least_squares_solution(
        n in 1..MAX_DIM, extra in 1..MAX_DIM, seed in any::<u64>(),
    ) {
        let r = (n + extra).min(MAX_DIM);
        let mut rng = rng(seed);
        let model = well_conditioned(&mut rng, r, n, 1);
        let target = random_vector(&mut rng, r, 2.0);
        let limits = Limits::unbounded(n).expect("valid");
        let (u, report) = Solver::default()
            .solve(&model, &target, &random_vector(&mut rng, n, 1.0), &limits)
            .expect("finite problem");
        let b1 = block(&model.coefficient(1).expect("N = 1"), r, n);
        let rhs = DMatrix::from_fn(r, 1, |i, _| target[i] - model.constant()[i]);
        let expected = least_squares_solution(&b1, &rhs).map_err(TestCaseError::fail)?;
        for i in 0..n {
            prop_assert!((u[i] - expected[i]).abs() <= 1e-10, "u = {u:?}, expected {expected:?}");
        }
        prop_assert!(report.converged, "{report:?}");
    }
}

/// Eq. 12's example, a 2-input 3-output cubic U-model, with a consistent target: the
/// least-squares solution is exact and Gauss–Newton recovers `u*`.
#[test]
fn consistent_two_input_three_output_target_is_met_exactly() {
    let mut model = PolynomialModel::new(3, 2, 3).expect("valid");
    model
        .set_constant(&Vector::from_column_slice(&[0.1, -0.2, 0.3, 0.0, 0.0, 0.0]))
        .expect("finite");
    let b1 = Matrix::from_row_slice(&[
        1.0, 0.2, 0.0, 0.0, 0.0, 0.0, //
        0.3, 1.5, 0.0, 0.0, 0.0, 0.0, //
        0.5, -0.4, 0.0, 0.0, 0.0, 0.0, //
        0.0, 0.0, 0.0, 0.0, 0.0, 0.0, //
        0.0, 0.0, 0.0, 0.0, 0.0, 0.0, //
        0.0, 0.0, 0.0, 0.0, 0.0, 0.0,
    ]);
    model.set_coefficient(1, &b1).expect("finite");
    model.set_coefficient(2, &(b1 * 0.1)).expect("finite");
    model.set_coefficient(3, &(b1 * -0.05)).expect("finite");
    let u_star = Vector::from_column_slice(&[0.4, -0.6, 0.0, 0.0, 0.0, 0.0]);
    let target = naive_value(&model, 3, 2, &u_star);
    let (u, report) = Solver::default()
        .solve(
            &model,
            &target,
            &Vector::zeros(),
            &Limits::symmetric(2, 1.0).expect("valid"),
        )
        .expect("finite problem");
    assert!((u - u_star).amax() < 1e-9, "u = {u:?}");
    assert!(report.residual_norm <= 1e-10, "{report:?}");
}

/// A least-squares minimum with a non-zero residual is found to full precision, not only to
/// the √ε (about 10⁻⁸) within which ‖e‖² is flat to round-off: `G(u) = (u, u²)` with
/// unreachable targets `x`. The minimisers of `‖x − G(u)‖²` are the roots of its half
/// derivative `2u³ + (1 − 2x₂)u − x₁` where it changes sign upwards, found here by bisection
/// on a grid; the solution must lie within 10⁻¹¹ of one of them.
#[test]
fn a_non_zero_residual_minimum_is_found_beyond_the_round_off_of_the_residual() {
    let mut model = PolynomialModel::new(2, 1, 2).expect("valid");
    let (mut b1, mut b2) = (Matrix::zeros(), Matrix::zeros());
    b1[(0, 0)] = 1.0;
    b2[(1, 0)] = 1.0;
    model.set_coefficient(1, &b1).expect("finite");
    model.set_coefficient(2, &b2).expect("finite");
    let limits = Limits::unbounded(1).expect("valid");
    for (x1, x2, warm_start) in [
        (1.5, 2.5, 1.0),
        (1.25, 2.5, 2.0),
        (0.25, 0.25, 0.0),
        (1.25, 1.0, 0.0),
        (1.5, 1.5, 2.0),
        (1.0, 0.0, 0.3),
        (1.0, 0.0, 0.9),
        (1.0, 0.0, -0.5),
    ] {
        let slope = |u: f64| 2.0 * u.powi(3) + (1.0 - 2.0 * x2) * u - x1;
        let minimisers: Vec<f64> = (-400..400)
            .map(|i| (f64::from(i) * 0.01, f64::from(i + 1) * 0.01))
            .filter(|&(a, b)| slope(a) < 0.0 && slope(b) >= 0.0)
            .map(|(mut a, mut b)| {
                for _ in 0..200 {
                    let m = 0.5 * (a + b);
                    if slope(m) < 0.0 { a = m } else { b = m }
                }
                0.5 * (a + b)
            })
            .collect();
        let mut target = Vector::zeros();
        target[0] = x1;
        target[1] = x2;
        let (u, report) = Solver::default()
            .solve(&model, &target, &Vector::repeat(warm_start), &limits)
            .expect("finite problem");
        assert!(report.converged, "x = ({x1}, {x2}): {report:?}");
        assert!(
            report.residual_norm > 0.02,
            "x = ({x1}, {x2}) is unreachable"
        );
        let error = minimisers
            .iter()
            .map(|m| (u[0] - m).abs())
            .fold(f64::INFINITY, f64::min);
        assert!(
            error < 1e-11,
            "x = ({x1}, {x2}): u = {}, minimisers {minimisers:?}",
            u[0]
        );
    }
}
