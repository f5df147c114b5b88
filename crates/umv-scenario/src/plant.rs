//! The vehicle of a scenario and how controllers command it.

use std::path::Path;

use serde::{Deserialize, Serialize};
use umv_plant::{Dof, PlantError, Usv3DofParams, UsvPaperParams, VehicleDescription};

use umv_control::MAX_CHANNELS;

use crate::controller::CommandInterface;
use crate::error::{ScenarioError, short};
use crate::field::{FieldError, non_negative, positive, refuse};

/// Largest RK4 substep count a scenario may ask for.
pub const MAX_SUBSTEPS: usize = 1000;

/// The vehicle and how controllers command it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum PlantSpec {
    /// The 6-DOF ROV of Table 2 through its allocator: by default commands are the
    /// body-frame demand (X, Y, Z) in N, tracked outputs the NED position (x, y, z) in m, and
    /// a shared auto-heading loop holds the heading reference (0 without one); a U-model may
    /// command the yaw moment too or the thruster forces ([`CommandInterface`]).
    Rov(RovSpec),
    /// A 6-DOF vehicle described as data (`umv_plant::VehicleDescription`, from a vehicle
    /// file or inline) through its allocator and thruster actuators, commanded as the ROV
    /// is.
    Vehicle(Box<VehicleSpec>),
    /// The paper's USV experiment model: commands (rudder δ in rad, thruster command),
    /// tracked outputs (ψ in rad, surge speed u in m/s).
    UsvPaper(UsvPaperSpec),
    /// The 3-DOF surface vessel of Eqs. 74–76: commands (τ_r in N·m, τ_u in N), in the order
    /// of the tracked outputs they mainly drive (ψ, u).
    Usv3Dof(Usv3DofSpec),
    /// The MIMO bilinear check plant of Ali, Al-Sunni and Shafiq (2006)
    /// (`umv_plant::Bilinear`): discrete-time, two inputs, two outputs.
    Bilinear(BilinearSpec),
}

/// The ROV set-up.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RovSpec {
    /// Per-thruster limit, N (`None`: unlimited, the paper's mode).
    #[serde(default)]
    pub thrust_limit_n: Option<f64>,
    /// The shared auto-heading loop.
    #[serde(default)]
    pub heading: HeadingHold,
    /// Diagonal of the added-mass matrix M_A (default zero, docs/DESIGN.md).
    #[serde(default)]
    pub added_mass_diagonal: Option<[f64; 6]>,
    /// Replaces Table 2's quadratic yaw damping 10.63 (for the sensitivity study).
    #[serde(default)]
    pub quadratic_yaw_damping: Option<f64>,
    /// RK4 substeps per sample.
    #[serde(default = "default_substeps")]
    pub substeps: usize,
}

fn default_substeps() -> usize {
    1
}

/// A vehicle described as data: exactly one of `file` and `description`.
///
/// A scenario read by [`Scenario::from_toml`](crate::Scenario::from_toml) or
/// [`Scenario::from_file`](crate::Scenario::from_file) has its vehicle file read, checked
/// (errors name the vehicle file, its field and line) and put in `description`, with `file`
/// cleared: a loaded scenario holds its vehicle inline, so that
/// [`Scenario::to_toml`](crate::Scenario::to_toml) writes a self-contained file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VehicleSpec {
    /// A vehicle file (TOML of a `VehicleDescription`, e.g. `vehicles/bluerov2_heavy.toml`),
    /// relative to the scenario file's folder.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub file: Option<String>,
    /// The vehicle inline.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub description: Option<VehicleDescription>,
    /// Replaces every thruster's limits by ±this, N (e.g. the realistic mode of a vehicle
    /// written with unlimited thrusters); the description's own limits if absent.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub thrust_limit_n: Option<f64>,
    /// The controllers' command limits on the body demand (X, Y, Z), N; if absent, the
    /// largest demand the allocator meets on each axis alone (`umv_sim::axis_reach_n`),
    /// which leaves no thrust for the heading loop at full demand.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub demand_limits_n: Option<[f64; 3]>,
    /// The shared auto-heading loop.
    #[serde(default)]
    pub heading: HeadingHold,
    /// A loop holding roll and pitch at zero, for a vehicle that allocates them (none if
    /// absent: the thrusters then only cancel their own roll and pitch moments, and the
    /// hydrodynamic ones are left to the restoring moment).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub attitude: Option<AttitudeHold>,
}

/// The roll and pitch PD loop of a described vehicle: K = −k_p φ − k_d p,
/// M = −k_p θ − k_d q (φ_ref = θ_ref = 0).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AttitudeHold {
    /// k_p, N·m/rad.
    pub kp: f64,
    /// k_d, N·m·s/rad.
    pub kd: f64,
}

/// The DOFs a described vehicle must allocate: the controllers' demands X, Y, Z and the
/// heading loop's N.
const COMMANDED_DOFS: [Dof; 4] = [Dof::Surge, Dof::Sway, Dof::Heave, Dof::Yaw];

impl VehicleSpec {
    /// The vehicle as simulated: the description with `thrust_limit_n` applied.
    ///
    /// # Errors
    ///
    /// A [`FieldError`] naming `file` for a scenario whose vehicle file was never read
    /// (one built in code, not loaded), or the spec itself if neither is given.
    pub fn vehicle(&self) -> Result<VehicleDescription, FieldError> {
        let Some(description) = &self.description else {
            return match &self.file {
                Some(file) => refuse(
                    "file",
                    format!(
                        "`{file}` was not read: load the scenario with Scenario::from_file or from_toml"
                    ),
                ),
                None => refuse("", "give a vehicle `file` or an inline `description`"),
            };
        };
        let mut vehicle = description.clone();
        if let Some(limit) = self.thrust_limit_n {
            for thruster in &mut vehicle.thrusters {
                thruster.min_force_n = -limit;
                thruster.max_force_n = limit;
            }
        }
        Ok(vehicle)
    }

    /// Reads the vehicle file, if one is named, into `description` (see the type's docs).
    /// `scenario_file` is the scenario's path (the file's folder is where `file` is looked
    /// up).
    ///
    /// # Errors
    ///
    /// [`ScenarioError::Invalid`] naming `plant.file` of the scenario if both `file` and
    /// `description` are given or the file cannot be read; naming the vehicle file, the field
    /// and its line if the vehicle file is malformed or its vehicle invalid.
    pub(crate) fn load(&mut self, scenario_file: &str) -> Result<(), ScenarioError> {
        let Some(file) = &self.file else {
            return Ok(());
        };
        if self.description.is_some() {
            return Err(ScenarioError::invalid(
                scenario_file,
                "plant.file",
                "give either a vehicle `file` or an inline `description`, not both",
            ));
        }
        let folder = Path::new(scenario_file).parent().unwrap_or(Path::new(""));
        let path = folder.join(file);
        let shown = path.display().to_string();
        let text = std::fs::read_to_string(&path).map_err(|err| {
            ScenarioError::invalid(scenario_file, "plant.file", format!("`{shown}`: {err}"))
        })?;
        let description: VehicleDescription = crate::parse::from_toml(&text, &shown)?;
        check_description(&description).map_err(|err| ScenarioError::Invalid {
            file: shown.clone(),
            line_column: crate::parse::line_column_of(&text, &err.field),
            field: err.field,
            reason: err.reason,
        })?;
        self.description = Some(description);
        self.file = None;
        Ok(())
    }

    fn validate(&self) -> Result<(), FieldError> {
        if self.file.is_some() && self.description.is_some() {
            return refuse(
                "file",
                "give either a vehicle `file` or an inline `description`, not both",
            );
        }
        let vehicle = self.vehicle()?;
        if let Some(description) = &self.description {
            check_description(description).map_err(|err| err.within("description"))?;
        }
        if let Some(limit) = self.thrust_limit_n {
            if !positive(limit) {
                return refuse(
                    "thrust_limit_n",
                    format!(
                        "{} must be positive (omit it for the vehicle's own limits)",
                        short(limit)
                    ),
                );
            }
            vehicle.validate().or_else(|err| {
                refuse(
                    "thrust_limit_n",
                    format!("{}: {}", short(limit), reason(&err)),
                )
            })?;
        }
        if let Some(limits) = self.demand_limits_n {
            for (i, l) in limits.iter().enumerate() {
                if !positive(*l) {
                    return refuse(
                        format!("demand_limits_n[{i}]"),
                        format!("{} must be finite and positive", short(*l)),
                    );
                }
            }
        }
        if let Some(attitude) = &self.attitude {
            check_gains("attitude", attitude.kp, attitude.kd)?;
        }
        check_gains("heading", self.heading.kp, self.heading.kd)
    }
}

/// Checks a description (`umv_plant::VehicleDescription::validate`) and that it allocates
/// the DOFs the controllers and the heading loop command; fields are relative to it.
fn check_description(description: &VehicleDescription) -> Result<(), FieldError> {
    description.validate().map_err(|err| match err {
        PlantError::InField { field, source } => FieldError::new(field, source.to_string()),
        other => FieldError::new("", other.to_string()),
    })?;
    if let Some(dof) = COMMANDED_DOFS
        .iter()
        .find(|dof| !description.allocated_dofs.contains(dof))
    {
        return refuse(
            "allocated_dofs",
            format!(
                "`{}` is not allocated: the controllers demand X, Y, Z and the heading \
                 loop N, so surge, sway, heave and yaw must be",
                format!("{dof:?}").to_lowercase()
            ),
        );
    }
    Ok(())
}

/// A plant error's reason, without the field wrapper.
fn reason(err: &PlantError) -> String {
    match err {
        PlantError::InField { field, source } => format!("`{field}`: {source}"),
        other => other.to_string(),
    }
}

/// PD gains k_p, k_d of the loop `prefix`: finite and ≥ 0.
fn check_gains(prefix: &str, kp: f64, kd: f64) -> Result<(), FieldError> {
    for (name, gain) in [("kp", kp), ("kd", kd)] {
        if !non_negative(gain) {
            return refuse(
                format!("{prefix}.{name}"),
                format!("{} must be finite and ≥ 0", short(gain)),
            );
        }
    }
    Ok(())
}

/// The auto-heading PD loop the body-demand and thruster controllers share:
/// N = −k_p (ψ − ψ_ref) − k_d ψ̇, the heading error on the circle (wrapped to (−π, π]),
/// ψ_ref the scenario's heading reference (0 if it gives none).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct HeadingHold {
    /// k_p, N·m/rad.
    pub kp: f64,
    /// k_d, N·m·s/rad.
    pub kd: f64,
}

impl Default for HeadingHold {
    /// k_p = 20 N·m/rad, k_d = 5 N·m·s/rad: with I_z = 9.59 kg·m² and Table 2's linear yaw
    /// damping 29.5 N·m·s/rad, a well-damped yaw loop of about 1.4 rad/s.
    fn default() -> Self {
        Self { kp: 20.0, kd: 5.0 }
    }
}

/// The paper's USV set-up.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct UsvPaperSpec {
    /// The model's parameters (Nomoto constants, sway speed, rudder and thruster limits).
    #[serde(default)]
    pub params: UsvPaperParams,
}

/// The 3-DOF surface-vessel set-up.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Usv3DofSpec {
    /// The model's parameters (default CyberShip II).
    #[serde(default = "Usv3DofParams::cybership2")]
    pub params: Usv3DofParams,
    /// Limits on the commands (τ_r, τ_u), N·m and N (`None`: unlimited).
    #[serde(default)]
    pub force_limits: Option<[f64; 2]>,
}

/// The bilinear check plant.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BilinearSpec {
    /// |u_i| ≤ this (`None`: unlimited).
    #[serde(default)]
    pub input_limit: Option<f64>,
}

impl PlantSpec {
    /// Number of tracked outputs of the body-demand interface (= number of its commands):
    /// a 6-DOF vehicle's (x, y, z), a surface plant's two. A scenario on a 6-DOF vehicle may
    /// track the heading ψ too ([`crate::Scenario::tracked`]).
    pub fn tracked(&self) -> usize {
        match self {
            Self::Rov(_) | Self::Vehicle(_) => 3,
            Self::UsvPaper(_) | Self::Usv3Dof(_) | Self::Bilinear(_) => 2,
        }
    }

    /// The (outputs, inputs) of a controller that commands `commands` on this plant: the
    /// body demand (X, Y, Z) → (x, y, z); with the yaw moment (X, Y, Z, N) → (x, y, z, ψ);
    /// the thruster forces f₁…f_m → (x, y, z).
    ///
    /// # Errors
    ///
    /// Why this plant cannot be commanded so: the yaw moment and the thrusters are a 6-DOF
    /// vehicle's, and a controller sees at most `umv_control::MAX_CHANNELS` thrusters.
    pub fn command_shape(&self, commands: CommandInterface) -> Result<(usize, usize), String> {
        let tracked = self.tracked();
        let kind = || match self {
            Self::Rov(_) => "rov",
            Self::Vehicle(_) => "vehicle",
            Self::UsvPaper(_) => "usv_paper",
            Self::Usv3Dof(_) => "usv3_dof",
            Self::Bilinear(_) => "bilinear",
        };
        if commands != CommandInterface::Body && !self.is_underwater() {
            return Err(format!(
                "\"{}\" needs a 6-DOF vehicle (plant kind \"rov\" or \"vehicle\"); this plant \
                 is \"{}\", whose only interface is \"body\"",
                commands.name(),
                kind()
            ));
        }
        match commands {
            CommandInterface::Body | CommandInterface::Earth => Ok((tracked, tracked)),
            CommandInterface::BodyYaw | CommandInterface::EarthYaw => {
                Ok((tracked + 1, tracked + 1))
            }
            CommandInterface::Thrusters => {
                let thrusters = self.thrusters();
                if thrusters > MAX_CHANNELS {
                    return Err(format!(
                        "\"thrusters\": the vehicle has {thrusters} thrusters, a controller \
                         commands at most {MAX_CHANNELS}"
                    ));
                }
                Ok((tracked, thrusters))
            }
        }
    }

    /// Whether the plant is a 6-DOF vehicle in water (the paper's ROV or a described
    /// vehicle): what currents and payload changes act on.
    pub fn is_underwater(&self) -> bool {
        matches!(self, Self::Rov(_) | Self::Vehicle(_))
    }

    /// Number of thrusters a fault event may name: the ROV's four, a described vehicle's
    /// (0 before its file is read), the paper USV's one.
    pub fn thrusters(&self) -> usize {
        match self {
            Self::Rov(_) => 4,
            Self::Vehicle(vehicle) => vehicle
                .description
                .as_ref()
                .map_or(0, |description| description.thrusters.len()),
            Self::UsvPaper(_) => 1,
            Self::Usv3Dof(_) | Self::Bilinear(_) => 0,
        }
    }

    /// Reads a described vehicle's file (see [`VehicleSpec`]); other plants have none.
    pub(crate) fn load(&mut self, scenario_file: &str) -> Result<(), ScenarioError> {
        match self {
            Self::Vehicle(vehicle) => vehicle.load(scenario_file),
            _ => Ok(()),
        }
    }

    /// Length of an additive generalised force on this plant (ROV: 6, 3-DOF USV: 3), if
    /// it takes one.
    pub fn force_dim(&self) -> Option<usize> {
        match self {
            Self::Rov(_) | Self::Vehicle(_) => Some(6),
            Self::Usv3Dof(_) => Some(3),
            Self::UsvPaper(_) | Self::Bilinear(_) => None,
        }
    }

    /// Checks the set-up and the plant's own parameters; fields are relative to `plant`.
    ///
    /// # Errors
    ///
    /// The first refused field.
    pub fn validate(&self) -> Result<(), FieldError> {
        let limit = |field: &str, value: Option<f64>| match value {
            Some(v) if !positive(v) => refuse(
                field,
                format!("{} must be positive (omit it for no limit)", short(v)),
            ),
            _ => Ok(()),
        };
        match self {
            Self::Rov(rov) => {
                limit("thrust_limit_n", rov.thrust_limit_n)?;
                check_gains("heading", rov.heading.kp, rov.heading.kd)?;
                check_substeps("substeps", rov.substeps)?;
                if let Some(d) = rov.quadratic_yaw_damping.filter(|d| !non_negative(*d)) {
                    return refuse(
                        "quadratic_yaw_damping",
                        format!("{} must be finite and ≥ 0", short(d)),
                    );
                }
                if let Some(diagonal) = rov.added_mass_diagonal
                    && let Some(m) = diagonal.iter().find(|m| !non_negative(**m))
                {
                    return refuse(
                        "added_mass_diagonal",
                        format!("{} must be finite and ≥ 0", short(*m)),
                    );
                }
            }
            Self::Vehicle(vehicle) => vehicle.validate()?,
            Self::UsvPaper(usv) => {
                check_substeps("params.substeps", usv.params.substeps)?;
                usv.params
                    .validate()
                    .or_else(|err| refuse("params", err.to_string()))?;
            }
            Self::Usv3Dof(usv) => {
                if let Some(limits) = usv.force_limits {
                    for (i, l) in limits.iter().enumerate() {
                        limit(&format!("force_limits[{i}]"), Some(*l))?;
                    }
                }
                check_substeps("params.substeps", usv.params.substeps)?;
                usv.params
                    .validate()
                    .or_else(|err| refuse("params", err.to_string()))?;
            }
            Self::Bilinear(bilinear) => limit("input_limit", bilinear.input_limit)?,
        }
        Ok(())
    }
}

fn check_substeps(field: &str, substeps: usize) -> Result<(), FieldError> {
    if substeps == 0 || substeps > MAX_SUBSTEPS {
        return refuse(
            field,
            format!("{substeps} must be between 1 and {MAX_SUBSTEPS}"),
        );
    }
    Ok(())
}
