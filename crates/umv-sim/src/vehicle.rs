//! The plants as controllers see them: commands in, tracked outputs (and auxiliary signals)
//! out. The ROV and the described vehicles are driven through their allocator and thruster
//! actuators with a shared auto-heading loop.

use nalgebra::{SVector, Vector3, Vector6};
use umv_control::{CommandLimits, UNLIMITED_BOUND};
use umv_plant::{
    ActuatorParams, Allocator, Bilinear, PayloadChange, Plant, Rov, RovParams, RovUncertainty,
    ThrusterActuators, Usv3Dof, UsvPaper, VehicleDescription,
};
use umv_scenario::{AttitudeHold, EventSpec, HeadingHold, PlantSpec, RovSpec, VehicleSpec};

use crate::SimError;

/// Largest measurement vector (tracked outputs plus auxiliary signals).
pub const MAX_MEASURED: usize = 4;

/// The thruster counts a described vehicle may have (the models are sized at compile time).
pub const SUPPORTED_THRUSTER_COUNTS: [usize; 3] = [4, 6, 8];

/// The body-frame demands (X, Y, Z) the ROV's allocator can meet on each axis alone with
/// every thruster at most `thrust_limit_n`, N: surge from thrusters 1 and 2 (unit gains),
/// sway and heave from 3 and 4 at 45°. These are the command limits of every controller
/// on the ROV, and the force limits of its physical floor.
pub fn rov_demand_limits(thrust_limit_n: f64) -> [f64; 3] {
    let l = thrust_limit_n;
    [
        2.0 * l,
        2.0 * l * std::f64::consts::FRAC_1_SQRT_2,
        2.0 * l * std::f64::consts::FRAC_1_SQRT_2,
    ]
}

/// A plant with its command interface.
#[derive(Debug, Clone)]
pub enum Vehicle {
    /// A 6-DOF vehicle with four thrusters (the paper's ROV, or a described one) with
    /// allocator and heading hold.
    Rov(Box<RovVehicle>),
    /// A described 6-DOF vehicle with six thrusters.
    Rov6(Box<RovVehicle<6>>),
    /// A described 6-DOF vehicle with eight thrusters (the BlueROV2 Heavy).
    Rov8(Box<RovVehicle<8>>),
    /// The paper's USV model.
    UsvPaper(Box<UsvPaper>),
    /// The 3-DOF surface vessel.
    Usv3Dof(Usv3Dof),
    /// The bilinear check plant.
    Bilinear(Bilinear),
}

/// A 6-DOF vehicle with `M` thrusters: the model, its allocator, its thruster actuators,
/// the auto-heading loop and the thruster faults.
///
/// At each sample the body demand (X, Y, Z) of the controller, the heading loop's
/// N = −k_p ψ − k_d r and the attitude loop's roll and pitch moments (zero without one) go
/// to the allocator, whose forces the actuators turn into their inputs (through each thrust
/// curve's inverse) and deliver (lag, limits); a stuck thruster delivers its stuck force.
#[derive(Debug, Clone)]
pub struct RovVehicle<const M: usize = 4> {
    rov: Rov<M>,
    allocator: Allocator<M>,
    actuators: ThrusterActuators<M>,
    heading: HeadingHold,
    /// The roll and pitch loop, if any.
    attitude: Option<AttitudeHold>,
    /// The controllers' command limits on (X, Y, Z), N.
    demand_limits_n: [f64; 3],
    /// Whether declared thruster faults are told to the allocator (described vehicles) or
    /// only felt through the loop (the paper's ROV, as its studies were run).
    declare_faults: bool,
    /// Thrusters stuck at a force (fault), N.
    stuck: [Option<f64>; M],
}

impl Vehicle {
    /// Builds the plant of a scenario, with optional parameter uncertainty for the ROV and
    /// the described vehicles.
    ///
    /// # Errors
    ///
    /// [`SimError::Plant`] when the parameters are invalid; [`SimError::Invalid`] for a
    /// described vehicle whose file was not read or whose thruster count is not one of
    /// [`SUPPORTED_THRUSTER_COUNTS`].
    pub fn new(spec: &PlantSpec, uncertainty: Option<&RovUncertainty>) -> Result<Self, SimError> {
        Ok(match spec {
            PlantSpec::Rov(rov) => Self::Rov(Box::new(RovVehicle::paper(rov, uncertainty)?)),
            PlantSpec::Vehicle(spec) => {
                let description = description_of(spec)?;
                match description.thrusters.len() {
                    4 => Self::Rov(Box::new(RovVehicle::described(
                        spec,
                        &description,
                        uncertainty,
                    )?)),
                    6 => Self::Rov6(Box::new(RovVehicle::described(
                        spec,
                        &description,
                        uncertainty,
                    )?)),
                    8 => Self::Rov8(Box::new(RovVehicle::described(
                        spec,
                        &description,
                        uncertainty,
                    )?)),
                    n => {
                        return Err(SimError::Invalid {
                            what: "plant.description.thrusters".to_string(),
                            reason: format!(
                                "{n} thrusters: the simulator supports vehicles with \
                                 {SUPPORTED_THRUSTER_COUNTS:?}"
                            ),
                        });
                    }
                }
            }
            PlantSpec::UsvPaper(usv) => Self::UsvPaper(Box::new(UsvPaper::new(usv.params)?)),
            PlantSpec::Usv3Dof(usv) => Self::Usv3Dof(Usv3Dof::new(usv.params)?),
            PlantSpec::Bilinear(_) => Self::Bilinear(Bilinear::default()),
        })
    }

    /// The 6-DOF vehicle inside, whatever its thruster count.
    fn underwater(&self) -> Option<&dyn Underwater> {
        match self {
            Self::Rov(rov) => Some(&**rov),
            Self::Rov6(rov) => Some(&**rov),
            Self::Rov8(rov) => Some(&**rov),
            Self::UsvPaper(_) | Self::Usv3Dof(_) | Self::Bilinear(_) => None,
        }
    }

    /// The 6-DOF vehicle inside, mutably.
    fn underwater_mut(&mut self) -> Option<&mut dyn Underwater> {
        match self {
            Self::Rov(rov) => Some(&mut **rov),
            Self::Rov6(rov) => Some(&mut **rov),
            Self::Rov8(rov) => Some(&mut **rov),
            Self::UsvPaper(_) | Self::Usv3Dof(_) | Self::Bilinear(_) => None,
        }
    }

    /// Number of tracked outputs (= number of commands).
    pub fn tracked(&self) -> usize {
        match self {
            Self::Rov(_) | Self::Rov6(_) | Self::Rov8(_) => 3,
            Self::UsvPaper(_) | Self::Usv3Dof(_) | Self::Bilinear(_) => 2,
        }
    }

    /// Number of measured signals: the tracked outputs, then auxiliary ones (ROV: ψ; USVs:
    /// x, y).
    pub fn measured(&self) -> usize {
        match self {
            Self::Rov(_) | Self::Rov6(_) | Self::Rov8(_) => 4,
            Self::UsvPaper(_) | Self::Usv3Dof(_) => 4,
            Self::Bilinear(_) => 2,
        }
    }

    /// Names of the measured signals, with units.
    pub fn signal_names(&self) -> &'static [&'static str] {
        match self {
            Self::Rov(_) | Self::Rov6(_) | Self::Rov8(_) => &["x_m", "y_m", "z_m", "psi_rad"],
            Self::UsvPaper(_) | Self::Usv3Dof(_) => &["psi_rad", "u_mps", "x_m", "y_m"],
            Self::Bilinear(_) => &["y1", "y2"],
        }
    }

    /// Names of the commands, with units.
    pub fn command_names(&self) -> &'static [&'static str] {
        match self {
            Self::Rov(_) | Self::Rov6(_) | Self::Rov8(_) => &["X_n", "Y_n", "Z_n"],
            Self::UsvPaper(_) => &["rudder_rad", "thruster_cmd"],
            Self::Usv3Dof(_) => &["tau_r_nm", "tau_u_n"],
            Self::Bilinear(_) => &["u1", "u2"],
        }
    }

    /// Writes the measured signals (noise-free) into `out` (length [`Vehicle::measured`]).
    pub fn measure(&self, out: &mut [f64]) {
        if let Some(rov) = self.underwater() {
            rov.measure(out);
            return;
        }
        match self {
            Self::UsvPaper(usv) => {
                let mut y = [0.0; 5];
                usv.output(&mut y);
                out[..4].copy_from_slice(&y[..4]);
            }
            Self::Usv3Dof(usv) => {
                let mut y = [0.0; 6];
                usv.output(&mut y);
                out[..4].copy_from_slice(&y[..4]);
            }
            Self::Bilinear(plant) => out[..2].copy_from_slice(&plant.output()),
            Self::Rov(_) | Self::Rov6(_) | Self::Rov8(_) => {}
        }
    }

    /// The box every controller's command must stay in.
    ///
    /// # Errors
    ///
    /// [`SimError::Control`] if the plant's limits do not form a valid box.
    pub fn command_limits(&self, spec: &PlantSpec) -> Result<CommandLimits, SimError> {
        // An unlimited channel (the paper's mode) is bounded at ±UNLIMITED_BOUND, so that
        // every command stays finite.
        let bound = |limit: Option<f64>| limit.unwrap_or(UNLIMITED_BOUND);
        let symmetric = |bounds: &[f64]| {
            let bounds: Vec<f64> = bounds.iter().map(|b| b.min(UNLIMITED_BOUND)).collect();
            CommandLimits::new(bounds.iter().map(|b| -b).collect(), bounds)
        };
        if let Some(rov) = self.underwater() {
            return Ok(symmetric(rov.demand_limits_n())?);
        }
        Ok(match (self, spec) {
            (Self::UsvPaper(usv), _) => symmetric(&[
                bound(usv.params().rudder_limit_rad),
                bound(usv.params().thruster_command_limit),
            ])?,
            (Self::Usv3Dof(_), PlantSpec::Usv3Dof(spec)) => {
                let limits = spec.force_limits.unwrap_or([UNLIMITED_BOUND; 2]);
                symmetric(&limits)?
            }
            (Self::Bilinear(_), PlantSpec::Bilinear(spec)) => {
                symmetric(&[bound(spec.input_limit), bound(spec.input_limit)])?
            }
            _ => CommandLimits::unlimited(self.tracked()),
        })
    }

    /// Advances one sample with `command` held. Returns whether an actuator saturated
    /// (an ROV thruster, the USV's rudder or thruster stop).
    ///
    /// # Errors
    ///
    /// [`SimError::Plant`] for a non-finite command or a diverged state.
    pub fn step(&mut self, sample_period_s: f64, command: &[f64]) -> Result<bool, SimError> {
        if let Some(rov) = self.underwater_mut() {
            return rov.step(sample_period_s, command);
        }
        match self {
            Self::UsvPaper(usv) => {
                // The rudder stop or the thruster limit saturates.
                let params = usv.params();
                let saturated = params
                    .rudder_limit_rad
                    .is_some_and(|limit| command[0].abs() > limit)
                    || params
                        .thruster_command_limit
                        .is_some_and(|limit| command[1].abs() > limit);
                usv.step(sample_period_s, command)?;
                Ok(saturated)
            }
            Self::Usv3Dof(usv) => {
                // The plant takes (τ_u, τ_r); commands come in the tracked outputs' order.
                usv.step(sample_period_s, &[command[1], command[0]])?;
                Ok(false)
            }
            Self::Bilinear(plant) => {
                plant.step(command)?;
                Ok(false)
            }
            Self::Rov(_) | Self::Rov6(_) | Self::Rov8(_) => Ok(false),
        }
    }

    /// Applies a plant event (currents, forces, payload, thruster faults, sway speed).
    /// Sensor events are the harness's, and are ignored here.
    ///
    /// # Errors
    ///
    /// [`SimError::Plant`] when the plant refuses the new value.
    pub fn apply(&mut self, event: &EventSpec) -> Result<(), SimError> {
        if let Some(rov) = self.underwater_mut() {
            return rov.apply(event);
        }
        match (self, event) {
            (Self::Usv3Dof(usv), EventSpec::Force { force, .. }) => {
                usv.set_disturbance_force(&Vector3::from_column_slice(force))?;
            }
            (Self::UsvPaper(usv), EventSpec::SwaySpeed { sway_speed_mps, .. }) => {
                usv.set_sway_speed(*sway_speed_mps)?;
            }
            (Self::UsvPaper(usv), EventSpec::ThrusterEfficiency { efficiency, .. }) => {
                usv.set_thruster_efficiency(*efficiency)?;
            }
            (Self::UsvPaper(usv), EventSpec::ThrusterStuck { force_n, .. }) => {
                usv.set_thruster_stuck(Some(*force_n))?;
            }
            _ => {}
        }
        Ok(())
    }
}

/// The vehicle of a described-vehicle spec, with its overrides.
///
/// # Errors
///
/// [`SimError::Invalid`] naming the `plant.` field when the vehicle file was not read.
pub(crate) fn description_of(spec: &VehicleSpec) -> Result<VehicleDescription, SimError> {
    spec.vehicle().map_err(|err| SimError::Invalid {
        what: format!("plant.{}", err.field)
            .trim_end_matches('.')
            .to_string(),
        reason: err.reason,
    })
}

/// A 6-DOF vehicle whatever its thruster count: what [`Vehicle`] asks of it.
trait Underwater {
    /// x, y, z, ψ.
    fn measure(&self, out: &mut [f64]);
    /// The controllers' command limits on (X, Y, Z), N.
    fn demand_limits_n(&self) -> &[f64; 3];
    /// One sample; whether the allocation left demand unmet.
    fn step(&mut self, sample_period_s: f64, command: &[f64]) -> Result<bool, SimError>;
    /// A plant event.
    fn apply(&mut self, event: &EventSpec) -> Result<(), SimError>;
}

impl RovVehicle {
    /// The paper's ROV (Table 2) with the scenario's overrides, its allocator and ideal
    /// thrusters within ±`thrust_limit_n`; faults are felt only through the loop.
    fn paper(spec: &RovSpec, uncertainty: Option<&RovUncertainty>) -> Result<Self, SimError> {
        let mut params = RovParams::paper().with_substeps(spec.substeps);
        if let Some(diagonal) = spec.added_mass_diagonal {
            params = params.with_added_mass(nalgebra::Matrix6::from_diagonal(
                &Vector6::from_column_slice(&diagonal),
            ));
        }
        if let Some(yaw) = spec.quadratic_yaw_damping {
            let mut damping = params.damping;
            damping.quadratic[5] = yaw;
            params = params.with_damping(damping);
        }
        if let Some(uncertainty) = uncertainty {
            params = params.with_uncertainty(uncertainty)?;
        }
        let thrust_limit_n = spec.thrust_limit_n.unwrap_or(f64::INFINITY);
        Ok(Self {
            rov: Rov::new(params)?,
            allocator: Allocator::paper_rov(thrust_limit_n)?,
            actuators: ThrusterActuators::new([ActuatorParams::ideal(thrust_limit_n); 4])?,
            heading: spec.heading,
            attitude: None,
            demand_limits_n: rov_demand_limits(thrust_limit_n),
            declare_faults: false,
            stuck: [None; 4],
        })
    }
}

impl<const M: usize> RovVehicle<M> {
    /// A described vehicle (`description` is `spec`'s vehicle with its overrides): the model
    /// from `VehicleDescription::rov_params` (with the uncertainty, if any) and the
    /// description's current, its allocator and its actuators; the command limits are the
    /// spec's `demand_limits_n` or, if absent, [`axis_reach_n`]. Faults are told to the
    /// allocator.
    fn described(
        spec: &VehicleSpec,
        description: &VehicleDescription,
        uncertainty: Option<&RovUncertainty>,
    ) -> Result<Self, SimError> {
        let mut params = description.rov_params::<M>()?;
        if let Some(uncertainty) = uncertainty {
            params = params.with_uncertainty(uncertainty)?;
        }
        let mut rov = Rov::new(params)?;
        rov.set_current_ned(&Vector3::from(description.current_ned_mps))?;
        let allocator = description.allocator::<M>()?;
        let demand_limits_n = spec
            .demand_limits_n
            .unwrap_or_else(|| std::array::from_fn(|axis| axis_reach_n(&allocator, axis)));
        Ok(Self {
            rov,
            actuators: description.actuators::<M>()?,
            allocator,
            heading: spec.heading,
            attitude: spec.attitude,
            demand_limits_n,
            declare_faults: true,
            stuck: [None; M],
        })
    }

    /// The vehicle model.
    pub fn rov(&self) -> &Rov<M> {
        &self.rov
    }

    /// The allocator (with the faults declared to it).
    pub fn allocator(&self) -> &Allocator<M> {
        &self.allocator
    }
}

impl<const M: usize> Underwater for RovVehicle<M> {
    fn measure(&self, out: &mut [f64]) {
        let mut y = [0.0; 12];
        self.rov.output(&mut y);
        out[..4].copy_from_slice(&[y[0], y[1], y[2], y[5]]);
    }

    fn demand_limits_n(&self) -> &[f64; 3] {
        &self.demand_limits_n
    }

    fn step(&mut self, sample_period_s: f64, command: &[f64]) -> Result<bool, SimError> {
        let mut y = [0.0; 12];
        self.rov.output(&mut y);
        // Auto-heading: N = −k_p ψ − k_d r, ψ wrapped to (−π, π].
        let psi = y[5];
        let yaw_moment = -self.heading.kp * psi - self.heading.kd * y[11];
        // Roll and pitch hold: K = −k_p φ − k_d p, M = −k_p θ − k_d q (ignored by an
        // allocator that does not allocate them).
        let (roll_moment, pitch_moment) = self.attitude.map_or((0.0, 0.0), |a| {
            (-a.kp * y[3] - a.kd * y[9], -a.kp * y[4] - a.kd * y[10])
        });
        let mut demand = Vector6::new(
            command[0],
            command[1],
            command[2],
            roll_moment,
            pitch_moment,
            yaw_moment,
        );
        if self.declare_faults {
            // The stuck thrusters' known forces are part of what the vehicle gets: the
            // others make up the rest.
            for (j, stuck) in self.stuck.iter().enumerate() {
                if let Some(force) = stuck {
                    let efficiency = self.rov.thruster_efficiency()[j];
                    demand -= self.allocator.configuration().column(j) * (efficiency * force);
                }
            }
        }
        let allocation = self.allocator.allocate(&demand)?;
        let inputs = self.actuators.commands_for_forces(&allocation.forces_n);
        let mut forces: SVector<f64, M> = self.actuators.step(sample_period_s, &inputs)?;
        for (force, stuck) in forces.iter_mut().zip(&self.stuck) {
            if let Some(value) = stuck {
                *force = *value;
            }
        }
        self.rov.step(sample_period_s, forces.as_slice())?;
        Ok(!allocation.is_met())
    }

    fn apply(&mut self, event: &EventSpec) -> Result<(), SimError> {
        match *event {
            EventSpec::Current {
                speed_mps,
                direction_rad,
                ..
            } => {
                let current = Vector3::new(
                    speed_mps * direction_rad.cos(),
                    speed_mps * direction_rad.sin(),
                    0.0,
                );
                self.rov.set_current_ned(&current)?;
            }
            EventSpec::Force { ref force, .. } => {
                self.rov
                    .set_disturbance_force(&Vector6::from_column_slice(force))?;
            }
            EventSpec::Payload {
                time_s,
                mass_kg,
                buoyancy_n,
                position_m,
            } => self.rov.apply_payload_change(&PayloadChange {
                time_s,
                mass_kg,
                buoyancy_n,
                position_m,
            })?,
            EventSpec::ThrusterEfficiency {
                thruster,
                efficiency,
                ..
            } => {
                let mut all = *self.rov.thruster_efficiency();
                all[thruster] = efficiency;
                self.rov.set_thruster_efficiency(&all)?;
                if self.declare_faults && self.stuck[thruster].is_none() {
                    self.allocator
                        .set_thruster_efficiency(thruster, efficiency)?;
                }
            }
            EventSpec::ThrusterStuck {
                thruster, force_n, ..
            } => {
                self.stuck[thruster] = Some(force_n);
                if self.declare_faults {
                    // The allocator plans without it (its force is subtracted in `step`).
                    self.allocator.set_thruster_efficiency(thruster, 0.0)?;
                }
            }
            EventSpec::SensorDropout { .. }
            | EventSpec::SensorBias { .. }
            | EventSpec::SensorNoise { .. }
            | EventSpec::SwaySpeed { .. } => {}
        }
        Ok(())
    }
}

/// The largest demand along body axis `axis` (0 = X, 1 = Y, 2 = Z) alone, with zero demand
/// on the other allocated DOFs, that the allocator meets within the thrust limits, in both
/// directions (the smaller of the two), N.
///
/// The demands the thrusters can meet form a convex set (the image of the box of thrust
/// limits), so along a ray they form an interval [0, s*]: s* is found by doubling, then
/// bisection to 1e-9 relative, on the allocator's own verdict (`Allocation::is_met`).
/// With every thruster unlimited the bound is `UNLIMITED_BOUND`.
pub fn axis_reach_n<const M: usize>(allocator: &Allocator<M>, axis: usize) -> f64 {
    let (lower, upper) = allocator.limits_n();
    if lower.iter().chain(upper.iter()).all(|l| l.is_infinite()) {
        return UNLIMITED_BOUND;
    }
    let met = |s: f64| {
        let mut demand = Vector6::zeros();
        demand[axis] = s;
        allocator.allocate(&demand).is_ok_and(|a| a.is_met())
    };
    let reach = |sign: f64| {
        let (mut inside, mut outside) = (0.0, 1.0);
        while met(sign * outside) {
            inside = outside;
            outside *= 2.0;
        }
        while outside - inside > 1e-9 * outside {
            let mid = 0.5 * (inside + outside);
            if met(sign * mid) {
                inside = mid;
            } else {
                outside = mid;
            }
        }
        inside
    };
    reach(1.0).min(reach(-1.0))
}
