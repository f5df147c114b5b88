//! Energy diagnostics of Section III for studies with a known true parameter θ*.
//!
//! Data come from y_k = θ* Φ_k + d_k (scaled units, per row). With θ̃_k = θ* − θ_k, the
//! a-priori error e_a = θ̃_k Φ_k, the a-posteriori error e_p = θ̃_{k+1} Φ_k and
//! η_k = 1/‖Φ_k‖², the relations the property tests check are (per row):
//!
//! 1. Eq. 51, lossless, for any step: ‖θ̃_{k+1}‖² + η e_a² = ‖θ̃_k‖² + η e_p².
//! 2. Eqs. 40, 42, for 0 < μ_k ≤ η_k: ‖θ̃_{k+1}‖² + μ e_a² ≤ ‖θ̃_k‖² + μ d², and summed,
//!    ‖θ̃_{M+1}‖² + Σ μ e_a² ≤ ‖θ̃_0‖² + Σ μ d². Exactly,
//!    LHS − RHS = μ (e_a + d)² (μ/η − 1).
//! 3. For μ_k > η_k and e_a + d ≠ 0 the step inequality fails.
//! 4. With d = 0 and 0 < μ‖Φ‖² < 2, ‖θ̃_{k+1}‖ ≤ ‖θ̃_k‖ (the Eq. 58 bound).
//!
//! (The paper's Eq. 41 has its three cases mislabelled; these are the correct statements,
//! derived in docs/DESIGN.md §5.)

use alloc::vec;
use alloc::vec::Vec;

use crate::config::MAX_DIM;
use crate::model::{check_finite, check_len, dot};
use crate::{IdentError, UModel};

/// The energy terms of one update of one row (all zero by default).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct RowEnergy {
    /// ‖θ̃_k‖² before the update.
    pub error_energy_before: f64,
    /// ‖θ̃_{k+1}‖² after the update.
    pub error_energy_after: f64,
    /// e_a = θ̃_k Φ_k.
    pub a_priori: f64,
    /// e_p = θ̃_{k+1} Φ_k.
    pub a_posteriori: f64,
    /// η_k = 1/‖Φ_k‖² (∞ for a zero regressor).
    pub eta: f64,
    /// The disturbance d_k.
    pub disturbance: f64,
    /// The step μ_k used.
    pub step: f64,
}

impl RowEnergy {
    /// Eq. 51's two sides: (‖θ̃_{k+1}‖² + η e_a², ‖θ̃_k‖² + η e_p²).
    pub fn lossless_sides(&self) -> (f64, f64) {
        (
            self.error_energy_after + self.eta * self.a_priori * self.a_priori,
            self.error_energy_before + self.eta * self.a_posteriori * self.a_posteriori,
        )
    }

    /// Eq. 40's two sides: (‖θ̃_{k+1}‖² + μ e_a², ‖θ̃_k‖² + μ d²).
    pub fn robustness_sides(&self) -> (f64, f64) {
        (
            self.error_energy_after + self.step * self.a_priori * self.a_priori,
            self.error_energy_before + self.step * self.disturbance * self.disturbance,
        )
    }
}

/// Running energy bookkeeping against a known θ*, per output row: the two sides of Eq. 42.
#[derive(Debug, Clone, PartialEq)]
pub struct EnergyMonitor {
    truth: Vec<f64>,
    rows: usize,
    row_len: usize,
    /// ‖θ̃_0‖² per row.
    initial: [f64; MAX_DIM],
    /// Σ μ e_a² per row.
    weighted_a_priori: [f64; MAX_DIM],
    /// Σ μ d² per row.
    weighted_disturbance: [f64; MAX_DIM],
    /// ‖θ̃_{M+1}‖² per row (latest).
    latest: [f64; MAX_DIM],
    before: Vec<f64>,
}

impl EnergyMonitor {
    /// Starts the bookkeeping for `model` (its current parameters are θ_0) against θ*.
    ///
    /// # Errors
    ///
    /// [`IdentError::Dimension`] or [`IdentError::NonFinite`] for a bad θ*.
    pub fn new(model: &UModel, truth: &[f64]) -> Result<Self, IdentError> {
        check_len("true parameters", truth, model.parameters().len())?;
        check_finite("true parameters", truth)?;
        let rows = model.outputs();
        let row_len = model.row_len();
        let mut monitor = Self {
            truth: truth.to_vec(),
            rows,
            row_len,
            initial: [0.0; MAX_DIM],
            weighted_a_priori: [0.0; MAX_DIM],
            weighted_disturbance: [0.0; MAX_DIM],
            latest: [0.0; MAX_DIM],
            before: vec![0.0; truth.len()],
        };
        for row in 0..rows {
            monitor.initial[row] = monitor.error_energy(model.parameters(), row);
            monitor.latest[row] = monitor.initial[row];
        }
        Ok(monitor)
    }

    /// The true parameters θ*.
    pub fn truth(&self) -> &[f64] {
        &self.truth
    }

    /// ‖θ* − θ‖² of one row.
    pub fn error_energy(&self, theta: &[f64], row: usize) -> f64 {
        let range = row * self.row_len..(row + 1) * self.row_len;
        theta[range.clone()]
            .iter()
            .zip(&self.truth[range])
            .map(|(t, s)| (s - t) * (s - t))
            .sum()
    }

    /// θ̃ Φ of one row for parameters `theta`.
    fn error_along(&self, theta: &[f64], phi: &[f64], row: usize) -> f64 {
        let range = row * self.row_len..(row + 1) * self.row_len;
        let truth = dot(&self.truth[range.clone()], &phi[range.clone()]);
        truth - dot(&theta[range.clone()], &phi[range])
    }

    /// Remembers θ_k before an update (call, then update, then [`EnergyMonitor::record`]).
    pub fn before_update(&mut self, model: &UModel) {
        self.before.copy_from_slice(model.parameters());
    }

    /// Records the update from θ_k (saved by [`EnergyMonitor::before_update`]) to the
    /// model's current θ_{k+1}, made with regressor `phi`, disturbance `disturbance` (scaled,
    /// per row) and steps `step` (per row). Writes the per-row terms into `out`.
    ///
    /// # Errors
    ///
    /// [`IdentError::Dimension`] for wrong lengths.
    pub fn record(
        &mut self,
        model: &UModel,
        phi: &[f64],
        disturbance: &[f64],
        step: &[f64],
        out: &mut [RowEnergy],
    ) -> Result<(), IdentError> {
        check_len("regressor", phi, self.truth.len())?;
        check_len("disturbance", disturbance, self.rows)?;
        check_len("steps", step, self.rows)?;
        if out.len() != self.rows {
            return Err(IdentError::Dimension {
                what: "energy terms",
                expected: self.rows,
                got: out.len(),
            });
        }
        let after = model.parameters();
        for (row, term) in out.iter_mut().enumerate() {
            let range = row * self.row_len..(row + 1) * self.row_len;
            let phi_row = &phi[range];
            let norm_sq = dot(phi_row, phi_row);
            *term = RowEnergy {
                error_energy_before: self.error_energy(&self.before, row),
                error_energy_after: self.error_energy(after, row),
                a_priori: self.error_along(&self.before, phi, row),
                a_posteriori: self.error_along(after, phi, row),
                eta: if norm_sq > 0.0 {
                    1.0 / norm_sq
                } else {
                    f64::INFINITY
                },
                disturbance: disturbance[row],
                step: step[row],
            };
            self.weighted_a_priori[row] += term.step * term.a_priori * term.a_priori;
            self.weighted_disturbance[row] += term.step * term.disturbance * term.disturbance;
            self.latest[row] = term.error_energy_after;
        }
        Ok(())
    }

    /// Eq. 42's two sides for one row so far:
    /// (‖θ̃_{M+1}‖² + Σ μ e_a², ‖θ̃_0‖² + Σ μ d²).
    pub fn summed_sides(&self, row: usize) -> (f64, f64) {
        (
            self.latest[row] + self.weighted_a_priori[row],
            self.initial[row] + self.weighted_disturbance[row],
        )
    }
}
