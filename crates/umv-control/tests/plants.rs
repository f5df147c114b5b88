//! Test fixtures: two one-channel plants of the feasibility study (docs/DESIGN.md, §9), as
//! independent closed loops for sign and tuning checks of the baselines. RK4 at h, the
//! controller's command held over each sample.
//!
//! - the ROV's surge axis: m v̇ = X − 26.114 v − 145.76 |v| v, ẋ = v (Table 2: m = 115 kg);
//! - the USV's thruster, Eq. 81: G(s) = (−28.77 s + 16.28)/(s² + 45.09 s + 16.33), from
//!   command to surge speed (controllable canonical form).

use umv_control::Controller;

/// Surge mass (kg), Table 2.
pub const ROV_MASS_KG: f64 = 115.0;
/// Linear surge damping (N·s/m), Table 2.
pub const ROV_LINEAR_DAMPING: f64 = 26.114;
/// Quadratic surge damping (N·s²/m²), Table 2.
pub const ROV_QUADRATIC_DAMPING: f64 = 145.76;
/// Sample period (s).
pub const H: f64 = 0.01;

fn acceleration(v: f64, force: f64) -> f64 {
    (force - ROV_LINEAR_DAMPING * v - ROV_QUADRATIC_DAMPING * v.abs() * v) / ROV_MASS_KG
}

/// One RK4 step of ẋ = f(x) over h.
fn rk4(x: [f64; 2], h: f64, f: impl Fn([f64; 2]) -> [f64; 2]) -> [f64; 2] {
    let along = |a: [f64; 2], k: [f64; 2], t: f64| [a[0] + t * k[0], a[1] + t * k[1]];
    let k1 = f(x);
    let k2 = f(along(x, k1, 0.5 * h));
    let k3 = f(along(x, k2, 0.5 * h));
    let k4 = f(along(x, k3, h));
    [0, 1].map(|i| x[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]))
}

/// ROV surge positions over `seconds` of a step to `target` from rest at 0, under
/// `controller` (one channel).
pub fn rov_surge_step(controller: &mut impl Controller, target: f64, seconds: f64) -> Vec<f64> {
    let mut state = [0.0, 0.0]; // x, v
    let mut u = [0.0];
    let steps = (seconds / H).round() as usize;
    let mut positions = Vec::with_capacity(steps);
    for _ in 0..steps {
        controller
            .step(&[target], &[state[0]], &mut u)
            .expect("one channel");
        let force = u[0];
        state = rk4(state, H, |[_, v]| [v, acceleration(v, force)]);
        positions.push(state[0]);
    }
    positions
}

/// USV surge speeds (Eq. 81) over `seconds` of a step to `target` from rest, under
/// `controller` (one channel).
pub fn usv_surge_step(controller: &mut impl Controller, target: f64, seconds: f64) -> Vec<f64> {
    let mut state = [0.0, 0.0];
    let mut u = [0.0];
    let steps = (seconds / H).round() as usize;
    let mut speeds = Vec::with_capacity(steps);
    for _ in 0..steps {
        let speed = 16.28 * state[0] - 28.77 * state[1];
        controller
            .step(&[target], &[speed], &mut u)
            .expect("one channel");
        let command = u[0];
        state = rk4(state, H, |[a, b]| [b, -16.33 * a - 45.09 * b + command]);
        speeds.push(speed);
    }
    speeds
}
