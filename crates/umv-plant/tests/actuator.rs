//! Thruster actuators: the T200 thrust curve and its inverse, the first-order lag against
//! its closed form, and bad parameters.

use nalgebra::{SVector, Vector2};
use proptest::prelude::*;
use umv_plant::{ActuatorParams, PlantError, T200_THRUST_CURVE_N, ThrustCurve, ThrusterActuators};

fn t200() -> ThrustCurve {
    ThrustCurve::new(&T200_THRUST_CURVE_N).expect("valid")
}

#[test]
fn t200_curve_values_and_rising_branch() {
    let curve = t200();
    // The source: F(±1) = ±30.4 N.
    assert!((curve.force(1.0) - 30.4).abs() < 1e-12);
    assert!((curve.force(-1.0) + 30.4).abs() < 1e-12);
    // F′(1) = 9·(−140.3) + 7·389.9 − 5·404.1 + 3·176 + 8.9 = −17 < 0: the curve peaks
    // before V = 1, so the rising branch ends where F′ = 0.
    assert!((curve.slope(1.0) + 17.0).abs() < 1e-9);
    let (v_lo, v_hi) = curve.command_range();
    assert!(v_hi > 0.9 && v_hi < 1.0);
    assert!((v_lo + v_hi).abs() < 1e-12, "odd curve: symmetric branch");
    assert!(curve.slope(v_hi).abs() < 1e-9);
    // The peak is the largest force on [0, 1].
    let (_, f_hi) = curve.force_range();
    for k in 0..=1000 {
        let v = f64::from(k) / 1000.0;
        assert!(curve.force(v) <= f_hi + 1e-12);
    }
    assert!(f_hi > 30.4 && f_hi < 31.0);
}

proptest! {
    /// command_for_force inverts the curve on its rising branch (the committed regression
    /// case, 6.5978 N, made an unguarded Newton step alternate between the two ends of the
    /// bracket).
    #[test]
    fn command_for_force_inverts_the_curve(force in -30.6..30.6f64) {
        let curve = t200();
        let v = curve.command_for_force(force);
        let (v_lo, v_hi) = curve.command_range();
        prop_assert!(v >= v_lo && v <= v_hi);
        prop_assert!((curve.force(v) - force).abs() < 1e-10, "F({v}) = {} ≠ {force}", curve.force(v));
    }

    /// A quadratic curve F(V) = a V + b V² (a > 0, b ≠ 0): its rising branch through V = 0
    /// ends at V* = −a/(2b) (or ±1 first), and its inverse is the root of b V² + a V − f
    /// closer to 0, V = 2f / (a + √(a² + 4bf)) (the cancellation-free form).
    #[test]
    fn quadratic_curve_inverse_matches_the_closed_form(
        a in 0.5..20.0f64,
        b in prop_oneof![-10.0..-0.1f64, 0.1..10.0f64],
        s in 0.0..1.0f64,
    ) {
        let curve = ThrustCurve::new(&[0.0, a, b]).expect("valid");
        // F′(V) = a + 2bV vanishes at V* = −a/(2b).
        let peak = -a / (2.0 * b);
        let expected = if b > 0.0 { (peak.max(-1.0), 1.0) } else { (-1.0, peak.min(1.0)) };
        let (v_lo, v_hi) = curve.command_range();
        prop_assert!((v_lo - expected.0).abs() < 1e-9, "V₋ = {v_lo}, expected {}", expected.0);
        prop_assert!((v_hi - expected.1).abs() < 1e-9, "V₊ = {v_hi}, expected {}", expected.1);
        // A force a fraction s of the way across the reachable span.
        let (f_lo, f_hi) = curve.force_range();
        let f = f_lo + s * (f_hi - f_lo);
        let v = curve.command_for_force(f);
        let root = 2.0 * f / (a + (a * a + 4.0 * b * f).max(0.0).sqrt());
        prop_assert!((curve.force(v) - f).abs() < 1e-12 * (a + b.abs()), "F({v}) = {} ≠ {f}", curve.force(v));
        // V is well-conditioned away from the peak (δV ≈ δF / F′).
        if curve.slope(root) > 1e-3 * a {
            prop_assert!((v - root).abs() < 1e-9, "V = {v}, closed form {root} for f = {f}");
        }
    }

    /// A linear curve F(V) = c₀ + c₁ V with c₀ ∈ (−c₁, c₁): the branch is [−1, 1] and the
    /// inverse is V = (f − c₀)/c₁ exactly (to rounding).
    #[test]
    fn linear_curve_inverse_is_exact(c1 in 0.1..50.0f64, shift in -0.9..0.9f64, s in 0.0..1.0f64) {
        let c0 = shift * c1;
        let curve = ThrustCurve::new(&[c0, c1]).expect("valid");
        prop_assert_eq!(curve.command_range(), (-1.0, 1.0));
        let f = (c0 - c1) + s * 2.0 * c1;
        let v = curve.command_for_force(f);
        let exact = (f - c0) / c1;
        prop_assert!((v - exact).abs() <= 4.0 * f64::EPSILON, "V = {v}, exact {exact}");
    }

    /// Without lag, forces → commands → actuators gives the forces back.
    #[test]
    fn commands_round_trip(f1 in -30.0..30.0f64, f2 in -50.0..50.0f64) {
        let mut actuators = ThrusterActuators::new([
            ActuatorParams { thrust_curve: Some(t200()), ..ActuatorParams::ideal(30.0) },
            ActuatorParams::ideal(50.0),
        ]).expect("valid");
        let forces = Vector2::new(f1, f2);
        let commands = actuators.commands_for_forces(&forces);
        prop_assert_eq!(commands[1], f2);
        let delivered = actuators.step(0.01, &commands).expect("finite");
        prop_assert!((delivered - forces).amax() < 1e-10);
    }
}

#[test]
fn forces_beyond_the_limits_are_clipped() {
    let mut actuators = ThrusterActuators::new([
        ActuatorParams {
            thrust_curve: Some(t200()),
            ..ActuatorParams::ideal(30.0)
        },
        ActuatorParams::ideal(50.0),
    ])
    .expect("valid");
    let delivered = actuators
        .step(0.01, &Vector2::new(1.0, -80.0))
        .expect("finite");
    assert_eq!(delivered, Vector2::new(30.0, -50.0));
    // Commands beyond ±1 are full commands.
    let delivered = actuators
        .step(0.01, &Vector2::new(-7.0, 0.0))
        .expect("finite");
    assert_eq!(delivered[0], -30.0);
}

#[test]
fn lag_follows_the_exponential_and_delivers_its_impulse() {
    // τ ḟ = c − f from rest: f(t) = c(1 − e^(−t/τ)), ∫₀ᵗ f = c(t − τ(1 − e^(−t/τ))).
    let tau = 0.15;
    let c = 20.0;
    let h = 0.01;
    let mut actuators = ThrusterActuators::new([ActuatorParams {
        time_constant_s: Some(tau),
        ..ActuatorParams::ideal(30.0)
    }])
    .expect("valid");
    let mut impulse = 0.0;
    for k in 1..=100 {
        let mean = actuators.step(h, &SVector::from([c])).expect("finite")[0];
        impulse += mean * h;
        let t = f64::from(k) * h;
        let f = actuators.forces_n()[0];
        assert!((f - c * (1.0 - (-t / tau).exp())).abs() < 1e-12, "t = {t}");
        assert!((impulse - c * (t - tau * (1.0 - (-t / tau).exp()))).abs() < 1e-12);
    }
    actuators.reset();
    assert_eq!(actuators.forces_n()[0], 0.0);
}

#[test]
fn bad_actuator_parameters_are_refused() {
    assert!(matches!(
        ThrustCurve::new(&[0.0, -1.0, 0.0, 2.0]),
        Err(PlantError::OutOfRange { value, .. }) if value == -1.0
    ));
    assert!(matches!(
        ThrustCurve::new(&[]),
        Err(PlantError::Dimension { got: 0, .. })
    ));
    assert!(matches!(
        ThrustCurve::new(&[0.0, f64::NAN]),
        Err(PlantError::NonFinite { .. })
    ));
    let lagged = |tau| ActuatorParams {
        time_constant_s: Some(tau),
        ..ActuatorParams::ideal(1.0)
    };
    assert!(
        matches!(lagged(0.0).validate(), Err(PlantError::OutOfRange { value, .. }) if value == 0.0)
    );
    assert!(lagged(f64::INFINITY).validate().is_err());
    let no_zero = ActuatorParams {
        min_force_n: 5.0,
        ..ActuatorParams::ideal(10.0)
    };
    assert!(
        matches!(no_zero.validate(), Err(PlantError::OutOfRange { value, .. }) if value == 5.0)
    );
    let unreachable = ActuatorParams {
        thrust_curve: Some(t200()),
        ..ActuatorParams::ideal(31.0)
    };
    assert!(matches!(
        unreachable.validate(),
        Err(PlantError::OutOfRange { value, .. }) if value == -31.0
    ));
    let mut ok = ThrusterActuators::new([ActuatorParams::ideal(1.0)]).expect("valid");
    assert!(ok.step(0.0, &SVector::from([0.5])).is_err());
    assert!(ok.step(0.01, &SVector::from([f64::NAN])).is_err());
}
