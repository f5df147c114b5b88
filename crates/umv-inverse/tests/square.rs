//! Square models (`r = n`): Newton's method (Eq. 17) from a warm start.

use proptest::prelude::*;
use umv_inverse::{
    Limits, MAX_DEGREE, MAX_DIM, Matrix, PolynomialModel, Solver, SolverSettings, StopReason,
    Vector,
};

use crate::common::{
    check_admissible, check_padding, check_square_solution, naive_residual_norm, naive_value,
    random_vector, rng, well_conditioned,
};

proptest! {
    /// Well-conditioned random models with a known `u*`: from a warm start perturbed by up to
    /// 0.2 per input the solver meets the target to 1e-10 within 10 iterations.
    #[test]
    fn reaches_the_target_within_ten_iterations(
        n in 1..=MAX_DIM, degree in 1..=MAX_DEGREE, seed in any::<u64>(),
    ) {
        let mut rng = rng(seed);
        let model = well_conditioned(&mut rng, n, n, degree);
        let u_star = random_vector(&mut rng, n, 0.8);
        let warm_start = u_star + random_vector(&mut rng, n, 0.2);
        let target = naive_value(&model, n, n, &u_star);
        let limits = Limits::symmetric(n, 1.0).expect("valid");
        let (u, report) = Solver::default()
            .solve(&model, &target, &warm_start, &limits)
            .expect("finite problem");
        check_square_solution(&model, n, &target, &u, report.iterations, 10)
            .map_err(TestCaseError::fail)?;
        check_admissible(&u, &limits).map_err(TestCaseError::fail)?;
        check_padding(&u, n).map_err(TestCaseError::fail)?;
        prop_assert!(report.converged);
        prop_assert_eq!(report.stop, StopReason::ResidualTolerance);
        let recomputed = naive_residual_norm(&model, n, n, &target, &u);
        prop_assert!((report.residual_norm - recomputed).abs() <= 1e-12);
    }

    /// Undamped Newton converges quadratically on well-conditioned problems:
    /// `‖e_{k+1}‖ ≤ C ‖e_k‖²` with a modest `C`, seen by capping the iterations at `k` and
    /// `k + 1`. (A damped or gradient-like step would converge only linearly and fail this.)
    #[test]
    fn convergence_is_quadratic(
        n in 1..=MAX_DIM, degree in 2..=MAX_DEGREE, seed in any::<u64>(),
    ) {
        let mut rng = rng(seed);
        let model = well_conditioned(&mut rng, n, n, degree);
        let u_star = random_vector(&mut rng, n, 0.8);
        let warm_start = u_star + random_vector(&mut rng, n, 0.2);
        let target = naive_value(&model, n, n, &u_star);
        let limits = Limits::symmetric(n, 1.0).expect("valid");
        let residual_after = |iterations: u32| {
            let settings = SolverSettings { max_iterations: iterations, ..SolverSettings::default() };
            let (u, _) = Solver::new(settings)
                .expect("valid settings")
                .solve(&model, &target, &warm_start, &limits)
                .expect("finite problem");
            naive_residual_norm(&model, n, n, &target, &u)
        };
        let mut previous = naive_residual_norm(&model, n, n, &target, &warm_start);
        for k in 1..=6 {
            let current = residual_after(k);
            // Below ~1e-7 the next residual is at round-off level, where the ratio means nothing.
            if previous > 1e-7 {
                prop_assert!(
                    current <= 10.0 * previous * previous,
                    "iteration {k}: residual {current:e} after {previous:e} is not quadratic"
                );
            }
            previous = current;
        }
    }
}

/// A target outside the reachable set of the box: the solver stops at a limit, converged as a
/// stationary point, with the best residual the box allows (here one input is held at its
/// upper limit and the other solves its own equation).
#[test]
fn unreachable_target_stops_on_the_limit() {
    // G(u) = (2 u_1, u_2 + u_2³): decoupled, so the constrained optimum is known.
    let mut model = umv_inverse::PolynomialModel::new(2, 2, 3).expect("valid");
    let mut b1 = umv_inverse::Matrix::zeros();
    b1[(0, 0)] = 2.0;
    b1[(1, 1)] = 1.0;
    let mut b3 = umv_inverse::Matrix::zeros();
    b3[(1, 1)] = 1.0;
    model.set_coefficient(1, &b1).expect("finite");
    model.set_coefficient(3, &b3).expect("finite");
    let limits = Limits::new(&[-1.0, -1.0], &[1.0, 1.0]).expect("valid");
    let mut target = umv_inverse::Vector::zeros();
    target[0] = 5.0; // needs u_1 = 2.5 > 1
    target[1] = 0.5; // u_2 + u_2³ = 0.5: u_2 ≈ 0.4534
    let (u, report) = Solver::default()
        .solve(&model, &target, &umv_inverse::Vector::zeros(), &limits)
        .expect("finite problem");
    assert_eq!(u[0], 1.0);
    let u2 = u[1];
    assert!((u2 + u2.powi(3) - 0.5).abs() < 1e-10, "u_2 = {u2}");
    assert!(report.converged, "{report:?}");
    assert!((report.residual_norm - 3.0).abs() < 1e-9, "{report:?}");
}

/// The step tolerance is relative to `√(1 + ‖u‖²)`: for `G(u) = u`, target 10⁶ and warm
/// start 10⁶ − 10⁻³, the Newton step 10⁻³ is below `10⁻⁸ · √(1 + 10¹²) ≈ 10⁻²`, so the solve
/// stops there with [`StopReason::StepTolerance`] (the residual and gradient tests are off);
/// with an absolute tolerance of 10⁻⁸ it would take the step and meet the target exactly.
#[test]
fn the_step_tolerance_is_relative_to_the_iterate() {
    let model = crate::siso::scalar_model(0.0, &[1.0]);
    let settings = SolverSettings {
        step_tolerance: 1e-8,
        residual_tolerance: 0.0,
        gradient_tolerance: 0.0,
        ..SolverSettings::default()
    };
    let solver = Solver::new(settings).expect("valid settings");
    let limits = Limits::unbounded(1).expect("valid");
    let target = umv_inverse::Vector::repeat(1e6);
    let warm_start = umv_inverse::Vector::repeat(1e6 - 1e-3);
    let (u, report) = solver
        .solve(&model, &target, &warm_start, &limits)
        .expect("finite problem");
    assert_eq!(report.stop, StopReason::StepTolerance);
    assert_eq!(u[0], warm_start[0]);
    // The same step from the origin's neighbourhood is far above 10⁻⁸ · √(1 + u²).
    let (u, report) = solver
        .solve(
            &model,
            &umv_inverse::Vector::repeat(1e-3),
            &umv_inverse::Vector::zeros(),
            &limits,
        )
        .expect("finite problem");
    assert_eq!(report.stop, StopReason::ResidualTolerance);
    assert_eq!(u[0], 1e-3);
}

/// Damping does not outlive its need (the reset to μ = 0 once it falls below
/// `damping_min`): on a square problem whose first Newton step from u = 0 is rejected
/// (B₁ = [[1, 1], [1, 1 + 10⁻⁷]] sends it 10⁷ times too far along the weak direction,
/// where the quadratic terms 0.01 u² make the residual grow), the solver damps, and the
/// last two steps of its converged solve are Newton steps again, J(u)Δ = x − G(u)
/// (Eq. 17), as nalgebra's LU computes them. A shift that never returned to 0, however
/// small, would leave the weak direction (σ_min² ≈ 2.5·10⁻¹⁵ against μ ≥ 10⁻¹⁰ s) nearly
/// unmoved: its steps differ from Newton's by about the whole step.
#[test]
fn after_the_damping_decays_the_steps_are_newton_steps() {
    use umv_inverse::{
        InputModel, Limits, Matrix, PolynomialModel, Solver, SolverSettings, Vector,
    };
    let mut model = PolynomialModel::new(2, 2, 2).expect("valid");
    model
        .set_row(0, 0.0, &[1.0, 1.0, 0.01, 0.0])
        .expect("finite");
    model
        .set_row(1, 0.0, &[1.0, 1.0 + 1e-7, 0.0, 0.01])
        .expect("finite");
    let u_star = Vector::from_fn(|i, _| [0.3, -0.2].get(i).copied().unwrap_or(0.0));
    let mut target = Vector::zeros();
    model.value(&u_star, &mut target);
    let limits = Limits::new(&[-10.0, -10.0], &[10.0, 10.0]).expect("valid");
    let solver = Solver::new(SolverSettings::default()).expect("valid");
    let after = |k| {
        solver
            .solve_within(&model, &target, &Vector::zeros(), &limits, k)
            .expect("solves")
    };
    let (_, full) = solver
        .solve(&model, &target, &Vector::zeros(), &limits)
        .expect("solves");
    assert!(full.converged, "{full:?}");
    assert_eq!(
        after(1).1.residual_norm,
        after(0).1.residual_norm,
        "the first step is rejected"
    );
    for k in [full.iterations - 2, full.iterations - 1] {
        let (u, next) = (after(k).0, after(k + 1).0);
        let (mut value, mut jacobian) = (Vector::zeros(), Matrix::zeros());
        model.value_and_jacobian(&u, &mut value, &mut jacobian);
        let j = nalgebra::Matrix2::new(
            jacobian[(0, 0)],
            jacobian[(0, 1)],
            jacobian[(1, 0)],
            jacobian[(1, 1)],
        );
        let e = nalgebra::Vector2::new(target[0] - value[0], target[1] - value[1]);
        let newton = j.lu().solve(&e).expect("J is invertible");
        let step = nalgebra::Vector2::new(next[0] - u[0], next[1] - u[1]);
        assert!(
            (step - newton).norm() <= 1e-6 * newton.norm(),
            "step {k}: {step:?} against the Newton step {newton:?}"
        );
    }
}

/// The iteration is a descent method: an accepted step reduces `‖G(u) − x‖²`, or changes it
/// only at round-off level (and reduces the gradient). For `G(u) = u³ − 3u`, `x = 0` from
/// `u₀ = −0.8` (`G = 1.888`), the undamped Newton step lands at `u ≈ 0.948`, near the local
/// minimum of `G` at 1, where `|G| ≈ 1.992` is larger although the gradient `G′·G` is smaller
/// (0.61 against 2.04); it must be refused. Budgets of 0 to 12 iterations give residuals
/// that never grow, and the solve ends at one of the roots 0, ±√3.
#[test]
fn no_accepted_step_increases_the_residual() {
    let model = crate::siso::scalar_model(0.0, &[-3.0, 0.0, 1.0]);
    let limits = Limits::unbounded(1).expect("valid");
    let target = umv_inverse::Vector::zeros();
    let warm_start = umv_inverse::Vector::repeat(-0.8);
    let solver = Solver::default();
    let mut previous = f64::INFINITY;
    for budget in 0..=12 {
        let (u, _) = solver
            .solve_within(&model, &target, &warm_start, &limits, budget)
            .expect("finite problem");
        let residual = (u[0].powi(3) - 3.0 * u[0]).abs();
        assert!(
            residual <= previous * (1.0 + 1e-12),
            "{budget} iterations: |G(u)| = {residual} at u = {}, after {previous}",
            u[0]
        );
        previous = residual;
    }
    let (u, report) = solver
        .solve(&model, &target, &warm_start, &limits)
        .expect("finite problem");
    assert!(report.converged, "{report:?}");
    let nearest_root = [0.0, 3.0_f64.sqrt(), -(3.0_f64.sqrt())]
        .into_iter()
        .map(|root| (u[0] - root).abs())
        .fold(f64::INFINITY, f64::min);
    assert!(nearest_root < 1e-10, "u = {}", u[0]);
}

/// With an input held at its limit, the undamped Gauss–Newton step on the free inputs solves
/// a linear model's constrained least squares exactly. G(u) = A u with A = [[1, ½], [½, 1]],
/// x = (3, 0), u ∈ [−1, 1]²: the Newton step from 0 is A⁻¹x = (4, −2), projected to (1, −1);
/// there u₁ is held (its descent direction (Aᵀe)₁ = 2.75 points out of the box) and least
/// squares in u₂ alone gives u₂ = a₂·(x − a₁)/‖a₂‖² = 0.4 (a_i the columns of A), where the
/// free gradient vanishes: stationary after exactly two steps, with ‖e‖ = √4.05. The same
/// for A and x scaled by c = 10⁷ (u is unchanged, ‖e‖ = c√4.05): the held row's diagonal
/// carries the scale of J (s = ‖a₂‖²c² = 1.25·10¹⁴), where a unit diagonal would make the
/// pivot ratio 8·10⁻¹⁵, below the singular ratio, and the step damped.
#[test]
fn a_held_input_leaves_an_exact_gauss_newton_step() {
    for scale in [1.0, 1e7] {
        let mut model = PolynomialModel::new(2, 2, 1).expect("valid degree");
        let mut a = Matrix::zeros();
        a[(0, 0)] = scale;
        a[(0, 1)] = 0.5 * scale;
        a[(1, 0)] = 0.5 * scale;
        a[(1, 1)] = scale;
        model.set_coefficient(1, &a).expect("finite");
        let mut target = Vector::zeros();
        target[0] = 3.0 * scale;
        let limits = Limits::symmetric(2, 1.0).expect("valid");
        let (u, report) = Solver::default()
            .solve(&model, &target, &Vector::zeros(), &limits)
            .expect("finite problem");
        assert_eq!(
            (report.stop, report.iterations),
            (StopReason::Stationary, 2),
            "scale {scale:e}"
        );
        assert_eq!(u[0], 1.0);
        assert!((u[1] - 0.4).abs() < 1e-15, "scale {scale:e}: u₂ = {}", u[1]);
        assert!((report.residual_norm / scale - 4.05f64.sqrt()).abs() < 1e-14);
    }
}

/// Newton's method solves a linear square system in one step (Eq. 17 with a constant J),
/// also an ill-conditioned one: for G(u) = B₁u with B₁ = [[1, 1], [1, 1 + 10⁻⁷]]
/// (κ ≈ 4·10⁷) and x = B₁u*, the first step from u = 0 lands on u* = (0.3, −0.2) to
/// κε, and the solve stops on the residual after it. The normal equations B₁ᵀB₁Δ = B₁ᵀx
/// (κ² ≈ 10¹⁵, pivot ratio below the singular ratio 10⁻¹²) would call the system singular
/// and fall back on damped steps that hardly move along the weak direction.
#[test]
fn a_linear_ill_conditioned_square_system_takes_one_newton_step() {
    use umv_inverse::{InputModel, PolynomialModel, Vector};
    let mut model = PolynomialModel::new(2, 2, 1).expect("valid");
    model.set_row(0, 0.0, &[1.0, 1.0]).expect("finite");
    model.set_row(1, 0.0, &[1.0, 1.0 + 1e-7]).expect("finite");
    let u_star = Vector::from_fn(|i, _| [0.3, -0.2].get(i).copied().unwrap_or(0.0));
    let mut target = Vector::zeros();
    model.value(&u_star, &mut target);
    let limits = Limits::new(&[-10.0, -10.0], &[10.0, 10.0]).expect("valid");
    let (u, report) = Solver::default()
        .solve(&model, &target, &Vector::zeros(), &limits)
        .expect("finite problem");
    assert_eq!(report.stop, StopReason::ResidualTolerance, "{report:?}");
    assert_eq!(report.iterations, 1, "{report:?}");
    assert!((u - u_star).norm() < 1e-7, "u = {u:?}");
}

/// An undamped factorisation whose pivot ratio is below `singular_pivot_ratio` counts as
/// singular, and the step is damped instead (the setting's documentation). G(u) = B₁u with
/// B₁ = [[1, 1], [1, 1 + δ]], δ = 2⁻⁴⁵ ≈ 2.8·10⁻¹⁴: Gaussian elimination's pivots are 1 and δ
/// exactly, a ratio below the default 10⁻¹². For x = (2, 2) from u = 0 the damped steps
/// move only along the strong direction (1, 1) (the weak singular value is about δ/2, and
/// x's component along it about δ/√2), so the solve ends near u = (1, 1), whose residual
/// (about δ/√2) is below the tolerance. With the ratio 0 the Newton step is taken instead:
/// the elimination is exact here, so it lands on B₁⁻¹x = (2, 0) in one step.
#[test]
fn below_the_singular_pivot_ratio_the_newton_step_is_damped() {
    use umv_inverse::{InputModel, PolynomialModel};
    let delta = 2f64.powi(-45);
    let mut model = PolynomialModel::new(2, 2, 1).expect("valid");
    model.set_row(0, 0.0, &[1.0, 1.0]).expect("finite");
    model.set_row(1, 0.0, &[1.0, 1.0 + delta]).expect("finite");
    let target = Vector::from_fn(|i, _| if i < 2 { 2.0 } else { 0.0 });
    let limits = Limits::new(&[-10.0, -10.0], &[10.0, 10.0]).expect("valid");
    let solve = |singular_pivot_ratio| {
        let settings = SolverSettings {
            singular_pivot_ratio,
            ..SolverSettings::default()
        };
        Solver::new(settings)
            .expect("valid settings")
            .solve(&model, &target, &Vector::zeros(), &limits)
            .expect("finite problem")
    };
    let (u, report) = solve(SolverSettings::default().singular_pivot_ratio);
    assert!(report.converged, "{report:?}");
    assert!(
        (u[0] - 1.0).abs() < 1e-9 && (u[1] - 1.0).abs() < 1e-9,
        "u = {u:?}"
    );
    let mut value = Vector::zeros();
    model.value(&u, &mut value);
    assert!((value - target).norm() < 1e-10, "{value:?}");

    let (u, report) = solve(0.0);
    assert_eq!(report.iterations, 1, "{report:?}");
    assert_eq!((u[0], u[1]), (2.0, 0.0));
}
