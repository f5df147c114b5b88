//! The closed loop: at each sample, events, measurement (noise and sensor faults),
//! controller, plant step, observers. The harness owns time; nothing else does.

use umv_control::{Controller, Diagnostics};
use umv_plant::{RovUncertainty, SensorNoise, SensorNoiseSettings};
use umv_scenario::{ControllerSpec, EventSpec, PlantSpec, Scenario};

use crate::SimError;
use crate::controllers::{self, BoxedController};
use crate::observer::{Observer, RunShape, Sample};
use crate::record::Record;
use crate::reference::Reference;
use crate::vehicle::{MAX_MEASURED, Vehicle, wrap_angle};

/// Variations of a run beyond its scenario: for Monte Carlo sweeps.
#[derive(Debug, Clone, Default)]
pub struct RunOptions {
    /// Parameter uncertainty of the ROV (ignored for other plants).
    pub uncertainty: Option<RovUncertainty>,
    /// Events added to the scenario's.
    pub extra_events: Vec<EventSpec>,
    /// Replaces the scenario's seed.
    pub seed: Option<u64>,
    /// Multiplies the plant's integration substeps: 2 halves every integration step, for
    /// the check that no result depends on it (0 and 1 keep the scenario's).
    pub integration_refinement: usize,
}

/// The plant of `spec` with its integration substeps multiplied by `factor` (≥ 1).
fn refined_plant(spec: &PlantSpec, factor: usize) -> PlantSpec {
    let factor = factor.max(1);
    let mut refined = spec.clone();
    match &mut refined {
        PlantSpec::Rov(rov) => rov.substeps *= factor,
        PlantSpec::UsvPaper(usv) => usv.params.substeps *= factor,
        PlantSpec::Usv3Dof(usv) => usv.params.substeps *= factor,
        // A described vehicle's file is read into `description` when the scenario loads.
        PlantSpec::Vehicle(vehicle) => {
            if let Some(description) = vehicle.description.as_mut() {
                description.substeps *= factor;
            }
        }
        // Discrete-time: nothing is integrated.
        PlantSpec::Bilinear(_) => {}
    }
    refined
}

/// Runs controller `spec` on the scenario and records every sample.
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
    let mut record = Record::default();
    observe(scenario, spec, options, &mut record)?;
    Ok(record)
}

/// Runs controller `spec` on the scenario, telling `observer` of every sample (nothing is
/// kept unless the observer keeps it).
///
/// # Errors
///
/// As [`simulate`].
pub fn observe(
    scenario: &Scenario,
    spec: &ControllerSpec,
    options: &RunOptions,
    observer: &mut dyn Observer,
) -> Result<(), SimError> {
    let seed = options.seed.unwrap_or(scenario.seed);
    let plant = refined_plant(&scenario.plant, options.integration_refinement);
    let vehicle =
        Vehicle::new(&plant, options.uncertainty.as_ref())?.with_commands(spec.commands())?;
    let controller = controllers::build(scenario, spec, &vehicle, seed)?;
    run_loop(scenario, vehicle, controller, options, seed, observer)
}

/// The measurement path: the scenario's noise, the noise that events start, and the
/// sensor faults (bias, dropouts).
struct Sensors<'a> {
    events: Vec<&'a EventSpec>,
    next_event: usize,
    noise: Option<SensorNoise>,
    event_noise: Vec<SensorNoise>,
    last_good: [f64; MAX_MEASURED],
    seed: u64,
}

impl<'a> Sensors<'a> {
    fn new(scenario: &'a Scenario, options: &'a RunOptions, seed: u64) -> Result<Self, SimError> {
        let mut events: Vec<&EventSpec> = scenario
            .events
            .iter()
            .chain(&options.extra_events)
            .collect();
        events.sort_by(|a, b| a.time_s().total_cmp(&b.time_s()));
        let noise = if scenario.noise_std.is_empty() {
            None
        } else {
            Some(SensorNoise::new(&SensorNoiseSettings {
                std_dev: scenario.noise_std.clone(),
                seed: seed.wrapping_add(0x5eed),
            })?)
        };
        Ok(Self {
            events,
            next_event: 0,
            noise,
            event_noise: Vec::new(),
            last_good: [0.0; MAX_MEASURED],
            seed,
        })
    }

    /// Applies the events due by `t` to the vehicle (sensor noise events start their own
    /// seeded generator).
    fn apply_due(&mut self, t: f64, vehicle: &mut Vehicle) -> Result<(), SimError> {
        while let Some(&event) = self.events.get(self.next_event) {
            if event.time_s() > t + 1e-12 {
                break;
            }
            if let EventSpec::SensorNoise { std_dev, .. } = event {
                self.event_noise
                    .push(SensorNoise::new(&SensorNoiseSettings {
                        std_dev: std_dev.clone(),
                        seed: self.seed.wrapping_add(0x5eed + 1 + self.next_event as u64),
                    })?);
            }
            vehicle.apply(event)?;
            self.next_event += 1;
        }
        Ok(())
    }

    /// The tracked measurement at `t` from the true `tracked` signals: noise, then the
    /// active sensor faults (bias; dropouts as NaN or the last good sample).
    fn measure(&mut self, t: f64, measurement: &mut [f64]) -> Result<(), SimError> {
        for noise in self.noise.iter_mut().chain(&mut self.event_noise) {
            noise.apply(measurement)?;
        }
        let last_good = &self.last_good[..measurement.len()];
        for event in &self.events[..self.next_event] {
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
        if measurement.iter().all(|v| v.is_finite()) {
            self.last_good[..measurement.len()].copy_from_slice(measurement);
        }
        Ok(())
    }
}

/// The loop itself, for a built vehicle (commanded through the controller's interface,
/// [`Vehicle::with_commands`]) and controller.
///
/// The scenario's tracked channels are recorded (on a 6-DOF vehicle with a fourth
/// reference channel, the heading ψ too); the controller is given the first of them that it
/// tracks. On a 6-DOF vehicle the heading reference (the fourth channel, 0 without one)
/// goes to the heading loop, and is given (to the controller and the record) on the branch
/// nearest the measured heading, ψ + wrap(ψ_ref − ψ): every heading error is on the circle,
/// so a step from 179° to −179° is a turn of 2°.
///
/// # Errors
///
/// [`SimError`] for invalid noise settings, an event the plant refuses, or a controller
/// whose dimensions are not the vehicle's.
pub fn run_loop(
    scenario: &Scenario,
    mut vehicle: Vehicle,
    mut controller: BoxedController,
    options: &RunOptions,
    seed: u64,
    observer: &mut dyn Observer,
) -> Result<(), SimError> {
    let h = scenario.sample_period_s;
    let samples = scenario.samples();
    let tracked = scenario.tracked();
    let measured = vehicle.measured();
    check_dimensions(&vehicle, &*controller)?;
    let heading = vehicle.heading_channel();
    let mut heading_branch = 0.0;
    let reference = Reference::new(&scenario.reference);
    let mut sensors = Sensors::new(scenario, options, seed)?;
    observer.observe_start(&RunShape {
        samples,
        tracked,
        signal_names: vehicle.signal_names(),
        command_names: vehicle.command_names(),
        sample_period_s: h,
    });
    let mut truth = [0.0; MAX_MEASURED];
    let mut measurement = [0.0; MAX_MEASURED];
    let mut r = [0.0; MAX_MEASURED];
    let mut reference_cursor = [0; MAX_MEASURED];
    let mut u = vec![0.0; controller.command_dim()];
    let preview_s = scenario.preview_samples as f64 * h;
    let mut failure = None;
    // What a controller without diagnostics reports.
    let no_diagnostics = Diagnostics::default();
    for k in 0..samples {
        let t = k as f64 * h;
        sensors.apply_due(t, &mut vehicle)?;
        vehicle.measure(&mut truth[..measured]);
        // Every signal reaches the controller (the ROV's heading frame reads ψ too); noise
        // and sensor faults act on the tracked outputs.
        measurement[..measured].copy_from_slice(&truth[..measured]);
        sensors.measure(t, &mut measurement[..tracked])?;
        reference.at_cursor(t + preview_s, &mut reference_cursor, &mut r[..tracked]);
        if let Some(c) = heading {
            let heading_reference = if tracked > c { r[c] } else { 0.0 };
            vehicle.set_heading_reference(heading_reference);
            if measurement[c].is_finite() {
                heading_branch = measurement[c];
            }
            r[c] = heading_branch + wrap_angle(heading_reference - heading_branch);
        }
        let seen = controller.measurement_dim().min(measured);
        controller.step(
            &r[..controller.reference_dim()],
            &measurement[..seen],
            &mut u,
        )?;
        let stepped = vehicle.step(h, &u);
        let diagnostics = controller.diagnostics().unwrap_or(&no_diagnostics);
        observer.observe_sample(&Sample {
            index: k,
            time_s: t,
            reference: &r[..tracked],
            output: &truth[..measured],
            measurement: &measurement[..tracked],
            command: &u,
            diagnostics,
            actuator_saturated: *stepped.as_ref().unwrap_or(&false),
        });
        if let Err(err) = stepped {
            failure = Some(failure_at(t, &err, &u));
            break;
        }
    }
    observer.observe_end(failure.as_deref());
    Ok(())
}

/// `Ok` if `controller` tracks the vehicle's outputs with its commands.
///
/// # Errors
///
/// [`SimError::Invalid`] naming the controller, with both sides' dimensions.
fn check_dimensions(vehicle: &Vehicle, controller: &dyn Controller) -> Result<(), SimError> {
    if controller.command_dim() == vehicle.command_count()
        && controller.reference_dim() == vehicle.tracked()
    {
        return Ok(());
    }
    Err(SimError::Invalid {
        what: format!("controller `{}`", controller.name()),
        reason: format!(
            "it tracks {} outputs with {} commands; the vehicle, commanded through \
             \"{}\", has {} and {}",
            controller.reference_dim(),
            controller.command_dim(),
            vehicle.commands().name(),
            vehicle.tracked(),
            vehicle.command_count()
        ),
    })
}

/// What a run that failed at `t` records: the plant's error and the command it refused.
fn failure_at(t: f64, err: &SimError, command: &[f64]) -> String {
    format!(
        "at t = {t:.2} s: {err} (command [{}])",
        command
            .iter()
            .map(|c| format!("{c:.3e}"))
            .collect::<Vec<_>>()
            .join(", ")
    )
}
