//! The error type of umv-sim.

use thiserror::Error;
use umv_scenario::ScenarioError;

/// What can go wrong in a simulation study.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum SimError {
    /// A scenario is malformed, or names something it does not have.
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    /// A plant could not be built or stepped.
    #[error("plant: {0}")]
    Plant(#[from] umv_plant::PlantError),
    /// A controller could not be built or stepped.
    #[error("controller: {0}")]
    Control(#[from] umv_control::ControlError),
    /// A model could not be fitted.
    #[error("identification: {0}")]
    Ident(#[from] umv_ident::IdentError),
    /// A request to the simulator is inconsistent (e.g. a controller named twice).
    #[error("{what}: {reason}")]
    Invalid {
        /// What was asked.
        what: String,
        /// Why it cannot be done.
        reason: String,
    },
    /// An observer refused what it was given (e.g. a record sink that cannot write).
    #[error("{reason}")]
    Observer {
        /// Why.
        reason: String,
    },
}
