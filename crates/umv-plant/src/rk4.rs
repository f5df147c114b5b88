//! Classical fourth-order Runge–Kutta integration over fixed-size state vectors.
//!
//! For an autonomous ODE ẋ = f(x) (the input is held constant over the step: zero-order
//! hold), one step of size Δ is
//!
//! ```text
//! k1 = f(x),  k2 = f(x + Δ/2 k1),  k3 = f(x + Δ/2 k2),  k4 = f(x + Δ k3)
//! x⁺ = x + Δ/6 (k1 + 2 k2 + 2 k3 + k4)
//! ```
//!
//! (Kutta 1901; Hairer, Nørsett and Wanner 1993, Section II.1). The local error
//! is O(Δ⁵), the global error O(Δ⁴). Everything lives on the stack: no heap allocation.
//!
//! # How many substeps
//!
//! The nonlinear plants choose their substeps each sample from the model itself
//! ([`substeps_for_rate`]): with λ the fastest local rate of the model at the current state
//! (1/s; for damping d(ν) and inertia m, λ ≈ ∂(d(ν)ν)/∂ν / m, so it grows with speed and
//! hence with the command), a sample of h seconds takes
//!
//! ```text
//! n = n₀ · max(1, ⌈h λ / ρ⌉),        ρ = MAX_RATE_STEP = 0.1
//! ```
//!
//! substeps, n₀ the plant's configured `substeps`. Each substep then has Δλ ≤ 0.1, where
//! RK4's relative local error on ẋ = −λx is below (Δλ)⁵/120 ≈ 1e-7, far inside its
//! stability limit Δλ < 2.78. Doubling n₀ halves every substep exactly, which is how the
//! integration-step check of the reproduction halves the step.

use nalgebra::SVector;

/// The largest Δ·λ a substep may have: see the module docs.
pub const MAX_RATE_STEP: f64 = 0.1;

/// The most substeps a fast rate can add per configured substep (a cap for a plant that is
/// already running away; its state then turns non-finite and is reported).
pub const MAX_RATE_SUBSTEPS: usize = 1000;

/// n = `substeps` · max(1, ⌈`step_s` · `rate_per_s` / [`MAX_RATE_STEP`]⌉), the factor capped
/// at [`MAX_RATE_SUBSTEPS`] (a non-finite rate takes the cap): see the module docs.
#[must_use]
pub fn substeps_for_rate(substeps: usize, step_s: f64, rate_per_s: f64) -> usize {
    // The common case without the division and `ceil`: h λ ≤ ρ is h λ / ρ ≤ 1 (an exact
    // equivalence in floating point too: a quotient above 1 is at least 1 + 1.4e-16,
    // which does not round to 1), so the factor is 1.
    if step_s * rate_per_s <= MAX_RATE_STEP {
        return substeps.max(1);
    }
    let needed = (step_s * rate_per_s / MAX_RATE_STEP).ceil();
    // In range by the clamp; NaN (a non-finite rate) takes the cap.
    #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
    let factor = if needed.is_nan() {
        MAX_RATE_SUBSTEPS
    } else {
        needed.clamp(1.0, MAX_RATE_SUBSTEPS as f64) as usize
    };
    substeps.max(1) * factor
}

/// Advances `x` over `step_s` seconds by `substeps` equal RK4 steps of ẋ = `derivative`(x).
///
/// `substeps = 0` is treated as 1. The derivative closure is called `4 · substeps` times.
/// The caller checks the result for finiteness (the [`Plant`](crate::Plant) models do).
#[inline]
pub fn rk4_step<const N: usize, F>(
    x: &SVector<f64, N>,
    step_s: f64,
    substeps: usize,
    mut derivative: F,
) -> SVector<f64, N>
where
    F: FnMut(&SVector<f64, N>) -> SVector<f64, N>,
{
    let n = substeps.max(1);
    // usize -> f64 is exact for any realistic substep count.
    #[allow(clippy::cast_precision_loss)]
    let dt = step_s / n as f64;
    let half = 0.5 * dt;
    let sixth = dt / 6.0;
    let mut state = *x;
    for _ in 0..n {
        let k1 = derivative(&state);
        let k2 = derivative(&(state + k1 * half));
        let k3 = derivative(&(state + k2 * half));
        let k4 = derivative(&(state + k3 * dt));
        state += (k1 + (k2 + k3) * 2.0 + k4) * sixth;
    }
    state
}
