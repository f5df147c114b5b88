//! The U-model IMC controller on plants that are themselves U-models: the closed-loop
//! equations against closed forms (perfect model: y = F r delayed by H), offset removal under
//! a constant output disturbance (Eq. 2), adaptive tracking after learning, and the guards.

use proptest::prelude::*;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use umv_control::{
    CommandLimits, ControlError, Controller, ImcFilter, UModelController, UModelSettings, WARM_UP,
};
use umv_ident::{
    Adaptation, FreeResponse, LearningRate, LinearTerms, OnlineLearner, RobustAdaptation, UModel,
    UModelConfig,
};

const H: f64 = 0.01;

/// A 2-output, 2-input cubic structure with a linear free response in the own output, a
/// bias and horizon `horizon`.
fn structure(horizon: usize) -> UModelConfig {
    UModelConfig {
        outputs: 2,
        inputs: 2,
        degree: 3,
        free_response: FreeResponse {
            rbf: None,
            linear: Some(LinearTerms {
                lags: 0,
                difference_scale: Vec::new(),
                coupled: false,
            }),
            bias: true,
        },
        horizon: umv_ident::Horizon::Uniform(horizon),
        input_scale: Vec::new(),
        output_scale: Vec::new(),
        initial_parameter: 0.1,
    }
}

/// A true plant of the controller's structure: y_{k+H} = θ* Φ_k, plus an optional constant
/// disturbance on the measured output.
struct TruePlant {
    model: UModel,
    history: umv_ident::OutputHistory,
    phi: Vec<f64>,
    /// True outputs y_{k+1..k+H} still to come (ring of the last H predictions).
    pending: std::collections::VecDeque<Vec<f64>>,
    output: Vec<f64>,
    disturbance: Vec<f64>,
}

impl TruePlant {
    fn new(config: UModelConfig, theta: &[f64], y0: &[f64]) -> Self {
        let mut model = UModel::new(config).expect("valid");
        model.set_parameters(theta).expect("finite");
        let horizon = model.max_horizon();
        let r = model.outputs();
        let mut history = model.new_history();
        history.push(y0);
        Self {
            phi: model.new_regressor(),
            pending: (1..horizon).map(|_| y0.to_vec()).collect(),
            history,
            model,
            output: y0.to_vec(),
            disturbance: vec![0.0; r],
        }
    }

    /// The measured output y_k (true output plus disturbance).
    fn measure(&self) -> Vec<f64> {
        self.output
            .iter()
            .zip(&self.disturbance)
            .map(|(y, d)| y + d)
            .collect()
    }

    /// Applies u_k: the output H samples later is θ*Φ_k(y_k, u_k).
    fn apply(&mut self, u: &[f64]) {
        self.model
            .write_free_regressor(&self.history, &mut self.phi)
            .expect("sizes");
        self.model
            .write_input_regressor(u, &mut self.phi)
            .expect("sizes");
        let mut next = vec![0.0; self.model.outputs()];
        self.model.predict(&self.phi, &mut next).expect("sizes");
        self.pending.push_back(next);
        self.output = self.pending.pop_front().expect("H ≥ 1");
        self.history.push(&self.output.clone());
    }
}

/// A stable, well-posed true θ* for [`structure`]: own-output coefficient in [−0.5, 0.5],
/// bias in [−0.5, 0.5], B_1 with a dominant diagonal of magnitude 0.5–1 (invertible), small
/// quadratic and cubic terms (G monotone in each input on the limits used below).
fn true_parameters(model: &UModel, rng: &mut ChaCha8Rng) -> Vec<f64> {
    let layout = model.layout();
    let p = layout.row_len();
    let mut theta = vec![0.0; layout.len()];
    for row in 0..layout.outputs {
        let t = &mut theta[row * p..(row + 1) * p];
        t[0] = rng.random_range(-0.5..0.5);
        t[1] = rng.random_range(-0.5..0.5);
        for i in 0..layout.inputs {
            let b1 = layout.input_power_index(1, i);
            t[b1] = if i == row {
                let magnitude = rng.random_range(0.5..1.0);
                if rng.random_bool(0.5) {
                    magnitude
                } else {
                    -magnitude
                }
            } else {
                rng.random_range(-0.2..0.2)
            };
            t[layout.input_power_index(2, i)] = rng.random_range(-0.01..0.01);
            t[layout.input_power_index(3, i)] = rng.random_range(-0.005..0.005);
        }
    }
    theta
}

fn controller(settings: UModelSettings, bound: f64) -> UModelController {
    let n = settings.model.inputs;
    UModelController::new(
        settings,
        H,
        CommandLimits::symmetric(n, bound).expect("valid"),
    )
    .expect("valid settings")
}

/// Runs the loop for `samples` with reference `reference(k)`, returning the measured outputs.
fn run(
    controller: &mut UModelController,
    plant: &mut TruePlant,
    samples: usize,
    reference: impl Fn(usize) -> Vec<f64>,
) -> Vec<Vec<f64>> {
    let mut u = vec![0.0; controller.command_dim()];
    (0..samples)
        .map(|k| {
            let y = plant.measure();
            controller.step(&reference(k), &y, &mut u).expect("sizes");
            plant.apply(&u);
            y
        })
        .collect()
}

/// With the true model and no adaptation, the loop is y_{k+H} = F(r) exactly: deadbeat
/// after H samples for F = 1, and the first-order closed form x_k = r + (y_0 − r) a^{k+1} for
/// a first-order F with pole a = exp(−h/τ).
#[test]
fn a_perfect_model_gives_y_equal_f_r_delayed_by_h() {
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    for horizon in [1, 3] {
        let config = structure(horizon);
        let model = UModel::new(config.clone()).expect("valid");
        let theta = true_parameters(&model, &mut rng);
        let y0 = [0.2, -0.1];
        let r = [1.0, 0.5];

        let mut settings = UModelSettings::paper(config.clone());
        settings.adaptive = false;
        // The closed form holds to the inverse's stopping tolerance: stop on the residual only.
        settings.solver.residual_tolerance = 1e-14;
        settings.solver.step_tolerance = 0.0;
        settings.solver.gradient_tolerance = 0.0;
        let mut deadbeat = controller(settings.clone(), 1e3);
        deadbeat.set_initial_parameters(&theta).expect("finite");
        let mut plant = TruePlant::new(config.clone(), &theta, &y0);
        let y = run(&mut deadbeat, &mut plant, 20, |_| r.to_vec());
        for (k, yk) in y.iter().enumerate().skip(horizon) {
            for i in 0..2 {
                assert!((yk[i] - r[i]).abs() < 1e-12, "H={horizon} k={k}: y={yk:?}");
            }
        }

        let tau = 0.05;
        settings.filter = ImcFilter::FirstOrder {
            time_constants_s: vec![tau, tau],
        };
        let mut filtered = controller(settings, 1e3);
        filtered.set_initial_parameters(&theta).expect("finite");
        let mut plant = TruePlant::new(config, &theta, &y0);
        let y = run(&mut filtered, &mut plant, 40, |_| r.to_vec());
        let a = (-H / tau).exp();
        for (k, yk) in y.iter().enumerate().skip(horizon) {
            // y_k = x_{k−H}, and x_j = r + (y_0 − r) a^{j+1} (the state starts at y_0).
            let j = (k - horizon) as i32;
            for i in 0..2 {
                let expected = r[i] + (y0[i] - r[i]) * a.powi(j + 1);
                assert!(
                    (yk[i] - expected).abs() < 1e-12,
                    "H={horizon} k={k}: {} vs {expected}",
                    yk[i]
                );
            }
        }
    }
}

/// Eq. 2: a constant output disturbance leaves no steady-state offset, with the model frozen
/// at the truth (the disturbance then enters the free response and the mismatch) and with
/// the model adapting.
#[test]
fn a_constant_output_disturbance_is_removed() {
    let mut rng = ChaCha8Rng::seed_from_u64(2);
    for adaptive in [false, true] {
        let config = structure(2);
        let model = UModel::new(config.clone()).expect("valid");
        let theta = true_parameters(&model, &mut rng);
        let mut settings = UModelSettings::paper(config.clone());
        settings.adaptive = adaptive;
        settings.filter = ImcFilter::FirstOrder {
            time_constants_s: vec![0.03, 0.03],
        };
        let mut imc = controller(settings, 1e3);
        imc.set_initial_parameters(&theta).expect("finite");
        let mut plant = TruePlant::new(config, &theta, &[0.0, 0.0]);
        plant.disturbance = vec![0.3, -0.2];
        let r = [0.8, -0.4];
        let y = run(&mut imc, &mut plant, 600, |_| r.to_vec());
        let last = y.last().expect("samples");
        for i in 0..2 {
            assert!(
                (last[i] - r[i]).abs() < 1e-9,
                "adaptive={adaptive}: offset {} on channel {i}",
                last[i] - r[i]
            );
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 32, ..ProptestConfig::default() })]

    /// From θ = 0.1, on a random well-posed true U-model: after 400 samples of online nLMS
    /// learning under independent random-step inputs, the adaptive controller (still
    /// learning) tracks a step to a new reference without offset: the mean output over the
    /// last 200 of 6,000 samples is within 1e-6 of it (Eq. 2: the mismatch feedback removes
    /// the offset whatever model error is left).
    ///
    /// The inputs during learning are open loop on purpose. Learning in closed loop from the
    /// paper's uniform θ = 0.1 starts at a model symmetric in its inputs (B_j has equal
    /// columns, so it is singular): the inverse then returns u₁ = u₂, every update keeps the
    /// symmetry, and in ~0.2 % of random plants (5 of 3,000) the model never leaves it, or
    /// stays near it, and the loop settles with an offset (once the output stops moving it
    /// repeats exactly, and the frozen-sensor guard stops the learning too). With excitation
    /// the model still carries some error after 400 samples, and the slowest of 3,000
    /// surveyed plants took ~1,600 samples to come within 1e-6 (a mode near −0.97 per
    /// sample); a later random draw (the committed regression case) was still 3.6e-6 off
    /// after 3,000 and within 1e-6 after 6,000, so the tracking phase is 6,000. Another (the
    /// second committed case) converges without offset but through a mode near −0.9988 per
    /// sample (for a deadbeat inverse, 1 − g/ĝ: in one direction the model's local gain at
    /// the settled command, u₁ ≈ −2.2 where its learned cubic terms matter, is about half the
    /// plant's): after 6,000 samples the output still alternates ±5.4e-5 about the
    /// reference, with its mean within 1e-6. Hence the mean, not the last sample: an
    /// alternating transient is not an offset.
    #[test]
    fn adaptive_tracking_after_learning(seed in any::<u64>()) {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let config = structure(1);
        let model = UModel::new(config.clone()).expect("valid");
        let theta = true_parameters(&model, &mut rng);
        let adaptation = Adaptation {
            learning_rate: LearningRate::Normalised { rate: 0.5, epsilon: 1e-9 },
            robust: RobustAdaptation::default(),
        };
        let mut learner = OnlineLearner::new(model, adaptation).expect("valid");
        let mut plant = TruePlant::new(config.clone(), &theta, &[0.0, 0.0]);
        let mut u = [0.0; 2];
        for k in 0..400 {
            if k % 10 == 0 {
                u = [rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0)];
            }
            learner.observe(&plant.measure()).expect("finite");
            learner.commit(&u).expect("finite");
            plant.apply(&u);
        }
        let mut settings = UModelSettings::paper(config);
        settings.adaptation = adaptation;
        let mut imc = controller(settings, 5.0);
        imc.set_initial_parameters(learner.model().parameters()).expect("finite");
        let target = [0.6, -0.3];
        let y = run(&mut imc, &mut plant, 6000, |_| target.to_vec());
        let tail = &y[y.len() - 200..];
        for i in 0..2 {
            let mean = tail.iter().map(|y| y[i]).sum::<f64>() / tail.len() as f64;
            prop_assert!((mean - target[i]).abs() < 1e-6, "channel {i}: mean y = {mean}, r = {}", target[i]);
        }
    }

    /// Whatever it is fed (finite, huge, NaN, infinite references and measurements), the
    /// controller writes finite commands inside its limits and never panics; a NaN
    /// measurement leaves the parameters untouched.
    #[test]
    fn commands_are_always_finite_and_limited(
        inputs in prop::collection::vec(
            (prop::collection::vec(signal(), 2), prop::collection::vec(signal(), 2)),
            1..60,
        ),
        paper in any::<bool>(),
    ) {
        let config = if paper {
            UModelConfig::paper(2, 2, umv_ident::RbfConfig::paper_usv())
        } else {
            structure(3)
        };
        let mut imc = controller(UModelSettings::paper(config), 2.0);
        let mut u = vec![0.0; 2];
        for (reference, measurement) in &inputs {
            let before = imc.learner().model().parameters().to_vec();
            imc.step(reference, measurement, &mut u).expect("sizes");
            for &v in &u {
                prop_assert!(v.is_finite() && (-2.0..=2.0).contains(&v), "command {v}");
            }
            prop_assert!(imc.learner().model().parameters().iter().all(|t| t.is_finite()));
            if measurement.iter().any(|m| !m.is_finite()) {
                prop_assert_eq!(imc.learner().model().parameters(), &before[..]);
                prop_assert!(imc.diagnostics().is_some_and(|d| d.flags.non_finite_input));
            }
        }
    }
}

/// Finite values of every magnitude, and the non-finite ones.
fn signal() -> impl Strategy<Value = f64> {
    prop_oneof![
        4 => -10.0f64..10.0,
        1 => -1e300f64..1e300,
        1 => Just(f64::NAN),
        1 => Just(f64::INFINITY),
        1 => Just(f64::NEG_INFINITY),
    ]
}

#[test]
fn bad_settings_fail_at_construction() {
    let config = structure(1);
    let limits = CommandLimits::symmetric(2, 1.0).expect("valid");
    let mut settings = UModelSettings::paper(config.clone());
    assert!(UModelController::new(settings.clone(), 0.0, limits.clone()).is_err());
    assert!(settings.validate().is_ok());
    settings.filter = ImcFilter::FirstOrder {
        time_constants_s: vec![0.1],
    };
    assert!(UModelController::new(settings.clone(), H, limits.clone()).is_err());
    assert!(settings.validate().is_err());
    // τ must be finite and ≥ 0 (a = exp(−h/τ) is then a pole in [0, 1)).
    for tau in [f64::NAN, -1.0, -1e-300, f64::INFINITY, f64::NEG_INFINITY] {
        settings.filter = ImcFilter::FirstOrder {
            time_constants_s: vec![0.1, tau],
        };
        for result in [
            UModelController::new(settings.clone(), H, limits.clone()).map(|_| ()),
            settings.validate(),
        ] {
            assert!(
                matches!(
                    result,
                    Err(ControlError::OutOfRange {
                        what: "filter.time_constants_s",
                        ..
                    })
                ),
                "τ = {tau}: {result:?}"
            );
        }
    }
    settings.filter = ImcFilter::Identity;
    settings.model.degree = 0;
    assert!(UModelController::new(settings.clone(), H, limits).is_err());
    assert!(settings.validate().is_err());
    settings.model.degree = 3;
    let wrong = CommandLimits::symmetric(3, 1.0).expect("valid");
    assert!(UModelController::new(settings, H, wrong).is_err());
}

/// The commands of the first-order plant y⁺ = 0.9 y + 0.1 u + 0.002 sin(k/10), from y = 0,
/// under `controller` for the reference 0.5 then 1.
fn first_order_loop(controller: &mut UModelController, samples: usize) -> Vec<f64> {
    let (mut y, mut u) = (0.0, [0.0]);
    (0..samples)
        .map(|k| {
            let reference = if k < samples / 3 { 0.5 } else { 1.0 };
            controller
                .step(&[reference], &[y], &mut u)
                .expect("one channel");
            y = 0.9 * y + 0.1 * u[0] + 0.002 * (k as f64 * 0.1).sin();
            u[0]
        })
        .collect()
}

/// `reset` returns the controller to its state after construction: a run after a reset
/// gives bit for bit the commands of a fresh controller, frozen or adapting.
#[test]
fn a_reset_controller_repeats_a_fresh_one() {
    for adaptive in [false, true] {
        let fresh = first_order_loop(&mut crate::gate::umodel(adaptive), 150);
        let mut used = crate::gate::umodel(adaptive);
        let first = first_order_loop(&mut used, 150);
        used.reset();
        assert_eq!(
            first_order_loop(&mut used, 150),
            fresh,
            "adaptive {adaptive}"
        );
        assert_eq!(first, fresh);
    }
}

/// The inverse starts from the previous command (the paper's warm start): once the loop
/// of a perfect frozen model (the plant is the model) has settled on a constant
/// reference, the previous command already solves G(u) = x, so no solver step is taken.
/// (With the input scale 2, θ = (0.9, 0, 0.1) in scaled units is the plant
/// y⁺ = 0.9 y + 0.05 u, and the steady command 4 is twice the scale: a warm start that
/// were not the previous command divided by the scale, e.g. multiplied by it or taken
/// modulo it, would have to move.)
#[test]
fn at_a_steady_state_the_warm_start_is_the_solution() {
    let mut settings = crate::gate::umodel(false).settings().clone();
    settings.model.input_scale = vec![2.0];
    let limits = CommandLimits::symmetric(1, 5.0).expect("valid");
    let mut controller = UModelController::new(settings, H, limits).expect("valid settings");
    controller
        .set_initial_parameters(&[0.9, 0.0, 0.1])
        .expect("finite");
    let (mut y, mut u) = (0.0, [0.0]);
    for _ in 0..200 {
        controller.step(&[2.0], &[y], &mut u).expect("one channel");
        y = 0.9 * y + 0.05 * u[0];
    }
    // The steady state y = 2 needs u = 4.
    assert!((u[0] - 4.0).abs() < 1e-12, "{}", u[0]);
    controller.step(&[2.0], &[y], &mut u).expect("one channel");
    let diagnostics = controller.diagnostics().expect("a U-model reports");
    assert_eq!(diagnostics.channels, 1, "one tracked channel");
    assert_eq!(diagnostics.solver_iterations, 0);
}

/// The solver works on `u / input_scale`, so it gets the command limits divided by the input
/// scales. With an input scale of 0.5 and limits ±5, a perfect frozen model of
/// y⁺ = 0.9 y + 0.1 u (θ = (0.9, 0, 0.05) in scaled units) settles on a reference of 3 with
/// the steady command u = y = 3, and a reference of 8, which would need u = 8, with the
/// command on its limit 5.
#[test]
fn the_limits_are_scaled_with_the_inputs() {
    let mut settings = crate::gate::umodel(false).settings().clone();
    settings.model.input_scale = vec![0.5];
    let limits = CommandLimits::symmetric(1, 5.0).expect("valid");
    let mut controller = UModelController::new(settings, H, limits).expect("valid settings");
    controller
        .set_initial_parameters(&[0.9, 0.0, 0.05])
        .expect("finite");
    let (mut y, mut u) = (0.0, [0.0]);
    for (reference, steady_command) in [(3.0, 3.0), (8.0, 5.0)] {
        for _ in 0..300 {
            controller
                .step(&[reference], &[y], &mut u)
                .expect("one channel");
            y = 0.9 * y + 0.1 * u[0];
        }
        assert!(
            (u[0] - steady_command).abs() < 1e-9,
            "reference {reference}: u = {}",
            u[0]
        );
    }
}

/// A finite reference beyond the filter's state bound (10⁶ output scales) is no target: the
/// state is re-initialised from the measurement, so the perfect frozen model of
/// y⁺ = 0.9 y + 0.1 u commands what keeps the output where it is (G(u) = y: u = y), not the
/// limit that an absurd target would demand. A reference inside the bound, or on it, is
/// pursued (the command saturates at the limit 5).
#[test]
fn a_reference_beyond_the_state_bound_holds_the_output() {
    let mut controller = crate::gate::umodel(false);
    let (mut y, mut u) = (0.0, [0.0]);
    for _ in 0..100 {
        controller.step(&[0.5], &[y], &mut u).expect("one channel");
        y = 0.9 * y + 0.1 * u[0];
    }
    assert!((y - 0.5).abs() < 1e-12, "settled at {y}");
    for reference in [1.5e6, -1e7, 1e300] {
        controller
            .step(&[reference], &[y], &mut u)
            .expect("one channel");
        assert!((u[0] - y).abs() < 1e-9, "r = {reference:e}: u = {}", u[0]);
        let flags = controller.diagnostics().expect("a U-model reports").flags;
        assert!(!flags.saturated, "r = {reference:e}");
    }
    // Only a state beyond the bound is re-initialised: one on it (10⁶ exactly, the
    // mismatch of the perfect model being at round-off) is pursued too.
    for reference in [9e5, 1e6] {
        controller
            .step(&[reference], &[y], &mut u)
            .expect("one channel");
        assert_eq!(u[0], 5.0, "a reference of {reference:e} is pursued");
        y = 0.9 * y + 0.1 * u[0];
    }
}

/// The controller's name in reports: "u-model" unless renamed.
#[test]
fn the_controller_is_named_u_model_unless_renamed() {
    assert_eq!(crate::gate::umodel(false).name(), "u-model");
    let renamed = crate::gate::umodel(false).with_name("u-model-paper");
    assert_eq!(renamed.name(), "u-model-paper");
}

/// Which samples the adapting controller learns from around an unusable one, on the plant
/// y⁺ = 0.9 y + 0.1 u + 0.002 sin(k/10) (H = 1, the free response reads y_k only): the
/// pair (Φ_{k−1}, y_k) is learned at sample k. A non-finite measurement at sample k is a
/// missing sample: nothing is learned at k, nor at k + 1 (Φ_k was formed without y_k);
/// learning resumes at k + 2. A non-finite reference at k leaves y_k usable: the pair
/// (Φ_{k−1}, y_k) is learned at k, and (Φ_k, y_{k+1}) at k + 1 (Φ_k holds y_k and the held
/// command, which is what the plant received).
#[test]
fn an_unusable_sample_is_learned_around_exactly() {
    for bad_measurement in [true, false] {
        let mut controller = crate::gate::umodel(true);
        let (mut y, mut u) = (0.0, [0.0]);
        let at = 40;
        let mut adapted = Vec::new();
        for k in 0..at + 3 {
            let (reference, measured) = match (k == at, bad_measurement) {
                (true, true) => (0.5, f64::NAN),
                (true, false) => (f64::NAN, y),
                _ => (0.5, y),
            };
            controller
                .step(&[reference], &[measured], &mut u)
                .expect("one channel");
            adapted.push(controller.diagnostics().expect("reports").flags.adapted);
            y = 0.9 * y + 0.1 * u[0] + 0.002 * (k as f64 * 0.1).sin();
        }
        let expected = if bad_measurement {
            [true, false, false, true]
        } else {
            [true, true, true, true]
        };
        assert_eq!(
            adapted[at - 1..],
            expected,
            "non-finite measurement: {bad_measurement}"
        );
    }
}

/// When the previous command sits on a flat point of G, Newton cannot leave it, and the
/// inverse solves again from the centre of the limits (the zero command). The perfect
/// frozen model y_{k+1} = 0.3 − 2u + u² (a bias and B₁ = −2, B₂ = 1; no output feedback)
/// under limits [−5, 1]: the first reference 0.3 − 1.5 lies below the minimum 0.3 − 1 of G,
/// so the command ends on the limit u = 1, the minimiser, where G′ = 0; the next reference
/// 0.3 + 0.44 is reached at (u − 1)² = 1.44, by the root u = −0.2 inside the limits, which
/// only the restart from 0 finds.
#[test]
fn from_a_flat_warm_start_the_inverse_restarts_from_the_centre() {
    let config = crate::gate::one_output_config(1, 2, false, 0.1);
    let mut settings = UModelSettings::paper(config);
    settings.adaptive = false;
    let limits = CommandLimits::new(vec![-5.0], vec![1.0]).expect("valid");
    let mut controller = UModelController::new(settings, H, limits).expect("valid settings");
    controller
        .set_initial_parameters(&[0.3, -2.0, 1.0])
        .expect("finite");
    let plant = |u: f64| 0.3 - 2.0 * u + u * u;
    let mut u = [0.0];
    controller
        .step(&[0.3 - 1.5], &[0.0], &mut u)
        .expect("one channel");
    assert_eq!(u[0], 1.0, "the minimiser, on the limit");
    controller
        .step(&[0.3 + 0.44], &[plant(u[0])], &mut u)
        .expect("one channel");
    assert!((u[0] + 0.2).abs() < 1e-9, "u = {}", u[0]);
}

/// After a re-centring the model learns again only from pairs whose regressor was formed
/// once the gate judges again: H samples refill the history, [`WARM_UP`] warm the gate and
/// H more complete the pair. So adaptation stays off for exactly 2H + WARM_UP admitted
/// samples, the re-centring one included, and is back on at the next: for H = 1, and for
/// H = 2 (θ = (0.81, 0, 0.19): y_{k+2} of the plant under a held command).
#[test]
fn learning_resumes_two_horizons_and_a_warm_up_after_a_recentring() {
    for (horizon, theta) in [(1, [0.9, 0.0, 0.1]), (2, [0.81, 0.0, 0.19])] {
        let mut settings = crate::gate::umodel(true).settings().clone();
        settings.model.horizon = umv_ident::Horizon::Uniform(horizon);
        let limits = CommandLimits::symmetric(1, 5.0).expect("valid");
        let mut controller = UModelController::new(settings, H, limits).expect("valid settings");
        controller.set_initial_parameters(&theta).expect("finite");
        let suspended = 2 * horizon + WARM_UP;
        let (mut y, mut u) = (0.0, [0.0]);
        // Admitted samples since the first re-centring.
        let mut since = None;
        let mut resumed = false;
        for k in 0..400 {
            // From sample 100 on the sensor reads 50 more: a persistent step.
            let measured = if k < 100 { y } else { y + 50.0 };
            controller
                .step(&[0.5], &[measured], &mut u)
                .expect("one channel");
            let flags = controller.diagnostics().expect("a U-model reports").flags;
            if flags.gate_recentred && since.is_none() {
                since = Some(0);
            }
            if let Some(j) = since
                && !flags.gated
            {
                assert_eq!(
                    controller.learner().is_adapting(),
                    j >= suspended,
                    "H = {horizon}: admitted sample {j} after the re-centring"
                );
                if j > suspended + 3 {
                    resumed = true;
                    break;
                }
                since = Some(j + 1);
            }
            // A small disturbance keeps the measurements from repeating (a stale sample is
            // not judged).
            y = 0.9 * y + 0.1 * u[0] + 0.002 * (k as f64 * 0.1).sin();
        }
        assert!(
            resumed,
            "H = {horizon}: the step never re-centred the gate, or learning never resumed"
        );
    }
}

/// A filter state beyond `STATE_BOUND_SCALED` output scales (here from the finite reference
/// 10³⁰⁰) is re-initialised from the measurement: the target becomes y, and a perfect frozen
/// model of y⁺ = 0.9 y + 0.1 u commands the u that holds it, u = y (not the limit the
/// huge target would ask for), with the identity filter and with a first-order one.
#[test]
fn a_runaway_filter_state_restarts_from_the_measurement() {
    for filter in [
        ImcFilter::Identity,
        ImcFilter::FirstOrder {
            time_constants_s: vec![0.05],
        },
    ] {
        let mut settings = crate::gate::umodel(false).settings().clone();
        settings.filter = filter;
        let mut controller = UModelController::new(
            settings,
            0.01,
            CommandLimits::symmetric(1, 5.0).expect("limits"),
        )
        .expect("valid");
        controller
            .set_initial_parameters(&[0.9, 0.0, 0.1])
            .expect("finite");
        let mut u = [0.0];
        controller
            .step(&[1e300], &[2.0], &mut u)
            .expect("one channel");
        assert!((u[0] - 2.0).abs() < 1e-9, "u = {}", u[0]);
    }
}

/// A frozen model with G(u) = u³ − 3u (scaled units, a zero bias) under the limits [−1, 1]
/// and a per-sample budget: after a first sample that leaves the command at u = 1, the
/// command and diagnostics of a second sample whose target is −1 (measurement −2 = G(1), as
/// predicted, and reference −1).
fn second_sample_of_the_cubic(budget: u32) -> (f64, umv_control::Diagnostics) {
    let config = crate::gate::one_output_config(1, 3, false, 0.0);
    let mut settings = UModelSettings::paper(config);
    settings.adaptive = false;
    settings.solver.sample_budget = budget;
    let mut controller = UModelController::new(
        settings,
        H,
        CommandLimits::symmetric(1, 1.0).expect("valid"),
    )
    .expect("valid");
    controller
        .set_initial_parameters(&[0.0, -3.0, 0.0, 1.0])
        .expect("finite");
    let mut u = [0.0];
    // Below the least value G(1) = −2 on the limits: Newton from 0 lands on u = 1, where
    // G′ = 0.
    controller
        .step(&[-3.0], &[0.0], &mut u)
        .expect("one channel");
    assert_eq!(u[0], 1.0);
    controller
        .step(&[-1.0], &[-2.0], &mut u)
        .expect("one channel");
    (u[0], *controller.diagnostics().expect("a U-model reports"))
}

/// When the warm start sits where G′ = 0 (the previous command u = 1, at the limit), the
/// first solve stops at once and the inverse restarts from the centre of the limits: with
/// the default budget it finds the root of u³ − 3u + 1 in [−1, 1], 2 cos(4π/9); with a
/// budget of one step the restart spends it without converging, and says so.
#[test]
fn a_stalled_warm_start_restarts_from_the_centre_within_the_budget() {
    let (u, diagnostics) = second_sample_of_the_cubic(10);
    let root = 2.0 * (4.0 * std::f64::consts::PI / 9.0).cos();
    assert!((u - root).abs() < 1e-9, "u = {u}, root {root}");
    assert!(
        !diagnostics.flags.inverse_budget_exhausted,
        "{diagnostics:?}"
    );

    let (u, diagnostics) = second_sample_of_the_cubic(1);
    // One Newton step from 0: Δ = (−1 − G(0)) / G′(0) = 1/3.
    assert!((u - 1.0 / 3.0).abs() < 1e-15, "u = {u}");
    assert_eq!(diagnostics.solver_iterations, 1);
    assert!(
        diagnostics.flags.inverse_budget_exhausted,
        "{diagnostics:?}"
    );
}

/// The Eq. 58 flag of an adapting step is its definition, "some updated row has
/// μ‖Φ‖² ∉ (0, 2)", from the step's own learning rate and regressor norm: a fixed μ = 10
/// violates it at every update (the bias alone makes ‖Φ‖² ≥ 1), nLMS with μ̄ = 0.3 never
/// (μ‖Φ‖² = 0.3 ‖Φ‖²/(ε + ‖Φ‖²) < 0.3). On the plant y⁺ = 0.9 y + 0.1 u + 0.002 sin(k/10).
#[test]
fn the_learning_rate_bound_flag_follows_eq_58() {
    for (learning_rate, violated) in [
        (LearningRate::Fixed { rate: 10.0 }, true),
        (
            LearningRate::Normalised {
                rate: 0.3,
                epsilon: 1e-6,
            },
            false,
        ),
    ] {
        let mut settings = crate::gate::umodel(true).settings().clone();
        settings.adaptation.learning_rate = learning_rate;
        let limits = CommandLimits::symmetric(1, 5.0).expect("valid");
        let mut controller = UModelController::new(settings, H, limits).expect("valid settings");
        let (mut y, mut u) = (0.0, [0.0]);
        let mut updates = 0;
        for k in 0..30 {
            controller.step(&[0.5], &[y], &mut u).expect("one channel");
            let diagnostics = controller.diagnostics().expect("a U-model reports");
            if diagnostics.flags.adapted {
                updates += 1;
                let product = diagnostics.learning_rate[0] * diagnostics.regressor_norm_sq[0];
                assert_eq!(
                    diagnostics.flags.learning_rate_bound_violated,
                    !(product > 0.0 && product < 2.0),
                    "{learning_rate:?}, sample {k}: μ‖Φ‖² = {product}"
                );
                assert_eq!(
                    diagnostics.flags.learning_rate_bound_violated, violated,
                    "{learning_rate:?}, sample {k}"
                );
            }
            y = 0.9 * y + 0.1 * u[0] + 0.002 * (k as f64 * 0.1).sin();
        }
        assert!(updates > 20, "{learning_rate:?}: {updates} updates");
    }
}

/// Settings that name only the model are the paper's structure, `UModelSettings::paper`
/// (Section IV-D.3): the model adapts online (an omitted `adaptive` is `true`; a frozen
/// model is asked for by name), with the paper's nLMS, no IMC filter, and the default solver
/// and gate.
#[test]
fn settings_that_name_only_the_model_are_the_papers() {
    let config = crate::gate::one_output_config(1, 3, true, 0.1);
    let json = serde_json::json!({ "model": serde_json::to_value(&config).expect("serialises") });
    let settings: UModelSettings = serde_json::from_value(json).expect("parses");
    assert!(settings.adaptive);
    assert_eq!(settings, UModelSettings::paper(config));
}

/// The budget flag means that the per-sample budget was spent without converging
/// (`StepFlags::inverse_budget_exhausted`), not that a solve stopped unconverged: with the
/// solver's own cap of one step below a budget of ten, a first sample (warm start 0, the
/// centre of the limits [−1, 1], so no restart) takes one Newton step of G(u) = u³ − 3u
/// towards −1, Δ = (−1 − G(0)) / G′(0) = 1/3, and stops unconverged with nine steps of the
/// budget left: the flag stays down.
#[test]
fn a_solve_capped_below_the_budget_does_not_exhaust_it() {
    let config = crate::gate::one_output_config(1, 3, false, 0.0);
    let mut settings = UModelSettings::paper(config);
    settings.adaptive = false;
    settings.solver.max_iterations = 1;
    settings.solver.sample_budget = 10;
    let mut controller = UModelController::new(
        settings,
        H,
        CommandLimits::symmetric(1, 1.0).expect("valid"),
    )
    .expect("valid");
    controller
        .set_initial_parameters(&[0.0, -3.0, 0.0, 1.0])
        .expect("finite");
    let mut u = [0.0];
    controller
        .step(&[-1.0], &[0.0], &mut u)
        .expect("one channel");
    let diagnostics = controller.diagnostics().expect("a U-model reports");
    assert!((u[0] - 1.0 / 3.0).abs() < 1e-15, "u = {}", u[0]);
    assert_eq!(diagnostics.solver_iterations, 1);
    assert!(diagnostics.solver_residual > 0.03, "{diagnostics:?}");
    assert!(
        !diagnostics.flags.inverse_budget_exhausted,
        "{diagnostics:?}"
    );
}

/// A wide model (more commands than outputs) is solved from the centre of the limits at
/// every sample, so its command is the limited minimum-norm solution whatever the previous
/// command left in the null space (docs/DESIGN.md §6.1). The frozen model y⁺ = u₁ + u₂
/// (θ = (b, B₁) = (0, 1, 1)) under u₁ ∈ [−1, 1], u₂ ∈ [−5, 5]: the reference 4 needs u₁ + u₂
/// = 4, so u₁ ≤ 1 < u₂; the reference 0.5 is then reached by the minimum-norm (0.25, 0.25),
/// one Newton step from the centre, where a solve from the previous command (u₁, 4 − u₁)
/// would move both entries by the same −1.75 and never make them equal.
#[test]
fn a_wide_model_is_solved_from_the_centre_of_the_limits() {
    let mut settings = UModelSettings::paper(crate::gate::one_output_config(2, 1, false, 0.0));
    settings.adaptive = false;
    let limits = CommandLimits::new(vec![-1.0, -5.0], vec![1.0, 5.0]).expect("limits");
    let mut controller = UModelController::new(settings, H, limits).expect("valid");
    controller
        .set_initial_parameters(&[0.0, 1.0, 1.0])
        .expect("finite");
    let mut u = [0.0; 2];
    controller.step(&[4.0], &[0.0], &mut u).expect("sizes");
    assert!((u[0] + u[1] - 4.0).abs() < 1e-9, "u = {u:?}");
    assert!(u[0] <= 1.0 && u[1] >= 3.0, "u = {u:?}");
    // The plant is the model: the measurement is what it predicts, so no mismatch.
    let y = u[0] + u[1];
    controller.step(&[0.5], &[y], &mut u).expect("sizes");
    assert!(
        (u[0] - 0.25).abs() < 1e-12 && (u[1] - 0.25).abs() < 1e-12,
        "u = {u:?}"
    );
}

/// The filter state's bound is in output scales (`STATE_BOUND_SCALED`,
/// 10⁶): with an output scale of 100 (the model y_s⁺ = 0.9 y_s + 0.1 u in scaled units, i.e.
/// the plant y⁺ = 0.9 y + 10 u), a reference of 10⁷ (10⁵ scales) is pursued, the command
/// going to its limit 5, and one of 2·10⁸ (2·10⁶ scales) is not: the state restarts from
/// the measurement and the command holds the output.
#[test]
fn the_state_bound_is_in_output_scales() {
    let mut config = crate::gate::one_output_config(1, 1, true, 0.1);
    config.output_scale = vec![100.0];
    let mut settings = UModelSettings::paper(config);
    settings.adaptive = false;
    let mut controller = UModelController::new(
        settings,
        H,
        CommandLimits::symmetric(1, 5.0).expect("limits"),
    )
    .expect("valid");
    controller
        .set_initial_parameters(&[0.9, 0.0, 0.1])
        .expect("finite");
    let (mut y, mut u) = (0.0, [0.0]);
    for _ in 0..100 {
        controller.step(&[50.0], &[y], &mut u).expect("one channel");
        y = 0.9 * y + 10.0 * u[0];
    }
    assert!((y - 50.0).abs() < 1e-9, "settled at {y}");
    controller.step(&[1e7], &[y], &mut u).expect("one channel");
    assert_eq!(u[0], 5.0, "a reference of 10⁵ scales is pursued");
    y = 0.9 * y + 10.0 * u[0];
    controller.step(&[2e8], &[y], &mut u).expect("one channel");
    // G(u) = y_s: 0.9 y_s + 0.1 u = y_s.
    assert!((u[0] - y / 100.0).abs() < 1e-9, "u = {}, y = {y}", u[0]);
}
