//! The controllers a scenario compares, each carrying the library's own settings type.

use std::path::PathBuf;

use serde::{Deserialize, Serialize};
use umv_control::{
    ExcitationSignal, FuzzySettings, PidSettings, SlidingModeSettings, UModelSettings,
};

use crate::error::short;
use crate::field::{FieldError, positive, refuse};
use crate::plant::PlantSpec;

/// Most inverse iterations a scenario may allow per sample.
pub const MAX_SOLVER_ITERATIONS: u32 = 10_000;

/// Most samples a run or an excitation run may have.
pub const MAX_SAMPLES: f64 = 10_000_000.0;

/// A controller in the comparison.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum ControllerSpec {
    /// The U-model IMC controller.
    Umodel(Box<UModelSpec>),
    /// The fuzzy logic controller, one channel per tracked output.
    Fuzzy(BaselineSpec<FuzzySettings>),
    /// The sliding mode controller, one channel per tracked output.
    SlidingMode(BaselineSpec<SlidingModeSettings>),
    /// PID, one channel per tracked output.
    Pid(BaselineSpec<PidSettings>),
}

/// A per-axis baseline: its name and one settings entry per tracked channel.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BaselineSpec<S> {
    /// Name in reports.
    pub name: String,
    /// Settings per tracked channel.
    pub channels: Vec<S>,
    /// Where the settings came from, if `umv tune` produced them.
    #[serde(default)]
    pub tuning: Option<TuningRecord>,
}

/// A U-model controller: its name, the library's settings, and where its parameters start.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct UModelSpec {
    /// Name in reports.
    pub name: String,
    /// The controller's settings (the sample period is the scenario's).
    pub settings: UModelSettings,
    /// What it commands on a 6-DOF vehicle (surface plants take only the default).
    #[serde(default, skip_serializing_if = "CommandInterface::is_body")]
    pub commands: CommandInterface,
    /// Where the parameters start.
    #[serde(default)]
    pub initialisation: Initialisation,
    /// Where the settings came from, if `umv tune` produced them.
    #[serde(default)]
    pub tuning: Option<TuningRecord>,
}

/// What a controller commands on a 6-DOF vehicle, and so which outputs it tracks
/// (docs/DESIGN.md §8.5). The per-axis baselines command the body demand only.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CommandInterface {
    /// The body demand (X, Y, Z), N, which the allocator meets together with the shared
    /// heading loop's yaw moment; tracks (x, y, z). The paper's ROV set-up, and the only
    /// interface of a surface plant.
    #[default]
    Body,
    /// The body demand and the yaw moment (X, Y, Z, N), N and N·m, with no heading loop;
    /// tracks (x, y, z, ψ), ψ on the circle.
    BodyYaw,
    /// Every thruster's force, N, each within its own limits; tracks (x, y, z). The heading
    /// (and attitude) loop owns the moments: what it asks for, less what the controller's
    /// forces already make, is allocated on its own (a pattern that makes no body force)
    /// and added.
    Thrusters,
    /// As [`CommandInterface::Body`], but the horizontal demand is earth-fixed: the
    /// controller commands (X_e, Y_e, Z), N, along north, east and down, and the vehicle
    /// rotates (X_e, Y_e) into its body axes at its heading before allocating,
    /// (X, Y) = R_z(ψ)ᵀ (X_e, Y_e) (Fossen 2011, Eq. 2.18 with φ = θ = 0). The map from
    /// these commands to the earth-fixed position then does not turn with the vehicle, so a
    /// model with constant input gains holds on a mission that changes heading.
    Earth,
    /// [`CommandInterface::Earth`] and the yaw moment (X_e, Y_e, Z, N), with no heading
    /// loop; tracks (x, y, z, ψ) as [`CommandInterface::BodyYaw`].
    EarthYaw,
}

impl CommandInterface {
    /// Whether the controller commands the yaw moment itself (and tracks ψ).
    pub fn has_yaw(self) -> bool {
        matches!(self, Self::BodyYaw | Self::EarthYaw)
    }

    /// Whether the horizontal demand is earth-fixed (rotated into the body by the vehicle).
    pub fn is_earth_frame(self) -> bool {
        matches!(self, Self::Earth | Self::EarthYaw)
    }

    /// Whether it is [`CommandInterface::Body`] (the default, not written back to files).
    #[allow(clippy::trivially_copy_pass_by_ref)]
    pub fn is_body(&self) -> bool {
        *self == Self::Body
    }

    /// The name used in scenario files.
    pub fn name(self) -> &'static str {
        match self {
            Self::Body => "body",
            Self::BodyYaw => "body_yaw",
            Self::Thrusters => "thrusters",
            Self::Earth => "earth",
            Self::EarthYaw => "earth_yaw",
        }
    }
}

/// Where a U-model's parameters start.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum Initialisation {
    /// Every parameter at the model's `initial_parameter` (the paper: 0.1).
    #[default]
    Configured,
    /// A batch least-squares fit of an open-loop excitation run of the same plant (same
    /// uncertainty and events) before the closed-loop run.
    Batch {
        /// The excitation signal.
        excitation: ExcitationSignal,
        /// Length of the excitation run, s.
        duration_s: f64,
    },
    /// The parameters of a model file written by `umv identify` (a
    /// [`umv_ident::SavedModel`] as JSON), whose structure must be `settings.model` and
    /// whose sample period, if it records one, the scenario's. A relative path is relative
    /// to the scenario file: [`crate::Scenario::from_file`] resolves it
    /// ([`crate::Scenario::resolve_paths`]).
    File {
        /// The model file.
        path: PathBuf,
    },
}

/// The provenance of tuned settings, written by `umv tune`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TuningRecord {
    /// The controller the search started from.
    pub start: String,
    /// Objective evaluations the search used.
    pub evaluations: usize,
    /// The objective reached (summed MSE over the scenario's tables).
    pub objective: f64,
    /// How far the evaluated runs' commands still exceed the scenario's effort budget at the
    /// end of the search (their summed relative excess, `umv_sim::tuning::Score`): 0, and
    /// not written, when the search brought the controller within the budget (or there is
    /// none). A controller tuned with a positive excess is not compared at equal effort.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub budget_excess: f64,
}

/// Whether a recorded excess is zero (a field left out of the file).
fn is_zero(value: &f64) -> bool {
    *value == 0.0
}

impl ControllerSpec {
    /// The controller's name in reports.
    pub fn name(&self) -> &str {
        match self {
            Self::Umodel(spec) => &spec.name,
            Self::Fuzzy(spec) => &spec.name,
            Self::SlidingMode(spec) => &spec.name,
            Self::Pid(spec) => &spec.name,
        }
    }

    /// How it was tuned, if it was.
    pub fn tuning(&self) -> Option<&TuningRecord> {
        match self {
            Self::Umodel(spec) => spec.tuning.as_ref(),
            Self::Fuzzy(spec) => spec.tuning.as_ref(),
            Self::SlidingMode(spec) => spec.tuning.as_ref(),
            Self::Pid(spec) => spec.tuning.as_ref(),
        }
    }

    /// What it commands (the baselines: always the body demand).
    pub fn commands(&self) -> CommandInterface {
        match self {
            Self::Umodel(spec) => spec.commands,
            Self::Fuzzy(_) | Self::SlidingMode(_) | Self::Pid(_) => CommandInterface::Body,
        }
    }

    /// The same controller renamed, with its tuning record.
    #[must_use]
    pub fn renamed(mut self, name: String, tuning: Option<TuningRecord>) -> Self {
        match &mut self {
            Self::Umodel(s) => (s.name, s.tuning) = (name, tuning),
            Self::Fuzzy(s) => (s.name, s.tuning) = (name, tuning),
            Self::SlidingMode(s) => (s.name, s.tuning) = (name, tuning),
            Self::Pid(s) => (s.name, s.tuning) = (name, tuning),
        }
        self
    }

    /// Checks the controller's settings against what it commands on `plant` (a baseline:
    /// one channel per tracked output) and the sample period; fields are relative to the
    /// controller.
    ///
    /// # Errors
    ///
    /// The first refused field.
    pub fn validate(&self, plant: &PlantSpec, sample_period_s: f64) -> Result<(), FieldError> {
        if self.name().trim().is_empty() {
            return refuse("name", "must not be empty");
        }
        if let Some(excess) = self
            .tuning()
            .map(|record| record.budget_excess)
            .filter(|excess| !(excess.is_finite() && *excess >= 0.0))
        {
            return refuse(
                "tuning.budget_excess",
                format!("{} must be finite and ≥ 0", short(excess)),
            );
        }
        let tracked = plant.tracked();
        match self {
            Self::Umodel(spec) => spec.validate(plant, sample_period_s),
            Self::Fuzzy(spec) => spec.validate(tracked, FuzzySettings::validate),
            Self::SlidingMode(spec) => spec.validate(tracked, SlidingModeSettings::validate),
            Self::Pid(spec) => spec.validate(tracked, PidSettings::validate),
        }
    }
}

impl<S> BaselineSpec<S> {
    /// Checks one valid settings entry per tracked channel.
    fn validate<E: std::fmt::Display>(
        &self,
        tracked: usize,
        check: impl Fn(&S) -> Result<(), E>,
    ) -> Result<(), FieldError> {
        if self.channels.len() != tracked {
            return refuse(
                "channels",
                format!(
                    "{} channels given, the plant tracks {tracked}",
                    self.channels.len()
                ),
            );
        }
        for (i, channel) in self.channels.iter().enumerate() {
            check(channel).or_else(|err| refuse(format!("channels[{i}]"), err.to_string()))?;
        }
        Ok(())
    }
}

impl UModelSpec {
    fn validate(&self, plant: &PlantSpec, sample_period_s: f64) -> Result<(), FieldError> {
        let (outputs, inputs) = plant
            .command_shape(self.commands)
            .or_else(|reason| refuse("commands", reason))?;
        let model = &self.settings.model;
        if model.outputs != outputs || model.inputs != inputs {
            return refuse(
                "settings.model",
                format!(
                    "outputs = {} and inputs = {} must be {outputs} and {inputs} for this \
                     plant with commands = \"{}\"",
                    model.outputs,
                    model.inputs,
                    self.commands.name()
                ),
            );
        }
        self.settings
            .validate()
            .or_else(|err| refuse("settings", err.to_string()))?;
        if self.settings.solver.max_iterations > MAX_SOLVER_ITERATIONS {
            return refuse(
                "settings.solver.max_iterations",
                format!(
                    "{} must be at most {MAX_SOLVER_ITERATIONS} per sample",
                    self.settings.solver.max_iterations
                ),
            );
        }
        if let Initialisation::File { path } = &self.initialisation
            && path.as_os_str().is_empty()
        {
            return refuse("initialisation.path", "must name a model file");
        }
        if let Initialisation::Batch { duration_s, .. } = &self.initialisation {
            if !positive(*duration_s) {
                return refuse(
                    "initialisation.duration_s",
                    format!("{} must be finite and positive", short(*duration_s)),
                );
            }
            if duration_s / sample_period_s > MAX_SAMPLES {
                return refuse(
                    "initialisation.duration_s",
                    format!("{}: more than 10 million samples", short(*duration_s)),
                );
            }
        }
        Ok(())
    }
}
