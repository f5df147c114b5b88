//! The model's regressor layout, prediction and Jacobian against hand computations.

use approx::assert_relative_eq;
use proptest::prelude::*;
use umv_ident::{
    FreeResponse, Layout, LinearTerms, MAX_DEGREE, MAX_DIM, RbfConfig, SavedModel, UModel,
    UModelConfig,
};

use crate::support::{config, rng, siso_linear, uniform};

/// A 2-output, 2-input cubic model with every free-response part, for hand checks.
fn full_model() -> UModel {
    UModel::new(UModelConfig {
        outputs: 2,
        inputs: 2,
        degree: 3,
        free_response: FreeResponse {
            rbf: Some(RbfConfig {
                centres: vec![0.0, 1.0],
                width: Some(2.0),
                lag: 0,
            }),
            linear: Some(LinearTerms {
                lags: 0,
                difference_scale: vec![0.5, 0.25],
                coupled: false,
            }),
            bias: true,
        },
        horizon: umv_ident::Horizon::Uniform(1),
        input_scale: vec![2.0, 4.0],
        output_scale: vec![10.0, 1.0],
        initial_parameter: 0.1,
    })
    .expect("valid configuration")
}

#[test]
fn regressor_follows_eq_12_layout() {
    let model = full_model();
    let layout = model.layout();
    // K = 2, F = y + velocity = 2, bias, N·n = 6: P = 11.
    assert_eq!(
        (layout.neurons, layout.features, layout.row_len()),
        (2, 2, 11)
    );
    // r·P = 22 parameters; a layout is empty exactly when it has none (no outputs, here).
    assert_eq!((layout.len(), layout.is_empty()), (22, false));
    let no_outputs = umv_ident::Layout {
        outputs: 0,
        ..layout
    };
    assert_eq!((no_outputs.len(), no_outputs.is_empty()), (0, true));
    let mut history = model.new_history();
    history.push(&[3.0, -1.0]);
    history.push(&[4.0, -2.0]);
    let mut phi = model.new_regressor();
    model
        .write_free_regressor(&history, &mut phi)
        .expect("sizes");
    model
        .write_input_regressor(&[1.0, 2.0], &mut phi)
        .expect("sizes");
    let row0 = &phi[..11];
    // φ_m(y_0 = 4) = exp(−(4 − c_m)²/4), c = 0, 1.
    assert_relative_eq!(row0[0], (-16.0f64 / 4.0).exp(), max_relative = 1e-15);
    assert_relative_eq!(row0[1], (-9.0f64 / 4.0).exp(), max_relative = 1e-15);
    // Linear features: y_k/10, (y_k − y_{k−1})/0.5; bias.
    assert_eq!(&row0[2..5], &[0.4, 2.0, 1.0]);
    // Scaled inputs u_s = (0.5, 0.5) and their powers, power after power.
    assert_eq!(&row0[5..11], &[0.5, 0.5, 0.25, 0.25, 0.125, 0.125]);
    let row1 = &phi[11..];
    assert_eq!(&row1[2..5], &[-2.0, -4.0, 1.0]);
    assert_eq!(&row1[5..11], &row0[5..11]);
    // r·P = 22 entries; a layout without outputs, or without any entry in a row, has none.
    assert_eq!((layout.len(), layout.is_empty()), (22, false));
    assert!(
        Layout {
            outputs: 0,
            ..layout
        }
        .is_empty()
    );
    assert!(
        Layout {
            degree: 0,
            neurons: 0,
            features: 0,
            bias: false,
            ..layout
        }
        .is_empty()
    );
}

/// At the largest dimensions (degree `MAX_DEGREE`, `MAX_DIM` inputs and outputs) every
/// row's input part holds every power u_s^j, j = 1..N, of every scaled input u_s = u / 2
/// (Eq. 6), each at its layout index. The inputs are multiples of 1/8, so every power is
/// exact.
#[test]
fn the_largest_model_carries_every_input_power() {
    let model = UModel::new(UModelConfig {
        outputs: MAX_DIM,
        inputs: MAX_DIM,
        degree: MAX_DEGREE,
        free_response: FreeResponse {
            rbf: None,
            linear: None,
            bias: true,
        },
        horizon: umv_ident::Horizon::Uniform(1),
        input_scale: vec![2.0; MAX_DIM],
        output_scale: Vec::new(),
        initial_parameter: 0.1,
    })
    .expect("valid configuration");
    let u: Vec<f64> = (0..MAX_DIM).map(|i| 0.5 + 0.25 * i as f64).collect();
    let mut phi = model.new_regressor();
    model.write_input_regressor(&u, &mut phi).expect("sizes");
    let layout = model.layout();
    for row in phi.chunks_exact(layout.row_len()) {
        for power in 1..=MAX_DEGREE {
            for (i, &ui) in u.iter().enumerate() {
                assert_eq!(
                    row[layout.input_power_index(power, i)],
                    (ui / 2.0).powi(power as i32),
                    "u_{i}^{power}"
                );
            }
        }
    }
}

#[test]
fn lags_enter_newest_first() {
    let model = UModel::new(UModelConfig {
        output_scale: vec![2.0],
        ..siso_linear(2, Vec::new(), false)
    })
    .expect("valid");
    let mut history = model.new_history();
    let mut phi = model.new_regressor();
    history.push(&[1.0]);
    model
        .write_free_regressor(&history, &mut phi)
        .expect("sizes");
    // Before the history fills, the first measurement stands in for the past.
    assert_eq!(&phi[..3], &[0.5, 0.5, 0.5]);
    history.push(&[2.0]);
    history.push(&[4.0]);
    history.push(&[8.0]);
    model
        .write_free_regressor(&history, &mut phi)
        .expect("sizes");
    assert_eq!(&phi[..3], &[4.0, 2.0, 1.0]);
}

#[test]
fn coupled_linear_terms_see_every_output() {
    let mut config = full_model().config().clone();
    if let Some(linear) = config.free_response.linear.as_mut() {
        linear.coupled = true;
    }
    let model = UModel::new(config).expect("valid");
    assert_eq!(model.layout().features, 4);
    let mut history = model.new_history();
    history.push(&[3.0, -1.0]);
    history.push(&[4.0, -2.0]);
    let mut phi = model.new_regressor();
    model
        .write_free_regressor(&history, &mut phi)
        .expect("sizes");
    let p = model.row_len();
    assert_eq!(&phi[2..6], &[0.4, 2.0, -2.0, -4.0]);
    assert_eq!(&phi[p + 2..p + 6], &phi[2..6]);
}

#[test]
fn coupled_lags_without_a_velocity_fill_every_feature() {
    let config = UModelConfig {
        outputs: 2,
        inputs: 1,
        degree: 1,
        free_response: FreeResponse {
            rbf: None,
            linear: Some(LinearTerms {
                lags: 1,
                difference_scale: Vec::new(),
                coupled: true,
            }),
            bias: false,
        },
        horizon: umv_ident::Horizon::Uniform(1),
        input_scale: Vec::new(),
        output_scale: vec![1.0, 2.0],
        initial_parameter: 0.0,
    };
    let model = UModel::new(config).expect("valid");
    assert_eq!(model.layout().features, 4);
    let mut history = model.new_history();
    history.push(&[3.0, -1.0]);
    history.push(&[4.0, -2.0]);
    let mut phi = model.new_regressor();
    model
        .write_free_regressor(&history, &mut phi)
        .expect("sizes");
    // [y1_k, y1_{k−1}, y2_k, y2_{k−1}] scaled, for each row.
    assert_eq!(&phi[..4], &[4.0, 3.0, -1.0, -0.5]);
    assert_eq!(&phi[5..9], &phi[..4]);
}

proptest! {
    /// ŷ = Σ θΦ in physical units, the free response plus the input polynomial equals the
    /// prediction, and the Jacobian matches central finite differences of the prediction.
    #[test]
    fn prediction_free_response_and_jacobian_agree(config in config(), seed in any::<u64>()) {
        let mut rng = rng(seed);
        let mut model = UModel::new(config).expect("valid");
        let (r, n) = (model.outputs(), model.inputs());
        let len = model.parameters().len();
        model.set_parameters(&uniform(&mut rng, len, 1.0)).expect("finite");
        let mut history = model.new_history();
        for _ in 0..3 {
            history.push(&uniform(&mut rng, r, 2.0));
        }
        let u = uniform(&mut rng, n, 1.0);
        let mut phi = model.new_regressor();
        model.write_free_regressor(&history, &mut phi).expect("sizes");
        model.write_input_regressor(&u, &mut phi).expect("sizes");
        let mut y_hat = vec![0.0; r];
        model.predict(&phi, &mut y_hat).expect("sizes");
        let mut c = vec![0.0; r];
        model.free_response_scaled(&phi, &mut c).expect("sizes");
        for row in 0..r {
            let polynomial: f64 = (1..=model.layout().degree)
                .map(|j| (0..n).map(|i| model.input_coefficient(j, row, i) * u[i].powi(j as i32)).sum::<f64>())
                .sum();
            prop_assert!((c[row] + polynomial - y_hat[row]).abs() <= 1e-12 * (1.0 + y_hat[row].abs()));
        }
        let mut jacobian = vec![0.0; r * n];
        model.jacobian_scaled(&u, &mut jacobian).expect("sizes");
        let step = 1e-6;
        for i in 0..n {
            let mut plus = u.clone();
            plus[i] += step;
            let mut minus = u.clone();
            minus[i] -= step;
            let mut y_plus = vec![0.0; r];
            let mut y_minus = vec![0.0; r];
            model.write_input_regressor(&plus, &mut phi).expect("sizes");
            model.predict(&phi, &mut y_plus).expect("sizes");
            model.write_input_regressor(&minus, &mut phi).expect("sizes");
            model.predict(&phi, &mut y_minus).expect("sizes");
            for row in 0..r {
                let numeric = (y_plus[row] - y_minus[row]) / (2.0 * step);
                prop_assert!((numeric - jacobian[row * n + i]).abs() <= 1e-6 * (1.0 + numeric.abs()),
                    "∂ŷ{row}/∂u{i}: analytic {} vs numeric {numeric}", jacobian[row * n + i]);
            }
        }
    }

    /// A saved model round-trips through JSON unchanged.
    #[test]
    fn saved_model_round_trips(config in config(), seed in any::<u64>()) {
        let mut model = UModel::new(config).expect("valid");
        let len = model.parameters().len();
        model.set_parameters(&uniform(&mut rng(seed), len, 3.0)).expect("finite");
        let json = serde_json::to_string(&SavedModel::from(&model)).expect("serialise");
        let saved: SavedModel = serde_json::from_str(&json).expect("parse");
        let restored = UModel::try_from(saved).expect("valid");
        prop_assert_eq!(restored, model);
    }

    /// `reset_parameters` puts every parameter back at the configured initial value, after
    /// any change.
    #[test]
    fn reset_parameters_restores_the_initial_value(config in config(), initial in -2.0f64..2.0, seed in any::<u64>()) {
        let config = UModelConfig { initial_parameter: initial, ..config };
        let mut model = UModel::new(config).expect("valid");
        prop_assert!(model.parameters().iter().all(|&t| t == initial));
        let len = model.parameters().len();
        model.set_parameters(&uniform(&mut rng(seed), len, 3.0)).expect("finite");
        model.reset_parameters();
        prop_assert!(model.parameters().iter().all(|&t| t == initial));
    }
}

#[test]
fn paper_preset_is_the_papers_structure() {
    let config = UModelConfig::paper(3, 3, RbfConfig::paper_rov());
    let model = UModel::new(config).expect("valid");
    let layout = model.layout();
    assert_eq!(
        (layout.degree, layout.neurons, layout.features, layout.bias),
        (3, 5, 0, false)
    );
    assert_eq!(model.max_horizon(), 1);
    assert!(model.parameters().iter().all(|&t| t == 0.1));
    assert_eq!(
        model
            .config()
            .free_response
            .rbf
            .as_ref()
            .map(RbfConfig::width_or_spacing),
        Some(2.5)
    );
}

#[test]
fn a_gap_in_the_history_is_bridged_by_a_straight_line() {
    let mut history = umv_ident::OutputHistory::new(1, 4);
    history.push(&[0.0]);
    // Three samples without a measurement: the last good one is repeated …
    for _ in 0..3 {
        history.push(&[0.0]);
    }
    // … until 4.0 arrives: the gap becomes 0 → 4 in equal steps.
    history.push_bridging(&[4.0], &[0.0], 3);
    let values: Vec<f64> = (0..4).map(|lag| history.get(lag, 0)).collect();
    assert_eq!(values, [4.0, 3.0, 2.0, 1.0]);
    // A gap longer than the window leaves only interpolated entries in it.
    history.push_bridging(&[14.0], &[4.0], 9);
    let values: Vec<f64> = (0..4).map(|lag| history.get(lag, 0)).collect();
    assert_eq!(values, [14.0, 13.0, 12.0, 11.0]);
}

/// A lag beyond the depth wraps around the ring (lag mod depth) instead of panicking.
#[test]
fn a_lag_beyond_the_depth_wraps_around_the_ring() {
    let mut history = umv_ident::OutputHistory::new(1, 3);
    for y in 1..=5 {
        history.push(&[f64::from(y)]);
    }
    // Newest first: 5, 4, 3.
    for lag in 0..40 {
        assert_eq!(history.get(lag, 0), [5.0, 4.0, 3.0][lag % 3], "lag {lag}");
    }
}

/// The bridge is drawn per output: with two outputs, from (0, 10) across a gap of three
/// samples to (4, 14), each output's entries step by 1.
#[test]
fn a_gap_is_bridged_in_every_output() {
    let mut history = umv_ident::OutputHistory::new(2, 4);
    history.push(&[0.0, 10.0]);
    for _ in 0..3 {
        history.push(&[0.0, 10.0]);
    }
    history.push_bridging(&[4.0, 14.0], &[0.0, 10.0], 3);
    for output in 0..2 {
        let values: Vec<f64> = (0..4).map(|lag| history.get(lag, output)).collect();
        let base = 10.0 * output as f64;
        assert_eq!(
            values,
            [4.0, 3.0, 2.0, 1.0].map(|v| v + base),
            "output {output}"
        );
    }
}

/// A history shallower than the model's `history_depth` cannot supply its lags: the free
/// regressor refuses it (`IdentError::Dimension` naming the depth) rather than read lags
/// that the ring does not hold; one of the model's own depth is used.
#[test]
fn a_history_shallower_than_the_model_is_refused() {
    let model = UModel::new(siso_linear(2, Vec::new(), true)).expect("valid");
    let depth = model.history_depth();
    assert!(depth >= 3, "y_k and two lags: depth {depth}");
    let mut phi = model.new_regressor();
    let shallow = umv_ident::OutputHistory::new(1, depth - 1);
    let err = model
        .write_free_regressor(&shallow, &mut phi)
        .expect_err("too shallow");
    assert!(
        matches!(
            err,
            umv_ident::IdentError::Dimension {
                what: "output history depth",
                ..
            }
        ),
        "{err:?}"
    );
    let mut history = umv_ident::OutputHistory::new(1, depth);
    history.push(&[1.0]);
    model
        .write_free_regressor(&history, &mut phi)
        .expect("the model's own depth");
}
