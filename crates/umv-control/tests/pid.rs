//! The PID controller: the parallel form term by term, the filtered derivative against
//! its closed form, conditional-integration anti-windup, bumpless reset, and a closed loop
//! on the ROV's surge axis.

use umv_control::{
    ChannelController, CommandLimits, Controller, DerivativeSource, PidChannel, PidController,
    PidSettings,
};

use crate::plants;

const H: f64 = 0.01;

fn pid(settings: PidSettings, limits: CommandLimits) -> PidController {
    PidController::new(&[settings], H, limits).expect("valid")
}

fn gains(kp: f64, ki: f64, kd: f64) -> PidSettings {
    PidSettings {
        kp,
        ki,
        kd,
        ..PidSettings::default()
    }
}

fn step(controller: &mut impl Controller, reference: f64, measurement: f64) -> f64 {
    let mut u = [0.0];
    controller
        .step(&[reference], &[measurement], &mut u)
        .expect("dims");
    u[0]
}

#[test]
fn proportional_and_backward_euler_integral() {
    let (kp, ki) = (3.0, 2.0);
    let mut controller = pid(gains(kp, ki, 0.0), CommandLimits::unlimited(1));
    let e = 0.5;
    for n in 1..=100 {
        let u = step(&mut controller, 1.0, 1.0 - e);
        // I_n = n · ki · h · e (the current sample included).
        let expected = kp * e + n as f64 * ki * H * e;
        assert!((u - expected).abs() < 1e-12, "n = {n}: {u} vs {expected}");
    }
}

#[test]
fn filtered_derivative_on_a_ramp_matches_its_closed_form() {
    // y = c·k·h, reference 0, derivative on the measurement: D_k = −c (1 − (1 − α)^(k))
    // after the first sample (which has no past), α = h/(T_f + h).
    let (kd, t_f, slope) = (4.0, 0.05, 0.3);
    let settings = PidSettings {
        kp: 0.0,
        kd,
        derivative_filter_s: t_f,
        ..PidSettings::default()
    };
    let mut controller = pid(settings, CommandLimits::unlimited(1));
    let alpha = H / (t_f + H);
    assert_eq!(
        step(&mut controller, 0.0, 0.0),
        0.0,
        "bumpless: no rate on the first sample"
    );
    for k in 1..200 {
        let u = step(&mut controller, 0.0, slope * k as f64 * H);
        let expected = -kd * slope * (1.0 - (1.0 - alpha).powi(k));
        assert!((u - expected).abs() < 1e-9, "k = {k}: {u} vs {expected}");
    }
}

#[test]
fn derivative_on_measurement_has_no_reference_kick() {
    let mut on_measurement = pid(gains(0.0, 0.0, 1.0), CommandLimits::unlimited(1));
    let mut on_error = pid(
        PidSettings {
            derivative_source: DerivativeSource::Error,
            ..gains(0.0, 0.0, 1.0)
        },
        CommandLimits::unlimited(1),
    );
    for controller in [&mut on_measurement, &mut on_error] {
        step(controller, 0.0, 0.0);
    }
    assert_eq!(step(&mut on_measurement, 1.0, 0.0), 0.0);
    assert!((step(&mut on_error, 1.0, 0.0) - 1.0 / H).abs() < 1e-9);
}

#[test]
fn conditional_integration_stops_windup_and_recovers_at_once() {
    // Pure integrator u = I against the limit 1: without anti-windup 10 s of e = 1 would
    // wind I up to 10 and take 9 s of negative error to unwind.
    let limits = CommandLimits::symmetric(1, 1.0).expect("limits");
    let mut controller = pid(gains(0.0, 1.0, 0.0), limits);
    for _ in 0..1000 {
        let u = step(&mut controller, 1.0, 0.0);
        assert!(u <= 1.0);
    }
    let integral = controller.channels()[0].integral();
    assert!(integral <= 1.0, "wound up to {integral}");
    assert!(integral > 1.0 - 2.0 * H, "stopped short at {integral}");
    // Error reverses: the command leaves the limit on the very first sample.
    let u = step(&mut controller, -1.0, 0.0);
    assert!(u < 1.0 && (u - (integral - H)).abs() < 1e-12, "u = {u}");
}

#[test]
fn reset_is_bumpless_and_equals_a_fresh_controller() {
    let settings = PidSettings {
        kp: 2.0,
        ki: 0.5,
        kd: 0.3,
        derivative_filter_s: 0.02,
        derivative_source: DerivativeSource::Error,
    };
    let mut used = PidChannel::new(&settings, H).expect("valid");
    for k in 0..50 {
        used.step(1.0, 0.01 * k as f64, -5.0, 5.0);
    }
    used.reset();
    let mut fresh = PidChannel::new(&settings, H).expect("valid");
    for k in 0..10 {
        let y = 0.5 + 0.02 * k as f64;
        assert_eq!(used.step(2.0, y, -5.0, 5.0), fresh.step(2.0, y, -5.0, 5.0));
    }
    // The first sample after reset is kp·e + ki·h·e: no derivative term.
    used.reset();
    let u = used.step(2.0, 0.5, -5.0, 5.0);
    assert!((u - (2.0 * 1.5 + 0.5 * H * 1.5)).abs() < 1e-12);
}

#[test]
fn settings_are_validated_and_parse_with_defaults() {
    for bad in [-1.0, f64::NAN, f64::INFINITY] {
        for settings in [
            gains(bad, 0.0, 0.0),
            gains(1.0, bad, 0.0),
            gains(1.0, 0.0, bad),
            PidSettings {
                derivative_filter_s: bad,
                ..PidSettings::default()
            },
        ] {
            assert!(settings.validate().is_err(), "{settings:?}");
        }
    }
    for h in [0.0, -0.01, f64::NAN, f64::INFINITY] {
        assert!(PidChannel::new(&PidSettings::default(), h).is_err());
    }
    let parsed: PidSettings =
        serde_json::from_str(r#"{"kp": 100.0, "kd": 250.0, "derivative_source": "error"}"#)
            .expect("json");
    assert_eq!(parsed.kd, 250.0);
    assert_eq!(parsed.ki, 0.0);
    assert_eq!(parsed.derivative_source, DerivativeSource::Error);
    assert!(serde_json::from_str::<PidSettings>(r#"{"kp": 1.0, "k_i": 1.0}"#).is_err());
}

/// A PD from the documented gain ranges (ω = 1 rad/s, ζ = 1: kp = mω², kd = 2mω − d_l)
/// on the surge axis with |X| ≤ 100 N reaches a 5 m step and holds it.
#[test]
fn documented_gains_reach_a_surge_step() {
    let omega = 1.0;
    let settings = PidSettings {
        kp: plants::ROV_MASS_KG * omega * omega,
        kd: 2.0 * plants::ROV_MASS_KG * omega - plants::ROV_LINEAR_DAMPING,
        ..PidSettings::default()
    };
    let mut controller = pid(
        settings,
        CommandLimits::symmetric(1, 100.0).expect("limits"),
    );
    let x = plants::rov_surge_step(&mut controller, 5.0, 20.0);
    let peak = x.iter().copied().fold(f64::MIN, f64::max);
    let last = x.last().copied().unwrap_or(f64::NAN);
    assert!(peak < 5.25, "overshoot: peak {peak} m");
    assert!((last - 5.0).abs() < 0.01, "final position {last} m");
}
