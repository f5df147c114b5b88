//! Identification from a log: a batch fit of a U-model on the first part of the log, scored
//! on the rest (held out) beside a linear ARX baseline of the same orders.

use alloc::vec::Vec;

use crate::arx::{ArxFit, ArxOrders, fit_arx};
use crate::batch::{BatchFit, fit_batch, log_length, predictions, rms_against_log};
use crate::{IdentError, UModel};

/// The result of [`identify`].
#[derive(Debug, Clone, PartialEq)]
pub struct Identification {
    /// The U-model's batch fit on the training part.
    pub fit: BatchFit,
    /// Rows of the log the models were fitted on (the first ones).
    pub training_rows: usize,
    /// Rows held out (the last ones); their predictions are scored.
    pub held_out_rows: usize,
    /// The fitted U-model's predictions of the held-out part ([`predictions`] from the
    /// first held-out row: row-major, `(k − training_rows) · r + ρ`).
    pub predictions: Vec<f64>,
    /// Root-mean-square prediction error per output at the model's horizon on the held-out
    /// part, in the output's units (as [`crate::prediction_rms`]).
    pub prediction_rms: Vec<f64>,
    /// The ARX baseline of the same orders ([`ArxOrders::of`]), fitted on the same rows.
    pub arx: ArxFit,
    /// The ARX baseline's predictions of the same held-out pairs, laid out as
    /// `predictions`.
    pub arx_predictions: Vec<f64>,
    /// The ARX baseline's prediction RMS on the same held-out pairs.
    pub arx_prediction_rms: Vec<f64>,
}

/// Fits `model`'s structure to the first `1 − held_out_fraction` of a log
/// ([`fit_batch`]) and an ARX baseline of the same orders ([`fit_arx`]), and scores both on
/// the rest: the prediction of y_{k+H_ρ} from sample k of the held-out part, which neither
/// fit has seen (its regressors may read measurements of the training part, as they would
/// online).
///
/// `inputs` (T × n) and `outputs` (T × r) are as for [`fit_batch`]; the held-out part has
/// `round(T · held_out_fraction)` rows.
///
/// # Errors
///
/// [`IdentError::OutOfRange`] for a fraction outside (0, 1), the errors of [`fit_batch`] and
/// [`fit_arx`] for the training part, and [`IdentError::Batch`] when the held-out part is
/// not longer than the horizon.
pub fn identify(
    model: &UModel,
    inputs: &[f64],
    outputs: &[f64],
    held_out_fraction: f64,
) -> Result<Identification, IdentError> {
    if !(held_out_fraction > 0.0 && held_out_fraction < 1.0) {
        return Err(IdentError::OutOfRange {
            what: "held_out_fraction",
            value: held_out_fraction,
            expected: "between 0 and 1, both excluded",
        });
    }
    let (r, n) = (model.outputs(), model.inputs());
    let length = log_length(n, r, inputs, outputs)?;
    let held_out_rows = (length as f64 * held_out_fraction).round() as usize;
    let training_rows = length - held_out_rows;
    let (train_inputs, train_outputs) =
        (&inputs[..training_rows * n], &outputs[..training_rows * r]);
    let fit = fit_batch(model, train_inputs, train_outputs)?;
    let arx = fit_arx(&ArxOrders::of(model), train_inputs, train_outputs)?;
    let mut fitted = model.clone();
    fitted.set_parameters(&fit.parameters)?;
    let predictions = predictions(&fitted, inputs, outputs, training_rows)?;
    let prediction_rms = rms_against_log(
        &predictions,
        outputs,
        |row| model.horizon(row),
        r,
        training_rows,
    );
    let arx_predictions = arx.predictions(inputs, outputs, training_rows)?;
    let arx_prediction_rms = rms_against_log(
        &arx_predictions,
        outputs,
        |row| arx.orders.horizons[row],
        r,
        training_rows,
    );
    Ok(Identification {
        fit,
        training_rows,
        held_out_rows,
        predictions,
        prediction_rms,
        arx,
        arx_predictions,
        arx_prediction_rms,
    })
}
