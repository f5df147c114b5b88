//! Iteration cap, tolerances and Levenberg–Marquardt damping of [`crate::Solver`].

use serde::{Deserialize, Serialize};

use crate::InverseError;

/// Settings of [`crate::Solver`]. Every field has a default (see [`SolverSettings::default`]),
/// so a scenario file names only what it changes.
///
/// The damping `μ` of the Levenberg–Marquardt step `(J_FᵀJ_F + μI) Δ = J_Fᵀ e` is set and
/// tested relative to `s = max_i ‖J_{:,i}‖²` (the largest diagonal entry of `J_FᵀJ_F`), so
/// the `damping_*` settings are dimensionless and suit models of any scale. `μ = 0` is the
/// undamped Newton / Gauss–Newton / minimum-norm step.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SolverSettings {
    /// Largest number of steps tried (accepted or rejected) in one solve, ≥ 1. Default 30.
    pub max_iterations: u32,
    /// Largest number of steps a caller that solves more than once per control sample
    /// spends on that sample over all its solves: the U-model controller gives its restart
    /// from the box centre only what the warm-started solve left, and keeps the better
    /// iterate ([`crate::Solver::solve_within`]). A model that is hard to invert then costs
    /// at most a few times a normal sample. ≥ 1, default 10.
    pub sample_budget: u32,
    /// Stop when the residual `‖G(u) − x‖₂` is at most this (output units), ≥ 0.
    /// Default 1e-10.
    pub residual_tolerance: f64,
    /// Stop (converged) when a step is at most `step_tolerance · √(1 + ‖u‖₂²)`: the iterate
    /// has settled to working precision. ≥ 0, default 1e-12.
    pub step_tolerance: f64,
    /// Stop (converged, stationary) when the projected gradient of `½‖G(u) − x‖²` is at most
    /// `gradient_tolerance · ‖J‖_F ‖G(u) − x‖` (the cosine between the residual and the range
    /// of the free Jacobian columns): a least-squares solution, or a point the limits hold.
    /// ≥ 0, default 1e-12.
    pub gradient_tolerance: f64,
    /// An undamped factorisation whose smallest pivot is below this fraction of its largest
    /// counts as singular and the step is damped instead: the pivots of `J` for the Newton
    /// step (LU), of `J_FᵀJ_F` or `J_F J_Fᵀ` (their squares) for the Gauss–Newton and
    /// minimum-norm steps (Cholesky). In `[0, 1)`, default 1e-12.
    pub singular_pivot_ratio: f64,
    /// `μ = damping_initial · s` when damping switches on (a step failed to reduce the
    /// residual, or `J` was singular). Positive, default 1e-3.
    pub damping_initial: f64,
    /// Factor on `μ` after a rejected step, > 1. Default 10.
    pub damping_increase: f64,
    /// Factor on `μ` after an accepted step, in `(0, 1)`. Default 0.1.
    pub damping_decrease: f64,
    /// Below `damping_min · s`, `μ` returns to 0 (undamped steps, quadratic convergence). In
    /// `[0, damping_initial)`, default 1e-9.
    pub damping_min: f64,
}

impl Default for SolverSettings {
    fn default() -> Self {
        Self {
            max_iterations: 30,
            sample_budget: 10,
            residual_tolerance: 1e-10,
            step_tolerance: 1e-12,
            gradient_tolerance: 1e-12,
            singular_pivot_ratio: 1e-12,
            damping_initial: 1e-3,
            damping_increase: 10.0,
            damping_decrease: 0.1,
            damping_min: 1e-9,
        }
    }
}

impl SolverSettings {
    /// Checks every field against its documented range.
    ///
    /// # Errors
    ///
    /// [`InverseError::OutOfRange`] naming the first field out of range.
    pub fn validate(&self) -> Result<(), InverseError> {
        let checks: [(&'static str, f64, bool, &'static str); 10] = [
            (
                "max_iterations",
                f64::from(self.max_iterations),
                self.max_iterations >= 1,
                "at least 1",
            ),
            (
                "sample_budget",
                f64::from(self.sample_budget),
                self.sample_budget >= 1,
                "at least 1",
            ),
            (
                "residual_tolerance",
                self.residual_tolerance,
                non_negative(self.residual_tolerance),
                "finite and non-negative",
            ),
            (
                "step_tolerance",
                self.step_tolerance,
                non_negative(self.step_tolerance),
                "finite and non-negative",
            ),
            (
                "gradient_tolerance",
                self.gradient_tolerance,
                non_negative(self.gradient_tolerance),
                "finite and non-negative",
            ),
            (
                "singular_pivot_ratio",
                self.singular_pivot_ratio,
                (0.0..1.0).contains(&self.singular_pivot_ratio),
                "in [0, 1)",
            ),
            (
                "damping_initial",
                self.damping_initial,
                self.damping_initial.is_finite() && self.damping_initial > 0.0,
                "finite and positive",
            ),
            (
                "damping_increase",
                self.damping_increase,
                self.damping_increase.is_finite() && self.damping_increase > 1.0,
                "finite and greater than 1",
            ),
            (
                "damping_decrease",
                self.damping_decrease,
                self.damping_decrease > 0.0 && self.damping_decrease < 1.0,
                "in (0, 1)",
            ),
            (
                "damping_min",
                self.damping_min,
                self.damping_min >= 0.0 && self.damping_min < self.damping_initial,
                "in [0, damping_initial)",
            ),
        ];
        match checks.into_iter().find(|&(_, _, ok, _)| !ok) {
            Some((what, value, _, expected)) => Err(InverseError::OutOfRange {
                what,
                value,
                expected,
            }),
            None => Ok(()),
        }
    }
}

/// Finite and `≥ 0`.
fn non_negative(value: f64) -> bool {
    value.is_finite() && value >= 0.0
}
