//! The plants as controllers see them: commands in, tracked outputs (and auxiliary signals)
//! out. The ROV is driven through its allocator with a shared auto-heading loop.

use nalgebra::{SVector, Vector3, Vector6};
use umv_control::{CommandLimits, UNLIMITED_BOUND};
use umv_plant::{
    Allocator, Bilinear, PayloadChange, Plant, Rov, RovParams, RovUncertainty, Usv3Dof, UsvPaper,
};
use umv_scenario::{EventSpec, HeadingHold, PlantSpec, RovSpec};

use crate::SimError;

/// Largest measurement vector (tracked outputs plus auxiliary signals).
pub const MAX_MEASURED: usize = 4;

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
    /// The ROV with allocator and heading hold.
    Rov(Box<RovVehicle>),
    /// The paper's USV model.
    UsvPaper(Box<UsvPaper>),
    /// The 3-DOF surface vessel.
    Usv3Dof(Usv3Dof),
    /// The bilinear check plant.
    Bilinear(Bilinear),
}

/// The ROV, its allocator, the auto-heading loop and its thruster faults.
#[derive(Debug, Clone)]
pub struct RovVehicle {
    rov: Rov,
    allocator: Allocator,
    heading: HeadingHold,
    thrust_limit_n: f64,
    /// Thrusters stuck at a force (fault), N.
    stuck: [Option<f64>; 4],
    /// Whether the last allocation clipped a thruster.
    saturated: bool,
}

impl Vehicle {
    /// Builds the plant of a scenario, with optional parameter uncertainty for the ROV.
    ///
    /// # Errors
    ///
    /// [`SimError::Plant`] when the parameters are invalid.
    pub fn new(spec: &PlantSpec, uncertainty: Option<&RovUncertainty>) -> Result<Self, SimError> {
        Ok(match spec {
            PlantSpec::Rov(rov) => Self::Rov(Box::new(RovVehicle::new(rov, uncertainty)?)),
            PlantSpec::UsvPaper(usv) => Self::UsvPaper(Box::new(UsvPaper::new(usv.params)?)),
            PlantSpec::Usv3Dof(usv) => Self::Usv3Dof(Usv3Dof::new(usv.params)?),
            PlantSpec::Bilinear(_) => Self::Bilinear(Bilinear::default()),
        })
    }

    /// Number of tracked outputs (= number of commands).
    pub fn tracked(&self) -> usize {
        match self {
            Self::Rov(_) => 3,
            Self::UsvPaper(_) | Self::Usv3Dof(_) | Self::Bilinear(_) => 2,
        }
    }

    /// Number of measured signals: the tracked outputs, then auxiliary ones (ROV: ψ; USVs:
    /// x, y).
    pub fn measured(&self) -> usize {
        match self {
            Self::Rov(_) => 4,
            Self::UsvPaper(_) | Self::Usv3Dof(_) => 4,
            Self::Bilinear(_) => 2,
        }
    }

    /// Names of the measured signals, with units.
    pub fn signal_names(&self) -> &'static [&'static str] {
        match self {
            Self::Rov(_) => &["x_m", "y_m", "z_m", "psi_rad"],
            Self::UsvPaper(_) | Self::Usv3Dof(_) => &["psi_rad", "u_mps", "x_m", "y_m"],
            Self::Bilinear(_) => &["y1", "y2"],
        }
    }

    /// Names of the commands, with units.
    pub fn command_names(&self) -> &'static [&'static str] {
        match self {
            Self::Rov(_) => &["X_n", "Y_n", "Z_n"],
            Self::UsvPaper(_) => &["rudder_rad", "thruster_cmd"],
            Self::Usv3Dof(_) => &["tau_r_nm", "tau_u_n"],
            Self::Bilinear(_) => &["u1", "u2"],
        }
    }

    /// Writes the measured signals (noise-free) into `out` (length [`Vehicle::measured`]).
    pub fn measure(&self, out: &mut [f64]) {
        match self {
            Self::Rov(rov) => {
                let mut y = [0.0; 12];
                rov.rov.output(&mut y);
                out[..4].copy_from_slice(&[y[0], y[1], y[2], y[5]]);
            }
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
        Ok(match (self, spec) {
            (Self::Rov(rov), _) => symmetric(&rov_demand_limits(rov.thrust_limit_n))?,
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
        match self {
            Self::Rov(rov) => rov.step(sample_period_s, command),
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
        }
    }

    /// Applies a plant event (currents, forces, payload, thruster faults, sway speed).
    /// Sensor events are the harness's, and are ignored here.
    ///
    /// # Errors
    ///
    /// [`SimError::Plant`] when the plant refuses the new value.
    pub fn apply(&mut self, event: &EventSpec) -> Result<(), SimError> {
        match (self, event) {
            (
                Self::Rov(rov),
                EventSpec::Current {
                    speed_mps,
                    direction_rad,
                    ..
                },
            ) => {
                let current = Vector3::new(
                    speed_mps * direction_rad.cos(),
                    speed_mps * direction_rad.sin(),
                    0.0,
                );
                rov.rov.set_current_ned(&current)?;
            }
            (Self::Rov(rov), EventSpec::Force { force, .. }) => {
                rov.rov
                    .set_disturbance_force(&Vector6::from_column_slice(force))?;
            }
            (Self::Usv3Dof(usv), EventSpec::Force { force, .. }) => {
                usv.set_disturbance_force(&Vector3::from_column_slice(force))?;
            }
            (
                Self::Rov(rov),
                &EventSpec::Payload {
                    time_s,
                    mass_kg,
                    buoyancy_n,
                    position_m,
                },
            ) => rov.rov.apply_payload_change(&PayloadChange {
                time_s,
                mass_kg,
                buoyancy_n,
                position_m,
            })?,
            (
                Self::Rov(rov),
                EventSpec::ThrusterEfficiency {
                    thruster,
                    efficiency,
                    ..
                },
            ) => {
                let mut all = *rov.rov.thruster_efficiency();
                all[*thruster] = *efficiency;
                rov.rov.set_thruster_efficiency(&all)?;
            }
            (
                Self::Rov(rov),
                EventSpec::ThrusterStuck {
                    thruster, force_n, ..
                },
            ) => rov.stuck[*thruster] = Some(*force_n),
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

impl RovVehicle {
    fn new(spec: &RovSpec, uncertainty: Option<&RovUncertainty>) -> Result<Self, SimError> {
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
            heading: spec.heading,
            thrust_limit_n,
            stuck: [None; 4],
            saturated: false,
        })
    }

    /// The vehicle model.
    pub fn rov(&self) -> &Rov {
        &self.rov
    }

    fn step(&mut self, sample_period_s: f64, command: &[f64]) -> Result<bool, SimError> {
        let mut y = [0.0; 12];
        self.rov.output(&mut y);
        // Auto-heading: N = −k_p ψ − k_d r, ψ wrapped to (−π, π].
        let psi = y[5];
        let yaw_moment = -self.heading.kp * psi - self.heading.kd * y[11];
        let demand = Vector6::new(command[0], command[1], command[2], 0.0, 0.0, yaw_moment);
        let allocation = self.allocator.allocate(&demand)?;
        let mut forces: SVector<f64, 4> = allocation.forces_n;
        for (force, stuck) in forces.iter_mut().zip(&self.stuck) {
            if let Some(value) = stuck {
                *force = *value;
            }
        }
        self.saturated = !allocation.is_met();
        self.rov.step(sample_period_s, forces.as_slice())?;
        Ok(self.saturated)
    }
}
