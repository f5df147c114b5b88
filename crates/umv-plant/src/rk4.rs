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

use nalgebra::SVector;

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
