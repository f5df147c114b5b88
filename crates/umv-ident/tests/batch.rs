//! Batch least squares recovers the true model and agrees with the online learner's limit.

use proptest::prelude::*;
use umv_ident::{
    Adaptation, IdentError, LearningRate, OnlineLearner, RobustAdaptation, UModel, fit_batch,
};

use crate::learner::replay;
use crate::support::{
    config_with_rbf_width, for_each_regressor_row, normalised_excitation, relative_distance, rng,
    simulate_truth, stable_truth,
};

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    /// From noise-free, persistently exciting data (λ_min of the normalised regressor
    /// covariance ≥ 1e-3, measured) the fit recovers θ* to 1e-8 (relative), and the online
    /// learner run over the same log ends at the same parameters.
    #[test]
    fn batch_recovers_the_truth_and_matches_the_online_limit(config in config_with_rbf_width(Some(0.25)), seed in any::<u64>()) {
        let mut rng = rng(seed);
        let model = UModel::new(config).expect("valid");
        let truth = stable_truth(&model, &mut rng);
        let (inputs, outputs) = simulate_truth(&model, &truth, 3_000, &mut rng);
        prop_assume!(normalised_excitation(&model, &inputs, &outputs) >= 1e-3);
        let fit = fit_batch(&model, &inputs, &outputs).expect("exciting log");
        let error = relative_distance(&fit.parameters, &truth);
        prop_assert!(error < 1e-8, "batch relative error {error:e} (condition {:?})", fit.condition);
        prop_assert!(fit.residual_rms.iter().all(|&rms| rms < 1e-9));
        let expected = scaled_conditions(&model, &inputs, &outputs);
        for (row, (&condition, &expected)) in fit.condition.iter().zip(&expected).enumerate() {
            prop_assert!(
                (condition - expected).abs() <= 1e-6 * expected,
                "row {}: condition {:e}, σ_max/σ_min of the scaled regressor {:e}", row, condition, expected
            );
        }

        let mut learner = OnlineLearner::new(
            model,
            Adaptation {
                learning_rate: LearningRate::Normalised { rate: 1.0, epsilon: 0.0 },
                robust: RobustAdaptation::default(),
            },
        ).expect("valid");
        for _ in 0..8 {
            learner.clear_signals();
            replay(&mut learner, &inputs, &outputs);
        }
        let gap = relative_distance(learner.model().parameters(), &fit.parameters);
        prop_assert!(gap < 1e-6, "online limit differs from the batch fit by {gap:e}");
    }
}

/// σ_max/σ_min of each row's regressor matrix (one Φ_k row per sample) with its columns
/// scaled to unit norm, by nalgebra's SVD: the condition number `fit_batch` documents.
fn scaled_conditions(model: &UModel, inputs: &[f64], outputs: &[f64]) -> Vec<f64> {
    let mut rows = vec![Vec::new(); model.outputs()];
    for_each_regressor_row(model, inputs, outputs, |row, phi| {
        rows[row].push(phi.to_vec())
    });
    rows.into_iter()
        .map(|phis| {
            let mut matrix =
                nalgebra::DMatrix::from_fn(phis.len(), model.row_len(), |k, col| phis[k][col]);
            for mut column in matrix.column_iter_mut() {
                let norm = column.norm();
                if norm > 0.0 {
                    column /= norm;
                }
            }
            let singular = matrix.singular_values();
            singular.max() / singular.min()
        })
        .collect()
}

#[test]
fn an_unexciting_log_is_refused() {
    let model = UModel::new(umv_ident::UModelConfig::paper(
        1,
        1,
        umv_ident::RbfConfig::paper_usv(),
    ))
    .expect("valid");
    let inputs = vec![0.5; 500];
    let outputs = vec![0.2; 500];
    // A constant log makes every regressor column constant: rank one, refused by its
    // singular values (not merely because some later step fails).
    let err = fit_batch(&model, &inputs, &outputs).expect_err("constant log");
    assert!(
        matches!(
            err,
            IdentError::Batch {
                reason: "the log does not excite every parameter (rank deficient)",
                ..
            }
        ),
        "{err:?}"
    );
    let err = fit_batch(&model, &inputs[..3], &outputs[..3]).expect_err("short log");
    assert!(
        matches!(
            err,
            IdentError::Batch {
                reason: "fewer samples than parameters",
                ..
            }
        ),
        "{err:?}"
    );
}

/// The rank test by its definition (`MIN_INVERSE_CONDITION`): a log is refused exactly when
/// its column-scaled regressor has σ_min ≤ 10⁻¹² σ_max. For the model y_{k+1} = θ · (y_k,
/// 1, u_k), outputs 1 + δ(−1)^k make the y column nearly the bias column (at an angle of
/// about δ: σ_max ≈ √2 and σ_min/σ_max ≈ δ/2) and inputs (−1)^⌊k/2⌋ add an independent
/// one; for δ from 0.5·10⁻¹² to 8·10⁻¹² the verdict must follow the ratio nalgebra's SVD
/// finds (a ratio within 10 % of the bound is not judged: the two SVDs round differently).
#[test]
fn a_log_is_refused_exactly_below_the_inverse_condition_bound() {
    let model = UModel::new(crate::support::siso_linear(0, Vec::new(), true)).expect("valid");
    let (mut refused, mut accepted) = (0, 0);
    for delta in [0.5e-12, 1e-12, 1.5e-12, 3e-12, 4e-12, 8e-12] {
        let outputs: Vec<f64> = (0..200)
            .map(|k| 1.0 + if k % 2 == 0 { delta } else { -delta })
            .collect();
        let inputs: Vec<f64> = (0..200)
            .map(|k| if (k / 2) % 2 == 0 { 1.0 } else { -1.0 })
            .collect();
        let ratio = 1.0 / scaled_conditions(&model, &inputs, &outputs)[0];
        let fit = fit_batch(&model, &inputs, &outputs);
        if ratio < 0.9 * umv_ident::MIN_INVERSE_CONDITION {
            refused += 1;
            assert!(
                matches!(
                    fit,
                    Err(IdentError::Batch {
                        reason: "the log does not excite every parameter (rank deficient)",
                        ..
                    })
                ),
                "δ = {delta:e}, σ_min/σ_max = {ratio:e}: {fit:?}"
            );
        } else if ratio > 1.1 * umv_ident::MIN_INVERSE_CONDITION {
            accepted += 1;
            assert!(
                fit.is_ok(),
                "δ = {delta:e}, σ_min/σ_max = {ratio:e}: {fit:?}"
            );
        }
    }
    assert!(
        refused >= 2 && accepted >= 2,
        "{refused} refused, {accepted} accepted"
    );
}

/// A log in which a regressor column is zero (here the command, never moved from 0) does
/// not excite that column's parameter: refused as rank deficient, like any other column
/// without excitation (the column scaling leaves a zero column zero).
#[test]
fn a_log_with_a_zero_column_is_refused_as_rank_deficient() {
    let model = UModel::new(crate::support::siso_linear(1, Vec::new(), true)).expect("valid");
    let outputs: Vec<f64> = (0..200).map(|k| (0.3 * f64::from(k)).sin()).collect();
    let err = fit_batch(&model, &[0.0; 200], &outputs).expect_err("u ≡ 0");
    assert!(
        matches!(
            err,
            IdentError::Batch {
                reason: "the log does not excite every parameter (rank deficient)",
                ..
            }
        ),
        "{err:?}"
    );
}

/// A log of exactly as many pairs as parameters is enough (`fit_batch` refuses only fewer):
/// made by a known U-model (y_k, y_{k−1}, a bias and u_k: P = 4) from chosen inputs, its P
/// pairs determine θ*, which the fit reproduces; one pair fewer is refused, naming both
/// counts.
#[test]
fn a_log_of_exactly_as_many_pairs_as_parameters_is_fitted_exactly() {
    let mut truth = UModel::new(crate::support::siso_linear(1, Vec::new(), true)).expect("valid");
    let theta = [0.5, -0.2, 0.3, 1.5];
    truth.set_parameters(&theta).expect("finite");
    let p = truth.row_len();
    assert_eq!(p, theta.len());
    let inputs = [0.7, -1.1, 0.4, 2.0, -0.3];
    let mut outputs = vec![0.2];
    let (mut history, mut phi) = (truth.new_history(), truth.new_regressor());
    for k in 0..p {
        history.push(&outputs[k..=k]);
        truth
            .write_free_regressor(&history, &mut phi)
            .expect("sizes");
        truth
            .write_input_regressor(&inputs[k..=k], &mut phi)
            .expect("sizes");
        let mut y = [0.0];
        truth.predict(&phi, &mut y).expect("sizes");
        outputs.push(y[0]);
    }
    let fit = fit_batch(&truth, &inputs, &outputs).expect("P pairs");
    assert_eq!(fit.samples, p);
    for (fitted, exact) in fit.parameters.iter().zip(&theta) {
        assert!((fitted - exact).abs() < 1e-9, "{:?}", fit.parameters);
    }
    let err = fit_batch(&truth, &inputs[..p], &outputs[..p]).expect_err("P − 1 pairs");
    assert!(
        matches!(
            err,
            IdentError::Batch {
                reason: "fewer samples than parameters",
                samples: 3,
                parameters: 4,
            }
        ),
        "{err:?}"
    );
}
