//! The fixed-size RK4 integrator.

use nalgebra::{SVector, Vector1, Vector2};
use umv_plant::rk4::{MAX_RATE_SUBSTEPS, substeps_for_rate};
use umv_plant::rk4_step;

#[test]
fn one_step_on_linear_decay_is_the_rk4_stability_polynomial() {
    // ẋ = λx: one RK4 step multiplies by 1 + z + z²/2 + z³/6 + z⁴/24, z = hλ.
    for (lambda, h) in [(-2.0, 0.1), (0.7, 0.3), (-40.0, 0.01)] {
        let z: f64 = lambda * h;
        let expected = 1.0 + z + z * z / 2.0 + z.powi(3) / 6.0 + z.powi(4) / 24.0;
        let x = rk4_step(&Vector1::new(1.0), h, 1, |x| x * lambda);
        assert!((x[0] - expected).abs() < 1e-15, "λ = {lambda}");
    }
}

#[test]
fn global_error_is_fourth_order() {
    // Harmonic oscillator over one period: halving the step divides the error by ≈ 16.
    let error = |steps: usize| {
        let period = 2.0 * std::f64::consts::PI;
        let x = rk4_step(&Vector2::new(1.0, 0.0), period, steps, |x| {
            Vector2::new(x[1], -x[0])
        });
        (x - Vector2::new(1.0, 0.0)).norm()
    };
    let ratio = error(50) / error(100);
    assert!((ratio - 16.0).abs() < 0.5, "error ratio {ratio}");
}

#[test]
fn substeps_equal_repeated_single_steps() {
    let f = |x: &SVector<f64, 3>| SVector::<f64, 3>::new(x[1], -x[0] * x[2], 0.1 * x[0]);
    let x0 = SVector::<f64, 3>::new(0.3, -0.2, 1.5);
    let with_substeps = rk4_step(&x0, 0.1, 4, f);
    let mut manual = x0;
    for _ in 0..4 {
        manual = rk4_step(&manual, 0.025, 1, f);
    }
    assert_eq!(with_substeps, manual);
    // Zero substeps means one.
    assert_eq!(rk4_step(&x0, 0.1, 0, f), rk4_step(&x0, 0.1, 1, f));
}

#[test]
fn substeps_follow_the_fastest_rate() {
    // n = n₀ · max(1, ⌈h λ / 0.1⌉).
    assert_eq!(substeps_for_rate(1, 0.01, 5.0), 1);
    assert_eq!(substeps_for_rate(1, 0.01, 10.0), 1);
    assert_eq!(substeps_for_rate(1, 0.01, 25.0), 3);
    assert_eq!(substeps_for_rate(2, 0.01, 25.0), 6);
    assert_eq!(substeps_for_rate(0, 0.01, 0.0), 1);
    assert_eq!(substeps_for_rate(1, 0.01, f64::NAN), MAX_RATE_SUBSTEPS);
    assert_eq!(
        substeps_for_rate(3, 0.01, f64::INFINITY),
        3 * MAX_RATE_SUBSTEPS
    );
}
