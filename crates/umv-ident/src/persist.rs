//! Saving and loading a model: its configuration and parameters, with serde.

use alloc::vec::Vec;

use serde::{Deserialize, Serialize};

use crate::config::{UModelConfig, check_magnitude};
use crate::{IdentError, UModel};

/// A model as stored on disk: configuration plus parameters (row after row, as
/// [`UModel::parameters`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SavedModel {
    /// The model's structure.
    pub config: UModelConfig,
    /// θ, r·P entries.
    pub parameters: Vec<f64>,
}

impl From<&UModel> for SavedModel {
    fn from(model: &UModel) -> Self {
        Self {
            config: model.config().clone(),
            parameters: model.parameters().to_vec(),
        }
    }
}

impl TryFrom<SavedModel> for UModel {
    type Error = IdentError;

    /// Rebuilds the model, validating the configuration (every range of
    /// [`UModelConfig::validate`]) and the parameters (finite, magnitude at most
    /// [`crate::MAX_MAGNITUDE`]).
    fn try_from(saved: SavedModel) -> Result<Self, IdentError> {
        let mut model = UModel::new(saved.config)?;
        model.set_parameters(&saved.parameters)?;
        check_magnitude("parameters", &saved.parameters)?;
        Ok(model)
    }
}
