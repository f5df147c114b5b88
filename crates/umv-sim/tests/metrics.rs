//! Metrics against closed forms: windowed and running MSE, overshoot and 2 % settling time.

use umv_scenario::{ChannelSchedule, Interpolation, ReferenceSpec, TableSpec, Unit};
use umv_sim::metrics::{Reading, RunSummary, Scorer, Scores, running_mse};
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

/// The scores of `record` (replayed through a [`Scorer`]) with one table of channel 0 over
/// `windows_s`.
fn scores(record: &Record, reference: &Reference, windows_s: &[[f64; 2]]) -> Scores {
    let table = TableSpec {
        name: "T".into(),
        title: String::new(),
        channels: vec![0],
        channel_names: vec!["y".into()],
        windows_s: windows_s.to_vec(),
        paper: Default::default(),
        claims: Vec::new(),
    };
    let mut scorer = Scorer::new(&[table], reference, H);
    record.replay(&mut scorer);
    scorer.finish()
}

fn summarise(record: &Record, reference: &Reference) -> RunSummary {
    scores(record, reference, &[]).summary
}

#[test]
fn windowed_mse_of_a_first_order_response() {
    // e_k = exp(−t_k/τ) at t_k = k h: the mean of e² over the samples k = a..b−1 of a window
    // is the geometric sum q^a (1 − q^(b−a)) / ((1 − q)(b − a)), q = exp(−2h/τ).
    let tau = 0.5;
    let (record, reference) = step_record(4.0, |t| 1.0 - (-t / tau).exp());
    let q = (-2.0 * H / tau).exp();
    let windows = [[0.0, 1.0], [1.0, 3.0], [0.5, 4.0], [10.0, 11.0]];
    let scores = scores(&record, &reference, &windows);
    // The mean of e² over the samples k = 0..b−1 is the running reading at b.
    let mean = |first: i32, last: i32| {
        q.powi(first) * (1.0 - q.powi(last - first)) / ((1.0 - q) * f64::from(last - first))
    };
    for (w, [a, b]) in windows[..3].iter().enumerate() {
        let (first, last) = ((a / H) as i32, (b / H) as i32);
        for (reading, exact) in [
            (Reading::Windowed, mean(first, last)),
            (Reading::Running, mean(0, last)),
        ] {
            let got = scores.cells(reading)[0][w][0];
            assert!(
                (got - exact).abs() < 1e-12 * exact,
                "[{a}, {b}) {reading:?}: {got} vs {exact}"
            );
        }
    }
    assert!(scores.tables[0][3][0].is_nan(), "an empty window is NaN");
    let running = running_mse(&record, 0);
    let whole = mean(0, (4.0 / H) as i32);
    assert!((running.last().copied().unwrap_or(f64::NAN) - whole).abs() < 1e-12 * whole);
    assert!((scores.summary.channels[0].mse - whole).abs() < 1e-12 * whole);
}

#[test]
fn effort_of_a_sinusoidal_command() {
    // u = A sin(2π t / T) over whole periods: RMS A/√2, peak A (to the sampling), ∫u² dt =
    // A² L / 2 over a window of length L.
    let (amplitude, period) = (3.0, 0.5);
    let (mut record, reference) = step_record(4.0, |_| 1.0);
    for (k, u) in record.command.iter_mut().enumerate() {
        *u = amplitude * (2.0 * std::f64::consts::PI * k as f64 * H / period).sin();
    }
    let scores = scores(&record, &reference, &[[0.0, 1.0], [1.0, 4.0]]);
    for (w, length) in [(0, 1.0), (1, 3.0)] {
        let effort = scores.effort[0][w][0];
        assert!(
            (effort.rms - amplitude / 2f64.sqrt()).abs() < 1e-9,
            "{effort:?}"
        );
        assert!((effort.peak - amplitude).abs() < 1e-4, "{effort:?}");
        let energy = amplitude * amplitude * length / 2.0;
        assert!((effort.energy - energy).abs() < 1e-9 * energy, "{effort:?}");
    }
    let whole = scores.run_effort[0];
    assert!((whole.energy - amplitude * amplitude * 2.0).abs() < 1e-9);
    assert!((scores.summary.channels[0].effort - whole.energy).abs() < 1e-12);
}

#[test]
fn a_run_scored_live_scores_as_its_record_replayed() {
    let text = include_str!("../../../scenarios/usv_paper.toml");
    let mut scenario = umv_scenario::Scenario::from_toml(text, "usv_paper.toml").expect("valid");
    scenario.duration_s = 40.0;
    for table in &mut scenario.tables {
        table.windows_s.retain(|w| w[1] <= 40.0);
    }
    for name in ["pid", "smc", "u-model"] {
        let run = umv_sim::run_one(&scenario, name, &Default::default()).expect("runs");
        let replayed = umv_sim::evaluate(&scenario, name, run.record.clone());
        // Bit for bit (NaN settling times included: compared as printed).
        assert_eq!(
            format!("{:?}", run.scores),
            format!("{:?}", replayed.scores),
            "{name}"
        );
        assert!(run.scores.summary.completed, "{name}");
    }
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
    let summary = summarise(&record, &reference);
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
    let channel = summarise(&record, &reference).channels[0];
    assert_eq!(channel.overshoot_pct, 0.0);
    assert!(
        (channel.settling_time_s - tau * 50f64.ln()).abs() <= 1.5 * H,
        "{}",
        channel.settling_time_s
    );
    // IAE of e^{−t/τ} over a long run is τ.
    assert!((channel.iae - tau).abs() < 1e-3);
}

/// A window bound for the property test below: a sample time itself half of the time (the
/// membership tolerance's edge), anywhere around the record otherwise.
fn window_bound() -> impl proptest::strategy::Strategy<Value = f64> {
    use proptest::prelude::*;
    prop_oneof![(-20i32..260).prop_map(|k| f64::from(k) * H), -0.02f64..0.26]
}

proptest::proptest! {
    /// The scorer finds each sample's windows once per interval between window bounds; its
    /// cells and efforts are, bit for bit, the direct formulas over the recorded series: for
    /// every window, the samples with t ≥ start − ε and t < end − ε (ε = 1e-9 s) summed in
    /// order (windowed), those with t < end − ε (running), NaN for none. Windows overlap,
    /// nest, repeat, lie outside the run or are empty at random.
    #[test]
    fn window_statistics_are_the_direct_sums(
        ys in proptest::collection::vec(-2.0f64..2.0, 240),
        us in proptest::collection::vec(-5.0f64..5.0, 240),
        windows in proptest::collection::vec((window_bound(), window_bound()), 0..12),
    ) {
        let (mut record, reference) = step_record(240.0 * H, |t| ys[(t / H).round() as usize]);
        record.command.copy_from_slice(&us);
        let windows: Vec<[f64; 2]> = windows.into_iter().map(|(a, b)| [a, b]).collect();
        let scores = scores(&record, &reference, &windows);
        let eps = 1e-9;
        let bits = |x: f64| if x.is_nan() { u64::MAX } else { x.to_bits() };
        let mean = |sum: f64, count: usize| if count == 0 { f64::NAN } else { sum / count as f64 };
        for (w, &[start, end]) in windows.iter().enumerate() {
            let (mut sum, mut count, mut running, mut before) = (0.0, 0, 0.0, 0);
            let (mut u_sum, mut u_peak) = (0.0, 0.0f64);
            for (k, &t) in record.time_s.iter().enumerate() {
                let e = 1.0 - ys[k];
                if t < end - eps {
                    running += e * e;
                    before += 1;
                    if t >= start - eps {
                        sum += e * e;
                        count += 1;
                        u_sum += us[k] * us[k];
                        u_peak = u_peak.max(us[k].abs());
                    }
                }
            }
            proptest::prop_assert_eq!(bits(scores.tables[0][w][0]), bits(mean(sum, count)));
            proptest::prop_assert_eq!(
                bits(scores.running_tables[0][w][0]),
                bits(mean(running, before))
            );
            let effort = scores.effort[0][w][0];
            if count == 0 {
                proptest::prop_assert!(effort.rms.is_nan() && effort.peak.is_nan());
            } else {
                proptest::prop_assert_eq!(bits(effort.rms), bits(mean(u_sum, count).sqrt()));
                proptest::prop_assert_eq!(bits(effort.peak), bits(u_peak));
                proptest::prop_assert_eq!(bits(effort.energy), bits(u_sum * H));
            }
        }
    }
}
