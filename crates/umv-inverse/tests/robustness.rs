//! Any finite input — including all-zero and rank-deficient models, fixed inputs, one-sided
//! limits and warm starts outside the box — gives a finite, admissible result and an honest
//! report.

use proptest::prelude::*;
use rand::RngExt;
use umv_inverse::{
    InputModel, Limits, MAX_DEGREE, MAX_DIM, Matrix, PolynomialModel, Solver, SolverSettings,
    StopReason, Vector,
};

use crate::common::{
    check_admissible, check_padding, evaluation_magnitude, naive_residual_norm, random_model, rng,
};

/// Which degenerate structure to give the model.
#[derive(Debug, Clone, Copy)]
enum Structure {
    /// Every coefficient random.
    Dense,
    /// All parameters zero: `G(u) = 0`, `J = 0`.
    Zero,
    /// Some rows and columns of every `B_j` zeroed (inputs with no effect, outputs no input
    /// reaches).
    ZeroRowsAndColumns,
    /// Every `B_j` of rank one (`a bᵀ`): `J(u)` has rank ≤ 1.
    RankOne,
    /// Two inputs with identical columns: `J` is singular along their difference.
    DuplicateInputs,
}

fn structure() -> impl Strategy<Value = Structure> {
    prop_oneof![
        Just(Structure::Dense),
        Just(Structure::Zero),
        Just(Structure::ZeroRowsAndColumns),
        Just(Structure::RankOne),
        Just(Structure::DuplicateInputs),
    ]
}

fn degenerate_model(
    rng: &mut rand_chacha::ChaCha8Rng,
    r: usize,
    n: usize,
    degree: usize,
    scale: f64,
    structure: Structure,
) -> PolynomialModel {
    let mut model = random_model(rng, r, n, degree, scale);
    let zero_row = rng.random_range(0..r);
    let zero_col = rng.random_range(0..n);
    for j in 1..=degree {
        let mut b = model.coefficient(j).expect("j in 1..=N");
        match structure {
            Structure::Dense => {}
            Structure::Zero => b = Matrix::zeros(),
            Structure::ZeroRowsAndColumns => {
                b.row_mut(zero_row).fill(0.0);
                b.column_mut(zero_col).fill(0.0);
            }
            Structure::RankOne => {
                let a = b.column(0).into_owned();
                let c = b.row(0).into_owned();
                b = a * c;
            }
            Structure::DuplicateInputs => {
                if n > 1 {
                    let first = b.column(0).into_owned();
                    b.set_column(n - 1, &first);
                }
            }
        }
        model.set_coefficient(j, &b).expect("finite");
    }
    if matches!(structure, Structure::Zero) {
        model.set_constant(&Vector::zeros()).expect("finite");
    }
    model
}

/// Random limits: per input, open (±f64::MAX), one-sided, a fixed value, or a box.
fn random_limits(rng: &mut rand_chacha::ChaCha8Rng, n: usize) -> Limits {
    let mut lower = [0.0; MAX_DIM];
    let mut upper = [0.0; MAX_DIM];
    for i in 0..n {
        let a: f64 = rng.random_range(-3.0..=3.0);
        let b: f64 = rng.random_range(-3.0..=3.0);
        (lower[i], upper[i]) = match rng.random_range(0..5) {
            0 => (f64::MIN, f64::MAX),
            1 => (a, f64::MAX),
            2 => (f64::MIN, a),
            3 => (a, a),
            _ => (a.min(b), a.max(b)),
        };
    }
    Limits::new(&lower[..n], &upper[..n]).expect("valid")
}

proptest! {
    #[test]
    fn result_is_finite_admissible_and_honestly_reported(
        r in 1..=MAX_DIM, n in 1..=MAX_DIM, degree in 1..=MAX_DEGREE, seed in any::<u64>(),
        structure in structure(), scale_exponent in -3..=3_i32,
    ) {
        let mut rng = rng(seed);
        let scale = 10f64.powi(scale_exponent);
        let model = degenerate_model(&mut rng, r, n, degree, scale, structure);
        let limits = random_limits(&mut rng, n);
        let target = Vector::from_fn(|_, _| rng.random_range(-1e3..=1e3));
        let warm_start = Vector::from_fn(|_, _| rng.random_range(-10.0..=10.0));
        let solver = Solver::default();
        let (u, report) = solver
            .solve(&model, &target, &warm_start, &limits)
            .expect("every input here is finite");
        check_admissible(&u, &limits).map_err(TestCaseError::fail)?;
        check_padding(&u, n).map_err(TestCaseError::fail)?;
        prop_assert!(report.residual_norm.is_finite());
        // Horner and term-by-term sums differ by round-off: ~31 terms of at most `magnitude`.
        let round_off = |v: &Vector| 1e-13 * evaluation_magnitude(&model, r, n, v);
        let recomputed = naive_residual_norm(&model, r, n, &target, &u);
        prop_assert!(
            (report.residual_norm - recomputed).abs() <= round_off(&u) + 1e-12 * recomputed,
            "reported {} but ‖x − G(u)‖ = {recomputed}", report.residual_norm
        );
        prop_assert_eq!(report.converged, report.stop.is_converged());
        prop_assert!(report.iterations <= solver.settings().max_iterations);
        if report.stop == StopReason::ResidualTolerance {
            prop_assert!(report.residual_norm <= solver.settings().residual_tolerance);
        }
        // Never worse than the (projected) warm start: only improving steps are accepted.
        let mut start = warm_start;
        limits.project(&mut start);
        let start_residual = naive_residual_norm(&model, r, n, &target, &start);
        prop_assert!(
            report.residual_norm <= start_residual * (1.0 + 1e-12) + round_off(&start),
            "residual {} is worse than the warm start's {start_residual}", report.residual_norm
        );
    }
}

/// `G ≡ 0`: nothing moves the output, the projected warm start is a stationary point.
#[test]
fn zero_model_is_stationary_at_the_projected_warm_start() {
    let model = PolynomialModel::new(3, 2, 3).expect("valid");
    let limits = Limits::symmetric(2, 1.0).expect("valid");
    let warm_start = Vector::from_column_slice(&[0.5, 4.0, 0.0, 0.0, 0.0, 0.0]);
    let (u, report) = Solver::default()
        .solve(&model, &Vector::repeat(1.0), &warm_start, &limits)
        .expect("finite problem");
    assert_eq!(
        u,
        Vector::from_column_slice(&[0.5, 1.0, 0.0, 0.0, 0.0, 0.0])
    );
    assert_eq!(report.stop, StopReason::Stationary);
    assert!(report.converged);
    assert_eq!(report.iterations, 0);
    assert!((report.residual_norm - 3f64.sqrt()).abs() < 1e-15);
}

/// `G(u) = u²` with target −1: no solution; the residual's minimum is at `u = 0`, where
/// `J = 0`, so Newton's steps overshoot and damped steps converge only linearly. Given the
/// iterations, the solver gets there and says so; with too few, it says it did not.
#[test]
fn unreachable_scalar_target_ends_at_the_residual_minimum() {
    let mut model = PolynomialModel::new(1, 1, 2).expect("valid");
    let mut b2 = Matrix::zeros();
    b2[(0, 0)] = 1.0;
    model.set_coefficient(2, &b2).expect("finite");
    let solve = |max_iterations| {
        Solver::new(SolverSettings {
            max_iterations,
            ..SolverSettings::default()
        })
        .expect("valid settings")
        .solve(
            &model,
            &Vector::repeat(-1.0),
            &Vector::repeat(0.7),
            &Limits::unbounded(1).expect("valid"),
        )
        .expect("finite problem")
    };
    let (u, report) = solve(300);
    assert!(report.converged, "{report:?}");
    assert!(u[0].abs() < 1e-6, "u = {}", u[0]);
    assert!((report.residual_norm - 1.0).abs() < 1e-12, "{report:?}");
    let (u, report) = solve(10);
    assert_eq!(report.stop, StopReason::MaxIterations);
    assert!(!report.converged);
    assert!(
        u[0].abs() < 0.7 && report.residual_norm < 1.49,
        "{report:?}"
    );
}

/// The same unreachable `u₁²` = −1 beside a second input held at its limit:
/// `G(u) = (u₁², u₂)` with target (−1, 3) and `u₂ ≤ 1`. The held input carries no step
/// however large the damping grows (the scalar problem needs it far above ‖J‖²), so the
/// free input still reaches the residual's minimum `u₁ = 0`, with `u₂ = 1` and the residual
/// norm √(1 + 2²).
#[test]
fn a_held_input_does_not_stop_the_damped_steps_of_the_others() {
    let mut model = PolynomialModel::new(2, 2, 2).expect("valid");
    let (mut b1, mut b2) = (Matrix::zeros(), Matrix::zeros());
    b1[(1, 1)] = 1.0;
    b2[(0, 0)] = 1.0;
    model.set_coefficient(1, &b1).expect("finite");
    model.set_coefficient(2, &b2).expect("finite");
    let mut target = Vector::zeros();
    target[0] = -1.0;
    target[1] = 3.0;
    let mut warm_start = Vector::zeros();
    warm_start[0] = 0.7;
    warm_start[1] = 1.0;
    let (u, report) = Solver::new(SolverSettings {
        max_iterations: 300,
        ..SolverSettings::default()
    })
    .expect("valid settings")
    .solve(
        &model,
        &target,
        &warm_start,
        &Limits::new(&[-2.0, -1.0], &[2.0, 1.0]).expect("valid"),
    )
    .expect("finite problem");
    assert!(report.converged, "{report:?}");
    assert_eq!(u[1], 1.0);
    assert!(u[0].abs() < 1e-6, "u = {}", u[0]);
    assert!(
        (report.residual_norm - 5f64.sqrt()).abs() < 1e-12,
        "{report:?}"
    );
}

/// A model that returns NaN away from the warm start: trial steps there are rejected and
/// damped, never an error or a NaN output.
#[test]
fn non_finite_values_at_trial_points_are_rejected_not_returned() {
    /// `G(u) = 3u` for `|u| ≤ 0.25`, NaN beyond.
    struct Cliff;
    impl InputModel for Cliff {
        fn output_dim(&self) -> usize {
            1
        }
        fn input_dim(&self) -> usize {
            1
        }
        fn value(&self, u: &Vector, value: &mut Vector) {
            value[0] = if u[0].abs() <= 0.25 {
                3.0 * u[0]
            } else {
                f64::NAN
            };
        }
        fn value_and_jacobian(&self, u: &Vector, value: &mut Vector, jacobian: &mut Matrix) {
            self.value(u, value);
            jacobian[(0, 0)] = 3.0;
        }
    }
    let solver = Solver::new(SolverSettings {
        max_iterations: 100,
        ..SolverSettings::default()
    })
    .expect("valid settings");
    let (u, report) = solver
        .solve(
            &Cliff,
            &Vector::repeat(3.0),
            &Vector::zeros(),
            &Limits::unbounded(1).expect("valid"),
        )
        .expect("finite at the warm start");
    assert!(u[0].is_finite() && u[0].abs() <= 0.25, "u = {}", u[0]);
    // The steps creep up to the edge u = 0.25 (geometrically, until the step tolerance or the
    // iteration cap stops them): the best the model's finite domain allows.
    assert!((report.residual_norm - 2.25).abs() < 1e-9, "{report:?}");
    assert!(
        matches!(
            report.stop,
            StopReason::StepTolerance | StopReason::MaxIterations
        ),
        "{report:?}"
    );
}

/// The round-off band of the acceptance test is closed: a trial whose ‖e‖² rises by exactly
/// 8ε(‖e‖² + ‖e′‖²), the band's edge, is accepted when it reduces the free gradient, as one
/// at round-off level (module docs of the solver, step 3).
#[test]
fn a_step_at_the_edge_of_the_round_off_band_is_judged_by_the_gradient() {
    /// Two outputs, one input: G(0) = (−1, −1) with J = (1, 0)ᵀ; anywhere else
    /// G = (−1 − 16ε, −1), flat. For x = 0 the Gauss–Newton step from 0 is Δ = 1.
    struct Shelf;
    impl InputModel for Shelf {
        fn output_dim(&self) -> usize {
            2
        }
        fn input_dim(&self) -> usize {
            1
        }
        fn value(&self, u: &Vector, value: &mut Vector) {
            value[0] = if u[0] == 0.0 {
                -1.0
            } else {
                -1.0 - 16.0 * f64::EPSILON
            };
            value[1] = -1.0;
        }
        fn value_and_jacobian(&self, u: &Vector, value: &mut Vector, jacobian: &mut Matrix) {
            self.value(u, value);
            jacobian[(0, 0)] = if u[0] == 0.0 { 1.0 } else { 0.0 };
            jacobian[(1, 0)] = 0.0;
        }
    }
    // The residuals e = (1, 1) and e′ = (1 + 16ε, 1) lie exactly on the band's edge.
    let (e, t) = ([1.0, 1.0], [1.0 + 16.0 * f64::EPSILON, 1.0]);
    let reduction: f64 = e.iter().zip(&t).map(|(a, b)| (a - b) * (a + b)).sum();
    let norms: f64 = e.iter().chain(&t).map(|v| v * v).sum();
    assert_eq!(reduction, -8.0 * f64::EPSILON * norms);

    let (u, report) = Solver::default()
        .solve(
            &Shelf,
            &Vector::zeros(),
            &Vector::zeros(),
            &Limits::symmetric(1, 10.0).expect("valid"),
        )
        .expect("finite");
    // Accepted: u = 1, where the gradient Jᵀe′ = 0 stops the iteration.
    assert_eq!(u[0], 1.0, "{report:?}");
    assert_eq!(
        (report.iterations, report.stop),
        (1, StopReason::Stationary)
    );
}

/// A trial that changes neither ‖e‖² nor the free gradient is no progress and is rejected
/// (the round-off band accepts a step only if it reduces the gradient). G(u) = u², x = −3,
/// from u = 1: the Gauss–Newton step (x − 1)/2 = −2 lands exactly on the mirror point −1,
/// with the same residual −4 and the same gradient² (2u e)² = 64. Accepting it would bounce
/// between ±1 for ever; rejected, the damped steps go down to the least-squares minimiser
/// u = 0 of (u² + 3)², where ‖e‖ = 3.
#[test]
fn a_mirror_step_that_changes_nothing_is_rejected() {
    let mut model = PolynomialModel::new(1, 1, 2).expect("valid");
    model.set_row(0, 0.0, &[0.0, 1.0]).expect("finite");
    let mut target = Vector::zeros();
    target[0] = -3.0;
    let mut warm_start = Vector::zeros();
    warm_start[0] = 1.0;
    let (u, report) = Solver::default()
        .solve(
            &model,
            &target,
            &warm_start,
            &Limits::symmetric(1, 2.0).expect("valid"),
        )
        .expect("finite");
    assert!(u[0].abs() < 0.1, "u = {}, {report:?}", u[0]);
    assert!(report.residual_norm < 3.0 + 0.01, "{report:?}");
}

proptest! {
    /// The solve does not depend on the units of the outputs. The damping settings are
    /// dimensionless (μ is set and tested relative to s = max_i ‖J_{:,i}‖², `SolverSettings`)
    /// and every other test of the iteration compares quantities of the same units, so
    /// scaling G and x by α = 2^k, and the residual tolerance (output units) with them,
    /// scales every residual, Jacobian, normal matrix and shift by exact powers of two and
    /// leaves each step, decision and iterate the same bit for bit; the residual scales by α.
    /// Boxed inputs keep every value far from overflow and underflow, where the scaling would
    /// not be exact.
    #[test]
    fn the_solve_does_not_depend_on_the_units_of_the_outputs(
        r in 1..=MAX_DIM, n in 1..=MAX_DIM, degree in 1..=MAX_DEGREE, seed in any::<u64>(),
        structure in structure(), scale_exponent in -3..=3_i32,
        k in prop::sample::select(vec![-20, 20]),
    ) {
        let mut rng = rng(seed);
        let model = degenerate_model(&mut rng, r, n, degree, 10f64.powi(scale_exponent), structure);
        let (lower, upper): (Vec<f64>, Vec<f64>) = (0..n)
            .map(|_| {
                let (a, b): (f64, f64) = (rng.random_range(-3.0..=3.0), rng.random_range(-3.0..=3.0));
                (a.min(b), a.max(b))
            })
            .unzip();
        let limits = Limits::new(&lower, &upper).expect("valid");
        let target = Vector::from_fn(|_, _| rng.random_range(-1e3..=1e3));
        let warm_start = Vector::from_fn(|_, _| rng.random_range(-10.0..=10.0));
        let alpha = 2f64.powi(k);
        let mut scaled = model.clone();
        scaled.set_constant(&(model.constant() * alpha)).expect("finite");
        for j in 1..=degree {
            let b = model.coefficient(j).expect("j in 1..=N");
            scaled.set_coefficient(j, &(b * alpha)).expect("finite");
        }
        let settings = SolverSettings::default();
        let scaled_settings = SolverSettings {
            residual_tolerance: alpha * settings.residual_tolerance,
            ..settings
        };
        let (u, report) = Solver::new(settings)
            .expect("valid settings")
            .solve(&model, &target, &warm_start, &limits)
            .expect("finite problem");
        let (v, scaled_report) = Solver::new(scaled_settings)
            .expect("valid settings")
            .solve(&scaled, &(target * alpha), &warm_start, &limits)
            .expect("finite problem");
        prop_assert_eq!(u, v, "{:?} against {:?}", report, scaled_report);
        prop_assert_eq!(
            (report.iterations, report.stop, report.converged),
            (scaled_report.iterations, scaled_report.stop, scaled_report.converged)
        );
        prop_assert_eq!(scaled_report.residual_norm, alpha * report.residual_norm);
    }
}
