//! Building a scenario's controllers, including the initialisation of a U-model by a batch
//! fit of an excitation run or from a model file.

use std::path::Path;
use umv_control::{
    Controller, Excitation, FuzzyController, HeadingFrame, PidController, SlidingModeController,
    UModelController,
};

use umv_ident::{SavedModel, UModel, UModelConfig, fit_batch};
use umv_scenario::{ControllerSpec, Initialisation, Scenario, UModelSpec};

use crate::SimError;
use crate::reference::Reference;
use crate::vehicle::Vehicle;

/// A controller the harness can drive and send to another thread.
pub type BoxedController = Box<dyn Controller + Send>;

/// Builds the controller `spec` for `vehicle` (the plant it will run on, used as is for a
/// batch initialisation's excitation run, commanded through the spec's interface).
///
/// The per-axis baselines on the ROV work in the body frame ([`HeadingFrame`]); the U-model
/// learns the map from its commands (body demand, yaw moment or thruster forces) to the
/// earth-frame outputs itself.
///
/// # Errors
///
/// [`SimError::Control`] for invalid settings, [`SimError::Ident`] when a batch fit fails,
/// [`SimError::Plant`] when the excitation run fails, [`SimError::Invalid`] for a model file
/// that cannot be read or does not fit ([`model_file`]).
pub fn build(
    scenario: &Scenario,
    spec: &ControllerSpec,
    vehicle: &Vehicle,
    seed: u64,
) -> Result<BoxedController, SimError> {
    let h = scenario.sample_period_s;
    let vehicle = &vehicle.clone().with_commands(spec.commands())?;
    let limits = vehicle.command_limits(&scenario.plant)?;
    let rov = scenario.plant.is_underwater();
    Ok(match spec {
        ControllerSpec::Umodel(spec) => Box::new(build_umodel(scenario, spec, vehicle, seed)?),
        ControllerSpec::Fuzzy(spec) => {
            let controller =
                FuzzyController::new(&spec.channels, h, limits)?.with_name(spec.name.clone());
            body_frame(controller, rov)?
        }
        ControllerSpec::SlidingMode(spec) => {
            let controller =
                SlidingModeController::new(&spec.channels, h, limits)?.with_name(spec.name.clone());
            body_frame(controller, rov)?
        }
        ControllerSpec::Pid(spec) => {
            let controller =
                PidController::new(&spec.channels, h, limits)?.with_name(spec.name.clone());
            body_frame(controller, rov)?
        }
    })
}

/// Wraps a per-axis baseline in the ROV's heading frame, or boxes it as is.
fn body_frame<C: Controller + Send + 'static>(
    controller: C,
    rov: bool,
) -> Result<BoxedController, SimError> {
    Ok(if rov {
        Box::new(HeadingFrame::new(controller)?)
    } else {
        Box::new(controller)
    })
}

/// The U-model controller for `vehicle` commanded through the spec's interface (its
/// command limits are the controller's), batch-initialised if its spec says so.
///
/// The excitation run of a batch initialisation starts where the closed-loop run does; a
/// `body_yaw` vehicle's heading loop assists it, holding the scenario's initial heading
/// reference, and the yaw moment logged is the one the vehicle got
/// ([`Vehicle::set_heading_assist`]).
///
/// # Errors
///
/// As [`build`].
pub fn build_umodel(
    scenario: &Scenario,
    spec: &UModelSpec,
    vehicle: &Vehicle,
    seed: u64,
) -> Result<UModelController, SimError> {
    let vehicle = &vehicle.clone().with_commands(spec.commands)?;
    let limits = vehicle.command_limits(&scenario.plant)?;
    let mut controller = UModelController::new(
        spec.settings.clone(),
        scenario.sample_period_s,
        limits.clone(),
    )?
    .with_name(spec.name.clone());
    if let Initialisation::Batch {
        excitation,
        duration_s,
    } = &spec.initialisation
    {
        let mut excitation =
            Excitation::new(excitation.clone(), limits, scenario.sample_period_s, seed)?;
        let mut plant = vehicle.clone();
        if let Some(c) = plant.heading_channel()
            && scenario.tracked() > c
        {
            let mut r = vec![0.0; scenario.tracked()];
            Reference::new(&scenario.reference).at(0.0, &mut r);
            plant.set_heading_reference(r[c]);
        }
        plant.set_heading_assist(true);
        let (inputs, outputs) = excite(
            &plant,
            &mut excitation,
            scenario.sample_period_s,
            *duration_s,
        )?;
        let fit = fit_batch(controller.learner().model(), &inputs, &outputs)?;
        controller.set_initial_parameters(&fit.parameters)?;
    }
    if let Initialisation::File { path } = &spec.initialisation {
        controller.set_initial_parameters(&model_file(scenario, spec, path)?.parameters)?;
    }
    Ok(controller)
}

/// Largest relative difference between the sample period a model file records and the
/// scenario's: the spacing tolerance of the logs `umv identify` reads (1 %).
pub const MODEL_PERIOD_TOLERANCE: f64 = 0.01;

/// Reads the model file of a [`Initialisation::File`] and checks it against `spec`: a
/// valid saved model ([`SavedModel`] as JSON) whose structure is `spec.settings.model` and
/// whose sample period, if recorded, is the scenario's within [`MODEL_PERIOD_TOLERANCE`].
///
/// # Errors
///
/// [`SimError::Invalid`] naming the controller and the file, with why it was refused.
pub fn model_file(
    scenario: &Scenario,
    spec: &UModelSpec,
    path: &Path,
) -> Result<SavedModel, SimError> {
    let refuse = |reason: String| SimError::Invalid {
        what: format!(
            "controller `{}`: initialisation.path {}",
            spec.name,
            path.display()
        ),
        reason,
    };
    let text = std::fs::read_to_string(path).map_err(|err| refuse(err.to_string()))?;
    let saved: SavedModel =
        serde_json::from_str(&text).map_err(|err| refuse(format!("not a saved U-model: {err}")))?;
    UModel::try_from(saved.clone()).map_err(|err| refuse(err.to_string()))?;
    if saved.config != spec.settings.model {
        let json = |config: &UModelConfig| serde_json::to_string(config).unwrap_or_default();
        return Err(refuse(format!(
            "its structure differs from `settings.model`: the file has {}, the scenario {}",
            json(&saved.config),
            json(&spec.settings.model)
        )));
    }
    let h = scenario.sample_period_s;
    if let Some(logged) = saved.sample_period_s
        && (logged - h).abs() > MODEL_PERIOD_TOLERANCE * h
    {
        return Err(refuse(format!(
            "fitted at a sample period of {logged} s, the scenario's is {h} s (its horizon \
             and lags count samples)"
        )));
    }
    Ok(saved)
}

/// Runs the checks of building controller `spec` for `vehicle` (the controller's own
/// validation, the excitation generator of a batch initialisation, the model file of a file
/// initialisation) without running the excitation or fitting: for validating scenario
/// files.
///
/// # Errors
///
/// As [`build`], except that no excitation run or fit is attempted.
pub fn check(
    scenario: &Scenario,
    spec: &ControllerSpec,
    vehicle: &Vehicle,
) -> Result<(), SimError> {
    let ControllerSpec::Umodel(spec) = spec else {
        return build(scenario, spec, vehicle, scenario.seed).map(drop);
    };
    let limits = vehicle
        .clone()
        .with_commands(spec.commands)?
        .command_limits(&scenario.plant)?;
    UModelController::new(
        spec.settings.clone(),
        scenario.sample_period_s,
        limits.clone(),
    )?;
    match &spec.initialisation {
        Initialisation::Configured => {}
        Initialisation::Batch { excitation, .. } => {
            Excitation::new(
                excitation.clone(),
                limits,
                scenario.sample_period_s,
                scenario.seed,
            )?;
        }
        Initialisation::File { path } => {
            model_file(scenario, spec, path)?;
        }
    }
    Ok(())
}

/// Runs a copy of `vehicle` open loop under `excitation` for `duration_s`, logging the
/// commands u_k as the vehicle got them ([`Vehicle::applied_commands`]) and the outputs the
/// controller tracks y_k (measured before u_k acts, the heading unwrapped), row after row.
///
/// # Errors
///
/// [`SimError::Plant`] if the plant diverges, [`SimError::Control`] on a dimension error.
pub fn excite(
    vehicle: &Vehicle,
    excitation: &mut Excitation,
    sample_period_s: f64,
    duration_s: f64,
) -> Result<(Vec<f64>, Vec<f64>), SimError> {
    let mut plant = vehicle.clone();
    let (tracked, measured) = (plant.tracked(), plant.measured());
    let commands = plant.command_count();
    let samples = (duration_s / sample_period_s).round() as usize;
    let mut inputs = Vec::with_capacity(samples * commands);
    let mut outputs = Vec::with_capacity(samples * tracked);
    let mut y = vec![0.0; measured];
    let mut u = vec![0.0; commands];
    for _ in 0..samples {
        plant.measure(&mut y);
        excitation.next(&mut u)?;
        outputs.extend_from_slice(&y[..tracked]);
        plant.step(sample_period_s, &u)?;
        plant.applied_commands(&mut u);
        inputs.extend_from_slice(&u);
    }
    Ok((inputs, outputs))
}
