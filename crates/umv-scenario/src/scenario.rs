//! The scenario: one study's plant, reference, events, tables, controllers and sweep.

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::budget::EffortBudget;
use crate::controller::{ControllerSpec, Initialisation, MAX_SAMPLES};
use crate::error::{ScenarioError, short};
use crate::event::EventSpec;
use crate::field::{FieldError, non_negative, positive, refuse};
use crate::plant::PlantSpec;
use crate::reference::ReferenceSpec;
use crate::sweep::SweepSpec;
use crate::table::TableSpec;

/// One study: a plant, a reference, what happens when, and the controllers compared on it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// Short name, used for output folders.
    pub name: String,
    /// What the scenario reproduces or shows.
    #[serde(default)]
    pub description: String,
    /// Sample period h, s (the paper: 0.01).
    pub sample_period_s: f64,
    /// Length of a run, s.
    pub duration_s: f64,
    /// Seed of every random element (noise, excitation, uncertainty).
    #[serde(default = "default_seed")]
    pub seed: u64,
    /// Reference preview in samples: every controller is given r(t + preview·h) instead of
    /// r(t). 0 (the default): no controller sees the reference ahead of time.
    #[serde(default)]
    pub preview_samples: usize,
    /// The vehicle.
    pub plant: PlantSpec,
    /// The reference of every tracked channel.
    pub reference: ReferenceSpec,
    /// Gaussian measurement noise on the tracked outputs (standard deviation per channel).
    #[serde(default)]
    pub noise_std: Vec<f64>,
    /// Disturbances and faults, with the time they start.
    #[serde(default)]
    pub events: Vec<EventSpec>,
    /// The metrics tables (the paper's Tables 6–8 and others).
    #[serde(default)]
    pub tables: Vec<TableSpec>,
    /// The controllers compared.
    pub controllers: Vec<ControllerSpec>,
    /// The common bound on every tuned controller's commands (`umv tune`), where the plant
    /// does not limit them itself.
    #[serde(default)]
    pub effort_budget: Option<EffortBudget>,
    /// The Monte Carlo sweep of `umv sweep`: uncertainty, faults and the success criterion.
    #[serde(default)]
    pub sweep: Option<SweepSpec>,
}

fn default_seed() -> u64 {
    1
}

impl Scenario {
    /// Reads and validates a scenario file.
    ///
    /// # Errors
    ///
    /// [`ScenarioError::Io`] if the file cannot be read, [`ScenarioError::Invalid`] naming
    /// the file, the field (and where the parser knows it, the line and column) and the
    /// reason if it cannot be parsed or fails validation.
    pub fn from_file(path: &Path) -> Result<Self, ScenarioError> {
        let text = std::fs::read_to_string(path).map_err(|source| ScenarioError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        let mut scenario = Self::from_toml(&text, &path.display().to_string())?;
        scenario.resolve_paths(path.parent().unwrap_or(Path::new("")));
        Ok(scenario)
    }

    /// Makes every relative path the scenario names (the model files of
    /// [`Initialisation::File`]) relative to `folder`, the scenario file's: what
    /// [`Scenario::from_file`] does. A scenario parsed with [`Scenario::from_toml`] keeps its
    /// paths as written (relative to the current folder) unless this is called.
    pub fn resolve_paths(&mut self, folder: &Path) {
        for spec in &mut self.controllers {
            if let ControllerSpec::Umodel(spec) = spec
                && let Initialisation::File { path } = &mut spec.initialisation
                && path.is_relative()
            {
                *path = folder.join(&*path);
            }
        }
    }

    /// Parses and validates a scenario; `file` names it in errors, and its folder is where
    /// a vehicle file named by the plant is looked up (see [`VehicleSpec`](crate::VehicleSpec)).
    ///
    /// # Errors
    ///
    /// [`ScenarioError::Invalid`] naming the file (the scenario's or the vehicle file's), the
    /// field and the reason.
    pub fn from_toml(text: &str, file: &str) -> Result<Self, ScenarioError> {
        let mut scenario: Self = crate::parse::from_toml(text, file)?;
        scenario.plant.load(file)?;
        scenario.validate().map_err(|err| ScenarioError::Invalid {
            file: file.to_string(),
            line_column: crate::parse::line_column_of(text, &err.field),
            field: err.field,
            reason: err.reason,
        })?;
        Ok(scenario)
    }

    /// Serialises the scenario back to TOML.
    ///
    /// # Errors
    ///
    /// [`ScenarioError::Encode`] if a value has no TOML form.
    pub fn to_toml(&self) -> Result<String, ScenarioError> {
        toml::to_string_pretty(self).map_err(|err| ScenarioError::Encode {
            name: self.name.clone(),
            reason: err.to_string(),
        })
    }

    /// Number of samples in a run.
    pub fn samples(&self) -> usize {
        (self.duration_s / self.sample_period_s).round() as usize
    }

    /// Number of tracked outputs: the plant's ([`PlantSpec::tracked`]), and on a 6-DOF
    /// vehicle whose reference gives one more channel, the heading ψ (rad) as the fourth,
    /// which every run records and the heading loop (or a `body_yaw` controller) follows.
    pub fn tracked(&self) -> usize {
        let plant = self.plant.tracked();
        if self.plant.is_underwater() && self.reference.channels.len() == plant + 1 {
            plant + 1
        } else {
            plant
        }
    }

    /// The names of the controllers, in order.
    pub fn controller_names(&self) -> Vec<&str> {
        self.controllers.iter().map(ControllerSpec::name).collect()
    }

    /// The controller called `name`.
    ///
    /// # Errors
    ///
    /// [`ScenarioError::UnknownController`] listing the names the scenario has.
    pub fn controller(&self, name: &str) -> Result<&ControllerSpec, ScenarioError> {
        self.controllers
            .iter()
            .find(|spec| spec.name() == name)
            .ok_or_else(|| ScenarioError::UnknownController {
                scenario: self.name.clone(),
                name: name.to_string(),
                available: self.controller_names().join(", "),
            })
    }

    /// Checks every field that the types alone do not, spec by spec.
    ///
    /// # Errors
    ///
    /// The first refused field, as a dotted path from the scenario's root.
    pub fn validate(&self) -> Result<(), FieldError> {
        self.validate_timing()?;
        self.plant.validate().map_err(|err| err.within("plant"))?;
        let tracked = self.tracked();
        self.reference
            .validate(tracked)
            .map_err(|err| err.within("reference"))?;
        self.validate_noise(tracked)?;
        for (i, event) in self.events.iter().enumerate() {
            event
                .validate(&self.plant, self.duration_s)
                .map_err(|err| err.within(&format!("events[{i}]")))?;
        }
        for (i, table) in self.tables.iter().enumerate() {
            table
                .validate(tracked, self.duration_s)
                .map_err(|err| err.within(&format!("tables[{i}]")))?;
        }
        self.validate_controllers()?;
        if let Some(budget) = &self.effort_budget {
            budget
                .validate()
                .map_err(|err| err.within("effort_budget"))?;
        }
        if let Some(sweep) = &self.sweep {
            sweep
                .validate(&self.plant, &self.controller_names(), self.duration_s)
                .map_err(|err| err.within("sweep"))?;
        }
        Ok(())
    }

    fn validate_timing(&self) -> Result<(), FieldError> {
        if !positive(self.sample_period_s) {
            return refuse(
                "sample_period_s",
                format!(
                    "{} must be finite and positive",
                    short(self.sample_period_s)
                ),
            );
        }
        if !positive(self.duration_s) || self.duration_s < self.sample_period_s {
            return refuse(
                "duration_s",
                format!(
                    "{} must be finite and at least one sample period",
                    short(self.duration_s)
                ),
            );
        }
        if self.samples() as f64 > MAX_SAMPLES {
            return refuse(
                "duration_s",
                format!(
                    "{}: more than 10 million samples in one run",
                    short(self.duration_s)
                ),
            );
        }
        Ok(())
    }

    fn validate_noise(&self, tracked: usize) -> Result<(), FieldError> {
        if !self.noise_std.is_empty() && self.noise_std.len() != tracked {
            return refuse(
                "noise_std",
                format!(
                    "{} entries: must be empty or hold one per tracked output ({tracked})",
                    self.noise_std.len()
                ),
            );
        }
        if let Some(s) = self.noise_std.iter().find(|s| !non_negative(**s)) {
            return refuse("noise_std", format!("{} must be finite and ≥ 0", short(*s)));
        }
        Ok(())
    }

    fn validate_controllers(&self) -> Result<(), FieldError> {
        if self.controllers.is_empty() {
            return refuse("controllers", "at least one controller");
        }
        for (i, spec) in self.controllers.iter().enumerate() {
            let field = format!("controllers[{i}]");
            if self.controllers[..i]
                .iter()
                .any(|b| b.name() == spec.name())
            {
                return refuse(
                    format!("{field}.name"),
                    format!("`{}`: names must be unique", spec.name()),
                );
            }
            spec.validate(&self.plant, self.sample_period_s)
                .map_err(|err| err.within(&field))?;
        }
        Ok(())
    }
}
