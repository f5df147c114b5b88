//! Batch identification: a least-squares fit of θ from a logged run (faer QR).
//!
//! For each output row ρ the fit solves `min_θρ Σ_k (y_{k+H_ρ,ρ}/s_ρ − θ_ρ Φ_{k,ρ})²` over the
//! logged samples, with the columns of the regressor matrix scaled to unit norm before the QR
//! factorisation (so that u³ columns do not swamp the RBF ones) and the scaling undone after.

use alloc::vec;
use alloc::vec::Vec;

use faer::Mat;
use faer::prelude::SolveLstsq;

use crate::model::{check_finite, check_len};
use crate::{IdentError, UModel};

/// Smallest accepted ratio σ_min/σ_max of the column-scaled regressor matrix: below it the
/// log does not excite every parameter and the fit is refused.
pub const MIN_INVERSE_CONDITION: f64 = 1e-12;

/// The result of [`fit_batch`].
#[derive(Debug, Clone, PartialEq)]
pub struct BatchFit {
    /// The fitted θ, laid out as [`UModel::parameters`].
    pub parameters: Vec<f64>,
    /// Root-mean-square residual per output row, in scaled units.
    pub residual_rms: Vec<f64>,
    /// Condition number σ_max/σ_min of each row's column-scaled regressor matrix.
    pub condition: Vec<f64>,
    /// Number of (Φ_k, y_{k+H}) pairs used.
    pub samples: usize,
}

/// Fits the parameters of `model`'s structure to a logged run.
///
/// `inputs` holds u_k row after row (T × n) and `outputs` holds y_k (T × r), where y_k was
/// measured at sample k, before u_k took effect. The free response of sample k is built from
/// y_k and its history exactly as online ([`UModel::write_free_regressor`]), and row ρ is
/// paired with y_{k+H_ρ}. The model itself is not changed: pass `fit.parameters` to
/// [`UModel::set_parameters`] or [`crate::OnlineLearner::set_parameters`].
///
/// # Errors
///
/// [`IdentError::Dimension`] when the logs do not have whole rows or have different lengths,
/// [`IdentError::NonFinite`] for non-finite samples, and [`IdentError::Batch`] when there are
/// fewer samples than parameters, the log does not excite every parameter (condition above
/// 1/[`MIN_INVERSE_CONDITION`]) or the fit is not finite.
pub fn fit_batch(model: &UModel, inputs: &[f64], outputs: &[f64]) -> Result<BatchFit, IdentError> {
    let (r, n, p) = (model.outputs(), model.inputs(), model.row_len());
    let length = log_length(n, r, inputs, outputs)?;
    let samples = length.saturating_sub(model.max_horizon());
    let refuse = |reason| IdentError::Batch {
        reason,
        samples,
        parameters: p,
    };
    if samples < p {
        return Err(refuse("fewer samples than parameters"));
    }

    // Regressor matrices (one per row) and targets, built by replaying the log.
    let mut regressors: Vec<Mat<f64>> = (0..r).map(|_| Mat::zeros(samples, p)).collect();
    let mut targets = Mat::<f64>::zeros(samples, r);
    let mut history = model.new_history();
    let mut phi = model.new_regressor();
    for k in 0..samples {
        history.push(&outputs[k * r..(k + 1) * r]);
        model.write_free_regressor(&history, &mut phi)?;
        model.write_input_regressor(&inputs[k * n..(k + 1) * n], &mut phi)?;
        for (row, matrix) in regressors.iter_mut().enumerate() {
            for (col, &value) in phi[row * p..(row + 1) * p].iter().enumerate() {
                matrix[(k, col)] = value;
            }
            let later = k + model.horizon(row);
            targets[(k, row)] = outputs[later * r + row] / model.output_scale()[row];
        }
    }

    let mut parameters = vec![0.0; r * p];
    let mut residual_rms = vec![0.0; r];
    let mut condition = vec![0.0; r];
    for (row, matrix) in regressors.iter_mut().enumerate() {
        let scales: Vec<f64> = (0..p)
            .map(|col| {
                let norm = matrix.col(col).norm_l2();
                if norm > 0.0 { norm } else { 1.0 }
            })
            .collect();
        for (col, scale) in scales.iter().enumerate() {
            for k in 0..samples {
                matrix[(k, col)] /= scale;
            }
        }
        let singular = matrix
            .singular_values()
            .map_err(|_| refuse("the singular values did not converge"))?;
        let (largest, smallest) = (singular[0], singular[singular.len() - 1]);
        if smallest.is_nan() || smallest <= MIN_INVERSE_CONDITION * largest {
            return Err(refuse(
                "the log does not excite every parameter (rank deficient)",
            ));
        }
        condition[row] = largest / smallest;
        let target = Mat::from_fn(samples, 1, |k, _| targets[(k, row)]);
        let solution = matrix.qr().solve_lstsq(&target);
        let theta = &mut parameters[row * p..(row + 1) * p];
        for (col, (out, scale)) in theta.iter_mut().zip(&scales).enumerate() {
            *out = solution[(col, 0)] / scale;
        }
        let mut squares = 0.0;
        for k in 0..samples {
            let fitted: f64 = (0..p)
                .map(|col| matrix[(k, col)] * solution[(col, 0)])
                .sum();
            squares += (targets[(k, row)] - fitted).powi(2);
        }
        residual_rms[row] = (squares / samples as f64).sqrt();
    }
    if parameters.iter().any(|v| !v.is_finite()) {
        return Err(refuse("the fitted parameters are not finite"));
    }
    Ok(BatchFit {
        parameters,
        residual_rms,
        condition,
        samples,
    })
}

/// The number of rows T of a log of `inputs` (T × n) and `outputs` (T × r), checked.
///
/// # Errors
///
/// [`IdentError::Dimension`] when the logs do not have whole rows or have different lengths,
/// [`IdentError::NonFinite`] for non-finite samples.
pub(crate) fn log_length(
    n: usize,
    r: usize,
    inputs: &[f64],
    outputs: &[f64],
) -> Result<usize, IdentError> {
    if !inputs.len().is_multiple_of(n) {
        return Err(IdentError::Dimension {
            what: "input log (whole rows of n)",
            expected: inputs.len() - inputs.len() % n,
            got: inputs.len(),
        });
    }
    let length = inputs.len() / n;
    check_len("output log (T rows of r)", outputs, length * r)?;
    check_finite("input log", inputs)?;
    check_finite("output log", outputs)?;
    Ok(length)
}

/// `model`'s predictions ŷ_{k+H_ρ,ρ} = s_ρ θ_ρ Φ_{k,ρ} (Eq. 12 at the horizon) of the logged
/// y_{k+H_ρ,ρ}, in the output's units, for k = `start`, …, T − 1 − max H (the same samples
/// for every row): row-major, entry `(k − start) · r + ρ`.
///
/// The log is replayed from its first row, so the free response of sample `start` sees the
/// measurements before it, as online; only the pairs from `start` on are predicted. With
/// `start` at the end of the part a model was fitted on, these are its predictions of data
/// it has not seen.
///
/// # Errors
///
/// As [`fit_batch`] for the log's shape and values, and [`IdentError::Batch`] when no pair
/// is left from `start` on.
pub fn predictions(
    model: &UModel,
    inputs: &[f64],
    outputs: &[f64],
    start: usize,
) -> Result<Vec<f64>, IdentError> {
    let (r, n) = (model.outputs(), model.inputs());
    let length = log_length(n, r, inputs, outputs)?;
    let end = scored_end(length, model.max_horizon(), start, model.row_len())?;
    let mut history = model.new_history();
    let mut phi = model.new_regressor();
    let mut predicted = Vec::with_capacity((end - start) * r);
    for k in 0..end {
        history.push(&outputs[k * r..(k + 1) * r]);
        if k < start {
            continue;
        }
        model.write_free_regressor(&history, &mut phi)?;
        model.write_input_regressor(&inputs[k * n..(k + 1) * n], &mut phi)?;
        predicted.extend(
            (0..r).map(|row| model.predict_row_scaled(row, &phi) * model.output_scale()[row]),
        );
    }
    Ok(predicted)
}

/// The end (exclusive) of the predicted samples k of a log of `length` rows from `start`:
/// T − max H.
///
/// # Errors
///
/// [`IdentError::Batch`] when no pair is left from `start` on.
pub(crate) fn scored_end(
    length: usize,
    max_horizon: usize,
    start: usize,
    parameters: usize,
) -> Result<usize, IdentError> {
    let end = length.saturating_sub(max_horizon);
    if end <= start {
        return Err(IdentError::Batch {
            reason: "no prediction to score: the scored part is not longer than the horizon",
            samples: end.saturating_sub(start),
            parameters,
        });
    }
    Ok(end)
}

/// The root-mean-square error per output, in the output's units, of `predicted` (as
/// [`predictions`] gives them, from sample `start`) against the logged y_{k+H_ρ,ρ}.
pub(crate) fn rms_against_log(
    predicted: &[f64],
    outputs: &[f64],
    horizons: impl Fn(usize) -> usize,
    r: usize,
    start: usize,
) -> Vec<f64> {
    let mut squares = vec![0.0; r];
    for (i, sample) in predicted.chunks_exact(r).enumerate() {
        let k = start + i;
        for (row, (square, y_hat)) in squares.iter_mut().zip(sample).enumerate() {
            *square += (outputs[(k + horizons(row)) * r + row] - y_hat).powi(2);
        }
    }
    let scored = (predicted.len() / r.max(1)) as f64;
    squares.iter().map(|s| (s / scored).sqrt()).collect()
}

/// The root-mean-square error, per output and in the output's units, of `model`'s
/// [`predictions`] from sample `start` against the logged y_{k+H_ρ,ρ}.
///
/// # Errors
///
/// As [`predictions`].
pub fn prediction_rms(
    model: &UModel,
    inputs: &[f64],
    outputs: &[f64],
    start: usize,
) -> Result<Vec<f64>, IdentError> {
    let predicted = predictions(model, inputs, outputs, start)?;
    Ok(rms_against_log(
        &predicted,
        outputs,
        |row| model.horizon(row),
        model.outputs(),
        start,
    ))
}
