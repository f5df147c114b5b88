//! The innovation gate: outliers against the median and MAD of recent innovations are
//! rejected and never recorded, a persistent change re-centres it, and a gated sample
//! reaches no controller state (U-model: exactly as a missing sample; PID: the integrator
//! and derivative filter are untouched).

use proptest::prelude::*;
use umv_control::{
    CommandLimits, Controller, GateSettings, InnovationGate, PidController, PidSettings,
    RECENTRE_SPAN, UModelController, UModelSettings, Verdict, WARM_UP,
};
use umv_ident::{FreeResponse, LinearTerms, UModelConfig};

/// A one-channel PID with command range [−2, 3], h = 0.01 s and no gate.
fn ungated_pid(settings: PidSettings) -> PidController {
    let limits = CommandLimits::new(vec![-2.0], vec![3.0]).expect("limits");
    PidController::new(&[settings], 0.01, limits)
        .expect("valid")
        .with_gate(GateSettings::disabled())
        .expect("valid")
}

fn gate() -> InnovationGate {
    InnovationGate::new(GateSettings::default(), 1).expect("valid settings")
}

/// Feeds `values` as single-channel innovations and returns the verdicts.
fn feed(gate: &mut InnovationGate, values: &[f64]) -> Vec<Verdict> {
    values.iter().map(|&v| gate.judge(&[Some(v)])).collect()
}

/// The robust scale the module docs define, by the direct formula: the median and the
/// median absolute deviation of the history, sorted.
fn direct_bound(history: &[f64], settings: &GateSettings) -> (f64, f64) {
    let median = |v: &mut Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    let mut values = history.to_vec();
    let centre = median(&mut values);
    let mut deviations: Vec<f64> = history.iter().map(|x| (x - centre).abs()).collect();
    let scale = (1.4826 * median(&mut deviations)).max(settings.floor);
    (centre, settings.threshold * scale)
}

/// The gate of the module docs by its direct formula: unbounded rings cut to the window,
/// the median and MAD by sorting, a re-centring (rings forgotten) at the
/// `recentre_after`-th rejection among the last [`RECENTRE_SPAN`] samples.
struct DirectGate {
    settings: GateSettings,
    rings: Vec<Vec<f64>>,
    recent: u64,
}

impl DirectGate {
    fn new(settings: GateSettings, channels: usize) -> Self {
        Self {
            settings,
            rings: vec![Vec::new(); channels],
            recent: 0,
        }
    }

    fn judge(&mut self, innovations: &[Option<f64>]) -> Verdict {
        let settings = self.settings;
        let outlier = innovations.iter().zip(&self.rings).any(|(nu, ring)| {
            nu.is_some_and(|nu| {
                !nu.is_finite()
                    || (ring.len() >= WARM_UP && {
                        let (centre, half_width) = direct_bound(ring, &settings);
                        (nu - centre).abs() > half_width
                    })
            })
        });
        self.recent = (self.recent << 1) | u64::from(outlier);
        let verdict = if !outlier {
            Verdict::Accepted
        } else if self.recent.count_ones() < settings.recentre_after {
            return Verdict::Rejected;
        } else {
            self.recent = 0;
            self.rings.iter_mut().for_each(Vec::clear);
            Verdict::Recentred
        };
        for (ring, nu) in self.rings.iter_mut().zip(innovations) {
            if let Some(nu) = nu.filter(|nu| nu.is_finite()) {
                ring.push(nu);
                if ring.len() > settings.window {
                    ring.remove(0);
                }
            }
        }
        verdict
    }
}

/// One channel's innovation at one sample: mostly noise, some outliers, gaps and NaNs.
fn innovation() -> impl Strategy<Value = Option<f64>> {
    prop_oneof![
        12 => (-1.0..1.0f64).prop_map(Some),
        1 => (-100.0..100.0f64).prop_map(Some),
        1 => Just(None),
        1 => Just(Some(f64::NAN)),
    ]
}

proptest! {
    /// Over long streams on several channels (noise at spreads below and above the floor's
    /// gate, outliers, a level shift, gaps, NaNs) and any settings, the gate's verdicts and
    /// counts are those of the direct formula.
    #[test]
    fn the_gate_is_the_direct_formula_over_streams(
        stream in prop::collection::vec(prop::collection::vec(innovation(), 3), 1..400),
        channels in 1usize..=3,
        decades in -3.0..0.5f64,
        shift in (0usize..400, -20.0..20.0f64),
        window in WARM_UP..=64usize,
        recentre_after in 1u32..=RECENTRE_SPAN,
        threshold in 2.0..8.0f64,
        floor in 0.01..1.0f64,
    ) {
        let settings = GateSettings { enabled: true, threshold, floor, window, recentre_after };
        let (mut gate, mut direct) =
            (InnovationGate::new(settings, channels).expect("valid"), DirectGate::new(settings, channels));
        let spread = 10f64.powf(decades);
        let (mut rejected, mut recentred) = (0, 0);
        for (k, sample) in stream.iter().enumerate() {
            let offset = if k >= shift.0 { shift.1 } else { 0.0 };
            let sample: Vec<Option<f64>> =
                sample[..channels].iter().map(|nu| nu.map(|v| v * spread + offset)).collect();
            let verdict = direct.judge(&sample);
            prop_assert_eq!(gate.judge(&sample), verdict, "sample {}", k);
            rejected += u64::from(verdict == Verdict::Rejected || verdict == Verdict::Recentred);
            recentred += u64::from(verdict == Verdict::Recentred);
        }
        prop_assert_eq!(gate.rejected(), rejected);
        prop_assert_eq!(gate.recentred(), recentred);
    }

    /// After a full window of accepted innovations, a new one is rejected exactly when it
    /// lies beyond threshold · max(1.4826 MAD, floor) of the median (direct formula). The
    /// spread runs from far inside the floor's gate (the gate's one-pass shortcut decides)
    /// to far beyond it (the medians decide).
    #[test]
    fn the_gate_matches_the_median_and_mad_formula(
        history in prop::collection::vec(-1.0..1.0f64, 32..96),
        probe in -10.0..10.0f64,
        decades in -3.0..1.0f64,
    ) {
        let settings = GateSettings::default();
        let spread = 10f64.powf(decades);
        let mut fed: Vec<f64> = history.iter().map(|v| v * spread).collect();
        let probe = probe * spread;
        // Every value must be accepted: in the drawn order when the spread allows (the
        // ring then slides over interior values as well as extremes), else sorted, so that
        // neighbours are close.
        let mut gate = gate();
        if !feed(&mut gate, &fed).iter().all(|v| *v == Verdict::Accepted) {
            gate = self::gate();
            fed.sort_by(f64::total_cmp);
            let verdicts = feed(&mut gate, &fed);
            prop_assume!(verdicts.iter().all(|v| *v == Verdict::Accepted));
        }
        let (centre, half_width) = direct_bound(&fed[fed.len() - settings.window..], &settings);
        let expected = if (probe - centre).abs() > half_width {
            Verdict::Rejected
        } else {
            Verdict::Accepted
        };
        prop_assert_eq!(gate.judge(&[Some(probe)]), expected);
    }

    /// A rejected innovation is never recorded, and the re-centring count forgets it after
    /// [`RECENTRE_SPAN`] samples: after a burst of outliers shorter than the re-centring
    /// count and that many sane samples, the gate judges every later sample as a gate that
    /// never saw the burst.
    #[test]
    fn rejected_samples_leave_no_trace(
        history in prop::collection::vec(-0.05..0.05f64, 8..40),
        burst in prop::collection::vec((1.0..300.0f64, any::<bool>()), 1..32),
        after in prop::collection::vec(-3.0..3.0f64, 1..20),
    ) {
        let (mut harmed, mut clean) = (gate(), gate());
        feed(&mut harmed, &history);
        feed(&mut clean, &history);
        for (exponent, negative) in &burst {
            let spike = if *negative { -10f64.powf(*exponent) } else { 10f64.powf(*exponent) };
            prop_assert_eq!(harmed.judge(&[Some(spike)]), Verdict::Rejected);
        }
        prop_assert_eq!(harmed.rejected(), burst.len() as u64);
        for k in 0..RECENTRE_SPAN as usize {
            let sane = history[k % history.len()];
            prop_assert_eq!(harmed.judge(&[Some(sane)]), Verdict::Accepted);
            prop_assert_eq!(clean.judge(&[Some(sane)]), Verdict::Accepted);
        }
        for &v in &after {
            prop_assert_eq!(harmed.judge(&[Some(v)]), clean.judge(&[Some(v)]));
        }
    }
}

#[test]
fn a_persistent_change_recentres_the_gate_after_the_stated_count() {
    let settings = GateSettings::default();
    let mut gate = gate();
    feed(&mut gate, &[0.0; 32]);
    assert_eq!(gate.recentred(), 0);
    let step = 100.0;
    for k in 1..settings.recentre_after {
        assert_eq!(gate.judge(&[Some(step)]), Verdict::Rejected, "sample {k}");
        assert_eq!(gate.consecutive_rejections(), k, "rejections in a row");
        assert_eq!(gate.rejected(), u64::from(k));
    }
    assert_eq!(gate.judge(&[Some(step)]), Verdict::Recentred);
    assert_eq!(gate.recentred(), 1);
    assert_eq!(gate.consecutive_rejections(), 0);
    // At the new level, and after the warm-up, the gate works again around it.
    assert!(
        feed(&mut gate, &[step; 40])
            .iter()
            .all(|v| *v == Verdict::Accepted)
    );
    assert_eq!(gate.judge(&[Some(0.0)]), Verdict::Rejected);
}

/// Innovations that alternate between two levels (a bimodal loop) do not lock the gate
/// into rejecting one of them: 32 scattered rejections among 64 samples re-centre it too,
/// so each level keeps being accepted (the MAD of a ring in which one level holds the
/// majority is zero, so the other is rejected again after the warm-up).
#[test]
fn scattered_rejections_recentre_the_gate_too() {
    let mut gate = gate();
    feed(&mut gate, &[0.0; 32]);
    let level = |k: usize| if k.is_multiple_of(2) { 0.0 } else { 5.0 };
    let alternating: Vec<f64> = (0..2000).map(level).collect();
    let verdicts = feed(&mut gate, &alternating);
    // 32 rejections of the 5.0 level take 63 samples (one in two).
    assert_eq!(
        verdicts.iter().position(|v| *v == Verdict::Recentred),
        Some(63)
    );
    let span = 2 * RECENTRE_SPAN as usize;
    for start in 0..verdicts.len() - span {
        for parity in 0..2 {
            let accepted = (start..start + span)
                .filter(|k| k % 2 == parity)
                .any(|k| verdicts[k].passes());
            assert!(
                accepted,
                "level {} never accepted in {start}..+{span}",
                level(parity)
            );
        }
    }
}

/// The gate's shortcut (a probe within threshold · floor of both ring extremes passes)
/// needs both extremes: a probe next to one lone extreme but far from the median is judged
/// by the median and MAD. Here the ring is one value at ∓10 and nine at 0: the median and
/// the MAD are 0, so the scale is the floor and a probe at ∓10.3 (0.3 from the lone extreme)
/// lies 10.3 from the centre, beyond 6 · 0.1.
#[test]
fn a_probe_near_one_lone_extreme_is_judged_by_the_median() {
    let settings = GateSettings::default();
    for side in [-1.0, 1.0] {
        let mut history = vec![10.0 * side];
        history.extend([0.0; 9]);
        let mut gate = gate();
        assert!(
            feed(&mut gate, &history)
                .iter()
                .all(|v| *v == Verdict::Accepted)
        );
        let probe = 10.3 * side;
        let (centre, half_width) = direct_bound(&history, &settings);
        assert!((probe - centre).abs() > half_width);
        assert_eq!(
            gate.judge(&[Some(probe)]),
            Verdict::Rejected,
            "probe {probe}"
        );
    }
}

/// The same with a lone extreme on each side, {∓20, ±10, 0 × 8}: a probe at ±10.3, 0.3
/// from the near extreme and 30.3 from the far one, is still judged by the median (0) and
/// the floor, and rejected.
#[test]
fn a_probe_near_one_of_two_lone_extremes_is_judged_by_the_median() {
    let settings = GateSettings::default();
    for side in [-1.0, 1.0] {
        let mut history = vec![-20.0 * side, 10.0 * side];
        history.extend([0.0; 8]);
        let mut gate = gate();
        assert!(
            feed(&mut gate, &history)
                .iter()
                .all(|v| *v == Verdict::Accepted)
        );
        let probe = 10.3 * side;
        let (centre, half_width) = direct_bound(&history, &settings);
        assert!((probe - centre).abs() > half_width);
        assert_eq!(
            gate.judge(&[Some(probe)]),
            Verdict::Rejected,
            "probe {probe}"
        );
    }
}

/// The gate is closed (module docs: reject when |ν − m| > threshold · s): a probe exactly
/// threshold · s from the median passes. Ring {∓10, 0 × 9}: m = 0, s = the floor, and the
/// probe ±threshold · floor lies beyond the shortcut's reach of the lone extreme.
#[test]
fn a_probe_exactly_on_the_gate_passes() {
    let settings = GateSettings::default();
    for side in [-1.0, 1.0] {
        let mut history = vec![-10.0 * side];
        history.extend([0.0; 9]);
        let mut gate = gate();
        assert!(
            feed(&mut gate, &history)
                .iter()
                .all(|v| *v == Verdict::Accepted)
        );
        let (centre, half_width) = direct_bound(&history, &settings);
        assert_eq!(centre, 0.0);
        let probe = half_width * side;
        assert_eq!(
            gate.judge(&[Some(probe)]),
            Verdict::Accepted,
            "probe {probe}"
        );
        let beyond = probe + side * 1e-12;
        assert_eq!(
            gate.judge(&[Some(beyond)]),
            Verdict::Rejected,
            "probe {beyond}"
        );
    }
}

#[test]
fn warm_up_disabled_gate_non_finite_and_missing_channels() {
    let mut fresh = gate();
    // Fewer than WARM_UP innovations: everything passes.
    let warm: Vec<f64> = (0..WARM_UP).map(|k| 10f64.powi(k as i32 * 40)).collect();
    assert!(
        feed(&mut fresh, &warm)
            .iter()
            .all(|v| *v == Verdict::Accepted)
    );

    let mut warmed = gate();
    feed(&mut warmed, &[0.0; 16]);
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        assert_eq!(warmed.judge(&[Some(bad)]), Verdict::Rejected);
    }
    // A channel without an innovation is neither tested nor recorded.
    assert_eq!(warmed.judge(&[None]), Verdict::Accepted);
    // Two channels: one outlier rejects the sample.
    let mut two = InnovationGate::new(GateSettings::default(), 2).expect("valid");
    for _ in 0..16 {
        two.judge(&[Some(0.0), Some(0.0)]);
    }
    assert_eq!(two.judge(&[Some(0.0), Some(1e3)]), Verdict::Rejected);
    assert_eq!(two.judge(&[Some(0.0), None]), Verdict::Accepted);

    let mut off = InnovationGate::new(GateSettings::disabled(), 1).expect("valid");
    feed(&mut off, &[0.0; 16]);
    assert_eq!(off.judge(&[Some(f64::NAN)]), Verdict::Accepted);
    assert_eq!(off.rejected(), 0);

    warmed.reset();
    assert_eq!(warmed.rejected(), 0);
    assert_eq!(warmed.judge(&[Some(1e300)]), Verdict::Accepted);
}

/// A jump is unjudged exactly while the channel holds fewer than WARM_UP innovations and
/// the jump exceeds threshold · floor (0.6 with the defaults; one exactly on it does not);
/// never on a disabled gate.
#[test]
fn unjudged_jumps_are_the_ones_beyond_the_narrowest_gate_during_warm_up() {
    let mut g = gate();
    let edge = g.settings().threshold * g.settings().floor;
    for recorded in 0..=WARM_UP {
        let warming = recorded < WARM_UP;
        assert_eq!(g.is_unjudged_jump(0, 0.61), warming, "{recorded} recorded");
        assert_eq!(g.is_unjudged_jump(0, -0.61), warming, "{recorded} recorded");
        assert!(!g.is_unjudged_jump(0, 0.59));
        assert!(!g.is_unjudged_jump(0, edge) && !g.is_unjudged_jump(0, -edge));
        assert_eq!(g.judge(&[Some(0.0)]), Verdict::Accepted);
    }
    let off = InnovationGate::new(GateSettings::disabled(), 1).expect("valid");
    assert!(!off.is_unjudged_jump(0, 1e300));
}

/// The sane gate is centred on the sane data's median, not on 0: for sane innovations
/// 2 ± 0.01 (median 2.01, scale the floor 0.1) it spans 2.01 ± 0.6 after a re-centring.
#[test]
fn the_sane_gate_is_centred_on_the_sane_median() {
    let mut g = gate();
    feed(&mut g, &[2.01, 1.99].repeat(16));
    let verdicts = feed(&mut g, &[1e8; 32]);
    assert_eq!(verdicts.last(), Some(&Verdict::Recentred));
    for (nu, beyond) in [
        (2.5, false),
        (1.5, false),
        (2.7, true),
        (1.3, true),
        (0.0, true),
    ] {
        assert_eq!(g.is_beyond_the_sane_gate(0, nu), beyond, "ν = {nu}");
    }
}

/// After a re-centring, jumps are told against the gate the channel had on sane data. An
/// offset of 1e8 held past the re-centring, whose innovations then alternate by ±5e7,
/// fills the ring with a scale of about 1.5e8, so its return (−1e8) passes that ring's
/// verdict; it is a jump (beyond 6 × the sane scale 0.1 around the sane median 0.01: the
/// upper median of the ring of ±0.01), and a small move at the new level is not.
#[test]
fn after_a_recentring_jumps_are_told_against_the_sane_gate() {
    let mut g = gate();
    feed(&mut g, &[0.01, -0.01].repeat(16));
    let mut verdict = Verdict::Rejected;
    for _ in 0..64 {
        verdict = g.judge(&[Some(1e8)]);
        if verdict == Verdict::Recentred {
            break;
        }
    }
    assert_eq!(verdict, Verdict::Recentred);
    feed(&mut g, &[5e7, -5e7].repeat(16));
    assert!(g.is_beyond_the_sane_gate(0, -1e8));
    assert_eq!(
        g.judge(&[Some(-1e8)]),
        Verdict::Accepted,
        "the held offset's ring passes it"
    );
    assert!(!g.is_beyond_the_sane_gate(0, 0.05));
    assert!(g.is_beyond_the_sane_gate(0, 0.7), "beyond 0.01 ± 6 × 0.1");
    // Centred on the sane median 0.01, not on 0: 0.605 lies inside 0.01 ± 0.6, −0.595
    // beyond it.
    assert!(!g.is_beyond_the_sane_gate(0, 0.605));
    assert!(g.is_beyond_the_sane_gate(0, -0.595));
    g.reset();
    feed(&mut g, &[0.0; WARM_UP]);
    assert!(
        !g.is_beyond_the_sane_gate(0, 1e8),
        "a reset gate has not re-centred"
    );
}

/// The sane gate is the gate itself as it stood at the re-centring: after an offset of 1e3
/// re-centres it, an innovation is beyond the sane gate exactly when the gate would have
/// rejected it just before the offset, up to its boundary. Two sane rings: zeros (median
/// 0, scale the floor) and 5 + (−1, −0.5, 0, 0.5, 1) (median 5, scale 1.4826 × 0.5 above
/// the floor, by the direct formula), probed from the centre to three half-widths out.
#[test]
fn the_sane_gate_is_the_gate_before_the_recentring() {
    let offset = [1e3; 64];
    for sane in [
        vec![0.0; 32],
        (0..32)
            .map(|k| 5.0 + [-1.0, -0.5, 0.0, 0.5, 1.0][k % 5])
            .collect::<Vec<f64>>(),
    ] {
        let mut g = gate();
        assert!(feed(&mut g, &sane).iter().all(|v| *v == Verdict::Accepted));
        let before = g.clone();
        let (centre, half_width) = direct_bound(&sane, g.settings());
        assert!(feed(&mut g, &offset).contains(&Verdict::Recentred));
        for side in [-1.0, 1.0] {
            for reach in [0.0, 0.5, 0.99, 1.0, 1.01, 3.0] {
                let nu = centre + side * reach * half_width;
                let rejected = before.clone().judge(&[Some(nu)]) == Verdict::Rejected;
                assert_eq!(
                    g.is_beyond_the_sane_gate(0, nu),
                    rejected,
                    "centre {centre}, innovation {nu}"
                );
            }
        }
    }
}

#[test]
fn gate_settings_are_validated() {
    let base = GateSettings::default();
    let bad = [
        GateSettings {
            threshold: 0.0,
            ..base
        },
        GateSettings {
            threshold: f64::NAN,
            ..base
        },
        GateSettings {
            floor: -1.0,
            ..base
        },
        GateSettings {
            floor: f64::INFINITY,
            ..base
        },
        GateSettings {
            window: WARM_UP - 1,
            ..base
        },
        GateSettings { window: 65, ..base },
        GateSettings {
            recentre_after: 0,
            ..base
        },
    ];
    for settings in bad {
        assert!(settings.validate().is_err(), "{settings:?}");
        assert!(InnovationGate::new(settings, 1).is_err(), "{settings:?}");
    }
    assert!(InnovationGate::new(base, 7).is_err());
    let custom = GateSettings {
        threshold: 4.0,
        floor: 0.25,
        window: 16,
        recentre_after: 9,
        ..base
    };
    assert!(custom.validate().is_ok());
    assert_eq!(
        InnovationGate::new(custom, 2).expect("valid").settings(),
        &custom
    );
    let parsed: GateSettings = serde_json::from_str(r#"{"floor": 0.5}"#).expect("defaults");
    assert_eq!(parsed, GateSettings { floor: 0.5, ..base });
    assert!(serde_json::from_str::<GateSettings>(r#"{"flor": 0.5}"#).is_err());
}

/// A one-output U-model over `inputs` inputs, polynomial of `degree` in the command, with a
/// bias and, if `linear`, y_k in its free response (no RBF, H = 1, unit scales, θ₀ =
/// `initial_parameter`): the small models the controller tests set θ of by hand.
pub(crate) fn one_output_config(
    inputs: usize,
    degree: usize,
    linear: bool,
    initial_parameter: f64,
) -> UModelConfig {
    UModelConfig {
        outputs: 1,
        inputs,
        degree,
        free_response: FreeResponse {
            rbf: None,
            linear: linear.then(|| LinearTerms {
                lags: 0,
                difference_scale: Vec::new(),
                coupled: false,
            }),
            bias: true,
        },
        horizon: umv_ident::Horizon::Uniform(1),
        input_scale: Vec::new(),
        output_scale: Vec::new(),
        initial_parameter,
    }
}

/// A one-output, one-input linear U-model controller (frozen or adapting): the model
/// y⁺ = 0.9 y + 0.1 u, commands in [−5, 5].
pub(crate) fn umodel(adaptive: bool) -> UModelController {
    let config = one_output_config(1, 1, true, 0.1);
    let mut settings = UModelSettings::paper(config);
    settings.adaptive = adaptive;
    let mut c = UModelController::new(
        settings,
        0.01,
        CommandLimits::symmetric(1, 5.0).expect("limits"),
    )
    .expect("valid");
    c.set_initial_parameters(&[0.9, 0.0, 0.1]).expect("finite");
    c
}

/// The U-model's gate judges the mismatch in the model's scaled output units, where the
/// narrowest gate is threshold · floor = 0.6: for an output scale s, 0.6 s in the output's
/// units. A perfect frozen model (θ = (0.9, 0, 0.1) in scaled units, i.e. the plant
/// y⁺ = 0.9 y + 0.1 s u) tracks a moving reference with a mismatch at round-off, so the
/// ring's MAD is 0 and its scale the floor; then a spike of 0.5 s on the measurement
/// passes and one of 0.7 s is gated, for s = 10 and s = 0.1.
#[test]
fn the_umodel_gate_judges_the_mismatch_in_scaled_units() {
    for scale in [10.0, 0.1] {
        for (spike, gated) in [(0.5, false), (0.7, true)] {
            let mut settings = umodel(false).settings().clone();
            settings.model.output_scale = vec![scale];
            let limits = CommandLimits::symmetric(1, 5.0).expect("limits");
            let mut c = UModelController::new(settings, 0.01, limits).expect("valid");
            c.set_initial_parameters(&[0.9, 0.0, 0.1]).expect("finite");
            let (mut y, mut u) = (0.0, [0.0]);
            for k in 0..=60 {
                let reference = scale * (0.5 + 0.2 * (k as f64 / 7.0).sin());
                let measured = if k == 60 { y + spike * scale } else { y };
                c.step(&[reference], &[measured], &mut u)
                    .expect("one channel");
                y = 0.9 * y + 0.1 * scale * u[0];
            }
            let flags = c.diagnostics().expect("a U-model reports").flags;
            assert_eq!(flags.gated, gated, "scale {scale}, spike {spike} scales");
        }
    }
}

/// The measurements of a first-order plant y⁺ = 0.9 y + 0.1 u under `controller`, with
/// sample `at` replaced by `corrupt`; returns the commands and the final parameters.
fn closed_loop(controller: &mut UModelController, at: usize, corrupt: f64) -> (Vec<f64>, Vec<f64>) {
    let (mut y, mut u) = (0.0, [0.0]);
    let mut commands = Vec::new();
    for k in 0..300 {
        let reference = if k < 50 { 0.5 } else { 1.0 };
        let measured = if k == at { corrupt } else { y };
        controller
            .step(&[reference], &[measured], &mut u)
            .expect("one channel");
        commands.push(u[0]);
        y = 0.9 * y + 0.1 * u[0] + 0.002 * (k as f64 * 0.1).sin();
    }
    (commands, controller.learner().model().parameters().to_vec())
}

proptest! {
    /// A gated spike of any magnitude reaches the U-model exactly as a missing sample: the
    /// commands and the parameters of the whole run are bit-identical to those of the run
    /// with a NaN at that sample (the dropout path), frozen or adapting.
    #[test]
    fn a_gated_spike_is_handled_exactly_as_a_missing_sample(
        at in 60usize..250,
        exponent in 1.0..300.0f64,
        negative in any::<bool>(),
        adaptive in any::<bool>(),
    ) {
        let spike = if negative { -10f64.powf(exponent) } else { 10f64.powf(exponent) };
        let mut spiked = umodel(adaptive);
        let harmed = closed_loop(&mut spiked, at, spike);
        prop_assert_eq!(spiked.gate().rejected(), 1);
        let dropout = closed_loop(&mut umodel(adaptive), at, f64::NAN);
        prop_assert_eq!(harmed, dropout);
    }

    /// A sample the U-model cannot use (a NaN, or a spike the gate rejects) holds the last
    /// command: it is written into the caller's buffer whatever that held before, frozen or
    /// adapting. (The plant of [`closed_loop`], whose disturbance keeps the measurements
    /// from repeating exactly: a repeated one is stale and not judged.)
    #[test]
    fn an_unusable_sample_writes_the_held_command(
        at in 60usize..250,
        corrupt in prop_oneof![Just(f64::NAN), Just(1e6), Just(-1e300)],
        adaptive in any::<bool>(),
    ) {
        let mut controller = umodel(adaptive);
        let (mut y, mut u) = (0.0, [0.0]);
        for k in 0..at {
            controller.step(&[1.0], &[y], &mut u).expect("one channel");
            y = 0.9 * y + 0.1 * u[0] + 0.002 * (k as f64 * 0.1).sin();
        }
        let held = u[0];
        let mut buffer = [f64::NAN];
        controller.step(&[1.0], &[corrupt], &mut buffer).expect("one channel");
        prop_assert_eq!(controller.gate().rejected(), u64::from(corrupt.is_finite()));
        prop_assert_eq!(buffer[0].to_bits(), held.to_bits());
    }

    /// A spike on a PID channel leaves its integrator and derivative filter untouched: the
    /// rest of the run equals the run with a NaN at that sample.
    #[test]
    fn a_gated_spike_never_reaches_the_pid_state(
        at in 20usize..200,
        exponent in 1.0..300.0f64,
        negative in any::<bool>(),
    ) {
        let settings = PidSettings { kp: 2.0, ki: 0.5, kd: 0.3, derivative_filter_s: 0.05, ..PidSettings::default() };
        let run = |corrupt: f64| {
            let mut pid = PidController::new(&[settings], 0.01, CommandLimits::symmetric(1, 3.0).expect("limits"))
                .expect("valid");
            let (mut y, mut u) = (0.0, [0.0]);
            let mut out = Vec::new();
            for k in 0..250 {
                let measured = if k == at { corrupt } else { y };
                pid.step(&[1.0], &[measured], &mut u).expect("one channel");
                out.push((u[0], pid.channels()[0].integral()));
                y += 0.01 * (u[0] - y);
            }
            out
        };
        let spike = if negative { -10f64.powf(exponent) } else { 10f64.powf(exponent) };
        prop_assert_eq!(run(spike), run(f64::NAN));
    }

    /// A measurement step that persists (an offset of 10^1…10^12 or 10^20…10^300 held for
    /// 40–300 samples, then removed) never kicks a pure-derivative PID (k_d = 1): the gate
    /// holds the first 31 samples of each jump, and the re-centring sample, or a jump the
    /// gate lets through while it warms up, restarts the rate estimator. With the signal's
    /// own increments |Δy| ≤ 10⁻³ (plus rounding) the filtered derivative of Eq. D_k stays
    /// below 10⁻³/h = 0.1 in magnitude; a jump of d inside it would give d/(T_f + h) ≥ 166.
    #[test]
    fn a_persistent_jump_never_kicks_the_derivative(
        exponent in prop_oneof![1.0..12.0f64, 20.0..300.0f64],
        negative in any::<bool>(),
        at in 20usize..100,
        length in 40usize..300,
    ) {
        let settings = PidSettings { kp: 0.0, ki: 0.0, kd: 1.0, derivative_filter_s: 0.05, ..PidSettings::default() };
        let mut pid = PidController::new(&[settings], 0.01, CommandLimits::unlimited(1)).expect("valid");
        let offset = if negative { -10f64.powf(exponent) } else { 10f64.powf(exponent) };
        let mut u = [0.0];
        for k in 0..at + length + 200 {
            let y = 1e-3 * (k as f64).sin() + if (at..at + length).contains(&k) { offset } else { 0.0 };
            pid.step(&[0.0], &[y], &mut u).expect("one channel");
            prop_assert!(u[0].abs() <= 1.0, "u = {} at sample {}", u[0], k);
        }
    }

    /// The return from an offset held past the re-centring never kicks the derivative, even
    /// when the offset's own innovations are of its size (it alternates in sign, ±10^e, so
    /// after the re-centring the ring's scale is several times the offset and the return
    /// passes the ring's verdict): the return lies beyond the gate of the sane data before
    /// the re-centring and brings the measurement back to that level, so the rate estimator
    /// restarts. From the return on, the filtered derivative stays below 0.1 in magnitude as
    /// in [`a_persistent_jump_never_kicks_the_derivative`] (inside the offset it is the
    /// offset's own: it got through, by design); a jump of 10^e through the 0.05 s filter
    /// would give at least 166.
    #[test]
    fn the_return_from_a_wide_offset_never_kicks_the_derivative(
        exponent in 1.0..300.0f64,
        at in 20usize..100,
        length in 50usize..300,
    ) {
        let settings = PidSettings { kp: 0.0, ki: 0.0, kd: 1.0, derivative_filter_s: 0.05, ..PidSettings::default() };
        let mut pid = PidController::new(&[settings], 0.01, CommandLimits::unlimited(1)).expect("valid");
        let offset = 10f64.powf(exponent);
        let mut u = [0.0];
        for k in 0..at + length + 200 {
            let sane = 1e-3 * (k as f64).sin();
            let y = if (at..at + length).contains(&k) {
                sane + if k % 2 == 0 { offset } else { -offset }
            } else {
                sane
            };
            pid.step(&[0.0], &[y], &mut u).expect("one channel");
            if k >= at + length {
                prop_assert!(u[0].abs() <= 1.0, "u = {} at sample {}", u[0], k);
            }
        }
    }

    /// While |P + D| exceeds the width of the command range, no I inside the range can move
    /// the clipped command, and the integrator stays exactly where it was (k_d = 0, so
    /// P + D = k_p e).
    #[test]
    fn the_pid_integrator_is_frozen_while_it_cannot_move_the_command(
        samples in prop::collection::vec(prop_oneof![-1.0..1.0f64, -1e6..1e6f64], 1..200),
        ki in 0.0..1e3f64,
    ) {
        let mut pid = ungated_pid(PidSettings { kp: 1.0, ki, kd: 0.0, ..PidSettings::default() });
        let mut u = [0.0];
        for y in samples {
            let before = pid.channels()[0].integral();
            pid.step(&[0.0], &[y], &mut u).expect("one channel");
            if y.abs() > 5.0 {
                prop_assert_eq!(pid.channels()[0].integral(), before, "y = {}", y);
            }
        }
    }

    /// The PID integrator never leaves the command range, whatever the (finite) signals.
    #[test]
    fn the_pid_integrator_stays_inside_the_command_limits(
        samples in prop::collection::vec((-1e6..1e6f64, -1e6..1e6f64), 1..200),
        ki in 0.0..1e4f64,
    ) {
        let mut pid = ungated_pid(PidSettings { kp: 1.0, ki, ..PidSettings::default() });
        let mut u = [0.0];
        for (r, y) in samples {
            pid.step(&[r], &[y], &mut u).expect("one channel");
            let integral = pid.channels()[0].integral();
            prop_assert!((-2.0..=3.0).contains(&integral), "I = {}", integral);
        }
    }
}
