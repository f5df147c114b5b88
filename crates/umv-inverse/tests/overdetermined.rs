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

/// A least-squares minimum with a non-zero residual is found beyond √ε: near it ‖e‖² is flat
/// to round-off, and the steps are told by the free gradient. G(u) = (u, u²), x = (1, 0):
/// the gradient of ½‖e‖² vanishes where 2u³ + u − 1 = 0, at Cardano's
/// u* = ∛(¼ + √(1/16 + 1/216)) + ∛(¼ − √(1/16 + 1/216)) ≈ 0.5898, where ‖e‖² ≈ 0.29.
/// Gauss–Newton converges linearly there with ratio ≈ −0.29, alternating about u*; the
/// solve must end within 10⁻¹¹ of u*, far closer than the √ε ≈ 1.5 · 10⁻⁸ at which the
/// residual stops resolving the steps.
#[test]
fn a_minimum_with_a_residual_is_found_beyond_the_square_root_of_epsilon() {
    let mut model = PolynomialModel::new(2, 1, 2).expect("valid degree");
    let mut linear = Matrix::zeros();
    linear[(0, 0)] = 1.0;
    let mut quadratic = Matrix::zeros();
    quadratic[(1, 0)] = 1.0;
    model.set_coefficient(1, &linear).expect("finite");
    model.set_coefficient(2, &quadratic).expect("finite");
    let mut target = Vector::zeros();
    target[0] = 1.0;
    let root = (1.0f64 / 16.0 + 1.0 / 216.0).sqrt();
    let u_star = (0.25 + root).cbrt() + (0.25 - root).cbrt();
    assert!((2.0 * u_star.powi(3) + u_star - 1.0).abs() < 1e-15);
    let limits = Limits::symmetric(1, 2.0).expect("valid");
    for warm in [0.3, 0.9, -0.5] {
        let mut warm_start = Vector::zeros();
        warm_start[0] = warm;
        let (u, report) = Solver::default()
            .solve(&model, &target, &warm_start, &limits)
            .expect("finite problem");
        assert!(report.converged, "from {warm}: {report:?}");
        assert!(
            (u[0] - u_star).abs() < 1e-11,
            "from {warm}: u = {}, u* = {u_star}, {report:?}",
            u[0]
        );
    }
}
