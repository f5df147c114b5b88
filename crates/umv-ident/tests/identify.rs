//! Identification from a noisy log: the fit recovers a known U-model within the noise's
//! standard errors, its held-out prediction error is the noise level, and the ARX baseline
//! agrees with the U-model where their regressors span the same space.

use nalgebra::DMatrix;
use umv_ident::{
    ArxFit, ArxOrders, FreeResponse, Horizon, IdentError, LinearTerms, RbfConfig, UModel,
    UModelConfig, fit_arx, fit_batch, identify, prediction_rms,
};

use crate::support::{for_each_regressor_row, rng, simulate_noisy_truth, stable_truth};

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
/// every output's y_k and y_{k−1} (as lags, or as y_k and a velocity), u_k and a bias.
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
    for velocity in [false, true] {
        let model = UModel::new(arx_like(velocity)).expect("valid");
        assert_eq!(ArxOrders::of(&model).output_lags, 1);
        let result = identify(&model, &inputs, &outputs, 0.3).expect("an exciting log");
        // Two independent implementations (OutputHistory and scaled columns against raw
        // lags) of the same least-squares problem.
        for (arx, umodel) in result.arx_prediction_rms.iter().zip(&result.prediction_rms) {
            assert!(
                (arx / umodel - 1.0).abs() < 1e-8,
                "velocity {velocity}: ARX {arx}, U-model {umodel}"
            );
        }
    }
}

/// `prediction_rms` (of a U-model and of an ARX fit) is the root-mean-square error of the
/// predictions against the logged y_{k+H_ρ,ρ}: for a model that predicts a constant c_ρ per
/// row (every parameter 0 but the bias), √(mean (y_{k+H_ρ,ρ} − c_ρ)²) over k = start …
/// T − 1 − max H, computed here from the log alone.
#[test]
fn the_prediction_rms_of_a_constant_predictor_is_the_log_deviation_from_it() {
    let mut rng = rng(7);
    let truth_model = UModel::new(nonlinear_config()).expect("valid");
    let truth = stable_truth(&truth_model, &mut rng);
    let (inputs, outputs) = simulate_noisy_truth(&truth_model, &truth, 300, NOISE, &mut rng);
    let model = UModel::new(arx_like(false)).expect("valid");
    let (r, start, horizons, constants) = (2, 120, [2, 5], [0.4, -2.5]);
    // The last pair is (Φ_{T−1−max H}, y_{T−1}) for the longest horizon.
    let end = outputs.len() / r - 5;
    let expected: Vec<f64> = (0..r)
        .map(|row| {
            let squares: f64 = (start..end)
                .map(|k| (outputs[(k + horizons[row]) * r + row] - constants[row]).powi(2))
                .sum();
            (squares / (end - start) as f64).sqrt()
        })
        .collect();

    let layout = model.layout();
    let mut theta = vec![0.0; layout.len()];
    for row in 0..r {
        // The bias is the last free entry; predictions are scaled by the output scale.
        theta[row * layout.row_len() + layout.free_len() - 1] =
            constants[row] / model.output_scale()[row];
    }
    let mut constant = model.clone();
    constant.set_parameters(&theta).expect("finite");
    let umodel = prediction_rms(&constant, &inputs, &outputs, start).expect("a long log");

    let orders = ArxOrders::of(&model);
    let q = orders.regressor_len();
    let mut coefficients = vec![0.0; r * q];
    for row in 0..r {
        coefficients[row * q + q - 1] = constants[row];
    }
    let arx = ArxFit {
        orders,
        coefficients,
        samples: end,
    }
    .prediction_rms(&inputs, &outputs, start)
    .expect("a long log");

    for (name, rms) in [("U-model", umodel), ("ARX", arx)] {
        assert_eq!(rms.len(), r, "{name}");
        for (row, (got, want)) in rms.iter().zip(&expected).enumerate() {
            assert!(
                (got / want - 1.0).abs() < 1e-12,
                "{name} row {row}: {got} against {want}"
            );
        }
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
}
