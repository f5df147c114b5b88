//! Online identification: convergence on noise-free data from a true U-model (through the
//! horizon ring), the robust modifications, and dropouts.

use proptest::prelude::*;
use umv_ident::{
    Adaptation, FreeResponse, LearningRate, MAX_DIM, Nlms, OnlineLearner, RobustAdaptation, UModel,
    UModelConfig, UpdateReport,
};

use crate::support::{
    config, config_with_rbf_width, normalised_excitation, relative_distance, rng, simulate_truth,
    siso_linear, stable_truth, uniform,
};

/// Runs `learner` over a logged sequence as the controller would: observe y_k, commit u_k.
pub fn replay(learner: &mut OnlineLearner, inputs: &[f64], outputs: &[f64]) {
    let (r, n) = (learner.model().outputs(), learner.model().inputs());
    for (u, y) in inputs.chunks_exact(n).zip(outputs.chunks_exact(r)) {
        learner.observe(y).expect("finite data");
        learner.commit(u).expect("finite input");
    }
}

fn normalised(rate: f64) -> Adaptation {
    Adaptation {
        learning_rate: LearningRate::Normalised { rate, epsilon: 0.0 },
        robust: RobustAdaptation::default(),
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    /// Noise-free data from a random true U-model under random inputs drive the relative
    /// parameter error below 1e-6 with μ̄ = 1, for every horizon H = 1..3, uniform or per row
    /// (the ring pairs row ρ of Φ_k with y_{k+H_ρ}, or this would not converge), whenever the data are persistently exciting:
    /// the normalised regressor covariance has λ_min ≥ 1e-3 (measured; about one draw in
    /// twenty is not, e.g. when the outputs rarely visit an RBF centre, and is skipped).
    #[test]
    fn online_nlms_converges_to_the_true_model(config in config_with_rbf_width(Some(0.25)), seed in any::<u64>()) {
        let mut rng = rng(seed);
        let model = UModel::new(config).expect("valid");
        let truth = stable_truth(&model, &mut rng);
        let (inputs, outputs) = simulate_truth(&model, &truth, 20_000, &mut rng);
        prop_assume!(normalised_excitation(&model, &inputs, &outputs) >= 1e-3);
        let mut learner = OnlineLearner::new(model, normalised(1.0)).expect("valid");
        replay(&mut learner, &inputs, &outputs);
        let error = relative_distance(learner.model().parameters(), &truth);
        prop_assert!(error < 1e-6, "relative parameter error {error:e}");
    }
}

#[test]
fn the_horizon_ring_pairs_phi_k_with_y_k_plus_h() {
    let mut config = UModelConfig::paper(1, 1, umv_ident::RbfConfig::paper_usv());
    config.horizon = umv_ident::Horizon::Uniform(2);
    let model = UModel::new(config).expect("valid");
    let mut learner = OnlineLearner::new(model, normalised(0.5)).expect("valid");
    let mut phis = Vec::new();
    for (k, y) in [0.1, 0.2, 0.3, 0.4].into_iter().enumerate() {
        let theta = learner.model().parameters().to_vec();
        let output_scale = learner.model().output_scale()[0];
        let observation = learner.observe(&[y]).expect("finite");
        if k < 2 {
            assert!(observation.prediction[0].is_none() && observation.update.is_none());
        } else {
            // The prediction is θ·Φ_{k−2} with θ before this update (the regressor
            // committed two samples ago), and the error is y_k minus it.
            let phi: &Vec<f64> = &phis[k - 2];
            assert_eq!(phi.len(), theta.len(), "one row: Φ as long as θ");
            let expected = output_scale * theta.iter().zip(phi).map(|(t, f)| t * f).sum::<f64>();
            let report = observation.update.expect("updated");
            let before = report.prediction[0];
            assert!(
                (before - expected).abs() <= 1e-12 * (1.0 + expected.abs()),
                "k = {k}: predicted {before}, θ·Φ_(k−2) = {expected}"
            );
            assert!((report.error[0] - (y - before)).abs() < 1e-15);
            assert!(phi.iter().all(|v| v.is_finite()));
        }
        learner.commit(&[0.5 * k as f64]).expect("finite");
        phis.push(learner.current_regressor().to_vec());
    }
}

/// With μ̄ = 1 and ε = 0 one nLMS step interpolates the sample it learns from: afterwards
/// the model predicts exactly the measured y on the same regressor, in physical units, for
/// an output scale of 4 (the step's error is in scaled units, y/4 − θΦ).
#[test]
fn a_unit_normalised_step_interpolates_its_sample_in_physical_units() {
    let mut config = UModelConfig::paper(1, 1, umv_ident::RbfConfig::paper_usv());
    config.output_scale = vec![4.0];
    let mut model = UModel::new(config).expect("valid");
    let mut nlms = Nlms::new(normalised(1.0), &model).expect("valid");
    let phi: Vec<f64> = (0..model.parameters().len())
        .map(|j| 0.5 + 0.1 * j as f64)
        .collect();
    let y = 3.0;
    let report = nlms.update(&mut model, &phi, &[y]).expect("finite");
    assert!(report.updated[0]);
    let mut predicted = [0.0];
    model.predict(&phi, &mut predicted).expect("sizes");
    assert!(
        (predicted[0] - y).abs() <= 1e-12 * y,
        "predicted {}",
        predicted[0]
    );
}

#[test]
fn dead_zone_skips_small_errors() {
    let model =
        UModel::new(UModelConfig::paper(1, 1, umv_ident::RbfConfig::paper_usv())).expect("valid");
    let mut nlms = Nlms::new(
        Adaptation {
            learning_rate: LearningRate::paper(),
            robust: RobustAdaptation {
                dead_zone: Some(0.05),
                ..RobustAdaptation::default()
            },
        },
        &model,
    )
    .expect("valid");
    let mut model = model;
    let phi = vec![1.0; model.parameters().len()];
    let prediction: f64 = model.parameters().iter().sum();
    let before = model.parameters().to_vec();
    let report = nlms
        .update(&mut model, &phi, &[prediction + 0.04])
        .expect("finite");
    assert!(!report.updated[0]);
    assert_eq!(model.parameters(), &before[..]);
    let report = nlms
        .update(&mut model, &phi, &[prediction + 0.06])
        .expect("finite");
    assert!(report.updated[0]);
    assert_ne!(model.parameters(), &before[..]);
}

proptest! {
    /// Projection keeps every row within its radius of θ₀ whatever the data.
    #[test]
    fn projection_keeps_parameters_in_the_ball(config in config(), seed in any::<u64>(), radius in 0.01f64..2.0) {
        let mut rng = rng(seed);
        let mut model = UModel::new(config).expect("valid");
        let anchor = model.parameters().to_vec();
        let mut nlms = Nlms::new(
            Adaptation {
                learning_rate: LearningRate::Normalised { rate: 1.0, epsilon: 1e-9 },
                robust: RobustAdaptation { projection_radius: Some(radius), ..RobustAdaptation::default() },
            },
            &model,
        ).expect("valid");
        let len = model.parameters().len();
        let p = model.row_len();
        for _ in 0..50 {
            let phi = uniform(&mut rng, len, 1.0);
            let y = uniform(&mut rng, model.outputs(), 100.0);
            nlms.update(&mut model, &phi, &y).expect("finite");
            for (row, centre) in model.parameters().chunks_exact(p).zip(anchor.chunks_exact(p)) {
                let distance: f64 = row.iter().zip(centre).map(|(a, b)| (a - b).powi(2)).sum::<f64>().sqrt();
                prop_assert!(distance <= radius * (1.0 + 1e-12), "distance {distance} > radius {radius}");
            }
        }
    }

    /// One update is Eq. 16 with the σ-modification, θ' = θ + μ(eΦ − σ(θ − θ₀)), then
    /// θ₀ + (θ' − θ₀)·R/‖θ' − θ₀‖ when θ' lies outside the ball of radius R, row by row,
    /// written here directly (sequential sums, the square root always taken) against the
    /// library's fused pass; outputs of both signs and sizes so the ball is left and not,
    /// and no leakage (None or σ = 0, the library's loop without the σ terms) a third of
    /// the time each.
    #[test]
    fn an_update_is_eq_16_with_leakage_then_the_projection(
        config in config(),
        seed in any::<u64>(),
        radius in 0.01f64..10.0,
        leakage in prop_oneof![Just(None), Just(Some(0.0)), (0.0f64..0.5).prop_map(Some)],
        output_scale in 0.01f64..1e3,
    ) {
        let mut rng = rng(seed);
        let mut model = UModel::new(config).expect("valid");
        let anchor = model.parameters().to_vec();
        let mut nlms = Nlms::new(
            Adaptation {
                learning_rate: LearningRate::Normalised { rate: 0.7, epsilon: 1e-9 },
                robust: RobustAdaptation {
                    projection_radius: Some(radius),
                    leakage,
                    ..RobustAdaptation::default()
                },
            },
            &model,
        ).expect("valid");
        let sigma = leakage.unwrap_or(0.0);
        let p = model.row_len();
        for _ in 0..20 {
            let phi = uniform(&mut rng, model.parameters().len(), 1.0);
            let y = uniform(&mut rng, model.outputs(), output_scale);
            let before = model.parameters().to_vec();
            let report = nlms.update(&mut model, &phi, &y).expect("finite");
            for row in 0..model.outputs() {
                let block = row * p..(row + 1) * p;
                let (theta, centre, f) = (&before[block.clone()], &anchor[block.clone()], &phi[block.clone()]);
                let (mu, e) = (report.step[row], report.error[row]);
                let mut expected: Vec<f64> = (0..p)
                    .map(|i| theta[i] + mu * (e * f[i] - sigma * (theta[i] - centre[i])))
                    .collect();
                let distance = expected.iter().zip(centre).map(|(t, c)| (t - c) * (t - c)).sum::<f64>().sqrt();
                if distance > radius {
                    for (t, c) in expected.iter_mut().zip(centre) {
                        *t = c + (*t - c) * radius / distance;
                    }
                }
                let got = &model.parameters()[block];
                for (g, x) in got.iter().zip(&expected) {
                    prop_assert!((g - x).abs() <= 1e-12 * (1.0 + x.abs()), "row {row}: {g} against {x}");
                }
            }
        }
    }

    /// With zero prediction error, leakage contracts θ − θ₀ by exactly (1 − μσ), θ₀ the
    /// parameters at construction or the anchor set later.
    #[test]
    fn leakage_pulls_towards_the_anchor(seed in any::<u64>(), sigma in 0.01f64..1.0, reanchor in any::<bool>()) {
        let mut rng = rng(seed);
        let config = UModelConfig { free_response: FreeResponse { bias: true, ..FreeResponse::default() }, ..UModelConfig::paper(1, 2, umv_ident::RbfConfig::paper_usv()) };
        let mut model = UModel::new(config).expect("valid");
        let mut anchor = model.parameters().to_vec();
        let len = anchor.len();
        let mut nlms = Nlms::new(
            Adaptation {
                learning_rate: LearningRate::Fixed { rate: 0.5 },
                robust: RobustAdaptation { leakage: Some(sigma), ..RobustAdaptation::default() },
            },
            &model,
        ).expect("valid");
        if reanchor {
            anchor = uniform(&mut rng, len, 1.0);
            nlms.set_anchor(&anchor).expect("finite");
        }
        let start = uniform(&mut rng, len, 1.0);
        model.set_parameters(&start).expect("finite");
        let phi = uniform(&mut rng, len, 1.0);
        let prediction: f64 = start.iter().zip(&phi).map(|(t, f)| t * f).sum();
        nlms.update(&mut model, &phi, &[prediction]).expect("finite");
        for ((after, before), a) in model.parameters().iter().zip(&start).zip(&anchor) {
            let expected = a + (before - a) * (1.0 - 0.5 * sigma);
            prop_assert!((after - expected).abs() <= 1e-12);
        }
    }
}

/// The paper's 1 × 1 model and an nLMS update with the excitation gate at `threshold`.
fn gated_update(threshold: f64) -> (UModel, Nlms) {
    let model =
        UModel::new(UModelConfig::paper(1, 1, umv_ident::RbfConfig::paper_usv())).expect("valid");
    let nlms = Nlms::new(
        Adaptation {
            learning_rate: LearningRate::paper(),
            robust: RobustAdaptation {
                excitation_threshold: Some(threshold),
                ..RobustAdaptation::default()
            },
        },
        &model,
    )
    .expect("valid");
    (model, nlms)
}

#[test]
fn excitation_gate_skips_a_repeated_regressor() {
    let (mut model, mut nlms) = gated_update(1e-6);
    let phi = vec![0.3; model.parameters().len()];
    assert!(
        nlms.update(&mut model, &phi, &[1.0])
            .expect("finite")
            .updated[0]
    );
    let held = model.parameters().to_vec();
    assert!(
        !nlms
            .update(&mut model, &phi, &[1.0])
            .expect("finite")
            .updated[0]
    );
    assert_eq!(model.parameters(), &held[..]);
    let moved: Vec<f64> = phi.iter().map(|v| v + 0.01).collect();
    assert!(
        nlms.update(&mut model, &moved, &[1.0])
            .expect("finite")
            .updated[0]
    );
    // The gate compares ‖Φ_k − Φ_{k−1}‖² with the threshold: a move of 10⁻⁴ in each of the
    // P < 100 entries (P · 10⁻⁸ < 10⁻⁶) is skipped, one of −10⁻² (P · 10⁻⁴) is learned.
    assert!(phi.len() < 100);
    let nudged: Vec<f64> = moved.iter().map(|v| v + 1e-4).collect();
    assert!(
        !nlms
            .update(&mut model, &nudged, &[1.0])
            .expect("finite")
            .updated[0]
    );
    let back: Vec<f64> = nudged.iter().map(|v| v - 0.01).collect();
    assert!(
        nlms.update(&mut model, &back, &[1.0])
            .expect("finite")
            .updated[0]
    );
    // The gate measures the distance ‖Φ_k − Φ_{k−1}‖², not a change of norm: −Φ (the
    // same norm, at distance 2‖Φ‖) and a shorter regressor are new excitation too.
    let flipped: Vec<f64> = moved.iter().map(|v| -v).collect();
    let shorter: Vec<f64> = flipped.iter().map(|v| 0.5 * v).collect();
    for phi in [&flipped, &shorter] {
        assert!(
            nlms.update(&mut model, phi, &[1.0])
                .expect("finite")
                .updated[0]
        );
    }
    // The test is on ‖Φ_k − Φ_{k−1}‖² against the threshold 10⁻⁶: a move of 0.8·10⁻⁶ is
    // gated, a further one of 1.25·10⁻⁶ is not.
    let len = phi.len() as f64;
    let shift = |from: &[f64], distance_sq: f64| -> Vec<f64> {
        from.iter()
            .map(|v| v + (distance_sq / len).sqrt())
            .collect()
    };
    let near = shift(&shorter, 0.8e-6);
    assert!(
        !nlms
            .update(&mut model, &near, &[1.0])
            .expect("finite")
            .updated[0]
    );
    let far = shift(&near, 1.25e-6);
    assert!(
        nlms.update(&mut model, &far, &[1.0])
            .expect("finite")
            .updated[0]
    );
    // A reset forgets the previous regressor: the same one is learned from again.
    nlms.reset();
    assert!(
        nlms.update(&mut model, &far, &[1.0])
            .expect("finite")
            .updated[0],
        "the gate starts afresh after a reset"
    );
}

/// A row the update leaves out keeps its parameters bit for bit, whatever the rule saw
/// before: θ set after the rule was built, then an update of row 1 only (Nlms::update_rows:
/// the other rows are neither changed nor reported).
#[test]
fn an_inactive_row_keeps_its_parameters() {
    let mut model =
        UModel::new(UModelConfig::paper(2, 2, umv_ident::RbfConfig::paper_usv())).expect("valid");
    let mut nlms = Nlms::new(normalised(0.5), &model).expect("valid");
    let mut rng = rng(3);
    let len = model.parameters().len();
    let theta = uniform(&mut rng, len, 1.0);
    model.set_parameters(&theta).expect("finite");
    let phi = uniform(&mut rng, len, 1.0);
    let mut active = [false; MAX_DIM];
    active[1] = true;
    let report = nlms
        .update_rows(&mut model, &phi, &[0.5, -0.5], &active)
        .expect("finite");
    assert!(!report.updated[0] && report.updated[1]);
    let p = model.row_len();
    assert_eq!(&model.parameters()[..p], &theta[..p]);
    assert_ne!(&model.parameters()[p..], &theta[p..]);
}

#[test]
fn a_dropout_is_never_paired_with_a_measurement() {
    let mut config = UModelConfig::paper(1, 1, umv_ident::RbfConfig::paper_usv());
    config.horizon = umv_ident::Horizon::Uniform(2);
    let model = UModel::new(config).expect("valid");
    let mut learner = OnlineLearner::new(model, Adaptation::paper()).expect("valid");
    learner.observe(&[0.1]).expect("finite");
    learner.commit(&[0.2]).expect("finite");
    learner.observe_missing();
    learner.commit(&[0.2]).expect("finite");
    // y_2 pairs with Φ_0 (valid): an update.
    assert!(learner.observe(&[0.3]).expect("finite").update.is_some());
    learner.commit(&[0.2]).expect("finite");
    // y_3 would pair with Φ_1, made from the missing sample: no update, no prediction.
    let observation = learner.observe(&[0.4]).expect("finite");
    assert!(observation.update.is_none() && observation.prediction[0].is_none());
}

/// During a dropout the history repeats its newest entry, and the regressor under
/// construction and the free response are those of the held history: with the features
/// y_k and the velocity (y_k − y_{k−1})/0.5 and a bias, after y = 0.1, 0.4 and a missing
/// sample the free part is (0.4, 0, 1), not (0.4, 0.6, 1), and c = θ_free · (0.4, 0, 1).
#[test]
fn a_dropout_holds_the_newest_output_in_the_regressor() {
    let config = UModelConfig {
        initial_parameter: 0.0,
        ..siso_linear(0, vec![0.5], true)
    };
    let model = UModel::new(config).expect("valid");
    let mut learner = OnlineLearner::new(model, Adaptation::paper()).expect("valid");
    learner
        .set_parameters(&[0.2, 0.7, 0.1, 0.5])
        .expect("finite");
    learner.set_adapting(false);
    for y in [0.1, 0.4] {
        learner.observe(&[y]).expect("finite");
        learner.commit(&[0.2]).expect("finite");
    }
    learner.observe_missing();
    let held = [0.4, 0.0, 1.0];
    assert_eq!(&learner.current_regressor()[..3], &held);
    let c: f64 = [0.2, 0.7, 0.1].iter().zip(&held).map(|(t, f)| t * f).sum();
    assert!((learner.free_response_scaled()[0] - c).abs() < 1e-15);
}

/// A learner of the paper's one-input USV structure with horizon 3, adapting by the paper's
/// nLMS under hold-consistent learning with tolerance `tolerance` (scaled input units) and
/// the input scale `input_scale`: the learner the hold tests drive.
fn hold_learner(tolerance: f64, input_scale: f64) -> OnlineLearner {
    let mut config = UModelConfig::paper(1, 1, umv_ident::RbfConfig::paper_usv());
    config.horizon = umv_ident::Horizon::Uniform(3);
    config.input_scale = vec![input_scale];
    let model = UModel::new(config).expect("valid");
    let adaptation = Adaptation {
        learning_rate: LearningRate::paper(),
        robust: RobustAdaptation {
            hold_tolerance: Some(tolerance),
            ..RobustAdaptation::default()
        },
    };
    OnlineLearner::new(model, adaptation).expect("valid")
}

#[test]
fn hold_consistent_learning_skips_pairs_whose_input_moved() {
    let mut learner = hold_learner(0.01, 1.0);
    // Inputs 0, 1, 2, 3, ...: every horizon sees the input move, so nothing is learned.
    for k in 0..10 {
        let observation = learner.observe(&[0.1 * k as f64]).expect("finite");
        assert!(
            observation.update.is_none(),
            "sample {k} learned across a moving input"
        );
        learner.commit(&[k as f64]).expect("finite");
    }
    // A held input: learning resumes once the hold covers a whole horizon (3 samples).
    let mut updates = Vec::new();
    for k in 10..20 {
        updates.push(learner.observe(&[1.0]).expect("finite").update.is_some());
        learner.commit(&[10.0]).expect("finite");
        let _ = k;
    }
    // Commits at samples 10, 11, 12 start the hold; the pair (Φ_10, y_13) is the first
    // consistent one.
    assert_eq!(
        updates,
        [
            false, false, false, true, true, true, true, true, true, true
        ]
    );
}

proptest! {
    /// `next_prediction` is θ_ρ Φ_{k−H_ρ} in physical units, from the regressor committed
    /// H_ρ samples before and the parameters of the moment (none before H_ρ commits, or
    /// when that regressor was formed at a dropout), to the rounding of the sum; and the
    /// next `observe` reports exactly it. Sample after sample, with dropouts, with
    /// predictions also asked for before a commit, and with the parameters replaced
    /// between a prediction and the measurement (what is kept for `observe` must follow
    /// both), and with the signals cleared after a prediction (the ring then refills
    /// from the next commit).
    #[test]
    fn next_prediction_is_the_prediction_from_the_committed_regressor(
        config in config(),
        seed in any::<u64>(),
    ) {
        let mut rng = rng(seed);
        let model = UModel::new(config).expect("valid");
        let truth = stable_truth(&model, &mut rng);
        let (inputs, outputs) = simulate_truth(&model, &truth, 300, &mut rng);
        let (r, n, p) = (model.outputs(), model.inputs(), model.row_len());
        let mut learner = OnlineLearner::new(model, normalised(0.5)).expect("valid");
        // Φ_k as committed at sample k, and whether it was formed at a dropout.
        let mut regressors: Vec<Vec<f64>> = Vec::new();
        let mut dropped: Vec<bool> = Vec::new();
        // The first sample after the latest clearing of the signals.
        let mut since = 0;
        for (k, (u, y)) in inputs.chunks_exact(n).zip(outputs.chunks_exact(r)).enumerate() {
            if k % 101 == 60 {
                let _ = learner.next_prediction();
                learner.clear_signals();
                since = k;
            }
            if k % 29 == 3 {
                let _ = learner.next_prediction();
                let theta: Vec<f64> =
                    learner.model().parameters().iter().map(|t| 0.9 * t + 0.01).collect();
                learner.set_parameters(&theta).expect("finite");
            }
            let predicted = learner.next_prediction();
            let model = learner.model();
            for row in 0..r {
                let horizon = model.horizon(row);
                let due = k >= since + horizon && !dropped[k - horizon];
                prop_assert_eq!(predicted[row].is_some(), due, "sample {} row {}", k, row);
                if let Some(prediction) = predicted[row] {
                    let phi = &regressors[k - horizon][row * p..(row + 1) * p];
                    let theta = model.row_parameters(row);
                    let exact: f64 = theta.iter().zip(phi).map(|(t, f)| t * f).sum();
                    let magnitude: f64 = theta.iter().zip(phi).map(|(t, f)| (t * f).abs()).sum();
                    let scale = model.output_scale()[row];
                    prop_assert!(
                        (prediction - exact * scale).abs() <= 1e-12 * magnitude * scale.abs(),
                        "sample {} row {}: {} against {}", k, row, prediction, exact * scale
                    );
                }
            }
            if k % 37 == 5 {
                learner.observe_missing();
            } else {
                let observed = learner.observe(y).expect("finite data").prediction;
                prop_assert_eq!(&observed[..r], &predicted[..r], "sample {}", k);
            }
            dropped.push(k % 37 == 5);
            if k % 3 == 0 {
                let _ = learner.next_prediction();
            }
            learner.commit(u).expect("finite input");
            regressors.push(learner.current_regressor().to_vec());
        }
    }

    /// Without a configured radius every row stays within the default R_ρ =
    /// 10 · max(‖θ₀,ρ‖, √P) of θ₀, whatever the data.
    #[test]
    fn the_default_projection_radius_scales_with_the_model(config in config(), seed in any::<u64>()) {
        let mut rng = rng(seed);
        let mut model = UModel::new(config).expect("valid");
        let anchor = model.parameters().to_vec();
        let adaptation = normalised(1.0);
        let mut nlms = Nlms::new(adaptation, &model).expect("valid");
        let (len, p) = (model.parameters().len(), model.row_len());
        for _ in 0..50 {
            let phi = uniform(&mut rng, len, 1.0);
            let y = uniform(&mut rng, model.outputs(), 1e6);
            nlms.update(&mut model, &phi, &y).expect("finite");
        }
        for (row, centre) in model.parameters().chunks_exact(p).zip(anchor.chunks_exact(p)) {
            let size = centre.iter().map(|a| a * a).sum::<f64>().sqrt().max((p as f64).sqrt());
            let distance = row.iter().zip(centre).map(|(a, b)| (a - b).powi(2)).sum::<f64>().sqrt();
            prop_assert!(distance <= 10.0 * size * (1.0 + 1e-12), "{distance} > 10 × {size}");
        }
    }
}

/// The Eq. 58 flags of an update report, by their definition: a row is within the bound
/// when 0 < μ‖Φ‖² < 2, and the report is when every active row is (an inactive row, whose
/// fields are zero, does not count).
#[test]
fn the_bound_flags_follow_their_definition() {
    let mut report = UpdateReport {
        rows: 2,
        prediction: [0.0; MAX_DIM],
        error: [0.0; MAX_DIM],
        step: [0.0; MAX_DIM],
        regressor_norm_sq: [0.0; MAX_DIM],
        active: [false; MAX_DIM],
        updated: [false; MAX_DIM],
    };
    // Row 0 active with μ‖Φ‖² = 0.5 · 3 = 1.5; row 1 inactive (all zero).
    report.active[0] = true;
    report.step[0] = 0.5;
    report.regressor_norm_sq[0] = 3.0;
    assert!(report.within_bound(0));
    assert!(!report.within_bound(1));
    assert!(report.all_within_bound());
    // Row 1 active too, with μ‖Φ‖² = 2 (the bound itself, outside the open interval).
    report.active[1] = true;
    report.step[1] = 1.0;
    report.regressor_norm_sq[1] = 2.0;
    assert!(!report.all_within_bound());
    report.step[1] = 0.9;
    assert!(report.all_within_bound());
}

/// A frozen learner (`set_adapting(false)`) predicts but keeps θ bit for bit on data from
/// another model; once adaptation is back on, noise-free nLMS with μ̄ = 1 moves θ towards the
/// true model (each update projects θ onto a hyperplane through θ*, so the distance to θ*
/// cannot grow, and it shrinks on the first update with a non-zero error).
#[test]
fn a_frozen_learner_keeps_its_parameters_until_adaptation_resumes() {
    let mut rng = rng(14);
    let model =
        UModel::new(UModelConfig::paper(1, 1, umv_ident::RbfConfig::paper_usv())).expect("valid");
    let truth = stable_truth(&model, &mut rng);
    let (inputs, outputs) = simulate_truth(&model, &truth, 500, &mut rng);
    let initial = model.parameters().to_vec();
    let mut learner = OnlineLearner::new(model, normalised(1.0)).expect("valid");
    assert!(learner.is_adapting());
    learner.set_adapting(false);
    assert!(!learner.is_adapting());
    replay(&mut learner, &inputs, &outputs);
    assert_eq!(learner.model().parameters(), &initial[..]);

    learner.set_adapting(true);
    assert!(learner.is_adapting());
    replay(&mut learner, &inputs, &outputs);
    let before = relative_distance(&initial, &truth);
    let after = relative_distance(learner.model().parameters(), &truth);
    assert!(after < before, "distance to θ* {before:e} -> {after:e}");
}

/// The normalised rules are their stated fractions of the Eq. 58 bound μ‖Φ‖² < 2: with
/// ε = 0, μ‖Φ‖² = μ̄ for `Normalised` and 2κ for `Bounded` whatever ‖Φ‖², ε adds to ‖Φ‖²,
/// and `Fixed` ignores the regressor.
#[test]
fn the_normalised_rates_are_their_fractions_of_the_eq58_bound() {
    let close = |a: f64, b: f64| (a - b).abs() <= 4.0 * f64::EPSILON * b.abs();
    for norm_sq in [1e-6, 0.5, 3.0, 1e6] {
        let step = |rule: LearningRate| rule.step(norm_sq, 0).expect("a non-zero regressor");
        let normalised = step(LearningRate::Normalised {
            rate: 0.3,
            epsilon: 0.0,
        });
        assert!(close(normalised * norm_sq, 0.3), "‖Φ‖² = {norm_sq}");
        let bounded = step(LearningRate::Bounded {
            fraction: 0.9,
            epsilon: 0.0,
        });
        assert!(close(bounded * norm_sq, 1.8), "‖Φ‖² = {norm_sq}");
        let regularised = step(LearningRate::Bounded {
            fraction: 0.9,
            epsilon: 0.25,
        });
        assert!(
            close(regularised * (0.25 + norm_sq), 1.8),
            "‖Φ‖² = {norm_sq}"
        );
        assert_eq!(step(LearningRate::Fixed { rate: 0.7 }), 0.7);
    }
}

/// The paper's presets are the normalised rules with a negligible regularisation: for
/// regressors of ordinary size (‖Φ‖² from 10⁻² to 10⁴) μ‖Φ‖² is μ̄ = 0.3 (`paper`) and
/// 2κ = 1.8 (`paper_adaptive`) to 10⁻³, a zero regressor still gets a finite step (ε > 0),
/// and a rule read without `epsilon` is the preset's.
#[test]
fn the_paper_rates_are_unregularised_for_ordinary_regressors() {
    for (rule, product) in [
        (LearningRate::paper(), 0.3),
        (LearningRate::paper_adaptive(), 1.8),
    ] {
        for norm_sq in [1e-2, 1.0, 1e4] {
            let mu = rule.step(norm_sq, 0).expect("a non-zero regressor");
            assert!(
                (mu * norm_sq / product - 1.0).abs() < 1e-3,
                "{rule:?}, ‖Φ‖² = {norm_sq}: μ‖Φ‖² = {}",
                mu * norm_sq
            );
        }
        assert!(rule.step(0.0, 0).expect("ε > 0").is_finite());
    }
    let read = |json| serde_json::from_str::<LearningRate>(json).expect("a valid rule");
    assert_eq!(
        read(r#"{"mode": "normalised", "rate": 0.3}"#),
        LearningRate::paper()
    );
    assert_eq!(
        read(r#"{"mode": "bounded", "fraction": 0.9}"#),
        LearningRate::paper_adaptive()
    );
}

/// After a dropout of two samples between y = 0 and y = 3, the velocity feature of the next
/// regressor sees the average rate over the gap, (3 − 0)/3 = 1 per sample (the history is
/// bridged by a straight line), not one jump of 3.
#[test]
fn a_dropout_is_bridged_in_the_velocity_feature() {
    let config = siso_linear(0, vec![0.5], true);
    let model = UModel::new(config).expect("valid");
    let mut learner = OnlineLearner::new(model, normalised(0.5)).expect("valid");
    learner.observe(&[0.0]).expect("finite");
    learner.commit(&[0.0]).expect("finite");
    for _ in 0..2 {
        learner.observe_missing();
        learner.commit(&[0.0]).expect("finite");
    }
    learner.observe(&[3.0]).expect("finite");
    // Φ = [y_k, (y_k − y_{k−1}) / 0.5, 1, u_k].
    let phi = learner.current_regressor();
    assert_eq!(phi[0], 3.0);
    assert!(
        (phi[1] - 1.0 / 0.5).abs() < 1e-12,
        "velocity feature {}",
        phi[1]
    );
}

/// `reset` returns a learner to its state after construction: every parameter is the
/// configured initial value again (0.1 for the paper's preset), and a replay after the
/// reset ends bit for bit where a fresh learner's replay of the same log does.
#[test]
fn a_reset_learner_repeats_a_fresh_one() {
    let model =
        UModel::new(UModelConfig::paper(1, 1, umv_ident::RbfConfig::paper_usv())).expect("valid");
    let inputs: Vec<f64> = (0..60).map(|k| (k as f64 * 0.3).sin()).collect();
    let outputs: Vec<f64> = (0..60).map(|k| 0.5 * (k as f64 * 0.2).cos()).collect();
    let mut fresh = OnlineLearner::new(model.clone(), normalised(0.5)).expect("valid");
    replay(&mut fresh, &inputs, &outputs);
    let mut used = OnlineLearner::new(model, normalised(0.5)).expect("valid");
    replay(&mut used, &inputs, &outputs);
    assert!(
        used.model().parameters().iter().any(|&t| t != 0.1),
        "the replay moved θ"
    );
    used.reset();
    assert!(used.model().parameters().iter().all(|&t| t == 0.1));
    replay(&mut used, &inputs, &outputs);
    assert_eq!(used.model().parameters(), fresh.model().parameters());
}

/// After a dropout of two samples between y = 0 and y = 3, the regressor reads the straight
/// line across the gap, 3, 2, 1 (newest first), not the held 3, 0, 0.
#[test]
fn a_dropout_is_bridged_in_the_regressor() {
    let model = UModel::new(siso_linear(2, Vec::new(), false)).expect("valid");
    let mut learner = OnlineLearner::new(model, normalised(0.5)).expect("valid");
    learner.observe(&[0.0]).expect("finite");
    learner.commit(&[0.0]).expect("finite");
    for _ in 0..2 {
        learner.observe_missing();
        learner.commit(&[0.0]).expect("finite");
    }
    learner.observe(&[3.0]).expect("finite");
    assert_eq!(&learner.current_regressor()[..3], &[3.0, 2.0, 1.0]);
}

/// With an output scale s the model predicts s · θ Φ in physical units: `next_prediction`,
/// `observe` and the update's report (`UpdateReport::prediction`, the a-priori prediction)
/// all give 4 θ Φ_{k−1} for s = 4.
#[test]
fn predictions_are_in_physical_units() {
    let mut config = UModelConfig::paper(1, 1, umv_ident::RbfConfig::paper_usv());
    config.output_scale = vec![4.0];
    let model = UModel::new(config).expect("valid");
    let mut learner = OnlineLearner::new(model, normalised(0.5)).expect("valid");
    for k in 0..20 {
        let phi = learner.current_regressor().to_vec();
        let theta = learner.model().parameters().to_vec();
        let predicted = learner.next_prediction()[0];
        let y = 0.3 * (k as f64 * 0.4).sin();
        let observation = learner.observe(&[y]).expect("finite");
        let observed = observation.prediction[0];
        let reported = observation.update.map(|report| report.prediction[0]);
        if k == 0 {
            assert_eq!((predicted, observed, reported), (None, None, None));
        } else {
            let expected = 4.0 * theta.iter().zip(&phi).map(|(t, f)| t * f).sum::<f64>();
            for value in [predicted, observed, reported] {
                let value = value.expect("a prediction");
                assert!(
                    (value - expected).abs() < 1e-12,
                    "sample {k}: {value} vs {expected}"
                );
            }
        }
        learner.commit(&[(k as f64 * 0.7).cos()]).expect("finite");
    }
}

/// `set_learning_rate` replaces the rule (the next update takes its step) and refuses an
/// invalid one, keeping the old rule.
#[test]
fn the_learning_rate_can_be_replaced() {
    let mut model =
        UModel::new(UModelConfig::paper(1, 1, umv_ident::RbfConfig::paper_usv())).expect("valid");
    let mut nlms = Nlms::new(Adaptation::paper(), &model).expect("valid");
    nlms.set_learning_rate(LearningRate::Fixed { rate: 0.01 })
        .expect("valid rate");
    assert_eq!(
        nlms.adaptation().learning_rate,
        LearningRate::Fixed { rate: 0.01 }
    );
    let phi = vec![0.5; model.parameters().len()];
    let report = nlms.update(&mut model, &phi, &[1.0]).expect("finite");
    assert_eq!(report.step[0], 0.01);
    assert!(
        nlms.set_learning_rate(LearningRate::Fixed { rate: -1.0 })
            .is_err()
    );
    assert_eq!(
        nlms.adaptation().learning_rate,
        LearningRate::Fixed { rate: 0.01 }
    );
}

/// A frozen stretch is bridged like a dropout: after y = 1 and two stale repeats of it, the
/// fresh y = 4 turns the history into the straight line 4, 3, 2 (seen in the regressor's
/// lag features), and a second stretch is bridged the same way from the new last good one.
#[test]
fn a_frozen_stretch_is_bridged_by_a_straight_line() {
    let model = UModel::new(siso_linear(2, Vec::new(), false)).expect("valid");
    let mut learner = OnlineLearner::new(model, Adaptation::paper()).expect("valid");
    for (good, fresh, line) in [(1.0, 4.0, [4.0, 3.0, 2.0]), (7.0, 1.0, [1.0, 3.0, 5.0])] {
        learner.observe(&[good]).expect("finite");
        learner.commit(&[0.2]).expect("finite");
        for _ in 0..2 {
            learner.observe_stale(&[good]).expect("finite");
            learner.commit(&[0.2]).expect("finite");
        }
        learner.observe(&[fresh]).expect("finite");
        let lags = &learner.current_regressor()[..3];
        for (got, want) in lags.iter().zip(line) {
            assert!((got - want).abs() < 1e-12, "{lags:?} against {line:?}");
        }
        learner.commit(&[0.2]).expect("finite");
    }
}

/// The hold tolerance is in scaled input units: with an input scale of 100 and a tolerance
/// of 0.01, commands that wander by up to 0.8 from the hold's start (0.008 scaled) still
/// hold, and a jump of 2 (0.02 scaled) starts a new hold, whose pairs are learned from once
/// it covers the horizon (3 samples).
#[test]
fn the_hold_tolerance_is_in_scaled_input_units() {
    let mut learner = hold_learner(0.01, 100.0);
    let mut updates = Vec::new();
    for k in 0..18 {
        updates.push(
            learner
                .observe(&[0.1 * k as f64])
                .expect("finite")
                .update
                .is_some(),
        );
        let command = if k < 12 {
            10.0 + 0.4 * (k % 3) as f64
        } else {
            12.0
        };
        learner.commit(&[command]).expect("finite");
    }
    let expected: Vec<bool> = (0..18).map(|k| (3..=12).contains(&k) || k >= 15).collect();
    assert_eq!(updates, expected);
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 32, ..ProptestConfig::default() })]

    /// After each observe/commit pair the learner's Φ_k is the regressor the model writes
    /// from the same measurements (its own history, `write_free_regressor`) and the applied
    /// command (`write_input_regressor`), and the free response it hands the inverse is the
    /// model's c = θ_free·Φ_free of that regressor, for every structure. A commit without a
    /// measurement since (a held sample) makes a regressor of the same free part and the new
    /// command, and the rows of horizon 1 then predict from it.
    #[test]
    fn the_learner_regressor_and_free_response_are_the_model_ones(config in config(), seed in any::<u64>()) {
        let mut rng = rng(seed);
        let model = UModel::new(config).expect("valid");
        let truth = stable_truth(&model, &mut rng);
        let (inputs, outputs) = simulate_truth(&model, &truth, 40, &mut rng);
        let (r, n) = (model.outputs(), model.inputs());
        let mut history = model.new_history();
        let mut phi = model.new_regressor();
        let mut free = vec![0.0; r];
        let mut learner = OnlineLearner::new(model, normalised(0.5)).expect("valid");
        for (k, (u, y)) in inputs.chunks_exact(n).zip(outputs.chunks_exact(r)).enumerate() {
            learner.observe(y).expect("finite data");
            learner.commit(u).expect("finite input");
            history.push(y);
            let model = learner.model();
            model.write_free_regressor(&history, &mut phi).expect("sizes");
            model.write_input_regressor(u, &mut phi).expect("sizes");
            model.free_response_scaled(&phi, &mut free).expect("sizes");
            prop_assert_eq!(learner.current_regressor(), &phi[..], "sample {}", k);
            prop_assert_eq!(learner.free_response_scaled(), &free[..], "sample {}", k);
            if k % 4 == 1 {
                let held: Vec<f64> = u.iter().map(|v| 0.5 * v - 0.1).collect();
                learner.commit(&held).expect("finite input");
                let predicted = learner.next_prediction();
                let model = learner.model();
                model.write_input_regressor(&held, &mut phi).expect("sizes");
                prop_assert_eq!(learner.current_regressor(), &phi[..], "held sample {}", k);
                let p = model.row_len();
                for row in (0..r).filter(|&row| model.horizon(row) == 1) {
                    let (theta, phi_row) = (model.row_parameters(row), &phi[row * p..(row + 1) * p]);
                    let exact: f64 = theta.iter().zip(phi_row).map(|(t, f)| t * f).sum();
                    let magnitude: f64 = theta.iter().zip(phi_row).map(|(t, f)| (t * f).abs()).sum();
                    let prediction = predicted[row].expect("a prediction from the held sample");
                    let scale = model.output_scale()[row];
                    prop_assert!(
                        (prediction - exact * scale).abs() <= 1e-12 * magnitude * scale.abs(),
                        "held sample {} row {}: {} against {}", k, row, prediction, exact * scale
                    );
                }
            }
        }
    }
}

/// A regressor whose history holds a sample that was not measured is never learned from
/// (`observe_missing`): with y_k and y_{k−1} in the free response (a history of depth 2)
/// and H = 1, after a dropout at sample 2 the pair (Φ₂, y₃) is not learned (Φ₂ was formed
/// without y₂), nor (Φ₃, y₄) (Φ₃ carries the bridged y₂ as its lag); (Φ₄, y₅) is again.
#[test]
fn a_regressor_over_a_bridged_sample_is_not_learned_from() {
    let model = UModel::new(siso_linear(1, Vec::new(), false)).expect("valid");
    let mut learner = OnlineLearner::new(model, normalised(0.5)).expect("valid");
    let measurements = [
        Some(0.3),
        Some(-0.2),
        None,
        Some(0.5),
        Some(0.1),
        Some(-0.4),
    ];
    let updated: Vec<bool> = measurements
        .iter()
        .enumerate()
        .map(|(k, y)| {
            let updated = match y {
                Some(y) => learner.observe(&[*y]).expect("finite").update.is_some(),
                None => {
                    learner.observe_missing();
                    false
                }
            };
            learner.commit(&[0.1 * k as f64]).expect("finite");
            updated
        })
        .collect();
    assert_eq!(updated, [false, true, false, false, false, true]);
}

/// The default projection radius by its definition, R_ρ = 10 · max(‖θ₀,ρ‖, √P): ten times
/// the anchor's norm for a large anchor (of either sign), 10 √P for a small one; a
/// configured radius replaces it.
#[test]
fn the_default_projection_radius_is_ten_times_the_anchor_norm_or_root_p() {
    let robust = RobustAdaptation::default();
    assert_eq!(robust.radius(&[3.0, 4.0]), 50.0);
    assert_eq!(robust.radius(&[-3.0, -4.0]), 50.0);
    assert_eq!(robust.radius(&[0.0, 12.0, -5.0, 0.0]), 130.0);
    assert_eq!(robust.radius(&[0.1, -0.1, 0.0, 0.2]), 20.0);
    assert_eq!(robust.radius(&[0.0; 9]), 30.0);
    let configured = RobustAdaptation {
        projection_radius: Some(0.5),
        ..RobustAdaptation::default()
    };
    assert_eq!(configured.radius(&[3.0, 4.0]), 0.5);
}

/// The excitation gate skips an update only while ‖Φ_k − Φ_{k−1}‖² is below its threshold
/// (`RobustAdaptation::excitation_threshold`): a move of exactly the threshold (0.5 in one
/// entry against 0.25, exact in binary) is learned from, a repeat is not.
#[test]
fn a_move_of_exactly_the_excitation_threshold_is_learned_from() {
    let (mut model, mut nlms) = gated_update(0.25);
    let mut phi = vec![0.25; model.parameters().len()];
    let mut updated = |phi: &[f64]| {
        nlms.update(&mut model, phi, &[1.0])
            .expect("finite")
            .updated[0]
    };
    assert!(updated(&phi), "the first regressor");
    phi[0] = 0.75;
    assert!(updated(&phi), "a move of exactly the threshold");
    assert!(!updated(&phi), "a repeat");
}

/// A move of exactly the hold tolerance stays within it (only a move beyond it starts a new
/// hold): commands alternating between 10 and 10.25 (a difference of exactly 0.25 in
/// binary) under a tolerance of 0.25 and H = 3 are one hold, so every pair is learned from
/// once the first regressor is three samples old.
#[test]
fn a_move_of_exactly_the_hold_tolerance_is_within_the_hold() {
    let mut learner = hold_learner(0.25, 1.0);
    let updates: Vec<bool> = (0..10)
        .map(|k| {
            let updated = learner
                .observe(&[0.1 * f64::from(k)])
                .expect("finite")
                .update
                .is_some();
            let command = if k % 2 == 0 { 10.0 } else { 10.25 };
            learner.commit(&[command]).expect("finite");
            updated
        })
        .collect();
    let expected: Vec<bool> = (0..10).map(|k| k >= 3).collect();
    assert_eq!(updates, expected);
}

/// The learning-rate constants and the projection radius must be positive: 0 is refused,
/// naming the field, and the smallest positive double is accepted.
#[test]
fn zero_is_not_a_positive_adaptation_constant() {
    let with = |learning_rate, projection_radius| Adaptation {
        learning_rate,
        robust: RobustAdaptation {
            projection_radius,
            ..RobustAdaptation::default()
        },
    };
    let tiny = f64::from_bits(1);
    for (adaptation, field) in [
        (
            with(LearningRate::Fixed { rate: 0.0 }, None),
            "learning_rate.rate",
        ),
        (
            with(
                LearningRate::Bounded {
                    fraction: 0.0,
                    epsilon: 0.0,
                },
                None,
            ),
            "learning_rate.fraction",
        ),
        (
            with(LearningRate::paper(), Some(0.0)),
            "robust.projection_radius",
        ),
    ] {
        let err = adaptation.validate().expect_err("zero");
        assert!(
            matches!(err, umv_ident::IdentError::OutOfRange { what, .. } if what == field),
            "{err:?}"
        );
    }
    for adaptation in [
        with(LearningRate::Fixed { rate: tiny }, None),
        with(
            LearningRate::Bounded {
                fraction: tiny,
                epsilon: 0.0,
            },
            None,
        ),
        with(LearningRate::paper(), Some(tiny)),
    ] {
        adaptation.validate().expect("positive");
    }
}
