//! The U-model inverse's per-sample iteration budget (`SolverSettings::sample_budget`) on
//! the paper's loop on the ROV axes, where the warm-started solve often cannot reach its
//! target (every parameter 0.1 at the start: identical rows, a rank-one Jacobian; targets
//! beyond the thrust limits) and the restart from the box centre follows.

use umv_control::{Controller, UModelController, UModelSettings};
use umv_ident::{RbfConfig, UModelConfig};

use crate::rov_axes::{H, Plant3, RovAxes, limits, waypoint};

/// The paper's structure on the ROV axes with a given per-sample budget.
fn paper_with_budget(budget: u32) -> UModelController {
    let mut settings = UModelSettings::paper(UModelConfig::paper(3, 3, RbfConfig::paper_rov()));
    settings.solver.sample_budget = budget;
    UModelController::new(settings, H, limits()).expect("valid")
}

/// No sample takes more steps than the budget; the flag is raised exactly when a sample
/// spent all of it without converging, and for small budgets it is raised (so the cap is
/// exercised, not vacuous).
#[test]
fn no_sample_spends_more_than_its_budget() {
    for budget in [1, 2, 5, 10, 60] {
        let mut controller = paper_with_budget(budget);
        let mut plant = RovAxes::default();
        let mut u = [0.0; 3];
        let mut exhausted = 0;
        for k in 0..3000 {
            let y = plant.output();
            controller
                .step(&waypoint(k as f64 * H), &y, &mut u)
                .expect("three channels");
            let diagnostics = controller.diagnostics().expect("diagnostics");
            let iterations = diagnostics.solver_iterations;
            assert!(
                iterations <= budget,
                "sample {k}: {iterations} steps, budget {budget}"
            );
            if diagnostics.flags.inverse_budget_exhausted {
                assert_eq!(iterations, budget, "sample {k}");
                exhausted += 1;
            }
            assert!(u.iter().all(|v| v.is_finite()));
            plant.step(&u);
        }
        if budget <= 10 {
            assert!(exhausted > 0, "budget {budget} never ran out");
        }
    }
}

/// From the same state (the first sample), a larger budget never leaves a larger residual:
/// the warm-started solve only accepts steps that reduce it, and the restart is kept only if
/// it does better.
#[test]
fn more_budget_is_never_worse() {
    let y = [0.0, 0.0, 0.0];
    let mut previous = f64::INFINITY;
    for budget in 1..=60 {
        let mut controller = paper_with_budget(budget);
        let mut u = [0.0; 3];
        // The first sample: the same state for every budget.
        controller
            .step(&waypoint(0.0), &y, &mut u)
            .expect("three channels");
        let residual = controller
            .diagnostics()
            .expect("diagnostics")
            .solver_residual;
        assert!(
            residual <= previous,
            "budget {budget}: residual {residual:e} after {previous:e}"
        );
        previous = residual;
    }
}

/// A wide model (two commands, one output) starts its solve from the centre of the limits,
/// so when the target is out of reach there is no restart from there: it would repeat the
/// same solve. For G(u) = 0.1 u₁ + 0.1 u₂ (y = 0, the model y⁺ = 0.9 y + 0.1 u₁ + 0.1 u₂),
/// limits ±5 and the target 10: the minimum-norm step from 0 is (50, 50), projected onto the
/// corner (5, 5), where G = 1 < 10 and both inputs are held (the descent direction points
/// out of the box): stationary after one step, and the sample reports one step, not two.
#[test]
fn a_wide_model_does_not_restart_from_where_it_started() {
    let mut controller = frozen_one_output(2, 1, &[0.9, 0.0, 0.1, 0.1]);
    let mut u = [0.0; 2];
    controller
        .step(&[10.0], &[0.0], &mut u)
        .expect("one output");
    assert_eq!(u, [5.0, 5.0]);
    let diagnostics = controller.diagnostics().expect("diagnostics");
    assert!((diagnostics.solver_residual - 9.0).abs() < 1e-12);
    assert_eq!(diagnostics.solver_iterations, 1);
    assert!(!diagnostics.flags.inverse_budget_exhausted);
}

/// A model linear in u is not restarted once its solve has converged (½‖G(u) − x‖² is then
/// convex, so the restart could only find the same minimum); a model of higher degree is.
/// For y⁺ = 0.9 y + 0.1 u (+ 0 · u² at degree 2), y = 0, limits ±5 and the target 10 (out
/// of reach: G ≤ 0.5), the first sample goes from the centre 0 to the limit 5 in one step
/// (residual 10 − 0.5); at the second (target 10 + 0.5, the mismatch 0 − 0.5 of the first
/// prediction corrected for, residual 10) the warm start 5 is already stationary (the input
/// is held at its limit), and only the degree-2 model, the same function, solves again from
/// the centre (one step back to 5).
#[test]
fn a_linear_model_is_not_restarted_after_a_converged_solve() {
    for (degree, parameters, second_sample_steps) in [
        (1, &[0.9, 0.0, 0.1][..], 0),
        (2, &[0.9, 0.0, 0.1, 0.0][..], 1),
    ] {
        let mut controller = frozen_one_output(1, degree, parameters);
        let mut u = [0.0];
        for (sample, residual, expected_steps) in [(0, 9.5, 1), (1, 10.0, second_sample_steps)] {
            controller
                .step(&[10.0], &[0.0], &mut u)
                .expect("one output");
            assert_eq!(u, [5.0], "degree {degree}, sample {sample}");
            let diagnostics = controller.diagnostics().expect("diagnostics");
            assert!((diagnostics.solver_residual - residual).abs() < 1e-12);
            assert_eq!(
                diagnostics.solver_iterations, expected_steps,
                "degree {degree}, sample {sample}"
            );
        }
    }
}

/// A frozen one-output U-model controller with `inputs` inputs, y⁺ = a y + b +
/// Σ_{j ≤ degree} B_j u^{∘j} for θ = `theta` = [a, b, B_1, …, B_degree], commands in [−5, 5].
fn frozen_one_output(inputs: usize, degree: usize, theta: &[f64]) -> UModelController {
    let mut settings =
        UModelSettings::paper(crate::gate::one_output_config(inputs, degree, true, 0.1));
    settings.adaptive = false;
    let mut controller = UModelController::new(
        settings,
        H,
        umv_control::CommandLimits::symmetric(inputs, 5.0).expect("limits"),
    )
    .expect("valid");
    controller.set_initial_parameters(theta).expect("finite");
    controller
}
