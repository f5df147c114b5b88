//! The plants as controllers see them: commands in, tracked outputs (and auxiliary signals)
//! out. The ROV and the described vehicles are driven through their allocator and thruster
//! actuators; what a controller commands on them is its [`CommandInterface`]
//! (docs/DESIGN.md §8.5).

use nalgebra::{SVector, Vector3, Vector6};
use umv_control::{CommandLimits, UNLIMITED_BOUND, earth_to_body};
use umv_plant::{
    ActuatorParams, Allocator, Bilinear, PayloadChange, Plant, Rov, RovParams, RovUncertainty,
    ThrusterActuators, Usv3Dof, UsvPaper, VehicleDescription,
};
use umv_scenario::{
    AttitudeHold, CommandInterface, EventSpec, HeadingHold, PlantSpec, RovSpec, VehicleSpec,
};

use crate::SimError;

/// Largest measurement vector (tracked outputs plus auxiliary signals).
pub const MAX_MEASURED: usize = 4;

/// The thruster counts a described vehicle may have (the models are sized at compile time).
pub const SUPPORTED_THRUSTER_COUNTS: [usize; 3] = [4, 6, 8];

/// The index of the heading ψ among a 6-DOF vehicle's measured signals (x, y, z, ψ).
pub const HEADING_CHANNEL: usize = 3;

/// Names of the thruster forces a `thrusters` controller commands, with units.
static THRUSTER_NAMES: [&str; 8] = [
    "f1_n", "f2_n", "f3_n", "f4_n", "f5_n", "f6_n", "f7_n", "f8_n",
];

/// `angle` on the circle: the representative in (−π, π]; an angle already there is
/// returned bit for bit (so that the heading loop's N = −k_p ψ of a heading that never
/// leaves (−π, π] is what it was before errors were taken on the circle).
pub fn wrap_angle(angle: f64) -> f64 {
    use std::f64::consts::{PI, TAU};
    if angle > -PI && angle <= PI {
        return angle;
    }
    let wrapped = (angle + PI).rem_euclid(TAU) - PI;
    if wrapped <= -PI {
        wrapped + TAU
    } else {
        wrapped
    }
}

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
/// the auto-heading loop, the thruster faults and what the controller commands.
///
/// At each sample the allocator is given the controller's body demand (X, Y, Z), the yaw
/// moment N and the attitude loop's roll and pitch moments (zero without one), and the
/// actuators turn its forces into their inputs (through each thrust curve's inverse) and
/// deliver them (lag, limits); a stuck thruster delivers its stuck force (the model keeps the
/// thruster faults, `umv_plant::ThrusterFaults`). What N and the body
/// demand are depends on the [`CommandInterface`]:
///
/// - `body`: (X, Y, Z) commanded, N = −k_p wrap(ψ − ψ_ref) − k_d r from the heading loop;
/// - `body_yaw`: (X, Y, Z, N) commanded, no heading loop;
/// - `thrusters`: the body demand is zero and the moments are the loops' less those the
///   controller's forces already make; the allocated forces, which make no body force on
///   the allocated DOFs, are added to the controller's own, so the net yaw moment is the
///   heading loop's.
///
/// The heading ψ is measured continuously (unwrapped: it goes on past ±π as the vehicle
/// turns), so that an output that crosses ±π does not jump by 2π.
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
    /// What the controller commands.
    commands: CommandInterface,
    /// The heading loop's reference ψ_ref, rad.
    heading_reference_rad: f64,
    /// The heading, unwrapped, rad.
    heading_rad: f64,
    /// Whether the heading loop adds its moment to a `body_yaw` command's N (the
    /// identification runs of a batch initialisation).
    heading_assist: bool,
    /// The yaw moment given to the allocator at the last sample, N·m.
    applied_yaw_moment_nm: f64,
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

    /// The same vehicle commanded through `commands`.
    ///
    /// # Errors
    ///
    /// [`SimError::Invalid`] naming `commands` for an interface other than the body demand
    /// on a surface plant, or `thrusters` on a vehicle with more thrusters than a controller
    /// can command (`umv_control::MAX_CHANNELS`).
    pub fn with_commands(mut self, commands: CommandInterface) -> Result<Self, SimError> {
        let refuse = |reason: String| SimError::Invalid {
            what: format!("commands = \"{}\"", commands.name()),
            reason,
        };
        match self.underwater_mut() {
            Some(rov) => {
                if commands == CommandInterface::Thrusters
                    && rov.thrusters() > umv_control::MAX_CHANNELS
                {
                    return Err(refuse(format!(
                        "{} thrusters; a controller commands at most {}",
                        rov.thrusters(),
                        umv_control::MAX_CHANNELS
                    )));
                }
                rov.set_commands(commands);
            }
            None if commands != CommandInterface::Body => {
                return Err(refuse(
                    "only a 6-DOF vehicle takes an earth-fixed demand, a yaw moment or thruster forces".to_string(),
                ));
            }
            None => {}
        }
        Ok(self)
    }

    /// What the controller commands.
    pub fn commands(&self) -> CommandInterface {
        self.underwater()
            .map_or(CommandInterface::Body, |rov| rov.commands())
    }

    /// Starts a 6-DOF vehicle at rest at the origin with heading `heading_rad` (level), the
    /// heading loop's reference there too; other plants are left as they are.
    ///
    /// # Errors
    ///
    /// [`SimError::Plant`] for a non-finite heading.
    pub fn set_initial_heading(&mut self, heading_rad: f64) -> Result<(), SimError> {
        match self.underwater_mut() {
            Some(rov) => rov.set_initial_heading(heading_rad),
            None => Ok(()),
        }
    }

    /// The index of the heading among the measured signals, on a 6-DOF vehicle.
    pub fn heading_channel(&self) -> Option<usize> {
        self.underwater().map(|_| HEADING_CHANNEL)
    }

    /// Sets the heading loop's reference ψ_ref, rad (a 6-DOF vehicle's; ignored by others).
    pub fn set_heading_reference(&mut self, heading_rad: f64) {
        if let Some(rov) = self.underwater_mut() {
            rov.set_heading_reference(heading_rad);
        }
    }

    /// For the open-loop identification runs of a batch initialisation: the heading loop
    /// adds its moment to a `body_yaw` command's N, so that the vehicle stays near its
    /// heading reference, where the model is fitted, instead of spinning under a random
    /// yaw moment ([`Vehicle::applied_commands`] gives the N the vehicle got).
    pub fn set_heading_assist(&mut self, assist: bool) {
        if let Some(rov) = self.underwater_mut() {
            rov.set_heading_assist(assist);
        }
    }

    /// Overwrites `command` (as given to the last [`Vehicle::step`]) with what the vehicle
    /// was given on those channels: the same, except for an assisted `body_yaw` yaw
    /// moment, which carries the heading loop's moment too.
    pub fn applied_commands(&self, command: &mut [f64]) {
        if let Some(rov) = self.underwater()
            && rov.commands().has_yaw()
            // (X, Y, Z, N): the yaw moment is the fourth command.
            && let Some(yaw) = command.get_mut(3)
        {
            *yaw = rov.applied_yaw_moment_nm();
        }
    }

    /// Number of outputs the controller tracks: (x, y, z), with ψ for `body_yaw`; a surface
    /// plant's two.
    pub fn tracked(&self) -> usize {
        match self {
            Self::Rov(_) | Self::Rov6(_) | Self::Rov8(_) => {
                if self.commands().has_yaw() {
                    4
                } else {
                    3
                }
            }
            Self::UsvPaper(_) | Self::Usv3Dof(_) | Self::Bilinear(_) => 2,
        }
    }

    /// Number of commands: the body demand's 3, 4 with the yaw moment, or one per thruster;
    /// a surface plant's two.
    pub fn command_count(&self) -> usize {
        match self.underwater() {
            Some(rov) => match rov.commands() {
                CommandInterface::Body | CommandInterface::Earth => 3,
                CommandInterface::BodyYaw | CommandInterface::EarthYaw => 4,
                CommandInterface::Thrusters => rov.thrusters(),
            },
            None => 2,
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
        if let Some(rov) = self.underwater() {
            return match rov.commands() {
                CommandInterface::Body => &["X_n", "Y_n", "Z_n"],
                CommandInterface::BodyYaw => &["X_n", "Y_n", "Z_n", "N_nm"],
                CommandInterface::Earth => &["X_earth_n", "Y_earth_n", "Z_n"],
                CommandInterface::EarthYaw => &["X_earth_n", "Y_earth_n", "Z_n", "N_nm"],
                CommandInterface::Thrusters => &THRUSTER_NAMES[..rov.thrusters()],
            };
        }
        match self {
            Self::Rov(_) | Self::Rov6(_) | Self::Rov8(_) => &[],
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
            let (lower, upper) = rov.command_bounds();
            let clamp = |bounds: Vec<f64>| -> Vec<f64> {
                bounds
                    .into_iter()
                    .map(|b| b.clamp(-UNLIMITED_BOUND, UNLIMITED_BOUND))
                    .collect()
            };
            return Ok(CommandLimits::new(clamp(lower), clamp(upper))?);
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
            _ => CommandLimits::unlimited(self.command_count()),
        })
    }

    /// Advances one sample with `command` held. Returns whether an actuator saturated
    /// (an ROV thruster, the USV's rudder or thruster stop).
    ///
    /// # Errors
    ///
    /// [`SimError::Plant`] for a non-finite command or a diverged state;
    /// [`SimError::Invalid`] for a command that is not [`Vehicle::command_count`] long.
    pub fn step(&mut self, sample_period_s: f64, command: &[f64]) -> Result<bool, SimError> {
        if command.len() != self.command_count() {
            return Err(SimError::Invalid {
                what: "vehicle command".to_string(),
                reason: format!(
                    "{} entries; the vehicle, commanded through \"{}\", takes {}",
                    command.len(),
                    self.commands().name(),
                    self.command_count()
                ),
            });
        }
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
    /// x, y, z, ψ (unwrapped).
    fn measure(&self, out: &mut [f64]);
    /// The lower and upper bounds of the controller's commands.
    fn command_bounds(&self) -> (Vec<f64>, Vec<f64>);
    /// Number of thrusters.
    fn thrusters(&self) -> usize;
    /// What the controller commands.
    fn commands(&self) -> CommandInterface;
    /// Sets what the controller commands.
    fn set_commands(&mut self, commands: CommandInterface);
    /// Starts at rest at the origin, level, heading `heading_rad`.
    fn set_initial_heading(&mut self, heading_rad: f64) -> Result<(), SimError>;
    /// Sets the heading loop's reference.
    fn set_heading_reference(&mut self, heading_rad: f64);
    /// Whether the heading loop assists a `body_yaw` command.
    fn set_heading_assist(&mut self, assist: bool);
    /// The yaw moment given to the allocator at the last sample, N·m.
    fn applied_yaw_moment_nm(&self) -> f64;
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
            commands: CommandInterface::Body,
            heading_reference_rad: 0.0,
            heading_rad: 0.0,
            heading_assist: false,
            applied_yaw_moment_nm: 0.0,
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
            commands: CommandInterface::Body,
            heading_reference_rad: 0.0,
            heading_rad: 0.0,
            heading_assist: false,
            applied_yaw_moment_nm: 0.0,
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
        out[..4].copy_from_slice(&[y[0], y[1], y[2], self.heading_rad]);
    }

    fn command_bounds(&self) -> (Vec<f64>, Vec<f64>) {
        match self.commands {
            CommandInterface::Body | CommandInterface::Earth => (
                self.demand_limits_n.iter().map(|l| -l).collect(),
                self.demand_limits_n.to_vec(),
            ),
            CommandInterface::BodyYaw | CommandInterface::EarthYaw => {
                // The yaw moment the thrusters make alone (with no body demand).
                let yaw = axis_reach_n(&self.allocator, 5);
                let upper: Vec<f64> = self.demand_limits_n.iter().copied().chain([yaw]).collect();
                (upper.iter().map(|l| -l).collect(), upper)
            }
            CommandInterface::Thrusters => {
                let (lower, upper) = self.allocator.limits_n();
                (
                    lower.iter().copied().collect(),
                    upper.iter().copied().collect(),
                )
            }
        }
    }

    fn thrusters(&self) -> usize {
        M
    }

    fn commands(&self) -> CommandInterface {
        self.commands
    }

    fn set_commands(&mut self, commands: CommandInterface) {
        self.commands = commands;
    }

    fn set_initial_heading(&mut self, heading_rad: f64) -> Result<(), SimError> {
        self.rov = self.rov.clone().with_initial_state(
            &Vector3::zeros(),
            &Vector3::new(0.0, 0.0, heading_rad),
            &Vector6::zeros(),
        )?;
        let mut y = [0.0; 12];
        self.rov.output(&mut y);
        self.heading_rad = y[5];
        self.heading_reference_rad = y[5];
        Ok(())
    }

    fn set_heading_reference(&mut self, heading_rad: f64) {
        self.heading_reference_rad = heading_rad;
    }

    fn set_heading_assist(&mut self, assist: bool) {
        self.heading_assist = assist;
    }

    fn applied_yaw_moment_nm(&self) -> f64 {
        self.applied_yaw_moment_nm
    }

    fn step(&mut self, sample_period_s: f64, command: &[f64]) -> Result<bool, SimError> {
        let mut y = [0.0; 12];
        self.rov.output(&mut y);
        // Auto-heading: N = −k_p wrap(ψ − ψ_ref) − k_d r, the error on the circle.
        let heading_error = wrap_angle(y[5] - self.heading_reference_rad);
        let heading_loop = -self.heading.kp * heading_error - self.heading.kd * y[11];
        // Roll and pitch hold: K = −k_p φ − k_d p, M = −k_p θ − k_d q (ignored by an
        // allocator that does not allocate them).
        let (roll_moment, pitch_moment) = self.attitude.map_or((0.0, 0.0), |a| {
            (-a.kp * y[3] - a.kd * y[9], -a.kp * y[4] - a.kd * y[10])
        });
        let thrusters = self.commands == CommandInterface::Thrusters;
        // An earth-fixed horizontal demand is turned into body axes at the heading ψ
        // (Fossen 2011, Eq. 2.18 with φ = θ = 0).
        let body = if thrusters {
            [0.0; 3]
        } else if self.commands.is_earth_frame() {
            let (surge, sway) = earth_to_body(y[5], command[0], command[1]);
            [surge, sway, command[2]]
        } else {
            [command[0], command[1], command[2]]
        };
        let yaw_moment = if self.commands.has_yaw() {
            command[3]
                + if self.heading_assist {
                    heading_loop
                } else {
                    0.0
                }
        } else {
            heading_loop
        };
        self.applied_yaw_moment_nm = yaw_moment;
        let mut demand = Vector6::new(
            body[0],
            body[1],
            body[2],
            roll_moment,
            pitch_moment,
            yaw_moment,
        );
        if thrusters {
            // The loops own the moments: they are given what they ask for less what the
            // controller's forces already make, so the net moments are the loops' (as for a
            // body demand) and the added forces make no body force.
            let efficiency = self.allocator.thruster_efficiency();
            for (j, force) in command.iter().enumerate() {
                let own = self.allocator.configuration().column(j) * (efficiency[j] * force);
                for dof in 3..6 {
                    demand[dof] -= own[dof];
                }
            }
        }
        // A thruster-level controller commands the stuck thrusters itself (and gets their
        // stuck force): the loops' moments are not asked to make up for them.
        if self.declare_faults && !thrusters {
            // The stuck thrusters' known forces are part of what the vehicle gets: the
            // others make up the rest.
            let faults = self.rov.thruster_faults();
            for (j, stuck) in faults.stuck().iter().enumerate() {
                if let Some(force) = stuck {
                    let efficiency = faults.efficiency()[j];
                    demand -= self.allocator.configuration().column(j) * (efficiency * force);
                }
            }
        }
        let allocation = self.allocator.allocate(&demand)?;
        let mut planned = allocation.forces_n;
        let mut beyond_limits = false;
        if thrusters {
            // The loops' moments ride on the controller's forces; the actuators clip the sum.
            let (lower, upper) = self.allocator.limits_n();
            for (j, force) in planned.iter_mut().enumerate() {
                *force += command[j];
                beyond_limits |= *force < lower[j] || *force > upper[j];
            }
        }
        let inputs = self.actuators.commands_for_forces(&planned);
        // A stuck thruster's force is replaced by its held one inside the model.
        let forces: SVector<f64, M> = self.actuators.step(sample_period_s, &inputs)?;
        self.rov.step(sample_period_s, forces.as_slice())?;
        self.rov.output(&mut y);
        self.heading_rad += wrap_angle(y[5] - self.heading_rad);
        Ok(!allocation.is_met() || beyond_limits)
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
                if self.declare_faults && self.rov.thruster_faults().stuck()[thruster].is_none() {
                    self.allocator
                        .set_thruster_efficiency(thruster, efficiency)?;
                }
            }
            EventSpec::ThrusterStuck {
                thruster, force_n, ..
            } => {
                self.rov.set_thruster_stuck(thruster, Some(force_n))?;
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
