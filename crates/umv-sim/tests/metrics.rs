//! Metrics against closed forms: windowed and running MSE, overshoot and 2 % settling time.

use umv_scenario::{ChannelSchedule, Interpolation, ReferenceSpec, Unit};
use umv_sim::metrics::{running_mse, summarise, window_mse};
use umv_sim::{Observer, Record, Reference, RunShape};

const H: f64 = 0.001;

/// A one-channel record of output `y(t)` against a unit step at t = 0.
fn step_record(duration_s: f64, y: impl Fn(f64) -> f64) -> (Record, Reference) {
    let samples = (duration_s / H).round() as usize;
    let mut record = Record::default();
    record.observe_start(&RunShape {
        samples,
        tracked: 1,
        signal_names: &["y"],
        command_names: &["u"],
        sample_period_s: H,
    });
    for k in 0..samples {
        let t = k as f64 * H;
        record.time_s.push(t);
        record.reference.push(1.0);
        record.output.push(y(t));
        record.measurement.push(y(t));
        record.command.push(0.0);
        record.model_output.push(f64::NAN);
        record.learning_rate.push(0.0);
        record.solver_iterations.push(0);
        record.solver_residual.push(0.0);
        record.flags.push(Default::default());
        record.actuator_saturated.push(false);
    }
    let reference = Reference::new(&ReferenceSpec {
        channels: vec![ChannelSchedule {
            times_s: vec![0.0],
            values: vec![1.0],
            interpolation: Interpolation::Steps,
            unit: Unit::Si,
        }],
    });
    (record, reference)
}

#[test]
fn windowed_mse_of_a_first_order_response() {
    // e_k = exp(−t_k/τ) at t_k = k h: the mean of e² over the samples k = a..b−1 of a window
    // is the geometric sum q^a (1 − q^(b−a)) / ((1 − q)(b − a)), q = exp(−2h/τ).
    let tau = 0.5;
    let (record, _) = step_record(4.0, |t| 1.0 - (-t / tau).exp());
    let q = (-2.0 * H / tau).exp();
    for (a, b) in [(0.0, 1.0), (1.0, 3.0), (0.5, 4.0)] {
        let (first, last) = ((a / H) as i32, (b / H) as i32);
        let n = f64::from(last - first);
        let exact = q.powi(first) * (1.0 - q.powi(last - first)) / ((1.0 - q) * n);
        let got = window_mse(&record, 0, a, b);
        assert!(
            (got - exact).abs() < 1e-12 * exact,
            "[{a}, {b}): {got} vs {exact}"
        );
    }
    assert!(
        window_mse(&record, 0, 10.0, 11.0).is_nan(),
        "an empty window is NaN"
    );
    let running = running_mse(&record, 0);
    let whole = window_mse(&record, 0, 0.0, 4.0);
    assert!((running.last().copied().unwrap_or(f64::NAN) - whole).abs() < 1e-12);
}

#[test]
fn overshoot_and_settling_of_second_and_first_order_responses() {
    // Underdamped: y = 1 − e^{−ζωt}(cos ω_d t + ζ/√(1−ζ²) sin ω_d t): overshoot
    // 100·exp(−πζ/√(1−ζ²)) %.
    let (zeta, omega) = (0.3f64, 4.0f64);
    let wd = omega * (1.0 - zeta * zeta).sqrt();
    let (record, reference) = step_record(10.0, |t| {
        1.0 - (-zeta * omega * t).exp()
            * ((wd * t).cos() + zeta / (1.0 - zeta * zeta).sqrt() * (wd * t).sin())
    });
    let summary = summarise(&record, &reference, H);
    let expected = 100.0 * (-std::f64::consts::PI * zeta / (1.0 - zeta * zeta).sqrt()).exp();
    let channel = summary.channels[0];
    assert!(
        (channel.overshoot_pct - expected).abs() < 0.05,
        "{} vs {expected}",
        channel.overshoot_pct
    );

    // First order: settles into the 2 % band at t = τ ln 50, never overshoots.
    let tau = 0.4;
    let (record, reference) = step_record(5.0, |t| 1.0 - (-t / tau).exp());
    let channel = summarise(&record, &reference, H).channels[0];
    assert_eq!(channel.overshoot_pct, 0.0);
    assert!(
        (channel.settling_time_s - tau * 50f64.ln()).abs() <= 1.5 * H,
        "{}",
        channel.settling_time_s
    );
    // IAE of e^{−t/τ} over a long run is τ.
    assert!((channel.iae - tau).abs() < 1e-3);
}
