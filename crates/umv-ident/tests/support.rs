//! Random U-models and data for the tests.

use proptest::prelude::*;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use umv_ident::{FreeResponse, Horizon, LinearTerms, RbfConfig, UModel, UModelConfig};

/// One output, one input, degree 1, H = 1, unit scales, θ₀ = 0.1: the free response is
/// y_k and `lags` past outputs, a velocity feature per entry of `difference_scale` (empty:
/// none), and a bias if `bias` — the small model the hand-checked tests read entries of.
pub fn siso_linear(lags: usize, difference_scale: Vec<f64>, bias: bool) -> UModelConfig {
    UModelConfig {
        outputs: 1,
        inputs: 1,
        degree: 1,
        free_response: FreeResponse {
            rbf: None,
            linear: Some(LinearTerms {
                lags,
                difference_scale,
                coupled: false,
            }),
            bias,
        },
        horizon: Horizon::Uniform(1),
        input_scale: Vec::new(),
        output_scale: Vec::new(),
        initial_parameter: 0.1,
    }
}

/// A random but valid model structure: r, n ≤ 3, N ≤ 3, RBF with 0–5 neurons (centres 0.5
/// apart around 0, where the simulated outputs live; width the spacing), optional linear
/// term (with lags or velocity) and bias, horizon 1–3 for every row or per row.
pub fn config() -> impl Strategy<Value = UModelConfig> {
    config_with_rbf_width(None)
}

/// [`config`] with a given RBF width (`None`: the centre spacing). Overlapping Gaussians
/// make nearly collinear regressor columns, which LMS learns slowly; the convergence tests
/// use narrower ones so that the regressor is persistently exciting in every direction.
pub fn config_with_rbf_width(width: Option<f64>) -> impl Strategy<Value = UModelConfig> {
    (
        1usize..=3,
        1usize..=3,
        1usize..=3,
        0usize..=5,
        any::<bool>(),
        0usize..=2,
        any::<bool>(),
        any::<bool>(),
        prop::collection::vec(1usize..=3, 3),
        any::<bool>(),
    )
        .prop_map(
            move |(
                outputs,
                inputs,
                degree,
                neurons,
                linear,
                lags,
                velocity,
                bias,
                horizons,
                per_row,
            )| {
                let rbf = (neurons > 0).then(|| RbfConfig {
                    centres: (0..neurons)
                        .map(|m| (m as f64 - (neurons - 1) as f64 / 2.0) * 0.5)
                        .collect(),
                    width,
                    lag: 0,
                });
                let linear = linear.then(|| LinearTerms {
                    lags,
                    difference_scale: if velocity && lags == 0 {
                        vec![1.0; outputs]
                    } else {
                        Vec::new()
                    },
                    coupled: false,
                });
                UModelConfig {
                    outputs,
                    inputs,
                    degree,
                    free_response: FreeResponse { rbf, linear, bias },
                    horizon: if per_row {
                        Horizon::PerRow(horizons[..outputs].to_vec())
                    } else {
                        Horizon::Uniform(horizons[0])
                    },
                    input_scale: Vec::new(),
                    output_scale: Vec::new(),
                    initial_parameter: 0.1,
                }
            },
        )
}

/// Uniform values in [−scale, scale].
pub fn uniform(rng: &mut ChaCha8Rng, len: usize, scale: f64) -> Vec<f64> {
    (0..len).map(|_| rng.random_range(-scale..=scale)).collect()
}

/// A seeded generator.
pub fn rng(seed: u64) -> ChaCha8Rng {
    ChaCha8Rng::seed_from_u64(seed)
}

/// A stable, well-excited random true parameter vector for `model`'s structure: RBF and
/// higher input coefficients in [−0.5, 0.5], first-power input coefficients of magnitude
/// 0.5–1 (so the outputs move with the random inputs and every regressor column is excited),
/// linear free-response coefficients small enough that the
/// simulated model stays bounded (their absolute sum below 0.3, so the sum of the absolute
/// coefficients on past outputs, a velocity counting twice, stays below 0.6).
pub fn stable_truth(model: &UModel, rng: &mut ChaCha8Rng) -> Vec<f64> {
    let layout = model.layout();
    let mut theta = uniform(rng, layout.len(), 0.5);
    let p = layout.row_len();
    for row in theta.chunks_exact_mut(p) {
        let linear = &mut row[layout.neurons..layout.neurons + layout.features];
        let bound = 0.3 / linear.len().max(1) as f64;
        for a in linear {
            *a *= bound / 0.5;
        }
        let first = layout.input_power_index(1, 0);
        for b in &mut row[first..first + layout.inputs] {
            *b = b.signum() * (0.5 + b.abs());
        }
    }
    theta
}

/// Simulates the true model y_{k+H_ρ,ρ} = θ*_ρ Φ_k (noise-free) under random inputs in
/// [−1, 1]: returns (inputs T×n, outputs T×r) as `fit_batch` takes them.
pub fn simulate_truth(
    model: &UModel,
    truth: &[f64],
    length: usize,
    rng: &mut ChaCha8Rng,
) -> (Vec<f64>, Vec<f64>) {
    simulate_noisy_truth(model, truth, length, 0.0, rng)
}

/// [`simulate_truth`] with an equation error: y_{k+H_ρ,ρ} = θ*_ρ Φ_k + e, e uniform in
/// [−`noise`, `noise`] and independent per sample and output (standard deviation
/// `noise`/√3), so the regressor Φ_k (built from y_k and older) is independent of the error
/// of its target and least squares is unbiased.
pub fn simulate_noisy_truth(
    model: &UModel,
    truth: &[f64],
    length: usize,
    noise: f64,
    rng: &mut ChaCha8Rng,
) -> (Vec<f64>, Vec<f64>) {
    let (r, n) = (model.outputs(), model.inputs());
    let mut true_model = model.clone();
    true_model.set_parameters(truth).expect("valid truth");
    let inputs = uniform(rng, length * n, 1.0);
    let mut outputs = uniform(rng, length * r, 1.0);
    let mut history = model.new_history();
    let mut phi = model.new_regressor();
    let mut y = vec![0.0; r];
    for k in 0..length {
        history.push(&outputs[k * r..(k + 1) * r]);
        true_model
            .write_free_regressor(&history, &mut phi)
            .expect("sizes");
        true_model
            .write_input_regressor(&inputs[k * n..(k + 1) * n], &mut phi)
            .expect("sizes");
        true_model.predict(&phi, &mut y).expect("sizes");
        for (row, &value) in y.iter().enumerate() {
            let later = k + model.horizon(row);
            if later < length {
                // No draw without noise: the noise-free logs stay those of earlier seeds.
                let error = if noise > 0.0 {
                    noise * rng.random_range(-1.0..=1.0)
                } else {
                    0.0
                };
                outputs[later * r + row] = value + error;
            }
        }
    }
    (inputs, outputs)
}

/// ‖a − b‖ / max(‖b‖, 1e-300).
pub fn relative_distance(a: &[f64], b: &[f64]) -> f64 {
    let diff: f64 = a.iter().zip(b).map(|(x, y)| (x - y).powi(2)).sum();
    let norm: f64 = b.iter().map(|y| y * y).sum();
    (diff / norm.max(1e-300)).sqrt()
}

/// Walks a log as the learner reads it (`inputs` n and `outputs` r per sample): for every
/// sample k whose target at the longest horizon is in the log, builds `model`'s regressor
/// Φ_k (outputs up to k, inputs at k) and calls `visit` with each output row and its slice
/// of Φ_k. Returns the number of samples walked.
pub fn for_each_regressor_row(
    model: &UModel,
    inputs: &[f64],
    outputs: &[f64],
    mut visit: impl FnMut(usize, &[f64]),
) -> usize {
    let (r, n, p) = (model.outputs(), model.inputs(), model.row_len());
    let samples = inputs.len() / n - model.max_horizon();
    let mut history = model.new_history();
    let mut phi = model.new_regressor();
    for k in 0..samples {
        history.push(&outputs[k * r..(k + 1) * r]);
        model
            .write_free_regressor(&history, &mut phi)
            .expect("sizes");
        model
            .write_input_regressor(&inputs[k * n..(k + 1) * n], &mut phi)
            .expect("sizes");
        for row in 0..r {
            visit(row, &phi[row * p..(row + 1) * p]);
        }
    }
    samples
}

/// Smallest eigenvalue of the normalised regressor covariance
/// R = (1/T) Σ_k Φ_k Φ_kᵀ / ‖Φ_k‖², minimised over the rows: the excitation level that sets
/// how fast noise-free nLMS with μ̄ = 1 converges (about (1 − λ_min) per step in the slowest
/// direction).
pub fn normalised_excitation(model: &UModel, inputs: &[f64], outputs: &[f64]) -> f64 {
    let p = model.row_len();
    let mut sums = vec![nalgebra::DMatrix::<f64>::zeros(p, p); model.outputs()];
    let samples = for_each_regressor_row(model, inputs, outputs, |row, phi| {
        let v = nalgebra::DVector::from_column_slice(phi);
        sums[row] += &v * v.transpose() / v.norm_squared();
    });
    sums.into_iter()
        .map(|sum| (sum / samples as f64).symmetric_eigenvalues().min())
        .fold(f64::INFINITY, f64::min)
}
