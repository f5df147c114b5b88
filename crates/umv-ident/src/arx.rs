//! The linear ARX baseline of a batch identification: the same log, output lags and
//! horizons as a U-model, but linear in every signal, fitted by least squares (faer's
//! column-pivoted QR).
//!
//! Row ρ predicts, in the signals' own units,
//!
//! ```text
//! ŷ_{k+H_ρ,ρ} = Σ_{s=1..r} Σ_{i=0..n_a} a_{ρ,s,i} y_{k−i,s} + Σ_{j=1..n} b_{ρ,j} u_{k,j} + c_ρ
//! ```
//!
//! every row seeing every output (a coupled MIMO ARX). Before the first sample the first
//! measurement stands in for the past, as in [`crate::OutputHistory`], so the fit uses the
//! same pairs (Φ_k, y_{k+H}) as [`crate::fit_batch`].

use alloc::vec;
use alloc::vec::Vec;

use faer::Mat;
use faer::prelude::SolveLstsq;

use crate::batch::{log_length, rms_against_log, scored_end};
use crate::{IdentError, UModel};

/// Smallest accepted ratio |R_qq| / |R_11| of the pivoted QR factor of the regressor
/// matrix: below it the log does not excite every ARX coefficient and the fit is refused.
pub const ARX_MIN_PIVOT_RATIO: f64 = 1e-12;

/// The orders of an ARX model: its dimensions, output lags n_a and per-row horizons.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ArxOrders {
    /// Outputs r.
    pub outputs: usize,
    /// Inputs n.
    pub inputs: usize,
    /// Past outputs y_{k−1} … y_{k−n_a} besides y_k.
    pub output_lags: usize,
    /// Horizon H_ρ ≥ 1 of every row (r entries).
    pub horizons: Vec<usize>,
}

impl ArxOrders {
    /// The orders of `model`: its dimensions and horizons, and as many output lags as its
    /// free response reads ([`UModel::history_depth`] − 1).
    pub fn of(model: &UModel) -> Self {
        Self {
            outputs: model.outputs(),
            inputs: model.inputs(),
            output_lags: model.history_depth() - 1,
            horizons: (0..model.outputs()).map(|row| model.horizon(row)).collect(),
        }
    }

    /// Entries of the regressor: r·(n_a + 1) + n + 1.
    pub fn regressor_len(&self) -> usize {
        self.outputs * (self.output_lags + 1) + self.inputs + 1
    }

    /// The longest horizon.
    fn max_horizon(&self) -> usize {
        self.horizons.iter().copied().max().unwrap_or(1)
    }

    fn validate(&self) -> Result<(), IdentError> {
        let bad = |reason| {
            Err(IdentError::Invalid {
                what: "arx",
                reason,
            })
        };
        if self.outputs == 0 || self.inputs == 0 {
            return bad("needs at least one output and one input");
        }
        if self.horizons.len() != self.outputs || self.horizons.contains(&0) {
            return bad("needs one horizon of at least 1 per output");
        }
        Ok(())
    }

    /// Writes the regressor of sample `k` into `out` ([`ArxOrders::regressor_len`] long).
    fn write_regressor(&self, inputs: &[f64], outputs: &[f64], k: usize, out: &mut [f64]) {
        let (r, n) = (self.outputs, self.inputs);
        let mut slots = out.iter_mut();
        for source in 0..r {
            for lag in 0..=self.output_lags {
                if let Some(slot) = slots.next() {
                    *slot = outputs[k.saturating_sub(lag) * r + source];
                }
            }
        }
        // Inputs first in the zip: it stops on them without taking the bias slot.
        for (&u, slot) in inputs[k * n..(k + 1) * n].iter().zip(slots.by_ref()) {
            *slot = u;
        }
        if let Some(slot) = slots.next() {
            *slot = 1.0;
        }
    }
}

/// A fitted ARX model.
#[derive(Debug, Clone, PartialEq)]
pub struct ArxFit {
    /// Its orders.
    pub orders: ArxOrders,
    /// The coefficients, row after row, each laid out as the regressor:
    /// `[a_{ρ,1,0} … a_{ρ,1,n_a} | … | a_{ρ,r,n_a} | b_{ρ,1} … b_{ρ,n} | c_ρ]`.
    pub coefficients: Vec<f64>,
    /// Number of (regressor, target) pairs used.
    pub samples: usize,
}

/// Fits an ARX model of `orders` to a log: `inputs` holds u_k row after row (T × n),
/// `outputs` holds y_k (T × r), measured before u_k took effect, as for
/// [`crate::fit_batch`].
///
/// # Errors
///
/// [`IdentError::Invalid`] for orders without outputs, inputs or a horizon per row,
/// [`IdentError::Dimension`] and [`IdentError::NonFinite`] as [`crate::fit_batch`], and
/// [`IdentError::Batch`] when there are fewer samples than coefficients or the log does not
/// excite every coefficient (pivot ratio below [`ARX_MIN_PIVOT_RATIO`]).
pub fn fit_arx(orders: &ArxOrders, inputs: &[f64], outputs: &[f64]) -> Result<ArxFit, IdentError> {
    orders.validate()?;
    let (r, q) = (orders.outputs, orders.regressor_len());
    let length = log_length(orders.inputs, r, inputs, outputs)?;
    let samples = length.saturating_sub(orders.max_horizon());
    let refuse = |reason| IdentError::Batch {
        reason,
        samples,
        parameters: q,
    };
    if samples < q {
        return Err(refuse("fewer samples than ARX coefficients"));
    }
    let mut regressors = Mat::<f64>::zeros(samples, q);
    let mut targets = Mat::<f64>::zeros(samples, r);
    let mut phi = vec![0.0; q];
    for k in 0..samples {
        orders.write_regressor(inputs, outputs, k, &mut phi);
        for (col, &value) in phi.iter().enumerate() {
            regressors[(k, col)] = value;
        }
        for (row, &horizon) in orders.horizons.iter().enumerate() {
            targets[(k, row)] = outputs[(k + horizon) * r + row];
        }
    }
    let qr = regressors.col_piv_qr();
    let diagonal = qr.thin_R().diagonal();
    let (first, last) = (diagonal[0].abs(), diagonal[q - 1].abs());
    if last.is_nan() || last <= ARX_MIN_PIVOT_RATIO * first {
        return Err(refuse(
            "the log does not excite every ARX coefficient (rank deficient)",
        ));
    }
    let solution = qr.solve_lstsq(&targets);
    let mut coefficients = vec![0.0; r * q];
    for (row, theta) in coefficients.chunks_exact_mut(q).enumerate() {
        for (col, out) in theta.iter_mut().enumerate() {
            *out = solution[(col, row)];
        }
    }
    if coefficients.iter().any(|v| !v.is_finite()) {
        return Err(refuse("the fitted ARX coefficients are not finite"));
    }
    Ok(ArxFit {
        orders: orders.clone(),
        coefficients,
        samples,
    })
}

impl ArxFit {
    /// The predictions ŷ_{k+H_ρ,ρ} of the logged y_{k+H_ρ,ρ} for k = `start`, …,
    /// T − 1 − max H, row-major, as [`crate::predictions`] for a U-model.
    ///
    /// # Errors
    ///
    /// As [`crate::predictions`].
    pub fn predictions(
        &self,
        inputs: &[f64],
        outputs: &[f64],
        start: usize,
    ) -> Result<Vec<f64>, IdentError> {
        let orders = &self.orders;
        let (r, q) = (orders.outputs, orders.regressor_len());
        let length = log_length(orders.inputs, r, inputs, outputs)?;
        let end = scored_end(length, orders.max_horizon(), start, q)?;
        let mut phi = vec![0.0; q];
        let mut predicted = Vec::with_capacity((end - start) * r);
        for k in start..end {
            orders.write_regressor(inputs, outputs, k, &mut phi);
            predicted.extend(
                (self.coefficients.chunks_exact(q))
                    .map(|theta| theta.iter().zip(&phi).map(|(a, b)| a * b).sum::<f64>()),
            );
        }
        Ok(predicted)
    }

    /// The root-mean-square error per output of the [`predictions`](Self::predictions)
    /// against the logged y_{k+H_ρ,ρ}, as [`crate::prediction_rms`] for a U-model.
    ///
    /// # Errors
    ///
    /// As [`crate::prediction_rms`].
    pub fn prediction_rms(
        &self,
        inputs: &[f64],
        outputs: &[f64],
        start: usize,
    ) -> Result<Vec<f64>, IdentError> {
        let predicted = self.predictions(inputs, outputs, start)?;
        let orders = &self.orders;
        Ok(rms_against_log(
            &predicted,
            outputs,
            |row| orders.horizons[row],
            orders.outputs,
            start,
        ))
    }
}
