//! The fuzzy logic controller: Table 5's surface and one FLC channel.

use proptest::prelude::*;
use umv_control::{
    AndOperator, CommandLimits, Controller, DerivativeSource, FuzzyController, FuzzySettings,
    RULE_TABLE, fuzzy_surface,
};

const OPERATORS: [AndOperator; 2] = [AndOperator::Product, AndOperator::Minimum];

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

#[test]
fn surface_is_zero_at_the_origin() {
    for and in OPERATORS {
        assert_eq!(fuzzy_surface(0.0, 0.0, and), 0.0);
    }
}

#[test]
fn every_peak_grid_point_gives_its_printed_table_entry() {
    let rules = printed_rules();
    assert_eq!(rules.len(), 49);
    for and in OPERATORS {
        for &(e, edot, printed) in &rules {
            let f = fuzzy_surface(e, edot, and);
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

/// Independent reference for the product AND: bilinear interpolation of the table
/// between the peaks, indexed by the printed layout.
fn bilinear_reference(e: f64, edot: f64) -> f64 {
    let cell = |x: f64| {
        let t = (x.clamp(-1.0, 1.0) + 1.0) * 3.0; // 0..6
        let k = (t.floor() as usize).min(5);
        (k, t - k as f64)
    };
    let value = |i: usize, j: usize| RULE_TABLE[i][6 - j]; // j: ė set index NL..PL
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
        let f = fuzzy_surface(e, edot, AndOperator::Product);
        prop_assert!((f - bilinear_reference(e, edot)).abs() < 1e-12);
    }

    #[test]
    fn surface_is_bounded_by_the_table_extremes(e in finite_or_huge(), edot in finite_or_huge()) {
        for and in OPERATORS {
            let f = fuzzy_surface(e, edot, and);
            prop_assert!((-0.75..=0.75).contains(&f), "{and:?}: f({e}, {edot}) = {f}");
        }
    }

    #[test]
    fn out_of_range_inputs_clamp(e in finite_or_huge(), edot in finite_or_huge()) {
        for and in OPERATORS {
            let clamped = fuzzy_surface(e.clamp(-1.0, 1.0), edot.clamp(-1.0, 1.0), and);
            prop_assert_eq!(fuzzy_surface(e, edot, and), clamped);
        }
    }

    /// Continuity, as a Lipschitz bound. Product: bilinear on cells of side 1/3 whose
    /// corner values differ by at most 1.5, so |∂f/∂x| ≤ 3 · 1.5 = 4.5. Minimum: four
    /// active strengths with slopes ≤ 3, total strength ≥ 1, |c − f| ≤ 1.5, so
    /// |∂f/∂x| ≤ 4 · 3 · 1.5 = 18.
    #[test]
    fn surface_is_lipschitz_continuous(
        e in -1.2..1.2f64, edot in -1.2..1.2f64,
        de in -0.05..0.05f64, dedot in -0.05..0.05f64,
    ) {
        for (and, lipschitz) in [(AndOperator::Product, 4.5), (AndOperator::Minimum, 18.0)] {
            let jump = (fuzzy_surface(e + de, edot + dedot, and) - fuzzy_surface(e, edot, and)).abs();
            prop_assert!(jump <= lipschitz * (de.abs() + dedot.abs()) + 1e-12,
                "{and:?}: jump {jump} over ({de}, {dedot})");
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
        derivative_filter_s: 0.0,
    };
    let mut controller = flc(settings, h);
    let mut u = [0.0];
    // First sample: no past, ė = 0; e = 2 − 0.5.
    controller.step(&[2.0], &[0.5], &mut u).expect("dims");
    let expected = settings.output_gain * fuzzy_surface(0.2 * 1.5, 0.0, AndOperator::Minimum);
    assert!((u[0] - expected).abs() < 1e-12);
    // Second: e = 2 − 0.501, ė = (1.499 − 1.5)/h = −0.1.
    controller.step(&[2.0], &[0.501], &mut u).expect("dims");
    let e = 2.0 - 0.501;
    let edot = (e - 1.5) / h;
    let expected = settings.output_gain * fuzzy_surface(0.2 * e, 0.5 * edot, AndOperator::Minimum);
    assert!((u[0] - expected).abs() < 1e-9, "{} vs {expected}", u[0]);
    // A huge error saturates the normalised input at 1 (full-scale row PL).
    let mut controller = flc(settings, h);
    controller.step(&[1e6], &[0.0], &mut u).expect("dims");
    let edge = settings.output_gain * fuzzy_surface(1.0, 0.0, AndOperator::Minimum);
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
