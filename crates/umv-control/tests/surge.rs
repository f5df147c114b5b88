//! Test fixture: the ROV's surge axis alone (DESIGN.md feasibility study), as an
//! independent closed loop for sign and tuning checks of the baselines.
//!
//! m v̇ = X − 26.114 v − 145.76 |v| v, ẋ = v (Table 2: m = 115 kg), RK4 at h, the
//! controller's command X held over each sample.

use umv_control::Controller;

/// Surge mass (kg), Table 2.
pub const MASS_KG: f64 = 115.0;
/// Linear surge damping (N·s/m), Table 2.
pub const LINEAR_DAMPING: f64 = 26.114;
/// Quadratic surge damping (N·s²/m²), Table 2.
pub const QUADRATIC_DAMPING: f64 = 145.76;
/// Sample period (s).
pub const H: f64 = 0.01;

fn acceleration(v: f64, force: f64) -> f64 {
    (force - LINEAR_DAMPING * v - QUADRATIC_DAMPING * v.abs() * v) / MASS_KG
}

/// One RK4 step of (x, v) under a held force.
fn rk4(x: f64, v: f64, force: f64, h: f64) -> (f64, f64) {
    let (k1x, k1v) = (v, acceleration(v, force));
    let (k2x, k2v) = (v + 0.5 * h * k1v, acceleration(v + 0.5 * h * k1v, force));
    let (k3x, k3v) = (v + 0.5 * h * k2v, acceleration(v + 0.5 * h * k2v, force));
    let (k4x, k4v) = (v + h * k3v, acceleration(v + h * k3v, force));
    (
        x + h / 6.0 * (k1x + 2.0 * k2x + 2.0 * k3x + k4x),
        v + h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v),
    )
}

/// Positions over `seconds` of a step to `target` from rest at 0, under `controller`
/// (one channel).
pub fn step_response(controller: &mut impl Controller, target: f64, seconds: f64) -> Vec<f64> {
    let (mut x, mut v) = (0.0, 0.0);
    let mut u = [0.0];
    let steps = (seconds / H).round() as usize;
    let mut positions = Vec::with_capacity(steps);
    for _ in 0..steps {
        controller
            .step(&[target], &[x], &mut u)
            .expect("one channel");
        (x, v) = rk4(x, v, u[0], H);
        positions.push(x);
    }
    positions
}
