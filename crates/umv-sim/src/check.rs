//! The checks of a scenario that need its vehicle and controllers built: what
//! `Scenario::validate` (data only) cannot see, reported under the same field paths.

use umv_scenario::{PlantSpec, Scenario, ScenarioError};

use crate::SimError;
use crate::controllers;
use crate::vehicle::Vehicle;

/// Builds the scenario's plant and every controller (without running a batch
/// initialisation's excitation or fit) to surface the errors of the plant's and the
/// controllers' own constructors; `file` names the scenario in errors.
///
/// # Errors
///
/// [`SimError::Scenario`] naming `plant` (or `plant.params`) or `controllers[i]`, with the
/// constructor's reason.
pub fn check(scenario: &Scenario, file: &str) -> Result<(), SimError> {
    let vehicle = Vehicle::new(&scenario.plant, None).map_err(|err| {
        let field = match scenario.plant {
            PlantSpec::Rov(_) | PlantSpec::Vehicle(_) => "plant",
            _ => "plant.params",
        };
        ScenarioError::invalid(file, field, err.to_string())
    })?;
    for (i, spec) in scenario.controllers.iter().enumerate() {
        controllers::check(scenario, spec, &vehicle).map_err(|err| {
            ScenarioError::invalid(file, format!("controllers[{i}]"), err.to_string())
        })?;
    }
    Ok(())
}
