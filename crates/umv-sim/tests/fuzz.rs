//! Guarantees under hostile inputs, as property tests over random finite, huge, NaN and
//! infinite values:
//!
//! 1. no controller of any shipped scenario ever emits a non-finite or out-of-limit command,
//!    whatever its reference and measurement sequences;
//! 2. NaN or frozen measurements never change the U-model's parameters;
//! 3. after a sensor dropout (NaN or frozen samples) ends, tracking recovers;
//! 4. the learning-rate bound of Eq. 58 is monitored at every update and a violation is
//!    flagged in the diagnostics;
//! 5. scenario files: arbitrary text and structurally valid TOML with extreme values never
//!    make parsing and validation panic, and every error is a `ScenarioError::Invalid`
//!    naming the offending field.

use std::sync::{Mutex, OnceLock};

use proptest::prelude::*;
use umv_control::{CommandLimits, Controller, UModelController};
use umv_ident::LearningRate;
use umv_scenario::{ControllerSpec, EventSpec, PlantSpec, Scenario, ScenarioError};
use umv_sim::{BoxedController, RunOptions, Vehicle, build, build_umodel};

use crate::support;

/// Every scenario shipped in `scenarios/`, parsed.
fn shipped() -> Vec<Scenario> {
    support::shipped()
        .iter()
        .map(|(file, text)| Scenario::from_toml(text, file).unwrap_or_else(|e| panic!("{e}")))
        .collect()
}

/// One built controller with the box its commands must stay in.
struct Built {
    label: String,
    controller: BoxedController,
    limits: CommandLimits,
    vehicle: Vehicle,
    sample_period_s: f64,
}

/// Every distinct (plant, controller) pair of the shipped scenarios, built once through
/// `umv_sim::build` (batch-initialised U-models fit their excitation run).
fn built() -> &'static Mutex<Vec<Built>> {
    static BUILT: OnceLock<Mutex<Vec<Built>>> = OnceLock::new();
    BUILT.get_or_init(|| {
        let mut seen: Vec<(PlantSpec, ControllerSpec)> = Vec::new();
        let mut all = Vec::new();
        for scenario in shipped() {
            let nominal = Vehicle::new(&scenario.plant, None).expect("nominal plant");
            for spec in &scenario.controllers {
                let key = (scenario.plant.clone(), spec.clone());
                if seen.contains(&key) {
                    continue;
                }
                seen.push(key);
                let vehicle = nominal
                    .clone()
                    .with_commands(spec.commands())
                    .expect("interface");
                let limits = vehicle.command_limits(&scenario.plant).expect("limits");
                let controller = build(&scenario, spec, &vehicle, scenario.seed)
                    .unwrap_or_else(|e| panic!("{} {}: {e}", scenario.name, spec.name()));
                all.push(Built {
                    label: format!("{}/{}", scenario.name, spec.name()),
                    controller,
                    limits: limits.clone(),
                    vehicle: vehicle.clone(),
                    sample_period_s: scenario.sample_period_s,
                });
            }
        }
        Mutex::new(all)
    })
}

/// A hostile number: mostly ordinary, often huge, NaN, ±∞, the extremes or subnormal.
fn hostile() -> impl Strategy<Value = f64> {
    prop_oneof![
        6 => -1e3..1e3f64,
        2 => prop::num::f64::ANY,
        1 => Just(f64::NAN),
        1 => Just(f64::INFINITY),
        1 => Just(f64::NEG_INFINITY),
        1 => Just(f64::MAX),
        1 => Just(-f64::MAX),
        1 => prop_oneof![Just(1e300), Just(-1e300), Just(1e-310), Just(0.0), Just(-0.0)],
    ]
}

/// Checks a command against its limits.
fn admissible(command: &[f64], limits: &CommandLimits) -> Result<(), String> {
    for (i, &u) in command.iter().enumerate() {
        if !(u.is_finite() && limits.lower()[i] <= u && u <= limits.upper()[i]) {
            return Err(format!(
                "command[{i}] = {u} outside [{}, {}]",
                limits.lower()[i],
                limits.upper()[i]
            ));
        }
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    /// Guarantee 1 on arbitrary sequences: the controller is reset, then fed the
    /// reference and measurement vectors of the sequence, one sample each.
    #[test]
    fn no_controller_emits_a_non_finite_or_out_of_limit_command(
        pick in any::<prop::sample::Index>(),
        sequence in prop::collection::vec(
            (prop::collection::vec(hostile(), 4), prop::collection::vec(hostile(), 4)),
            1..150,
        ),
    ) {
        let mut all = built().lock().unwrap_or_else(std::sync::PoisonError::into_inner);
        let index = pick.index(all.len());
        let built = &mut all[index];
        let controller = &mut built.controller;
        controller.reset();
        let mut command = vec![0.0; controller.command_dim()];
        let (r, m) = (controller.reference_dim(), controller.measurement_dim());
        for (k, (reference, measurement)) in sequence.iter().enumerate() {
            controller
                .step(&reference[..r], &measurement[..m], &mut command)
                .map_err(|e| TestCaseError::fail(format!("{}: {e}", built.label)))?;
            admissible(&command, &built.limits)
                .map_err(|e| TestCaseError::fail(format!("{} at sample {k}: {e}", built.label)))?;
        }
    }

    /// Guarantee 1 in closed loop: the controller drives its vehicle towards a random
    /// reference, and the measurements it gets are corrupted at random (each entry replaced
    /// by a hostile value with probability 1/8), so that its state (adapted parameters,
    /// filters, integrators) is realistic when the garbage arrives.
    #[test]
    fn no_controller_emits_a_bad_command_in_a_corrupted_closed_loop(
        pick in any::<prop::sample::Index>(),
        target in prop::collection::vec(-10.0..10.0f64, 4),
        corruption in prop::collection::vec(
            (prop::bool::weighted(0.125), hostile()),
            4 * 400,
        ),
    ) {
        let mut all = built().lock().unwrap_or_else(std::sync::PoisonError::into_inner);
        let index = pick.index(all.len());
        let built = &mut all[index];
        let mut vehicle = built.vehicle.clone();
        let controller = &mut built.controller;
        controller.reset();
        let (r, m) = (controller.reference_dim(), controller.measurement_dim());
        let mut command = vec![0.0; controller.command_dim()];
        let mut y = vec![0.0; vehicle.measured()];
        for k in 0..400 {
            vehicle.measure(&mut y);
            for (i, value) in y.iter_mut().enumerate() {
                let (corrupt, hostile) = corruption[4 * k + i];
                if corrupt {
                    *value = hostile;
                }
            }
            controller
                .step(&target[..r], &y[..m], &mut command)
                .map_err(|e| TestCaseError::fail(format!("{}: {e}", built.label)))?;
            admissible(&command, &built.limits)
                .map_err(|e| TestCaseError::fail(format!("{} at sample {k}: {e}", built.label)))?;
            if vehicle.step(built.sample_period_s, &command).is_err() {
                // A diverging plant (e.g. the unlimited ROV) ends the case; the commands
                // up to here were checked.
                break;
            }
        }
    }
}

/// Every distinct adaptive U-model of the shipped scenarios, with its nominal vehicle and
/// sample period.
fn adaptive_umodels() -> &'static Vec<(String, UModelController, Vehicle, f64)> {
    static MODELS: OnceLock<Vec<(String, UModelController, Vehicle, f64)>> = OnceLock::new();
    MODELS.get_or_init(|| {
        let mut seen = Vec::new();
        let mut all = Vec::new();
        for scenario in shipped() {
            let nominal = Vehicle::new(&scenario.plant, None).expect("nominal plant");
            for spec in &scenario.controllers {
                let ControllerSpec::Umodel(umodel) = spec else {
                    continue;
                };
                let vehicle = nominal
                    .clone()
                    .with_commands(umodel.commands)
                    .expect("interface");
                let key = (scenario.plant.clone(), spec.clone());
                if !umodel.settings.adaptive || seen.contains(&key) {
                    continue;
                }
                seen.push(key);
                let controller =
                    build_umodel(&scenario, umodel, &vehicle, scenario.seed).expect("builds");
                all.push((
                    format!("{}/{}", scenario.name, spec.name()),
                    controller,
                    vehicle.clone(),
                    scenario.sample_period_s,
                ));
            }
        }
        assert!(all.len() >= 8, "adaptive U-models of the shipped scenarios");
        all
    })
}

/// What a dropout feeds the controller.
#[derive(Debug, Clone)]
enum Dropout {
    /// Per sample: a channel forced non-finite (an index into the tracked channels) with its
    /// value, and per channel Some(non-finite value) or None (the true value).
    NonFinite(Vec<(prop::sample::Index, f64, Vec<Option<f64>>)>),
    /// The last measurement repeated `n` times.
    Frozen(usize),
}

fn non_finite() -> impl Strategy<Value = f64> {
    prop_oneof![
        Just(f64::NAN),
        Just(f64::INFINITY),
        Just(f64::NEG_INFINITY),
        Just(-f64::NAN)
    ]
}

fn dropout() -> impl Strategy<Value = Dropout> {
    prop_oneof![
        prop::collection::vec(
            (
                any::<prop::sample::Index>(),
                non_finite(),
                prop::collection::vec(prop::option::weighted(0.3, non_finite()), 4)
            ),
            1..300
        )
        .prop_map(Dropout::NonFinite),
        (1..300usize).prop_map(Dropout::Frozen),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    /// Guarantee 2: closed loop for `warm_up` samples towards a random target, then the
    /// dropout; the parameters after the dropout are bit-identical to those before it.
    /// Then the loop goes on: the parameters stay finite and the commands admissible.
    #[test]
    fn nan_and_frozen_measurements_never_change_the_umodel_parameters(
        pick in any::<prop::sample::Index>(),
        target in prop::collection::vec(-5.0..5.0f64, 4),
        warm_up in 1..500usize,
        dropout in dropout(),
    ) {
        let models = adaptive_umodels();
        let (label, prototype, vehicle, h) = &models[pick.index(models.len())];
        let mut controller = prototype.clone();
        let mut vehicle = vehicle.clone();
        let tracked = controller.reference_dim();
        let target = &target[..tracked];
        let limits = controller.limits().clone();
        let mut command = vec![0.0; controller.command_dim()];
        let mut y = vec![0.0; vehicle.measured()];
        let mut last = vec![0.0; tracked];
        let step = |controller: &mut UModelController,
                        vehicle: &mut Vehicle,
                        given: &[f64],
                        command: &mut [f64]|
         -> Result<bool, TestCaseError> {
            controller
                .step(target, given, command)
                .map_err(|e| TestCaseError::fail(format!("{label}: {e}")))?;
            admissible(command, &limits).map_err(|e| TestCaseError::fail(format!("{label}: {e}")))?;
            Ok(vehicle.step(*h, command).is_ok())
        };
        for _ in 0..warm_up {
            vehicle.measure(&mut y);
            last.copy_from_slice(&y[..tracked]);
            if !step(&mut controller, &mut vehicle, &last, &mut command)? {
                return Ok(());
            }
        }
        let before = controller.learner().model().parameters().to_vec();
        let samples = match &dropout {
            Dropout::NonFinite(samples) => samples.len(),
            Dropout::Frozen(n) => *n,
        };
        for k in 0..samples {
            vehicle.measure(&mut y);
            let given: Vec<f64> = match &dropout {
                Dropout::NonFinite(samples) => {
                    let (forced, value, rest) = &samples[k];
                    let mut given: Vec<f64> =
                        (0..tracked).map(|i| rest[i].unwrap_or(y[i])).collect();
                    given[forced.index(tracked)] = *value;
                    given
                }
                Dropout::Frozen(_) => last.clone(),
            };
            let ok = step(&mut controller, &mut vehicle, &given, &mut command)?;
            let flags = controller.diagnostics().map(|d| d.flags).unwrap_or_default();
            match dropout {
                Dropout::NonFinite(_) => prop_assert!(flags.non_finite_input),
                Dropout::Frozen(_) => prop_assert!(flags.stale_input),
            }
            prop_assert!(!flags.adapted, "{label}: adapted during the dropout");
            if !ok {
                break;
            }
        }
        let after = controller.learner().model().parameters();
        prop_assert!(
            before.iter().zip(after).all(|(a, b)| a.to_bits() == b.to_bits()),
            "{label}: the parameters changed during a {samples}-sample dropout"
        );
        for _ in 0..200 {
            vehicle.measure(&mut y);
            if !step(&mut controller, &mut vehicle, &y[..tracked], &mut command)? {
                break;
            }
        }
        prop_assert!(controller.learner().model().parameters().iter().all(|p| p.is_finite()));
    }
}

/// The largest |r − y| of each tracked channel over the last `tail_s` of a run.
fn final_error(record: &umv_sim::Record, tail_s: f64) -> Vec<f64> {
    let end = record.time_s.last().copied().unwrap_or(0.0);
    (0..record.tracked)
        .map(|c| {
            record
                .time_s
                .iter()
                .zip(record.error(c))
                .filter(|(t, _)| **t >= end - tail_s)
                .fold(0.0f64, |worst, (_, e)| worst.max(e.abs()))
        })
        .collect()
}

/// Controllers whose nominal run ends within the bound but whose loop is bistable: the
/// smallest perturbation can send it to a second attractor, so "ends within the bound after
/// a dropout" is not a property of their recovery. The USV's `u-model-adaptive-mu0.3` (the
/// paper's rate μ̄ = 0.3, a sweep-only study variant) has a saturated surge limit cycle
/// beside its equilibrium: over a grid of frozen dropouts (0.05–2 s at 40, 100, 168.5 and
/// 200 s) 4 of 16 end in it, against none for `u-model`, `u-model-adaptive` (μ̄ = 0.05) and
/// `u-model-adaptive-kappa0.9`. [`the_mu03_variant_has_a_saturated_surge_limit_cycle`]
/// checks the second attractor is there, so this list cannot outlive its reason.
const BISTABLE: &[(&str, &str)] = &[("usv_sweep.toml", "u-model-adaptive-mu0.3")];

/// The controllers of a sweep scenario whose nominal run ends within the sweep's success
/// bound, less the [`BISTABLE`] ones, with that scenario.
fn recovering(file: &str) -> &'static (Scenario, Vec<ControllerSpec>) {
    static ROV: OnceLock<(Scenario, Vec<ControllerSpec>)> = OnceLock::new();
    static USV: OnceLock<(Scenario, Vec<ControllerSpec>)> = OnceLock::new();
    let cell = if file.starts_with("rov") { &ROV } else { &USV };
    cell.get_or_init(|| {
        let scenario = support::scenario(file);
        let bound = scenario
            .sweep
            .as_ref()
            .expect("sweep")
            .success
            .error_bound
            .clone();
        let eligible = scenario
            .controllers
            .iter()
            .filter(|spec| !BISTABLE.contains(&(file, spec.name())))
            .filter(|spec| {
                let record =
                    umv_sim::simulate(&scenario, spec, &RunOptions::default()).expect("runs");
                final_error(&record, 2.0)
                    .iter()
                    .zip(&bound)
                    .all(|(e, b)| e <= b)
            })
            .cloned()
            .collect::<Vec<_>>();
        assert!(
            eligible.len() >= 6,
            "{file}: {} controllers end within the bound",
            eligible.len()
        );
        (scenario, eligible)
    })
}

/// Guarantee 3: a controller that ends within the sweep's bound without a dropout ends
/// within it with one (NaN or frozen samples for `duration_s` from `start_s`).
fn recovers(
    file: &str,
    pick: prop::sample::Index,
    start_s: f64,
    duration_s: f64,
    frozen: bool,
) -> Result<(), TestCaseError> {
    let (scenario, eligible) = recovering(file);
    let spec = &eligible[pick.index(eligible.len())];
    let options = RunOptions {
        extra_events: vec![EventSpec::SensorDropout {
            time_s: start_s,
            duration_s,
            frozen,
        }],
        ..RunOptions::default()
    };
    let record = umv_sim::simulate(scenario, spec, &options).expect("runs");
    prop_assert!(record.failure.is_none() && record.all_finite());
    let held = record.flags.iter().filter(|f| f.non_finite_input).count();
    if !frozen {
        // The dropout reached the controller.
        prop_assert!(held > 0);
    }
    let bound = &scenario.sweep.as_ref().expect("sweep").success.error_bound;
    let error = final_error(&record, 2.0);
    prop_assert!(
        error.iter().zip(bound).all(|(e, b)| e <= b),
        "{}: final error {error:?} above {bound:?} after a dropout at {start_s} s for {duration_s} s (frozen: {frozen})",
        spec.name()
    );
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]

    #[test]
    fn rov_tracking_recovers_after_a_dropout(
        pick in any::<prop::sample::Index>(),
        start_s in 5.0..25.0f64,
        duration_s in 0.05..3.0f64,
        frozen in any::<bool>(),
    ) {
        recovers("rov_sweep.toml", pick, start_s, duration_s, frozen)?;
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 6, ..ProptestConfig::default() })]

    #[test]
    fn usv_tracking_recovers_after_a_dropout(
        pick in any::<prop::sample::Index>(),
        start_s in 10.0..220.0f64,
        duration_s in 0.05..3.0f64,
        frozen in any::<bool>(),
    ) {
        recovers("usv_sweep.toml", pick, start_s, duration_s, frozen)?;
    }
}

/// The second attractor behind [`BISTABLE`]: `u-model-adaptive-mu0.3` ends within the
/// USV's bound without a fault, and after a frozen dropout of 0.85 s at 168.5 s (found by
/// `usv_tracking_recovers_after_a_dropout`; the plant barely moves while the sensor is
/// frozen) its surge loop ends in a limit cycle: the speed error above the bound and the
/// thruster command reaching its limit of 2 again and again in the last 10 s.
#[test]
fn the_mu03_variant_has_a_saturated_surge_limit_cycle() {
    let scenario = support::scenario("usv_sweep.toml");
    let spec = scenario
        .controller("u-model-adaptive-mu0.3")
        .expect("exists");
    let bound = &scenario.sweep.as_ref().expect("sweep").success.error_bound;
    let nominal = umv_sim::simulate(&scenario, spec, &RunOptions::default()).expect("runs");
    assert!(final_error(&nominal, 2.0)[1] <= bound[1]);
    let options = RunOptions {
        extra_events: vec![EventSpec::SensorDropout {
            time_s: 168.53268438516054,
            duration_s: 0.8532674048827,
            frozen: true,
        }],
        ..RunOptions::default()
    };
    let record = umv_sim::simulate(&scenario, spec, &options).expect("runs");
    assert!(final_error(&record, 2.0)[1] > bound[1]);
    let end = record.time_s.last().copied().expect("samples");
    let thrust = umv_sim::Record::channel(&record.command, record.commands, 1);
    let mut at_limit = record
        .time_s
        .iter()
        .zip(thrust)
        .filter(|(t, _)| **t >= end - 10.0)
        .map(|(_, u)| u >= 2.0 - 1e-9)
        .collect::<Vec<_>>();
    at_limit.dedup();
    // Each visit to the limit is one `true` run after dedup: at least two visits in 10 s.
    let visits = at_limit.iter().filter(|&&limit| limit).count();
    assert!(
        visits >= 2,
        "{visits} visits to the thruster limit in the last 10 s"
    );
}

/// The paper's U-model of the ROV (H = 1, so the update at sample k uses Φ_{k−1}, the
/// regressor the learner holds after step k − 1) with learning rate `rate`.
fn paper_umodel(rate: LearningRate) -> UModelController {
    static SCENARIO: OnceLock<Scenario> = OnceLock::new();
    let scenario = SCENARIO.get_or_init(|| support::scenario("rov_paper.toml"));
    let ControllerSpec::Umodel(spec) = scenario.controller("u-model-paper").expect("exists") else {
        panic!("a U-model")
    };
    let mut spec = spec.clone();
    spec.settings.adaptation.learning_rate = rate;
    let vehicle = Vehicle::new(&scenario.plant, None).expect("plant");
    build_umodel(scenario, &spec, &vehicle, 1).expect("builds")
}

/// Steps the controller through `measurements` (references `references`) and returns, per
/// update, (the flag, whether some active row had μ‖Φ‖² outside (0, 2) with ‖Φ‖² computed
/// here from the regressor of the previous step, and μ from the rule).
fn flags_and_expectations(
    controller: &mut UModelController,
    rate: LearningRate,
    measurements: &[Vec<f64>],
    references: &[Vec<f64>],
) -> Vec<(bool, bool)> {
    let rows = controller.reference_dim();
    let p = controller.learner().model().row_len();
    let mut command = vec![0.0; controller.command_dim()];
    let mut previous_norms: Option<Vec<f64>> = None;
    let mut seen = Vec::new();
    for (y, r) in measurements.iter().zip(references) {
        controller
            .step(&r[..rows], &y[..rows], &mut command)
            .expect("dimensions");
        let diagnostics = *controller.diagnostics().expect("kept");
        if let Some(norms) = &previous_norms {
            let active: Vec<usize> = (0..rows)
                .filter(|&i| diagnostics.learning_rate[i] > 0.0)
                .collect();
            if !active.is_empty() {
                let violated = active.iter().any(|&i| {
                    let mu = rate.step(norms[i], i).expect("positive");
                    let product = mu * norms[i];
                    !(product > 0.0 && product < 2.0)
                });
                for &i in &active {
                    let relative =
                        (diagnostics.regressor_norm_sq[i] - norms[i]).abs() / norms[i].max(1e-300);
                    assert!(
                        relative < 1e-12,
                        "‖Φ‖² {} vs {}",
                        diagnostics.regressor_norm_sq[i],
                        norms[i]
                    );
                }
                seen.push((diagnostics.flags.learning_rate_bound_violated, violated));
            }
        }
        let phi = controller.learner().current_regressor();
        previous_norms = Some(
            (0..rows)
                .map(|i| phi[i * p..(i + 1) * p].iter().map(|v| v * v).sum())
                .collect(),
        );
    }
    seen
}

/// Measurements within the RBF centres (0 to 10 m), so that every row has ‖Φ‖² ≥ φ_max² ≥
/// exp(−1/8)² (a centre within half a spacing β of z), and references anywhere near.
fn signals(len: usize) -> impl Strategy<Value = (Vec<Vec<f64>>, Vec<Vec<f64>>)> {
    (
        prop::collection::vec(prop::collection::vec(0.0..10.0f64, 3), len),
        prop::collection::vec(prop::collection::vec(-10.0..10.0f64, 3), len),
    )
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    /// Guarantee 4: with a fixed rate μ the flag is set exactly at the updates where some
    /// row has μ‖Φ‖² ≥ 2; above the bound that happens.
    #[test]
    fn a_fixed_rate_above_the_eq58_bound_is_flagged(
        exponent in 0.0..6.0f64,
        (measurements, references) in signals(60),
    ) {
        let rate = LearningRate::Fixed { rate: 10f64.powf(exponent) };
        let mut controller = paper_umodel(rate);
        let seen = flags_and_expectations(&mut controller, rate, &measurements, &references);
        prop_assert!(!seen.is_empty(), "no update was made");
        for (flag, expected) in &seen {
            prop_assert_eq!(flag, expected);
        }
        // ‖Φ‖² ≥ 0.6 on these signals: at μ ≥ 10 every update breaks the bound.
        if exponent >= 1.0 {
            prop_assert!(seen.iter().all(|(flag, _)| *flag));
        }
    }

    /// Guarantee 4: the normalised rate μ̄ < 2 and the bounded rate κ < 1 stay inside the
    /// bound, and the flag stays down.
    #[test]
    fn normalised_and_bounded_rates_below_the_bound_are_not_flagged(
        normalised in 0.01..1.99f64,
        fraction in 0.01..0.99f64,
        (measurements, references) in signals(60),
    ) {
        for rate in [
            LearningRate::Normalised { rate: normalised, epsilon: 1e-6 },
            LearningRate::Bounded { fraction, epsilon: 1e-6 },
        ] {
            let mut controller = paper_umodel(rate);
            let seen = flags_and_expectations(&mut controller, rate, &measurements, &references);
            prop_assert!(!seen.is_empty(), "no update was made");
            prop_assert!(seen.iter().all(|(flag, expected)| !flag && !expected), "{rate:?}");
        }
    }
}

/// The error a scenario text read as `file` gets (a shipped file's own path, so that a
/// vehicle file it names is found), checked to be `ScenarioError::Invalid` naming `file`
/// when there is one.
fn scenario_error(text: &str, file: &str) -> Result<Option<String>, TestCaseError> {
    match Scenario::from_toml(text, file) {
        Ok(_) => Ok(None),
        Err(ScenarioError::Invalid {
            file: named, field, ..
        }) => {
            prop_assert_eq!(named, file);
            Ok(Some(field))
        }
        Err(other) => Err(TestCaseError::fail(format!(
            "not a scenario error: {other}"
        ))),
    }
}

/// A leaf of a TOML document: its path (`controllers[3].settings.model.horizon`) and value.
fn leaves(value: &toml::Value, path: &str, out: &mut Vec<String>) {
    match value {
        toml::Value::Table(table) => {
            for (key, value) in table {
                let path = if path.is_empty() {
                    key.clone()
                } else {
                    format!("{path}.{key}")
                };
                leaves(value, &path, out);
            }
        }
        toml::Value::Array(array) if !array.is_empty() => {
            out.push(path.to_string());
            for (i, value) in array.iter().enumerate() {
                leaves(value, &format!("{path}[{i}]"), out);
            }
        }
        _ => out.push(path.to_string()),
    }
}

/// The value at `path` in `root`, mutably.
fn at<'a>(root: &'a mut toml::Value, path: &str) -> &'a mut toml::Value {
    let mut value = root;
    for part in path.split('.') {
        let (key, indices) = part
            .split_once('[')
            .map_or((part, ""), |(k, rest)| (k, rest));
        value = match value {
            toml::Value::Table(table) => table.get_mut(key).expect("key exists"),
            _ => panic!("not a table at {part}"),
        };
        for index in indices.split('[').filter(|s| !s.is_empty()) {
            let i: usize = index.trim_end_matches(']').parse().expect("index");
            value = match value {
                toml::Value::Array(array) => &mut array[i],
                _ => panic!("not an array at {part}"),
            };
        }
    }
    value
}

/// The extreme values a leaf is replaced with.
fn extreme() -> impl Strategy<Value = toml::Value> {
    prop_oneof![
        Just(toml::Value::Float(f64::NAN)),
        Just(toml::Value::Float(f64::INFINITY)),
        Just(toml::Value::Float(f64::NEG_INFINITY)),
        Just(toml::Value::Float(1e308)),
        Just(toml::Value::Float(-1e308)),
        Just(toml::Value::Float(1e-308)),
        Just(toml::Value::Float(-1.0)),
        Just(toml::Value::Float(0.0)),
        Just(toml::Value::Integer(i64::MAX)),
        Just(toml::Value::Integer(i64::MIN)),
        Just(toml::Value::Integer(0)),
        Just(toml::Value::Integer(-1)),
        Just(toml::Value::Integer(1_000_000_000)),
        Just(toml::Value::Array(Vec::new())),
        Just(toml::Value::String(String::new())),
        Just(toml::Value::Boolean(true)),
    ]
}

/// The path of a field with indices and names dropped: `controllers[3] (u-model).settings`
/// and `controllers[3].settings` both give `controllers.settings`.
fn normalised(path: &str) -> String {
    let mut out = String::new();
    let mut depth = 0;
    for c in path.chars() {
        match c {
            '[' | '(' => depth += 1,
            ']' | ')' => depth -= 1,
            ' ' => {}
            _ if depth == 0 => out.push(c),
            _ => {}
        }
    }
    out
}

/// Whether an error naming `field` names the mutated `path`: the field is the path or one of
/// its parents (a table that failed as a whole, e.g. a controller), or names the field the
/// value is checked against.
fn names(field: &str, path: &str) -> bool {
    let (field, path) = (normalised(field), normalised(path));
    let parent = |a: &str, b: &str| a == b || b.starts_with(&format!("{a}."));
    // Cross-field checks: the duration against the sample period, the time windows and
    // the fault times against the duration.
    let related: &[(&str, &str)] = &[
        ("sample_period_s", "duration_s"),
        ("duration_s", "tables.windows_s"),
        ("duration_s", "sweep.faults.event.time_s"),
    ];
    !field.is_empty()
        && (parent(&field, &path)
            || related
                .iter()
                .any(|(changed, named)| path == *changed && field.starts_with(named)))
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 512, ..ProptestConfig::default() })]

    /// Hostile files 1: any text.
    #[test]
    fn arbitrary_text_never_panics_and_gets_a_scenario_error(text in ".{0,600}") {
        scenario_error(&text, "fuzz.toml")?;
    }

    /// Hostile files 2: a shipped file with a stretch of it overwritten by TOML-ish noise.
    #[test]
    fn corrupted_scenario_files_never_panic(
        file in any::<prop::sample::Index>(),
        at in any::<prop::sample::Index>(),
        noise in "[\\[\\]{}=\",.0-9eE+\\-naif# \\n]{1,12}",
    ) {
        let files = support::shipped();
        let (path, text) = &files[file.index(files.len())];
        let mut cut = at.index(text.len());
        while !text.is_char_boundary(cut) {
            cut -= 1;
        }
        let mut end = (cut + noise.len()).min(text.len());
        while !text.is_char_boundary(end) {
            end -= 1;
        }
        let corrupted = format!("{}{noise}{}", &text[..cut], &text[end..]);
        scenario_error(&corrupted, path)?;
    }

    /// Hostile files 3: structurally valid TOML, one value replaced by an extreme one; the
    /// error, if any, names that value's field.
    #[test]
    fn extreme_values_are_refused_with_their_field(
        file in any::<prop::sample::Index>(),
        leaf in any::<prop::sample::Index>(),
        value in extreme(),
    ) {
        let files = support::shipped();
        let (file, text) = &files[file.index(files.len())];
        let mut document: toml::Value = toml::from_str(text).expect("shipped TOML");
        let mut paths = Vec::new();
        leaves(&document, "", &mut paths);
        let path = paths[leaf.index(paths.len())].clone();
        *at(&mut document, &path) = value.clone();
        let mutated = toml::to_string(&document).expect("serialises");
        if let Some(field) = scenario_error(&mutated, file)? {
            prop_assert!(
                names(&field, &path),
                "{path} = {value:?}: the error names `{field}`"
            );
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 32, ..ProptestConfig::default() })]

    /// Hostile files 4: a mutated file that passes validation builds its plant and every
    /// controller, and runs them for a second, without panicking; every recorded command is
    /// finite.
    #[test]
    fn extreme_values_that_validate_build_and_run(
        file in any::<prop::sample::Index>(),
        leaf in any::<prop::sample::Index>(),
        value in extreme(),
    ) {
        let files = support::shipped();
        let (file, text) = &files[file.index(files.len())];
        let mut document: toml::Value = toml::from_str(text).expect("shipped TOML");
        let mut paths = Vec::new();
        leaves(&document, "", &mut paths);
        let path = paths[leaf.index(paths.len())].clone();
        *at(&mut document, &path) = value;
        let mutated = toml::to_string(&document).expect("serialises");
        let Ok(mut scenario) = Scenario::from_toml(&mutated, file) else {
            return Ok(());
        };
        scenario.duration_s = scenario.duration_s.min(1.0).max(scenario.sample_period_s);
        for spec in &scenario.controllers {
            // Errors are allowed (a plant that diverges, a fit that fails); panics are not.
            if let Ok(record) = umv_sim::simulate(&scenario, spec, &RunOptions::default()) {
                prop_assert!(record.command.iter().all(|u| u.is_finite()), "{path}: {}", spec.name());
            }
        }
    }
}

#[test]
fn enormous_durations_and_empty_arrays_are_refused_by_name() {
    let text = support::text("rov_paper.toml");
    for (old, new, field) in [
        ("duration_s = 40.0", "duration_s = 1e300", "duration_s"),
        ("duration_s = 40.0", "duration_s = 1e9", "duration_s"),
        (
            "sample_period_s = 0.01",
            "sample_period_s = 1e-300",
            "duration_s",
        ),
        (
            "name = \"u-model-paper\"\nsettings.model = { outputs = 3, inputs = 3, degree = 3, horizon = 1,",
            "name = \"u-model-paper\"\nsettings.model = { outputs = 3, inputs = 3, degree = 3, horizon = 1000000000,",
            "controllers[0].settings",
        ),
    ] {
        assert!(text.contains(old), "{old}");
        let bad = text.replacen(old, new, 1);
        match Scenario::from_toml(&bad, "bad.toml") {
            Err(ScenarioError::Invalid { field: got, .. }) => assert_eq!(got, field, "{new}"),
            other => panic!("{new}: {other:?}"),
        }
    }
}
