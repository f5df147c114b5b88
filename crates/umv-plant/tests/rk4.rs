//! The fixed-size RK4 integrator.

use nalgebra::{SVector, Vector1, Vector2};
use proptest::prelude::*;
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

proptest! {
    /// The rule's shortcut for h λ ≤ ρ (no division, no `ceil`) gives the substeps of the
    /// direct formula n₀ · clamp(⌈h λ / ρ⌉, 1, cap), around the boundary h λ = ρ to the ulp
    /// and for any rate, negative, zero and non-finite included.
    #[test]
    fn substep_rule_is_the_direct_formula(
        substeps in 0usize..5,
        step_s in 1e-4..1.0f64,
        ulps in -4i64..5,
        rate in prop_oneof![
            Just(None),
            (-10.0..1e4f64).prop_map(Some),
            Just(Some(0.0)),
            Just(Some(f64::NAN)),
            Just(Some(f64::INFINITY)),
        ],
    ) {
        // None: the rate at the boundary, h λ = ρ, moved by a few ulps.
        let rate = rate.unwrap_or_else(|| {
            let boundary = umv_plant::rk4::MAX_RATE_STEP / step_s;
            f64::from_bits(boundary.to_bits().wrapping_add_signed(ulps))
        });
        let needed = (step_s * rate / umv_plant::rk4::MAX_RATE_STEP).ceil();
        #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss, clippy::cast_precision_loss)]
        let factor = if needed.is_nan() {
            MAX_RATE_SUBSTEPS
        } else {
            needed.clamp(1.0, MAX_RATE_SUBSTEPS as f64) as usize
        };
        prop_assert_eq!(substeps_for_rate(substeps, step_s, rate), substeps.max(1) * factor);
    }
}
