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
    /// The sample period of the log the parameters were fitted on, s, when known: the
    /// horizon and the lags are in samples, so the model holds only at this period.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sample_period_s: Option<f64>,
}

impl From<&UModel> for SavedModel {
    fn from(model: &UModel) -> Self {
        Self {
            config: model.config().clone(),
            parameters: model.parameters().to_vec(),
            sample_period_s: None,
        }
    }
}

impl TryFrom<SavedModel> for UModel {
    type Error = IdentError;

    /// Rebuilds the model, validating the configuration (every range of
    /// [`UModelConfig::validate`]), the parameters (finite, magnitude at most
    /// [`crate::MAX_MAGNITUDE`]) and the sample period (finite and positive, if given).
    fn try_from(saved: SavedModel) -> Result<Self, IdentError> {
        if let Some(h) = saved
            .sample_period_s
            .filter(|h| !(h.is_finite() && *h > 0.0))
        {
            return Err(IdentError::OutOfRange {
                what: "sample_period_s",
                value: h,
                expected: "finite and positive",
            });
        }
        let mut model = UModel::new(saved.config)?;
        model.set_parameters(&saved.parameters)?;
        check_magnitude("parameters", &saved.parameters)?;
        Ok(model)
    }
}
