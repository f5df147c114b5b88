//! The property checks can fail: deliberately wrong solvers ("mutants") are caught by the
//! same checks the real solver passes, on the same problems.

use nalgebra::DMatrix;
use umv_inverse::siso::{self, polynomial_roots};
use umv_inverse::{InputModel, Limits, Matrix, PolynomialModel, Solver, SolverSettings, Vector};

use crate::common::{
    check_admissible, check_least_squares_optimality, check_minimum_norm_step,
    check_square_solution, minimum_norm_solution, naive_value, random_vector, rng,
    well_conditioned,
};
use crate::siso::{check_nearest_root, check_root, scalar_model};

/// The mutant "Jᵀ instead of J⁻¹": `u ← Π(u + J(u)ᵀ (x − G(u)))`.
fn transpose_step_solve(
    model: &PolynomialModel,
    target: &Vector,
    warm_start: &Vector,
    limits: &Limits,
    iterations: u32,
) -> Vector {
    let (r, n) = (model.output_dim(), model.input_dim());
    let mut u = *warm_start;
    limits.project(&mut u);
    for _ in 0..iterations {
        let mut value = Vector::zeros();
        let mut jacobian = Matrix::zeros();
        model.value_and_jacobian(&u, &mut value, &mut jacobian);
        let e = Vector::from_fn(|i, _| if i < r { target[i] - value[i] } else { 0.0 });
        u += jacobian.tr_mul(&e);
        limits.project(&mut u);
        if u.iter().take(n).any(|v| !v.is_finite()) {
            break;
        }
    }
    u
}

#[test]
fn square_check_catches_a_transposed_jacobian_step() {
    for seed in 0..20 {
        let mut rng = rng(seed);
        let n = 3;
        let model = well_conditioned(&mut rng, n, n, 3);
        let u_star = random_vector(&mut rng, n, 0.8);
        let warm_start = u_star + random_vector(&mut rng, n, 0.2);
        let target = naive_value(&model, n, n, &u_star);
        let limits = Limits::symmetric(n, 1.0).expect("valid");
        let (u, report) = Solver::default()
            .solve(&model, &target, &warm_start, &limits)
            .expect("finite problem");
        assert_eq!(
            check_square_solution(&model, n, &target, &u, report.iterations, 10),
            Ok(()),
            "seed {seed}"
        );
        let mutant = transpose_step_solve(&model, &target, &warm_start, &limits, 10);
        assert!(
            check_square_solution(&model, n, &target, &mutant, 10, 10).is_err(),
            "seed {seed}: the Jᵀ step passed the check"
        );
    }
}

#[test]
fn admissibility_check_catches_a_dropped_projection() {
    for seed in 0..20 {
        let mut rng = rng(seed);
        let n = 4;
        let model = well_conditioned(&mut rng, n, n, 3);
        // Every component of u* is at least 0.5 in magnitude; the limits are ±0.3.
        let u_star = random_vector(&mut rng, n, 1.0).map(|v| {
            if v >= 0.0 {
                0.5 + 0.3 * v
            } else {
                -0.5 + 0.3 * v
            }
        });
        let target = naive_value(&model, n, n, &u_star);
        let limits = Limits::symmetric(n, 0.3).expect("valid");
        let (u, _) = Solver::default()
            .solve(&model, &target, &Vector::zeros(), &limits)
            .expect("finite problem");
        assert_eq!(check_admissible(&u, &limits), Ok(()), "seed {seed}");
        // The mutant: the same iteration without the projection.
        let (unprojected, _) = Solver::default()
            .solve(
                &model,
                &target,
                &Vector::zeros(),
                &Limits::unbounded(n).expect("valid"),
            )
            .expect("finite problem");
        assert!(
            check_admissible(&unprojected, &limits).is_err(),
            "seed {seed}"
        );
    }
}

#[test]
fn optimality_check_catches_ignoring_the_extra_outputs() {
    let settings = SolverSettings {
        max_iterations: 200,
        ..SolverSettings::default()
    };
    let solver = Solver::new(settings).expect("valid settings");
    for seed in 0..20 {
        let mut rng = rng(seed);
        let (r, n) = (5, 2);
        let model = well_conditioned(&mut rng, r, n, 3);
        let target = random_vector(&mut rng, r, 2.0);
        // No limits: at a corner of a box both answers could satisfy the conditions.
        let limits = Limits::unbounded(n).expect("valid");
        let (u, _) = solver
            .solve(&model, &target, &Vector::zeros(), &limits)
            .expect("finite problem");
        assert_eq!(
            check_least_squares_optimality(&model, r, n, &target, &u, &limits, 1e-8),
            Ok(()),
            "seed {seed}"
        );
        // The mutant: Newton on the first n outputs only.
        let mut square = PolynomialModel::new(n, n, 3).expect("valid");
        square.set_constant(model.constant()).expect("finite");
        for j in 1..=3 {
            square
                .set_coefficient(j, &model.coefficient(j).expect("j ≤ N"))
                .expect("finite");
        }
        let (mutant, _) = solver
            .solve(&square, &target, &Vector::zeros(), &limits)
            .expect("finite problem");
        assert!(
            check_least_squares_optimality(&model, r, n, &target, &mutant, &limits, 1e-8).is_err(),
            "seed {seed}: solving the square part passed the least-squares check"
        );
    }
}

#[test]
fn minimum_norm_check_catches_a_basic_solution() {
    for seed in 0..20 {
        let mut rng = rng(seed);
        let (r, n) = (2, 5);
        let jacobian = Matrix::from_fn(|i, j| {
            if i < r && j < n {
                use rand::RngExt;
                rng.random_range(-1.0..=1.0) + if i == j { 2.0 } else { 0.0 }
            } else {
                0.0
            }
        });
        let e = random_vector(&mut rng, r, 1.0);
        // The mutant: solve with the first r columns only, zero on the rest. It does solve
        // J Δ = e, but is not the minimum-norm solution.
        let square = DMatrix::from_fn(r, r, |i, j| jacobian[(i, j)]);
        let rhs = DMatrix::from_fn(r, 1, |i, _| e[i]);
        let basic = square.lu().solve(&rhs).expect("invertible");
        let mut step = Vector::zeros();
        step.rows_mut(0, r).copy_from(&basic);
        assert!((jacobian * step - e).amax() < 1e-12);
        assert!(
            check_minimum_norm_step(&jacobian, &e, &step, r, n, 1e-10).is_err(),
            "seed {seed}"
        );
        // The pseudo-inverse step itself passes.
        let pinv_step =
            minimum_norm_solution(&DMatrix::from_fn(r, n, |i, j| jacobian[(i, j)]), &rhs)
                .expect("full rank");
        let mut reference = Vector::zeros();
        reference.rows_mut(0, n).copy_from(&pinv_step);
        assert_eq!(
            check_minimum_norm_step(&jacobian, &e, &reference, r, n, 1e-10),
            Ok(())
        );
    }
}

#[test]
fn siso_checks_catch_a_complex_root_and_the_farthest_root() {
    // G(u) = (u − 2)(u² + 1) = u³ − 2u² + u − 2, target 0: real root 2, complex pair ±i.
    let (c, b) = (-2.0, [1.0, -2.0, 1.0]);
    let (lo, hi, previous) = (-3.0, 3.0, 0.0);
    let limits = Limits::new(&[lo], &[hi]).expect("valid");
    let solution = siso::solve(&scalar_model(c, &b), 0.0, previous, &limits).expect("finite");
    assert_eq!(check_root(c, &b, 0.0, lo, hi, solution.input), Ok(()));
    // The mutant: the real part of the eigenvalue nearest the previous control, root or not.
    let roots = polynomial_roots(&[c, b[0], b[1], b[2]]).expect("finite");
    let nearest_real_part = roots
        .iter()
        .map(|z| z.re)
        .min_by(|a, z| (a - previous).abs().total_cmp(&(z - previous).abs()))
        .expect("three roots");
    assert!(check_root(c, &b, 0.0, lo, hi, nearest_real_part).is_err());

    // G(u) = u² − u, target 2: roots −1 and 2; from 1.5 the nearest is 2.
    let (c, b, x, previous) = (0.0, [-1.0, 1.0], 2.0, 1.5);
    let solution = siso::solve(&scalar_model(c, &b), x, previous, &limits).expect("finite");
    assert_eq!(
        check_nearest_root(c, &b, x, lo, hi, previous, solution.input),
        Ok(())
    );
    // The mutant: the farthest admissible root.
    assert!(check_nearest_root(c, &b, x, lo, hi, previous, -1.0).is_err());
}
