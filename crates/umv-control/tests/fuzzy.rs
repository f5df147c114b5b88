//! The fuzzy logic controller: Table 5's surface and one FLC channel.

use proptest::prelude::*;
use umv_control::{
    AndOperator, ChannelController, CommandLimits, Controller, DerivativeSource, FuzzyChannel,
    FuzzyController, FuzzyForm, FuzzySettings, PATTERN_TABLE, RULE_TABLE, RuleTable, fuzzy_surface,
};

const OPERATORS: [AndOperator; 2] = [AndOperator::Product, AndOperator::Minimum];
const TABLES: [RuleTable; 2] = [RuleTable::Printed, RuleTable::Pattern];

/// Table 5 as printed in the paper (rows e, columns ė), transcribed independently of
/// `RULE_TABLE` and parsed by label.
const PRINTED_TABLE_5: &str = "
e\\ė PL PM PS Z NS NM NL
NL 0 -0.25 -0.5 -0.75 -0.75 -0.75 -0.75
NM 0.25 0 -0.25 -0.5 -0.75 -0.75 -0.75
NS 0.5 0.25 0 -0.25 -0.5 -0.75 -0.75
Z 0.25 0.5 0.25 0 -0.25 -0.5 -0.75
PS 0.75 0.25 0.5 0.25 0 -0.25 -0.5
PM 0.75 0.75 0.25 0.5 0.25 0 -0.25
PL 0.75 0.75 0.75 0.25 0.5 0.25 0
";

/// Peak of a linguistic label on a normalised input.
fn label_peak(label: &str) -> f64 {
    let order = ["NL", "NM", "NS", "Z", "PS", "PM", "PL"];
    let index = order.iter().position(|&l| l == label).expect("known label");
    (index as f64 - 3.0) / 3.0
}

/// (e peak, ė peak, printed constant) for all 49 rules.
fn printed_rules() -> Vec<(f64, f64, f64)> {
    let mut lines = PRINTED_TABLE_5.lines().filter(|l| !l.trim().is_empty());
    let header: Vec<&str> = lines
        .next()
        .expect("header")
        .split_whitespace()
        .skip(1)
        .collect();
    let mut rules = Vec::new();
    for line in lines {
        let mut cells = line.split_whitespace();
        let e = label_peak(cells.next().expect("row label"));
        for (column, cell) in header.iter().zip(cells) {
            rules.push((e, label_peak(column), cell.parse().expect("number")));
        }
    }
    rules
}

/// The printed constant of the rule (e is `e`, ė is `edot`), by label.
fn printed(e: &str, edot: &str) -> f64 {
    let (e, edot) = (label_peak(e), label_peak(edot));
    printed_rules()
        .into_iter()
        .find(|&(pe, pd, _)| pe == e && pd == edot)
        .map(|(_, _, c)| c)
        .expect("a rule for every pair of labels")
}

#[test]
fn surface_is_zero_at_the_origin() {
    for and in OPERATORS {
        assert_eq!(fuzzy_surface(0.0, 0.0, and, RuleTable::Printed), 0.0);
    }
}

#[test]
fn every_peak_grid_point_gives_its_printed_table_entry() {
    let rules = printed_rules();
    assert_eq!(rules.len(), 49);
    for and in OPERATORS {
        for &(e, edot, printed) in &rules {
            let f = fuzzy_surface(e, edot, and, RuleTable::Printed);
            assert!(
                (f - printed).abs() < 1e-12,
                "{and:?}: f({e}, {edot}) = {f}, Table 5 says {printed}"
            );
        }
    }
}

#[test]
fn rule_table_constant_matches_the_printed_table() {
    // RULE_TABLE[i][j]: e in set i (NL..PL), ė in column j (PL..NL).
    for (e, edot, printed) in printed_rules() {
        let i = ((e * 3.0).round() + 3.0) as usize;
        let j = (3.0 - (edot * 3.0).round()) as usize;
        assert_eq!(RULE_TABLE[i][j], printed, "e = {e}, ė = {edot}");
    }
}

/// Independent reference for the product AND: bilinear interpolation of `table` between
/// the peaks, indexed by the printed layout.
fn bilinear_reference(table: &[[f64; 7]; 7], e: f64, edot: f64) -> f64 {
    let cell = |x: f64| {
        let t = (x.clamp(-1.0, 1.0) + 1.0) * 3.0; // 0..6
        let k = (t.floor() as usize).min(5);
        (k, t - k as f64)
    };
    let value = |i: usize, j: usize| table[i][6 - j]; // j: ė set index NL..PL
    let ((i, a), (j, b)) = (cell(e), cell(edot));
    (1.0 - a) * (1.0 - b) * value(i, j)
        + a * (1.0 - b) * value(i + 1, j)
        + (1.0 - a) * b * value(i, j + 1)
        + a * b * value(i + 1, j + 1)
}

fn finite_or_huge() -> impl Strategy<Value = f64> {
    prop_oneof![
        4 => -1.5..1.5f64,
        1 => prop::num::f64::NORMAL,
        1 => Just(f64::MAX),
        1 => Just(f64::NEG_INFINITY),
    ]
}

proptest! {
    #[test]
    fn product_surface_is_the_bilinear_interpolation_of_the_table(
        e in -1.0..=1.0f64, edot in -1.0..=1.0f64,
    ) {
        for table in TABLES {
            let f = fuzzy_surface(e, edot, AndOperator::Product, table);
            prop_assert!((f - bilinear_reference(table.constants(), e, edot)).abs() < 1e-12);
        }
    }

    #[test]
    fn surface_is_bounded_by_the_table_extremes(e in finite_or_huge(), edot in finite_or_huge()) {
        for (and, table) in OPERATORS.into_iter().flat_map(|a| TABLES.map(|t| (a, t))) {
            let f = fuzzy_surface(e, edot, and, table);
            prop_assert!((-0.75..=0.75).contains(&f), "{and:?} {table:?}: f({e}, {edot}) = {f}");
        }
    }

    #[test]
    fn out_of_range_inputs_clamp(e in finite_or_huge(), edot in finite_or_huge()) {
        for (and, table) in OPERATORS.into_iter().flat_map(|a| TABLES.map(|t| (a, t))) {
            let clamped = fuzzy_surface(e.clamp(-1.0, 1.0), edot.clamp(-1.0, 1.0), and, table);
            prop_assert_eq!(fuzzy_surface(e, edot, and, table), clamped);
        }
    }

    /// Continuity, as a Lipschitz bound (either table). Product: bilinear on cells of side
    /// 1/3 whose corner values differ by at most 1.5, so |∂f/∂x| ≤ 3 · 1.5 = 4.5. Minimum: four
    /// active strengths with slopes ≤ 3, total strength ≥ 1, |c − f| ≤ 1.5, so
    /// |∂f/∂x| ≤ 4 · 3 · 1.5 = 18.
    #[test]
    fn surface_is_lipschitz_continuous(
        e in -1.2..1.2f64, edot in -1.2..1.2f64,
        de in -0.05..0.05f64, dedot in -0.05..0.05f64,
    ) {
        for (and, lipschitz) in [(AndOperator::Product, 4.5), (AndOperator::Minimum, 18.0)] {
            for table in TABLES {
                let jump = (fuzzy_surface(e + de, edot + dedot, and, table)
                    - fuzzy_surface(e, edot, and, table)).abs();
                prop_assert!(jump <= lipschitz * (de.abs() + dedot.abs()) + 1e-12,
                    "{and:?} {table:?}: jump {jump} over ({de}, {dedot})");
            }
        }
    }
}

fn flc(settings: FuzzySettings, h: f64) -> FuzzyController {
    FuzzyController::new(&[settings], h, CommandLimits::unlimited(1)).expect("valid settings")
}

#[test]
fn channel_scales_and_clamps_error_and_backward_difference_rate() {
    let h = 0.01;
    let settings = FuzzySettings {
        error_gain: 0.2,
        rate_gain: 0.5,
        output_gain: 100.0 / 0.75,
        and_operator: AndOperator::Minimum,
        derivative_source: DerivativeSource::Error,
        ..FuzzySettings::default()
    };
    let mut controller = flc(settings, h);
    let mut u = [0.0];
    // First sample: no past, ė = 0; e = 2 − 0.5.
    controller.step(&[2.0], &[0.5], &mut u).expect("dims");
    let expected = settings.output_gain
        * fuzzy_surface(0.2 * 1.5, 0.0, AndOperator::Minimum, RuleTable::Printed);
    assert!((u[0] - expected).abs() < 1e-12);
    // Second: e = 2 − 0.501, ė = (1.499 − 1.5)/h = −0.1.
    controller.step(&[2.0], &[0.501], &mut u).expect("dims");
    let e = 2.0 - 0.501;
    let edot = (e - 1.5) / h;
    let expected = settings.output_gain
        * fuzzy_surface(
            0.2 * e,
            0.5 * edot,
            AndOperator::Minimum,
            RuleTable::Printed,
        );
    assert!((u[0] - expected).abs() < 1e-9, "{} vs {expected}", u[0]);
    // A huge error saturates the normalised input at 1 (full-scale row PL).
    let mut controller = flc(settings, h);
    controller.step(&[1e6], &[0.0], &mut u).expect("dims");
    let edge =
        settings.output_gain * fuzzy_surface(1.0, 0.0, AndOperator::Minimum, RuleTable::Printed);
    assert_eq!(u[0], edge);
}

#[test]
fn settings_reject_non_positive_gains_and_unknown_fields() {
    for bad in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        for settings in [
            FuzzySettings {
                error_gain: bad,
                ..FuzzySettings::default()
            },
            FuzzySettings {
                rate_gain: bad,
                ..FuzzySettings::default()
            },
            FuzzySettings {
                output_gain: bad,
                ..FuzzySettings::default()
            },
        ] {
            assert!(settings.validate().is_err());
            assert!(FuzzyController::new(&[settings], 0.01, CommandLimits::unlimited(1)).is_err());
        }
    }
    let parsed: FuzzySettings =
        serde_json::from_str(r#"{"error_gain": 0.5, "and_operator": "minimum"}"#).expect("json");
    assert_eq!(
        parsed,
        FuzzySettings {
            error_gain: 0.5,
            and_operator: AndOperator::Minimum,
            ..FuzzySettings::default()
        }
    );
    assert!(serde_json::from_str::<FuzzySettings>(r#"{"eror_gain": 0.5}"#).is_err());
}

/// Whether `table` (printed layout) is Toeplitz, and whether it is non-decreasing in e
/// (down a column) and in ė (right to left along a row).
fn toeplitz_and_monotone(table: &[[f64; 7]; 7]) -> (bool, bool) {
    let toeplitz = (0..6).all(|i| (0..6).all(|j| table[i][j] == table[i + 1][j + 1]));
    let monotone = (0..7).all(|i| {
        (0..7).all(|j| {
            (i == 6 || table[i + 1][j] >= table[i][j]) && (j == 6 || table[i][j + 1] <= table[i][j])
        })
    });
    (toeplitz, monotone)
}

#[test]
fn pattern_table_is_toeplitz_monotone_and_differs_from_the_printed_one_on_one_diagonal() {
    for (i, row) in PATTERN_TABLE.iter().enumerate() {
        for (j, &c) in row.iter().enumerate() {
            // The progression's formula, in the printed layout (rows NL..PL, columns PL..NL).
            let formula = (0.25 * (i as f64 - j as f64)).clamp(-0.75, 0.75);
            assert_eq!(c, formula, "cell ({i}, {j})");
        }
    }
    assert_eq!(toeplitz_and_monotone(&PATTERN_TABLE), (true, true));
    // The printed table is Toeplitz as its caption says, but not monotone.
    assert_eq!(toeplitz_and_monotone(&RULE_TABLE), (true, false));
    // They differ exactly in the four cells the module docs name, 0.25 printed, 0.75 pattern.
    let labels = ["NL", "NM", "NS", "Z", "PS", "PM", "PL"];
    let mut differing = Vec::new();
    for (i, e) in labels.iter().enumerate() {
        for (j, edot) in labels.iter().rev().enumerate() {
            if PATTERN_TABLE[i][j] != printed(e, edot) {
                assert_eq!((printed(e, edot), PATTERN_TABLE[i][j]), (0.25, 0.75));
                differing.push((*e, *edot));
            }
        }
    }
    assert_eq!(
        differing,
        [("Z", "PL"), ("PS", "PM"), ("PM", "PS"), ("PL", "Z")]
    );
}

#[test]
fn the_printed_surface_is_not_monotone_where_the_pattern_one_is() {
    // Along ė = 0 from PM to PL: printed 0.5 → 0.25, pattern 0.5 → 0.75.
    let at = |e, table| fuzzy_surface(e, 0.0, AndOperator::Product, table);
    assert!(at(1.0, RuleTable::Printed) < at(2.0 / 3.0, RuleTable::Printed));
    assert!(at(1.0, RuleTable::Pattern) > at(2.0 / 3.0, RuleTable::Pattern));
}

proptest! {
    /// A bilinear interpolation of a table non-decreasing in both indices is non-decreasing
    /// in both inputs.
    #[test]
    fn pattern_surface_is_monotone_in_error_and_rate(
        e in -1.2..1.2f64, edot in -1.2..1.2f64, de in 0.0..0.5f64, dedot in 0.0..0.5f64,
    ) {
        let f = |e, edot| fuzzy_surface(e, edot, AndOperator::Product, RuleTable::Pattern);
        prop_assert!(f(e + de, edot) >= f(e, edot) - 1e-15);
        prop_assert!(f(e, edot + dedot) >= f(e, edot) - 1e-15);
    }
}

fn incremental(output_gain: f64, table: RuleTable) -> FuzzySettings {
    FuzzySettings {
        error_gain: 1.0,
        rate_gain: 0.1,
        output_gain,
        form: FuzzyForm::Incremental,
        rule_table: table,
        ..FuzzySettings::default()
    }
}

/// With a constant error the rate is 0 from the first sample on, so every sample adds
/// exactly h k_u f(e_n, 0): a linear ramp up to the limit, held there without winding up,
/// and left on the first sample the error reverses.
#[test]
fn incremental_form_ramps_linearly_and_does_not_wind_up() {
    let (h, k_u, limit) = (0.01, 2.0, 1.0);
    for table in TABLES {
        // e_n saturates at PL, ė = 0 (Z): c(PL, Z), 0.25 printed and 0.75 by the pattern.
        let c = match table {
            RuleTable::Printed => printed("PL", "Z"),
            RuleTable::Pattern => 0.75,
        };
        let limits = CommandLimits::symmetric(1, limit).expect("limits");
        let mut flc = FuzzyController::new(&[incremental(k_u, table)], h, limits).expect("valid");
        let mut u = [0.0];
        let ramp = (limit / (h * k_u * c)).ceil() as usize;
        for k in 1..=ramp + 300 {
            flc.step(&[10.0], &[0.0], &mut u).expect("dims");
            let expected = (k as f64 * h * k_u * c).min(limit);
            assert!(
                (u[0] - expected).abs() < 1e-12,
                "{table:?}, sample {k}: {} vs {expected}",
                u[0]
            );
        }
        assert_eq!(u[0], limit);
        // The error reverses: e_n = NL. The first sample sees ė_n = −1 (NL), the next ė = 0
        // (Z); c(NL, NL) = c(NL, Z) = −0.75 in both tables. From the limit at once.
        let c_down = printed("NL", "Z");
        assert_eq!((printed("NL", "NL"), c_down), (-0.75, -0.75));
        for k in 1..=50 {
            flc.step(&[-10.0], &[0.0], &mut u).expect("dims");
            let expected = limit + k as f64 * h * k_u * c_down;
            assert!(
                (u[0] - expected).abs() < 1e-12,
                "{table:?}, down {k}: {}",
                u[0]
            );
        }
    }
}

/// k_u is a rate per second: the command after T seconds of a constant error does not
/// depend on the sample period.
#[test]
fn incremental_form_is_independent_of_the_sample_period() {
    let (k_u, seconds, e) = (3.0, 0.5, 0.3);
    // f(0.3, 0) interpolates c(Z, Z) = 0 and c(PS, Z) = 0.25 with weight 0.9 on PS.
    let f = 0.9 * printed("PS", "Z") + 0.1 * printed("Z", "Z");
    for h in [0.01, 0.002, 0.0005] {
        let mut flc = FuzzyController::new(
            &[incremental(k_u, RuleTable::Printed)],
            h,
            CommandLimits::unlimited(1),
        )
        .expect("valid");
        let mut u = [0.0];
        for _ in 0..(seconds / h).round() as usize {
            flc.step(&[e], &[0.0], &mut u).expect("dims");
        }
        assert!(
            (u[0] - k_u * f * seconds).abs() < 1e-12,
            "h = {h}: {}",
            u[0]
        );
    }
}

/// The first-order plant ẏ = −a y + b u, discretised exactly under a held command.
struct FirstOrder {
    decay: f64,
    gain: f64,
    y: f64,
}

impl FirstOrder {
    const A: f64 = 0.5;
    const B: f64 = 2.0;

    fn new(h: f64) -> Self {
        let decay = (-Self::A * h).exp();
        Self {
            decay,
            gain: Self::B / Self::A * (1.0 - decay),
            y: 0.0,
        }
    }

    fn step(&mut self, u: f64) {
        self.y = self.decay * self.y + self.gain * u;
    }
}

/// Runs `settings` on the first-order plant for `seconds` with reference `r`; the
/// measurement reads `corrupt` on samples `hostile`. Returns the final error r − y.
fn first_order_loop(
    settings: FuzzySettings,
    r: f64,
    seconds: f64,
    hostile: core::ops::Range<usize>,
    corrupt: f64,
) -> f64 {
    let h = 0.01;
    let mut flc = FuzzyController::new(
        &[settings],
        h,
        CommandLimits::symmetric(1, 10.0).expect("limits"),
    )
    .expect("valid");
    let mut plant = FirstOrder::new(h);
    let mut u = [0.0];
    for k in 0..(seconds / h).round() as usize {
        let y = if hostile.contains(&k) {
            corrupt
        } else {
            plant.y
        };
        flc.step(&[r], &[y], &mut u).expect("dims");
        assert!(u[0].is_finite() && u[0].abs() <= 10.0);
        plant.step(u[0]);
    }
    r - plant.y
}

/// The position form leaves the offset r / (1 + K), K = 0.75 k_e k_u b / a, of a
/// proportional law on a type-0 plant (module docs); the incremental form removes it.
#[test]
fn on_a_first_order_plant_only_the_incremental_form_reaches_zero_error() {
    let r = 0.8;
    for table in TABLES {
        let position = FuzzySettings {
            form: FuzzyForm::Position,
            ..incremental(1.0, table)
        };
        let k = 0.75 * position.error_gain * position.output_gain * FirstOrder::B / FirstOrder::A;
        let offset = r / (1.0 + k);
        assert!(
            position.error_gain * offset <= 2.0 / 3.0,
            "inside f's linear core"
        );
        let e = first_order_loop(position, r, 120.0, 0..0, 0.0);
        assert!(
            (e - offset).abs() < 1e-9,
            "{table:?}: position form error {e}, closed form {offset}"
        );
        let e = first_order_loop(incremental(1.0, table), r, 120.0, 0..0, 0.0);
        assert!(e.abs() < 1e-9, "{table:?}: incremental form error {e}");
    }
}

/// A burst of NaN or ±∞ measurements holds the command (the integrator untouched), and the
/// loop returns to zero error afterwards.
#[test]
fn incremental_form_recovers_from_non_finite_measurements() {
    for corrupt in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        for table in TABLES {
            let e = first_order_loop(incremental(1.0, table), 0.8, 120.0, 2000..2500, corrupt);
            assert!(e.abs() < 1e-9, "{table:?} after {corrupt}: error {e}");
        }
    }
}

/// Huge gains on an unlimited channel (or, through the trait, infinite limits) overflow
/// the sum, never the state: the command saturates at the largest finite value.
#[test]
fn incremental_state_stays_finite_at_overflow() {
    let settings = FuzzySettings {
        output_gain: f64::MAX,
        ..incremental(1.0, RuleTable::Printed)
    };
    let mut channel = FuzzyChannel::new(&settings, 1.0).expect("valid");
    for _ in 0..10 {
        let u = channel.step(1e300, -1e300, f64::NEG_INFINITY, f64::INFINITY);
        assert!(u.is_finite(), "{u}");
    }
    assert_eq!(
        channel.step(1e300, -1e300, f64::NEG_INFINITY, f64::INFINITY),
        f64::MAX
    );
    let mut flc =
        FuzzyController::new(&[settings], 1.0, CommandLimits::unlimited(1)).expect("valid");
    let mut u = [0.0];
    for _ in 0..10 {
        flc.step(&[-1e300], &[1e300], &mut u).expect("dims");
        assert!(u[0].is_finite());
    }
    assert_eq!(u[0], -f64::MAX);
}

/// A reset controller replays the fresh one's commands exactly (the accumulated command
/// and the rate's memory are cleared).
#[test]
fn incremental_form_resets_to_its_fresh_state() {
    let limits = CommandLimits::symmetric(1, 1.0).expect("limits");
    let fresh =
        FuzzyController::new(&[incremental(2.0, RuleTable::Printed)], 0.01, limits).expect("valid");
    let run = |flc: &mut FuzzyController| {
        let mut u = [0.0];
        (0..300)
            .map(|k| {
                let y = 0.3 * (k as f64 * 0.05).sin();
                flc.step(&[0.5], &[y], &mut u).expect("dims");
                u[0]
            })
            .collect::<Vec<_>>()
    };
    let mut used = fresh.clone();
    let first = run(&mut used);
    used.reset();
    assert_eq!(run(&mut used), first);
    assert_eq!(run(&mut fresh.clone()), first);
}

#[test]
fn form_and_rule_table_parse_default_to_the_paper_and_refuse_unknown_names() {
    let default = FuzzySettings::default();
    assert_eq!(
        (default.form, default.rule_table),
        (FuzzyForm::Position, RuleTable::Printed)
    );
    let parsed: FuzzySettings =
        serde_json::from_str(r#"{"form": "incremental", "rule_table": "pattern"}"#).expect("json");
    assert_eq!(
        (parsed.form, parsed.rule_table),
        (FuzzyForm::Incremental, RuleTable::Pattern)
    );
    for bad in [r#"{"form": "velocity"}"#, r#"{"rule_table": "toeplitz"}"#] {
        let err = serde_json::from_str::<FuzzySettings>(bad).expect_err("unknown variant");
        let message = err.to_string();
        assert!(
            message.contains("unknown variant")
                && (message.contains("incremental") || message.contains("pattern")),
            "{message}"
        );
    }
}
