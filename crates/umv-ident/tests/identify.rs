//! Identification from a noisy log: the fit recovers a known U-model within the noise's
//! standard errors, its held-out prediction error is the noise level, and the ARX baseline
//! agrees with the U-model where their regressors span the same space.

use nalgebra::DMatrix;
use umv_ident::{
    ArxFit, ArxOrders, FreeResponse, Horizon, IdentError, LinearTerms, RbfConfig, UModel,
    UModelConfig, fit_arx, fit_batch, identify, prediction_rms,
};

use crate::support::{
    for_each_regressor_row, rng, simulate_noisy_truth, simulate_truth, stable_truth, uniform,
};

/// Amplitude of the uniform equation error; its standard deviation is this / √3.
const NOISE: f64 = 0.05;

/// Two outputs, two inputs, N = 2, three RBF neurons, one lag of each row's own output, a
/// bias and a horizon per row: 10 parameters per row.
fn nonlinear_config() -> UModelConfig {
    UModelConfig {
        outputs: 2,
        inputs: 2,
        degree: 2,
        free_response: FreeResponse {
            rbf: Some(RbfConfig {
                centres: vec![-0.5, 0.0, 0.5],
                width: Some(0.5),
                lag: 0,
            }),
            linear: Some(LinearTerms {
                lags: 1,
                difference_scale: Vec::new(),
                coupled: false,
            }),
            bias: true,
        },
        horizon: Horizon::PerRow(vec![1, 3]),
        input_scale: Vec::new(),
        output_scale: Vec::new(),
        initial_parameter: 0.0,
    }
}

/// The least-squares standard error σ √[(ΦᵀΦ)⁻¹]_jj of every parameter of every row, for an
/// equation error of standard deviation `sigma` (the textbook covariance σ²(ΦᵀΦ)⁻¹ of the
/// estimate, computed directly from the regressors of the log).
fn standard_errors(model: &UModel, inputs: &[f64], outputs: &[f64], sigma: f64) -> Vec<f64> {
    let p = model.row_len();
    let mut gram = vec![DMatrix::<f64>::zeros(p, p); model.outputs()];
    for_each_regressor_row(model, inputs, outputs, |row, phi| {
        let v = nalgebra::DVector::from_column_slice(phi);
        gram[row] += &v * v.transpose();
    });
    gram.into_iter()
        .flat_map(|g| {
            let inverse = g.try_inverse().expect("an exciting log");
            (0..p)
                .map(|j| sigma * inverse[(j, j)].sqrt())
                .collect::<Vec<_>>()
        })
        .collect()
}

#[test]
fn the_fit_recovers_a_known_model_within_five_standard_errors() {
    let sigma = NOISE / 3f64.sqrt();
    for seed in 0..4 {
        let mut rng = rng(seed);
        let model = UModel::new(nonlinear_config()).expect("valid");
        let truth = stable_truth(&model, &mut rng);
        let (inputs, outputs) = simulate_noisy_truth(&model, &truth, 4_000, NOISE, &mut rng);
        let fit = fit_batch(&model, &inputs, &outputs).expect("an exciting log");
        let errors = standard_errors(&model, &inputs, &outputs, sigma);
        for (j, ((fitted, true_value), se)) in
            fit.parameters.iter().zip(&truth).zip(&errors).enumerate()
        {
            assert!(
                (fitted - true_value).abs() <= 5.0 * se,
                "seed {seed}, θ[{j}]: fitted {fitted}, true {true_value}, standard error {se:e}"
            );
        }
        // The model is exact: what is left is the noise (±5 % on 4 000 samples, where the
        // sample RMS of the noise itself varies by about 1 %).
        for rms in &fit.residual_rms {
            assert!(
                (rms / sigma - 1.0).abs() < 0.05,
                "seed {seed}: residual RMS {rms} against the noise's {sigma}"
            );
        }
    }
}

#[test]
fn the_held_out_error_of_an_exact_structure_is_the_noise_level() {
    let sigma = NOISE / 3f64.sqrt();
    let mut rng = rng(11);
    let model = UModel::new(nonlinear_config()).expect("valid");
    let truth = stable_truth(&model, &mut rng);
    let (inputs, outputs) = simulate_noisy_truth(&model, &truth, 4_000, NOISE, &mut rng);
    let result = identify(&model, &inputs, &outputs, 0.25).expect("an exciting log");
    assert_eq!((result.training_rows, result.held_out_rows), (3_000, 1_000));
    // No predictor of y_{k+H} from data up to k can beat the independent error of y_{k+H};
    // the exact structure fitted on 3 000 rows adds only its parameter error (p/N ≈ 0.3 %).
    for rms in &result.prediction_rms {
        assert!(
            (rms / sigma - 1.0).abs() < 0.1,
            "held-out RMS {rms} against the noise's {sigma}"
        );
    }
    // The ARX baseline lacks the u² and RBF terms of the truth: it cannot do better than the
    // noise either, and here does worse.
    for (arx, umodel) in result.arx_prediction_rms.iter().zip(&result.prediction_rms) {
        assert!(arx > umodel, "ARX {arx} against the U-model's {umodel}");
    }
}

/// A linear U-model whose regressor spans what the ARX baseline of its orders reads:
/// every output's y_k and y_{k−1} (as lags, or as y_k and a velocity), u_k and a bias
/// (more lags: more of the outputs' past).
fn arx_like(velocity: bool) -> UModelConfig {
    UModelConfig {
        outputs: 2,
        inputs: 2,
        degree: 1,
        free_response: FreeResponse {
            rbf: None,
            linear: Some(LinearTerms {
                lags: usize::from(!velocity),
                difference_scale: if velocity {
                    vec![0.01, 0.02]
                } else {
                    Vec::new()
                },
                coupled: true,
            }),
            bias: true,
        },
        horizon: Horizon::PerRow(vec![2, 5]),
        input_scale: vec![2.0, 0.5],
        output_scale: vec![0.3, 3.0],
        initial_parameter: 0.0,
    }
}

#[test]
fn the_arx_baseline_matches_a_u_model_of_the_same_span() {
    let mut rng = rng(3);
    let truth_model = UModel::new(nonlinear_config()).expect("valid");
    let truth = stable_truth(&truth_model, &mut rng);
    let (inputs, outputs) = simulate_noisy_truth(&truth_model, &truth, 3_000, NOISE, &mut rng);
    // n_a = 1 (y_{k−1} as a lag, or through a velocity) and n_a = 2 (two lags).
    let mut two_lags = arx_like(false);
    if let Some(linear) = &mut two_lags.free_response.linear {
        linear.lags = 2;
    }
    for (label, config, lags) in [
        ("one lag", arx_like(false), 1),
        ("velocity", arx_like(true), 1),
        ("two lags", two_lags, 2),
    ] {
        let model = UModel::new(config).expect("valid");
        let orders = ArxOrders::of(&model);
        assert_eq!(orders.output_lags, lags, "{label}");
        // r (n_a + 1) + n + 1 coefficients per row: the U-model's row of the same span.
        assert_eq!(orders.regressor_len(), model.row_len(), "{label}");
        let result = identify(&model, &inputs, &outputs, 0.3).expect("an exciting log");
        // Two independent implementations (OutputHistory and scaled columns against raw
        // lags) of the same least-squares problem.
        for (arx, umodel) in result.arx_prediction_rms.iter().zip(&result.prediction_rms) {
            assert!(
                (arx / umodel - 1.0).abs() < 1e-8,
                "{label}: ARX {arx}, U-model {umodel}"
            );
        }
    }
}

/// Where the truth is itself linear in what the ARX baseline reads (a U-model of its span),
/// the baseline fitted on the first 3 000 rows predicts the last 1 000 at the noise level,
/// and so does the truth itself: one RMS per output, each within 10 % of the noise's
/// standard deviation.
#[test]
fn the_arx_baseline_of_a_linear_truth_and_the_truth_score_the_noise_level() {
    let sigma = NOISE / 3f64.sqrt();
    let mut rng = rng(7);
    let model = UModel::new(arx_like(false)).expect("valid");
    let truth = stable_truth(&model, &mut rng);
    let (inputs, outputs) = simulate_noisy_truth(&model, &truth, 4_000, NOISE, &mut rng);
    let (r, n) = (model.outputs(), model.inputs());
    let arx = fit_arx(
        &ArxOrders::of(&model),
        &inputs[..3_000 * n],
        &outputs[..3_000 * r],
    )
    .expect("an exciting log");
    let rms = arx
        .prediction_rms(&inputs, &outputs, 3_000)
        .expect("a held-out part");
    let mut true_model = model.clone();
    true_model.set_parameters(&truth).expect("finite");
    let true_rms = prediction_rms(&true_model, &inputs, &outputs, 3_000).expect("a held-out part");
    assert_eq!((rms.len(), true_rms.len()), (r, r));
    for value in rms.iter().chain(&true_rms) {
        assert!(
            (value / sigma - 1.0).abs() < 0.1,
            "held-out RMS {value} against the noise's {sigma}"
        );
    }
}

/// A predictor of constants scores the RMS of the logged outputs about them, per output and
/// in the output's units: a U-model whose only non-zero parameters are its biases b_ρ (it
/// predicts b_ρ s_ρ, with output scales s = (2, 0.5)) and an ARX model whose only non-zero
/// coefficients are its constants c_ρ, scored on a random log of 600 rows from sample 200,
/// against the RMS of y_{k+H_ρ,ρ} minus the constant over k = 200, …, T − 1 − max H,
/// computed directly from the log.
#[test]
fn a_constant_predictor_scores_the_rms_of_the_outputs_about_it() {
    let mut config = nonlinear_config();
    config.output_scale = vec![2.0, 0.5];
    let mut model = UModel::new(config).expect("valid");
    let (r, n, p) = (model.outputs(), model.inputs(), model.row_len());
    let (length, start) = (600, 200);
    let mut rng = rng(13);
    let inputs = uniform(&mut rng, length * n, 1.0);
    let outputs = uniform(&mut rng, length * r, 1.0);
    let horizons: Vec<usize> = (0..r).map(|row| model.horizon(row)).collect();
    let end = length - model.max_horizon();
    let direct = |constant: &[f64]| -> Vec<f64> {
        (0..r)
            .map(|row| {
                let sum: f64 = (start..end)
                    .map(|k| (outputs[(k + horizons[row]) * r + row] - constant[row]).powi(2))
                    .sum();
                (sum / (end - start) as f64).sqrt()
            })
            .collect()
    };
    let close = |got: &[f64], expected: &[f64], what: &str| {
        assert_eq!(got.len(), expected.len(), "{what}: one RMS per output");
        for (g, e) in got.iter().zip(expected) {
            assert!((g / e - 1.0).abs() < 1e-12, "{what}: {g} against {e}");
        }
    };

    let bias = [0.3, -0.4];
    let layout = model.layout();
    let mut theta = vec![0.0; r * p];
    for (row, b) in bias.iter().enumerate() {
        theta[row * p + layout.neurons + layout.features] = *b;
    }
    model.set_parameters(&theta).expect("finite");
    let scaled: Vec<f64> = bias
        .iter()
        .zip(model.output_scale())
        .map(|(b, s)| b * s)
        .collect();
    close(
        &prediction_rms(&model, &inputs, &outputs, start).expect("a scored part"),
        &direct(&scaled),
        "U-model",
    );

    let orders = ArxOrders::of(&model);
    let q = orders.regressor_len();
    let constants = [0.25, -0.1];
    let mut coefficients = vec![0.0; r * q];
    for (row, c) in constants.iter().enumerate() {
        coefficients[row * q + q - 1] = *c;
    }
    let arx = ArxFit {
        orders,
        coefficients,
        samples: 0,
    };
    close(
        &arx.prediction_rms(&inputs, &outputs, start)
            .expect("a scored part"),
        &direct(&constants),
        "ARX",
    );
}

/// The ARX fit needs as many (regressor, target) pairs as coefficients: with q = 7 per row
/// (two outputs with one lag each, two inputs, a constant) and a longest horizon of 5, a
/// random log of 11 rows (6 pairs) is refused, and one of 12 rows (7 pairs) is fitted
/// exactly: a square, non-singular least-squares problem, so the fit predicts its own
/// targets to round-off.
#[test]
fn an_arx_fit_needs_as_many_pairs_as_coefficients() {
    let model = UModel::new(arx_like(false)).expect("valid");
    let orders = ArxOrders::of(&model);
    let (r, n, q) = (orders.outputs, orders.inputs, orders.regressor_len());
    assert_eq!(q, 7);
    let mut rng = rng(17);
    let inputs = uniform(&mut rng, 12 * n, 1.0);
    let outputs = uniform(&mut rng, 12 * r, 1.0);
    let err = fit_arx(&orders, &inputs[..11 * n], &outputs[..11 * r]).expect_err("6 pairs");
    assert!(
        matches!(
            err,
            IdentError::Batch {
                samples: 6,
                parameters: 7,
                ..
            }
        ),
        "{err:?}"
    );
    let fit = fit_arx(&orders, &inputs, &outputs).expect("7 pairs");
    assert_eq!(fit.samples, 7);
    for rms in fit.prediction_rms(&inputs, &outputs, 0).expect("7 pairs") {
        assert!(rms < 1e-10, "{rms}");
    }
}

#[test]
fn identification_refuses_a_bad_split_and_an_unexciting_log() {
    let model = UModel::new(arx_like(false)).expect("valid");
    let mut rng = rng(5);
    let (inputs, outputs) =
        simulate_noisy_truth(&model, &model.new_regressor(), 200, NOISE, &mut rng);
    for fraction in [0.0, 1.0, f64::NAN, -0.5] {
        let err = identify(&model, &inputs, &outputs, fraction).expect_err("a bad fraction");
        assert!(
            matches!(
                err,
                IdentError::OutOfRange {
                    what: "held_out_fraction",
                    ..
                }
            ),
            "{fraction}: {err:?}"
        );
    }
    // 200 rows with 1 % held out: two rows, fewer than the horizon of 5.
    let err = identify(&model, &inputs, &outputs, 0.01).expect_err("nothing to score");
    assert!(err.to_string().contains("no prediction to score"), "{err}");
    let constant = vec![0.5; inputs.len()];
    let orders = ArxOrders::of(&model);
    let err = fit_arx(&orders, &constant, &outputs).expect_err("constant inputs");
    assert!(err.to_string().contains("does not excite"), "{err}");
    // The rank test is relative, so its verdicts do not depend on the units of the log:
    // inputs that vary by 10⁻¹⁴ around 0.5 (collinear with the bias to round-off) are
    // refused, the exciting ones accepted, in any units.
    let nearly_constant: Vec<f64> = inputs.iter().map(|v| 0.5 + 1e-14 * v).collect();
    for units in [1.0, 1e-6, 1e6] {
        let scaled = |signal: &[f64]| signal.iter().map(|v| v * units).collect::<Vec<f64>>();
        let err = fit_arx(&orders, &scaled(&nearly_constant), &scaled(&outputs))
            .expect_err("inputs collinear with the bias");
        assert!(
            err.to_string().contains("does not excite"),
            "{units}: {err}"
        );
        assert!(
            fit_arx(&orders, &scaled(&inputs), &scaled(&outputs)).is_ok(),
            "{units}"
        );
    }
    // Orders without outputs, inputs or one horizon of at least 1 per output.
    for bad in [
        ArxOrders {
            outputs: 0,
            horizons: Vec::new(),
            ..orders.clone()
        },
        ArxOrders {
            inputs: 0,
            ..orders.clone()
        },
        ArxOrders {
            horizons: vec![2],
            ..orders.clone()
        },
        ArxOrders {
            horizons: vec![2, 0],
            ..orders.clone()
        },
    ] {
        assert!(
            matches!(
                fit_arx(&bad, &inputs, &outputs),
                Err(IdentError::Invalid { what: "arx", .. })
            ),
            "{bad:?}"
        );
    }
}

/// The prediction RMS of a model that is the truth but for its constant term: on a
/// noise-free log of an ARX-like U-model (output scales 0.3 and 3), raising row ρ's bias by
/// δ_ρ (scaled units) moves every prediction by δ_ρ s_ρ, so the RMS is |δ_ρ| s_ρ: 0.03 and
/// 0.6 for δ = (0.1, −0.2), from any start. The ARX fit of the same log is exact (its
/// regressor spans the truth's), and shifting its constant c_ρ by the same amount in output
/// units gives the same RMS.
#[test]
fn the_prediction_rms_of_a_shifted_bias_is_the_shift() {
    let model = UModel::new(arx_like(false)).expect("valid");
    let truth = stable_truth(&model, &mut rng(5));
    let (inputs, outputs) = simulate_truth(&model, &truth, 400, &mut rng(6));
    let layout = model.layout();
    let bias = layout.neurons + layout.features;
    let shift = [0.1, -0.2];
    let expected = [0.03, 0.6];
    let mut shifted = truth.clone();
    for (row, delta) in shift.iter().enumerate() {
        shifted[row * layout.row_len() + bias] += delta;
    }
    let mut exact = model.clone();
    exact.set_parameters(&truth).expect("finite");
    let mut biased = model.clone();
    biased.set_parameters(&shifted).expect("finite");
    let mut arx = fit_arx(&ArxOrders::of(&model), &inputs, &outputs).expect("an exciting log");
    let q = arx.orders.regressor_len();
    let arx_exact = arx.clone();
    for (row, theta) in arx.coefficients.chunks_exact_mut(q).enumerate() {
        theta[q - 1] += if row == 0 { 0.03 } else { -0.6 };
    }
    for start in [0, 250] {
        let zero = prediction_rms(&exact, &inputs, &outputs, start).expect("a long log");
        let arx_zero = arx_exact
            .prediction_rms(&inputs, &outputs, start)
            .expect("a long log");
        let rms = prediction_rms(&biased, &inputs, &outputs, start).expect("a long log");
        let arx_rms = arx
            .prediction_rms(&inputs, &outputs, start)
            .expect("a long log");
        for values in [&zero, &arx_zero, &rms, &arx_rms] {
            assert_eq!(values.len(), 2, "start {start}: one RMS per output");
        }
        for row in 0..2 {
            assert!(
                zero[row] < 1e-12 && arx_zero[row] < 1e-9,
                "start {start}, row {row}"
            );
            assert!(
                (rms[row] - expected[row]).abs() < 1e-12,
                "start {start}: {rms:?}"
            );
            assert!(
                (arx_rms[row] - expected[row]).abs() < 1e-9,
                "start {start}: {arx_rms:?}"
            );
        }
    }
}

/// ARX orders without an output or without an input are refused by name, before the log is
/// read.
#[test]
fn arx_orders_need_an_output_and_an_input() {
    for (outputs, inputs) in [(0, 1), (1, 0), (0, 0)] {
        let orders = ArxOrders {
            outputs,
            inputs,
            output_lags: 0,
            horizons: vec![1; outputs],
        };
        let err = fit_arx(&orders, &[0.0; 8], &[0.0; 8]).expect_err("no output or input");
        assert!(
            matches!(
                err,
                IdentError::Invalid {
                    what: "arx",
                    reason: "needs at least one output and one input"
                }
            ),
            "r = {outputs}, n = {inputs}: {err:?}"
        );
    }
}
