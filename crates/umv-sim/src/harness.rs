//! The closed loop: at each sample, events, measurement (noise and sensor faults),
//! controller, record, plant step. The harness owns time; nothing else does.

use umv_plant::{RovUncertainty, SensorNoise, SensorNoiseSettings};

use crate::SimError;
use crate::controllers::{self, BoxedController};
use crate::record::Record;
use crate::reference::Reference;
use crate::scenario::{ControllerSpec, EventSpec, Scenario};
use crate::vehicle::{MAX_MEASURED, Vehicle};

/// Variations of a run beyond its scenario: for Monte Carlo sweeps.
#[derive(Debug, Clone, Default)]
pub struct RunOptions {
    /// Parameter uncertainty of the ROV (ignored for other plants).
    pub uncertainty: Option<RovUncertainty>,
    /// Events added to the scenario's.
    pub extra_events: Vec<EventSpec>,
    /// Replaces the scenario's seed.
    pub seed: Option<u64>,
}

/// Runs controller `spec` on the scenario.
///
/// Time indexing: at sample k (t_k = k h) the events due by t_k act, the controller reads
/// y_k and r_k (r(t_k + preview·h) with preview) and chooses u_k, which the plant holds over
/// [t_k, t_{k+1}). A plant that diverges ends the run early; [`Record::failure`] says why.
///
/// # Errors
///
/// [`SimError`] when the plant, the controller or an event cannot be built.
pub fn simulate(
    scenario: &Scenario,
    spec: &ControllerSpec,
    options: &RunOptions,
) -> Result<Record, SimError> {
    let seed = options.seed.unwrap_or(scenario.seed);
    let vehicle = Vehicle::new(&scenario.plant, options.uncertainty.as_ref())?;
    let controller = controllers::build(scenario, spec, &vehicle, seed)?;
    run_loop(scenario, vehicle, controller, options, seed)
}

/// The loop itself, for a built vehicle and controller.
///
/// # Errors
///
/// [`SimError`] for invalid noise settings or a controller dimension error.
pub fn run_loop(
    scenario: &Scenario,
    mut vehicle: Vehicle,
    mut controller: BoxedController,
    options: &RunOptions,
    seed: u64,
) -> Result<Record, SimError> {
    let h = scenario.sample_period_s;
    let samples = scenario.samples();
    let tracked = vehicle.tracked();
    let measured = vehicle.measured();
    let reference = Reference::new(&scenario.reference);
    let mut record = Record::with_capacity(
        samples,
        tracked,
        vehicle.signal_names(),
        vehicle.command_names(),
    );
    let mut events: Vec<&EventSpec> = scenario
        .events
        .iter()
        .chain(&options.extra_events)
        .collect();
    events.sort_by(|a, b| a.time_s().total_cmp(&b.time_s()));
    let mut next_event = 0;
    let mut noise = if scenario.noise_std.is_empty() {
        None
    } else {
        Some(SensorNoise::new(&SensorNoiseSettings {
            std_dev: scenario.noise_std.clone(),
            seed: seed.wrapping_add(0x5eed),
        })?)
    };

    // Noise started by `SensorNoise` events, each with its own seeded generator.
    let mut event_noise: Vec<SensorNoise> = Vec::new();

    let mut truth = [0.0; MAX_MEASURED];
    let mut measurement = [0.0; MAX_MEASURED];
    let mut last_good = [0.0; MAX_MEASURED];
    let mut r = [0.0; MAX_MEASURED];
    let mut u = vec![0.0; controller.command_dim()];
    let preview_s = scenario.preview_samples as f64 * h;
    for k in 0..samples {
        let t = k as f64 * h;
        while next_event < events.len() && events[next_event].time_s() <= t + 1e-12 {
            if let EventSpec::SensorNoise { std_dev, .. } = events[next_event] {
                event_noise.push(SensorNoise::new(&SensorNoiseSettings {
                    std_dev: std_dev.clone(),
                    seed: seed.wrapping_add(0x5eed + 1 + next_event as u64),
                })?);
            }
            vehicle.apply(events[next_event])?;
            next_event += 1;
        }
        vehicle.measure(&mut truth[..measured]);
        measurement[..measured].copy_from_slice(&truth[..measured]);
        for noise in noise.iter_mut().chain(&mut event_noise) {
            noise.apply(&mut measurement[..tracked])?;
        }
        apply_sensor_faults(
            &events[..next_event],
            t,
            &mut measurement[..tracked],
            &last_good[..tracked],
        );
        if measurement[..tracked].iter().all(|v| v.is_finite()) {
            last_good[..tracked].copy_from_slice(&measurement[..tracked]);
        }
        reference.at(t + preview_s, &mut r[..tracked]);
        let seen = controller.measurement_dim().min(measured);
        controller.step(&r[..tracked], &measurement[..seen], &mut u)?;

        record.time_s.push(t);
        record.reference.extend_from_slice(&r[..tracked]);
        record.output.extend_from_slice(&truth[..measured]);
        record
            .measurement
            .extend_from_slice(&measurement[..tracked]);
        record.command.extend_from_slice(&u);
        let diagnostics = controller.diagnostics().copied().unwrap_or_default();
        record
            .model_output
            .extend_from_slice(&diagnostics.model_output[..tracked]);
        record
            .learning_rate
            .extend_from_slice(&diagnostics.learning_rate[..tracked]);
        record.solver_iterations.push(diagnostics.solver_iterations);
        record.solver_residual.push(diagnostics.solver_residual);
        record.flags.push(diagnostics.flags);

        match vehicle.step(h, &u) {
            Ok(saturated) => record.actuator_saturated.push(saturated),
            Err(err) => {
                record.actuator_saturated.push(false);
                record.failure = Some(format!("at t = {t:.2} s: {err}"));
                break;
            }
        }
    }
    Ok(record)
}

/// Sensor faults active at `t`: bias, and dropouts (NaN, or the last good sample).
fn apply_sensor_faults(active: &[&EventSpec], t: f64, measurement: &mut [f64], last_good: &[f64]) {
    for event in active {
        match **event {
            EventSpec::SensorBias { channel, bias, .. } => {
                if let Some(value) = measurement.get_mut(channel) {
                    *value += bias;
                }
            }
            EventSpec::SensorDropout {
                time_s,
                duration_s,
                frozen,
            } if t < time_s + duration_s => {
                if frozen {
                    measurement.copy_from_slice(last_good);
                } else {
                    measurement.fill(f64::NAN);
                }
            }
            _ => {}
        }
    }
}
