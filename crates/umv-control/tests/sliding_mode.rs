//! The sliding mode controller: the boundary-layer law, the equivalent control, the
//! paper's presets and a closed loop on the ROV's surge axis.

use proptest::prelude::*;
use umv_control::{
    CommandLimits, ControlError, Controller, DerivativeSource, NominalModel,
    PAPER_ROV_BOUNDARY_LAYER, PAPER_USV_BOUNDARY_LAYER, SlidingModeController, SlidingModeSettings,
    SlidingSurface, boundary_layer_saturation,
};

use crate::plants;

const H: f64 = 0.01;

fn smc(settings: SlidingModeSettings) -> SlidingModeController {
    SlidingModeController::new(&[settings], H, CommandLimits::unlimited(1)).expect("valid")
}

fn settings(bandwidth: f64, switching_gain: f64, boundary_layer: f64) -> SlidingModeSettings {
    SlidingModeSettings {
        bandwidth,
        switching_gain,
        boundary_layer,
        ..SlidingModeSettings::default()
    }
}

/// Command after two samples with the reference fixed at `reference` and the measurement
/// going `y0 → y1`: then ė = (y1 − y0)/h and s = ė + γ (y1 − reference).
fn two_sample_command(s: SlidingModeSettings, reference: f64, y0: f64, y1: f64) -> f64 {
    let mut controller = smc(s);
    let mut u = [0.0];
    controller.step(&[reference], &[y0], &mut u).expect("dims");
    controller.step(&[reference], &[y1], &mut u).expect("dims");
    u[0]
}

proptest! {
    #[test]
    fn linear_in_s_inside_the_layer_and_saturated_at_k_outside(
        gamma in 0.1..10.0f64,
        k in 0.0..200.0f64,
        phi in 0.01..1.0f64,
        reference in -10.0..10.0f64,
        y0 in -10.0..10.0f64,
        dy in -0.05..0.05f64,
    ) {
        let law = settings(gamma, k, phi);
        let y1 = y0 + dy;
        let sliding = dy / H + gamma * (y1 - reference);
        let u = two_sample_command(law, reference, y0, y1);
        let tolerance = 1e-9 * (1.0 + k);
        if sliding.abs() < phi {
            prop_assert!((u + k * sliding / phi).abs() < tolerance, "u = {u}, s = {sliding}");
        } else {
            prop_assert!((u + k * sliding.signum()).abs() < tolerance, "u = {u}, s = {sliding}");
        }
    }

    #[test]
    fn saturation_is_eq_70(s in -1e3..1e3f64, phi in 1e-3..10.0f64) {
        let sat = boundary_layer_saturation(s, phi);
        if (s / phi).abs() >= 1.0 {
            prop_assert_eq!(sat, (s / phi).signum());
        } else {
            prop_assert_eq!(sat, s / phi);
        }
    }
}

#[test]
fn first_sample_has_zero_rate() {
    // ė = 0 on the first sample: s = γ e exactly.
    let mut controller = smc(settings(2.0, 10.0, 0.5));
    let mut u = [0.0];
    controller.step(&[1.0], &[0.9], &mut u).expect("dims");
    // e = y − y_d = −0.1, s = −0.2, inside the layer: u = −K s/Φ = 4.
    assert!((u[0] - 4.0).abs() < 1e-12);
}

#[test]
fn equivalent_control_follows_the_nominal_model() {
    let nominal = NominalModel {
        mass: 115.0,
        linear_damping: 26.114,
        quadratic_damping: 145.76,
    };
    let (gamma, k, phi) = (1.5, 20.0, 0.1);
    let law = SlidingModeSettings {
        nominal: Some(nominal),
        ..settings(gamma, k, phi)
    };
    // Reference fixed: ė = ẏ = (y1 − y0)/h.
    let (reference, y0, y1) = (3.0, 2.0, 2.003);
    let rate = (y1 - y0) / H;
    let error = y1 - reference;
    let sliding = rate + gamma * error;
    let u_eq = -nominal.mass * gamma * rate
        + nominal.linear_damping * rate
        + nominal.quadratic_damping * rate.abs() * rate;
    let expected = u_eq - k * (sliding / phi).clamp(-1.0, 1.0);
    let u = two_sample_command(law, reference, y0, y1);
    assert!((u - expected).abs() < 1e-9, "{u} vs {expected}");
}

#[test]
fn derivative_on_measurement_ignores_the_reference_rate() {
    let law = SlidingModeSettings {
        derivative_source: DerivativeSource::Measurement,
        ..settings(1.0, 10.0, 100.0)
    };
    let mut controller = smc(law);
    let mut u = [0.0];
    controller.step(&[0.0], &[0.0], &mut u).expect("dims");
    // Reference steps by 1, measurement still: ė = ẏ = 0, s = γ e = −1.
    controller.step(&[1.0], &[0.0], &mut u).expect("dims");
    assert!((u[0] - 10.0 / 100.0).abs() < 1e-12);
    // On the error the same step is a rate of −1/h: s = −100 − 1.
    let mut controller = smc(settings(1.0, 10.0, 1000.0));
    controller.step(&[0.0], &[0.0], &mut u).expect("dims");
    controller.step(&[1.0], &[0.0], &mut u).expect("dims");
    assert!((u[0] - 10.0 * 101.0 / 1000.0).abs() < 1e-9);
}

#[test]
fn paper_presets_in_command_units() {
    let rov = SlidingModeSettings::paper_rov([100.0, 70.7, 70.7]).expect("valid scales");
    let gains: Vec<f64> = rov.iter().map(|s| s.switching_gain).collect();
    // Table 3: K₁/10 = 1 and 0.7, K₂/6 = 1 of each channel's scale.
    assert_eq!(gains, vec![100.0, 0.7 * 70.7, 70.7]);
    assert!(
        rov.iter()
            .all(|s| s.boundary_layer == PAPER_ROV_BOUNDARY_LAYER)
    );
    assert_eq!(PAPER_ROV_BOUNDARY_LAYER, 0.1);
    assert!(rov.iter().all(|s| s.surface == SlidingSurface::ErrorRate));
    let usv = SlidingModeSettings::paper_usv([0.6, 2.0]).expect("valid scales");
    assert_eq!(usv[0].surface, SlidingSurface::ErrorRate);
    assert_eq!(usv[1].surface, SlidingSurface::ErrorIntegral);
    // Table 4: K₁/10 = 0.4, K₂/6 = 0.5.
    assert_eq!(usv[0].switching_gain, 0.4 * 0.6);
    assert_eq!(usv[1].switching_gain, 0.5 * 2.0);
    assert!(
        usv.iter()
            .all(|s| s.boundary_layer == PAPER_USV_BOUNDARY_LAYER)
    );
    assert_eq!(PAPER_USV_BOUNDARY_LAYER, 0.7);
    for bad in [0.0, -1.0, f64::INFINITY, f64::NAN] {
        assert!(matches!(
            SlidingModeSettings::paper_rov([100.0, bad, 70.7]),
            Err(ControlError::OutOfRange {
                what: "command_scale",
                ..
            })
        ));
    }
}

#[test]
fn settings_are_validated_and_parse_with_defaults() {
    for bad in [
        settings(0.0, 1.0, 0.1),
        settings(1.0, -1.0, 0.1),
        settings(1.0, 1.0, 0.0),
        settings(f64::NAN, 1.0, 0.1),
        SlidingModeSettings {
            nominal: Some(NominalModel {
                mass: 0.0,
                linear_damping: 0.0,
                quadratic_damping: 0.0,
            }),
            ..SlidingModeSettings::default()
        },
    ] {
        assert!(bad.validate().is_err(), "{bad:?}");
        assert!(SlidingModeController::new(&[bad], H, CommandLimits::unlimited(1)).is_err());
    }
    let parsed: SlidingModeSettings = serde_json::from_str(
        r#"{"switching_gain": 100.0, "nominal": {"mass": 115.0, "linear_damping": 26.1, "quadratic_damping": 145.8}}"#,
    )
    .expect("json");
    assert_eq!(parsed.switching_gain, 100.0);
    assert_eq!(parsed.bandwidth, SlidingModeSettings::default().bandwidth);
    assert!(parsed.nominal.is_some());
    assert!(serde_json::from_str::<SlidingModeSettings>(r#"{"gain": 1.0}"#).is_err());
}

/// The ROV preset on the surge axis (|X| ≤ 100 N): a 5 m step is reached without
/// overshoot beyond the boundary layer's residual and held.
#[test]
fn rov_preset_reaches_a_surge_step() {
    let [surge_law, _, _] = SlidingModeSettings::paper_rov([100.0, 70.7, 70.7]).expect("valid");
    let mut controller = SlidingModeController::new(
        &[surge_law],
        plants::H,
        CommandLimits::symmetric(1, 100.0).expect("limits"),
    )
    .expect("valid");
    let x = plants::rov_surge_step(&mut controller, 5.0, 20.0);
    let peak = x.iter().copied().fold(f64::MIN, f64::max);
    let last = x.last().copied().unwrap_or(f64::NAN);
    assert!(peak < 5.05, "overshoot: peak {peak} m");
    assert!((last - 5.0).abs() < 0.01, "final position {last} m");
}

fn integral_surface(gamma: f64, k: f64, phi: f64) -> SlidingModeSettings {
    SlidingModeSettings {
        surface: SlidingSurface::ErrorIntegral,
        ..settings(gamma, k, phi)
    }
}

#[test]
fn integral_surface_is_linear_in_s_inside_the_layer() {
    // Constant error e: after n samples ∫e = n h e (backward Euler), s = e + γ n h e.
    let (gamma, k, phi) = (0.5, 2.0, 1.0);
    let mut controller = smc(integral_surface(gamma, k, phi));
    let (reference, y) = (0.4, 0.3);
    let e = y - reference;
    let mut u = [0.0];
    for n in 1..=100 {
        controller.step(&[reference], &[y], &mut u).expect("dims");
        let sliding = e + gamma * n as f64 * H * e;
        assert!(sliding.abs() < phi);
        assert!(
            (u[0] + k * sliding / phi).abs() < 1e-12,
            "n = {n}: {} vs {}",
            u[0],
            -k * sliding / phi
        );
    }
}

#[test]
fn integral_surface_does_not_wind_up_outside_the_layer() {
    let (gamma, k, phi) = (0.5, 2.0, 0.1);
    let mut controller = smc(integral_surface(gamma, k, phi));
    let mut u = [0.0];
    // e = −1: |s| ≥ 1 > Φ, and integrating would only push s further out.
    for _ in 0..1000 {
        controller.step(&[1.0], &[0.0], &mut u).expect("dims");
        assert_eq!(u[0], k);
    }
    assert_eq!(controller.channels()[0].error_integral(), 0.0);
    // Back inside the layer the integrator runs again: e = −0.05, s = e + γ h e.
    controller.step(&[1.0], &[0.95], &mut u).expect("dims");
    let e: f64 = 0.95 - 1.0;
    assert!((controller.channels()[0].error_integral() - H * e).abs() < 1e-15);
    assert!((u[0] + k * (e + gamma * H * e) / phi).abs() < 1e-12);
}

#[test]
fn integral_surface_equivalent_control_uses_the_output_as_velocity() {
    let nominal = NominalModel {
        mass: 2.7,
        linear_damping: 1.0,
        quadratic_damping: 0.5,
    };
    let (gamma, k, phi) = (0.3, 1.0, 0.7);
    let mut controller = smc(SlidingModeSettings {
        nominal: Some(nominal),
        ..integral_surface(gamma, k, phi)
    });
    let (reference, y) = (0.8, 0.5);
    let e = y - reference;
    let mut u = [0.0];
    controller.step(&[reference], &[y], &mut u).expect("dims");
    let sliding = e + gamma * H * e;
    let expected = -nominal.mass * gamma * e
        + nominal.linear_damping * y
        + nominal.quadratic_damping * y.abs() * y
        - k * sliding / phi;
    assert!((u[0] - expected).abs() < 1e-12, "{} vs {expected}", u[0]);
}

/// On the USV's non-minimum-phase thruster (Eq. 81) the Table 4 surge preset tracks a
/// 0.4 m/s step on the integral surface, while the rate surface does worse than a zero
/// command (MSE above the reference's own square, 0.16).
#[test]
fn usv_surge_preset_tracks_where_the_rate_surface_cannot() {
    let [_, surge_law] = SlidingModeSettings::paper_usv([0.61, 2.0]).expect("valid");
    let limits = || CommandLimits::symmetric(1, 2.0).expect("limits");
    let mut integral = SlidingModeController::new(&[surge_law], H, limits()).expect("valid");
    let speeds = plants::usv_surge_step(&mut integral, 0.4, 60.0);
    let tail = &speeds[speeds.len() - 1000..];
    assert!(
        tail.iter().all(|v| (v - 0.4).abs() < 0.01),
        "last 10 s: {:?}",
        tail.last()
    );
    let rate_law = SlidingModeSettings {
        surface: SlidingSurface::ErrorRate,
        ..surge_law
    };
    let mut rate = SlidingModeController::new(&[rate_law], H, limits()).expect("valid");
    let speeds = plants::usv_surge_step(&mut rate, 0.4, 60.0);
    let mse = speeds.iter().map(|v| (v - 0.4).powi(2)).sum::<f64>() / speeds.len() as f64;
    assert!(mse > 0.16, "rate surface MSE {mse}");
}
