//! Building a scenario's controllers, including the batch initialisation of a U-model from
//! an excitation run.

use umv_control::{
    CommandLimits, Controller, Excitation, FuzzyController, HeadingFrame, PidController,
    SlidingModeController, UModelController,
};
use umv_ident::fit_batch;
use umv_scenario::{ControllerSpec, Initialisation, Scenario, UModelSpec};

use crate::SimError;
use crate::vehicle::Vehicle;

/// A controller the harness can drive and send to another thread.
pub type BoxedController = Box<dyn Controller + Send>;

/// Builds the controller `spec` for `vehicle` (the plant it will run on, used as is for a
/// batch initialisation's excitation run).
///
/// The per-axis baselines on the ROV work in the body frame ([`HeadingFrame`]); the U-model
/// learns the map from body demand to earth-frame position itself.
///
/// # Errors
///
/// [`SimError::Control`] for invalid settings, [`SimError::Ident`] when a batch fit fails,
/// [`SimError::Plant`] when the excitation run fails.
pub fn build(
    scenario: &Scenario,
    spec: &ControllerSpec,
    vehicle: &Vehicle,
    seed: u64,
) -> Result<BoxedController, SimError> {
    let h = scenario.sample_period_s;
    let limits = vehicle.command_limits(&scenario.plant)?;
    let rov = scenario.plant.is_underwater();
    Ok(match spec {
        ControllerSpec::Umodel(spec) => {
            Box::new(build_umodel(scenario, spec, vehicle, limits, seed)?)
        }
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

/// The U-model controller, batch-initialised if its spec says so.
///
/// # Errors
///
/// As [`build`].
pub fn build_umodel(
    scenario: &Scenario,
    spec: &UModelSpec,
    vehicle: &Vehicle,
    limits: CommandLimits,
    seed: u64,
) -> Result<UModelController, SimError> {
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
        let (inputs, outputs) = excite(
            vehicle,
            &mut excitation,
            scenario.sample_period_s,
            *duration_s,
        )?;
        let fit = fit_batch(controller.learner().model(), &inputs, &outputs)?;
        controller.set_initial_parameters(&fit.parameters)?;
    }
    Ok(controller)
}

/// Runs the checks of building controller `spec` for `vehicle` (the controller's own
/// validation, and the excitation generator of a batch initialisation) without running the
/// excitation or fitting: for validating scenario files.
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
    let limits = vehicle.command_limits(&scenario.plant)?;
    UModelController::new(
        spec.settings.clone(),
        scenario.sample_period_s,
        limits.clone(),
    )?;
    if let Initialisation::Batch { excitation, .. } = &spec.initialisation {
        Excitation::new(
            excitation.clone(),
            limits,
            scenario.sample_period_s,
            scenario.seed,
        )?;
    }
    Ok(())
}

/// Runs a copy of `vehicle` open loop under `excitation` for `duration_s`, logging the
/// commands u_k and the tracked outputs y_k (measured before u_k acts), row after row.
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
    let samples = (duration_s / sample_period_s).round() as usize;
    let mut inputs = Vec::with_capacity(samples * tracked);
    let mut outputs = Vec::with_capacity(samples * tracked);
    let mut y = vec![0.0; measured];
    let mut u = vec![0.0; tracked];
    for _ in 0..samples {
        plant.measure(&mut y);
        excitation.next(&mut u)?;
        outputs.extend_from_slice(&y[..tracked]);
        inputs.extend_from_slice(&u);
        plant.step(sample_period_s, &u)?;
    }
    Ok((inputs, outputs))
}
