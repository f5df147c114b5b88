//! The RBF activations (Eq. 14) against the direct formula `exp(−(z − c_m)²/β²)`, over the
//! whole range of z: near the centres, far outside them, and where the activations
//! underflow to subnormal numbers and to zero.

use proptest::prelude::*;
use umv_ident::{Rbf, RbfConfig};

/// The direct formula, one `exp` per neuron.
fn direct(config: &RbfConfig, z: f64) -> Vec<f64> {
    let width = config.width_or_spacing();
    config
        .centres
        .iter()
        .map(|c| (-((z - c) * (z - c)) / (width * width)).exp())
        .collect()
}

/// Largest subnormal spacing, 2⁻¹⁰⁷⁴.
const SUBNORMAL_ULP: f64 = f64::from_bits(1);

/// Checks the network's neuron count K and its activations at `z` against [`direct`]. The
/// allowed error is relative, for the rounding of both formulas: that of the exponent
/// x = (z − c)²/β² (about ε x), that of the difference z − c (about ε (|z| + |c|)·2√x/β),
/// and a few ulp for the two exponentials; plus, once the activations are subnormal, a few
/// subnormal ulp.
fn check(config: &RbfConfig, z: f64) -> Result<(), TestCaseError> {
    let rbf = Rbf::new(config);
    prop_assert_eq!(
        rbf.neurons(),
        config.centres.len(),
        "K is the number of centres"
    );
    let mut fast = vec![f64::NAN; config.centres.len()];
    rbf.activations(z, &mut fast);
    let expected = direct(config, z);
    let width = config.width_or_spacing();
    let span = config.centres.iter().fold(z.abs(), |m, c| m.max(c.abs()));
    for (m, (&got, &want)) in fast.iter().zip(&expected).enumerate() {
        let d = (z - config.centres[m]) / width;
        let x = d * d;
        let relative = 8.0 * f64::EPSILON * (1.0 + x + 2.0 * x.sqrt() * span / width);
        let allowed = relative * got.max(want) + 4.0 * SUBNORMAL_ULP;
        prop_assert!(
            got.is_finite() && got >= 0.0 && (got - want).abs() <= allowed,
            "neuron {m} of {:?} (width {width}) at z = {z}: {got:e} vs {want:e} (allowed {allowed:e})",
            config.centres
        );
    }
    Ok(())
}

/// Equally spaced centres: K, the first centre, the spacing (either sign), the width in
/// units of the spacing (or the default, the spacing), and z in units of the width from a
/// point anywhere between 2 widths below the first centre and 2 above the last.
fn spaced() -> impl Strategy<Value = (RbfConfig, f64)> {
    (
        2usize..=16,
        -50.0f64..50.0,
        -3.0f64..1.5,
        any::<bool>(),
        prop::option::of(-1.18f64..1.5),
        0.0f64..1.0,
        -40.0f64..40.0,
    )
        .prop_map(
            |(neurons, first, log_step, descending, log_width, along, offset)| {
                let step = 10f64.powf(log_step) * if descending { -1.0 } else { 1.0 };
                let centres: Vec<f64> = (0..neurons).map(|m| first + m as f64 * step).collect();
                let config = RbfConfig {
                    centres,
                    width: log_width.map(|w| step.abs() * 10f64.powf(w)),
                    lag: 0,
                };
                let width = config.width_or_spacing();
                let span = (neurons - 1) as f64 * step;
                let z = first + along * span + offset * width;
                (config, z)
            },
        )
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 4096, ..ProptestConfig::default() })]

    /// Equally spaced centres (the paper's presets): the activations agree with the direct
    /// formula everywhere, activations that underflow included.
    #[test]
    fn equally_spaced_activations_match_the_direct_formula((config, z) in spaced()) {
        check(&config, z)?;
    }

    /// Far outside the centres (every activation 0 or subnormal) nothing is NaN and the
    /// result is the direct formula's.
    #[test]
    fn far_outside_the_centres_activations_underflow_cleanly(
        (config, _) in spaced(),
        far in 20.0f64..1e6,
        below in any::<bool>(),
    ) {
        let width = config.width_or_spacing();
        let (low, high) = config
            .centres
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &c| (l.min(c), h.max(c)));
        let z = if below { low - far * width } else { high + far * width };
        check(&config, z)?;
    }

    /// Centres that are not equally spaced.
    #[test]
    fn unequally_spaced_activations_match_the_direct_formula(
        mut centres in prop::collection::vec(-10.0f64..10.0, 3..=16),
        width in 0.1f64..5.0,
        z in -60.0f64..60.0,
    ) {
        centres[1] = centres[0] + 1.0;
        centres[2] = centres[0] + 2.5;
        check(&RbfConfig { centres, width: Some(width), lag: 0 }, z)?;
    }
}

/// Subnormal activations, exactly: with centres 0, 1, 2, …, width 1 and z = 27, the
/// activation of centre 0 is exp(−729) ≈ 2.5e−317, subnormal, and those below are 0.
#[test]
fn subnormal_and_zero_activations() {
    let config = RbfConfig {
        centres: (0..16).map(f64::from).collect(),
        width: Some(1.0),
        lag: 0,
    };
    for z in [27.0, 26.6, 27.4, 42.0, -12.0, -27.0, -27.3] {
        if let Err(err) = check(&config, z) {
            panic!("{err}");
        }
    }
    let mut out = [0.0; 16];
    Rbf::new(&config).activations(27.0, &mut out);
    assert!(out[0] > 0.0 && out[0] < f64::MIN_POSITIVE, "{:e}", out[0]);
}

/// Widths far below the spacing: the neighbours of the nearest centre are tiny or
/// subnormal, the direct values, not a premature 0 or a NaN.
#[test]
fn narrow_widths_match_the_direct_formula() {
    for width in [0.03, 0.05, 0.066, 0.07, 0.1] {
        let config = RbfConfig {
            centres: vec![0.0, 1.0, 2.0, 3.0, 4.0],
            width: Some(width),
            lag: 0,
        };
        for z in [-0.3, 0.5, 1.49, 2.0, 2.51, 3.7, 4.2] {
            if let Err(err) = check(&config, z) {
                panic!("{err}");
            }
        }
    }
}
