//! The normalised-LMS update of the U-model's parameters (Eqs. 15–16).

use alloc::vec::Vec;

use num_traits::Float;

use crate::config::MAX_DIM;
use crate::learning_rate::{Adaptation, LearningRate, RobustAdaptation};
use crate::model::{LANES, all_finite, check_finite, check_len};
use crate::{IdentError, UModel};

/// What one update did, per output row. Fixed-size: recording it allocates nothing.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct UpdateReport {
    /// Number of rows filled in.
    pub rows: usize,
    /// A-priori prediction ŷ_ρ = θ_ρ Φ_ρ before the update, physical units.
    pub prediction: [f64; MAX_DIM],
    /// A-priori prediction error e_ρ = y_ρ − θ_ρ Φ_ρ in scaled units (the error of Eqs.
    /// 15–16).
    pub error: [f64; MAX_DIM],
    /// The step μ_ρ the learning-rate rule gave (whether or not it was applied).
    pub step: [f64; MAX_DIM],
    /// ‖Φ_ρ‖².
    pub regressor_norm_sq: [f64; MAX_DIM],
    /// Whether the row took part in the update (a learner skips rows whose horizon has no
    /// usable pair yet); the other fields of a row that did not are zero.
    pub active: [bool; MAX_DIM],
    /// Whether the row's parameters were changed (a dead zone or the excitation gate may
    /// skip a row).
    pub updated: [bool; MAX_DIM],
}

impl UpdateReport {
    /// A report of `rows` rows with nothing filled in yet.
    pub(crate) fn empty(rows: usize) -> Self {
        Self {
            rows,
            prediction: [0.0; MAX_DIM],
            error: [0.0; MAX_DIM],
            step: [0.0; MAX_DIM],
            regressor_norm_sq: [0.0; MAX_DIM],
            active: [false; MAX_DIM],
            updated: [false; MAX_DIM],
        }
    }

    /// μ_ρ‖Φ_ρ‖² of one row: the quantity the Eq. 58 bound keeps inside (0, 2).
    pub fn step_times_norm(&self, row: usize) -> f64 {
        self.step[row] * self.regressor_norm_sq[row]
    }

    /// Whether row `row` satisfied the Eq. 58 bound 0 < μ‖Φ‖² < 2 (Ẏ_m = 1).
    pub fn within_bound(&self, row: usize) -> bool {
        let product = self.step_times_norm(row);
        product > 0.0 && product < 2.0
    }

    /// Whether every active row satisfied the Eq. 58 bound.
    pub fn all_within_bound(&self) -> bool {
        (0..self.rows).all(|row| !self.active[row] || self.within_bound(row))
    }
}

/// The nLMS update with its learning-rate rule and robust modifications.
///
/// Eqs. 15–16, for every row ρ: `θ_ρ ← θ_ρ + μ_ρ e_ρ Φ_ρᵀ`, with `e_ρ = y_ρ − θ_ρ Φ_ρ` (scaled)
/// and μ_ρ from the [`LearningRate`]. The buffers are allocated once in [`Nlms::new`].
#[derive(Debug, Clone, PartialEq)]
pub struct Nlms {
    adaptation: Adaptation,
    /// θ₀, the parameters leakage pulls towards and projection is centred on.
    anchor: Vec<f64>,
    /// The projection radius R_ρ of every row around θ₀ ([`RobustAdaptation::radius`]).
    radius: [f64; MAX_DIM],
    /// Entries P of one row.
    row_len: usize,
    /// The regressor of the previous call, for the excitation gate (kept only with one).
    previous: Vec<f64>,
    has_previous: bool,
    /// The updated rows of θ, checked for finiteness before they replace θ's rows.
    candidate: Vec<f64>,
}

impl Nlms {
    /// An update rule for `model`, anchored at its current parameters.
    ///
    /// # Errors
    ///
    /// [`IdentError::OutOfRange`] for an invalid adaptation constant.
    pub fn new(adaptation: Adaptation, model: &UModel) -> Result<Self, IdentError> {
        adaptation.validate()?;
        let anchor = model.parameters().to_vec();
        Ok(Self {
            radius: radii(&adaptation.robust, &anchor, model.row_len()),
            row_len: model.row_len(),
            adaptation,
            anchor,
            previous: model.new_regressor(),
            has_previous: false,
            candidate: model.parameters().to_vec(),
        })
    }

    /// The adaptation settings.
    pub fn adaptation(&self) -> &Adaptation {
        &self.adaptation
    }

    /// Replaces the learning-rate rule.
    ///
    /// # Errors
    ///
    /// [`IdentError::OutOfRange`] for an invalid constant; the rule is then unchanged.
    pub fn set_learning_rate(&mut self, learning_rate: LearningRate) -> Result<(), IdentError> {
        learning_rate.validate()?;
        self.adaptation.learning_rate = learning_rate;
        Ok(())
    }

    /// Sets θ₀, the anchor of leakage and projection (e.g. to a batch fit).
    ///
    /// # Errors
    ///
    /// [`IdentError::Dimension`] or [`IdentError::NonFinite`].
    pub fn set_anchor(&mut self, anchor: &[f64]) -> Result<(), IdentError> {
        check_len("anchor", anchor, self.anchor.len())?;
        check_finite("anchor", anchor)?;
        self.anchor.copy_from_slice(anchor);
        self.radius = radii(&self.adaptation.robust, anchor, self.row_len);
        Ok(())
    }

    /// Forgets the previous regressor (the excitation gate starts afresh).
    pub fn reset(&mut self) {
        self.has_previous = false;
    }

    /// One update of `model` from the regressor `phi` (r·P) and the measurement `y`
    /// (physical units, length r) it predicts.
    ///
    /// # Errors
    ///
    /// [`IdentError::Dimension`] for wrong lengths, [`IdentError::NonFinite`] for a
    /// non-finite regressor, measurement or resulting parameter, [`IdentError::ZeroRegressor`]
    /// for a zero row with ε = 0. On any error the parameters (and the gate's memory) are
    /// left untouched.
    pub fn update(
        &mut self,
        model: &mut UModel,
        phi: &[f64],
        y: &[f64],
    ) -> Result<UpdateReport, IdentError> {
        self.update_rows(model, phi, y, &[true; MAX_DIM])
    }

    /// [`Nlms::update`] restricted to the rows with `active[ρ]` (the others are neither
    /// changed nor reported: their report entries stay zero), for learners whose rows have
    /// different horizons.
    ///
    /// # Errors
    ///
    /// As [`Nlms::update`].
    pub fn update_rows(
        &mut self,
        model: &mut UModel,
        phi: &[f64],
        y: &[f64],
        active: &[bool; MAX_DIM],
    ) -> Result<UpdateReport, IdentError> {
        self.check_lengths(model, phi, y)?;
        check_finite("regressor", phi)?;
        check_finite("measurement", y)?;
        let p = model.row_len();
        let phi_row = |row: usize| &phi[row * p..(row + 1) * p];
        let predictions_and_norms = model.predictions_and_norms(phi_row);
        let mut report = UpdateReport::empty(model.outputs());
        self.update_checked(
            model,
            phi_row,
            y,
            active,
            predictions_and_norms,
            &mut report,
        )?;
        Ok(report)
    }

    /// [`Nlms::update_rows`] for [`crate::OnlineLearner::observe`], into `report`
    /// (`UpdateReport::empty`), with row ρ of the regressor given by `phi_row(ρ)` (each row
    /// learns from the past regressor of its own horizon, read where it lies in the
    /// learner's ring) and the scaled a-priori predictions θ_ρ Φ_ρ and squared norms
    /// ‖Φ_ρ‖² of every row already computed (the learner reports the predictions too).
    ///
    /// The learner has checked the measurement (length and finiteness), and the lengths
    /// of the regressor and the parameters hold by construction; what is left is the
    /// regressor's finiteness: a row's ‖Φ_ρ‖² is finite only if every entry of the row is,
    /// so finite norms of every row (the usual case) make the entry-by-entry check
    /// redundant.
    ///
    /// # Errors
    ///
    /// As [`Nlms::update`]; `report` is then to be discarded.
    pub(crate) fn update_predicted<'a>(
        &mut self,
        model: &mut UModel,
        phi_row: impl Fn(usize) -> &'a [f64],
        y: &[f64],
        active: &[bool; MAX_DIM],
        predictions_and_norms: ([f64; MAX_DIM], [f64; MAX_DIM]),
        report: &mut UpdateReport,
    ) -> Result<(), IdentError> {
        let rows = model.outputs();
        debug_assert_eq!(y.len(), rows);
        debug_assert_eq!(model.parameters().len(), self.candidate.len());
        let norms = &predictions_and_norms.1;
        if !norms[..rows].iter().all(|norm| norm.is_finite())
            && !(0..rows).all(|row| all_finite(phi_row(row)))
        {
            return Err(IdentError::NonFinite { what: "regressor" });
        }
        self.update_checked(model, phi_row, y, active, predictions_and_norms, report)
    }

    /// The length checks of [`Nlms::update`].
    fn check_lengths(&self, model: &UModel, phi: &[f64], y: &[f64]) -> Result<(), IdentError> {
        let rows = model.outputs();
        check_len("regressor", phi, rows * model.row_len())?;
        check_len("measurement", y, rows)?;
        check_len("parameters", model.parameters(), self.candidate.len())
    }

    /// The update of checked inputs into `report` (`UpdateReport::empty`), with row ρ of
    /// the regressor given by `phi_row(ρ)`, `predictions[ρ] = θ_ρ Φ_ρ` and
    /// `norms[ρ] = ‖Φ_ρ‖²`.
    ///
    /// One pass over the active rows fills in the report and writes the updated rows into
    /// `candidate`; θ is replaced only after every row's step was computed and every
    /// updated entry found finite, so an error (a zero regressor row with ε = 0 comes
    /// before any check of the updated entries, whichever row it is in) leaves θ as it
    /// was.
    fn update_checked<'a>(
        &mut self,
        model: &mut UModel,
        phi_row: impl Fn(usize) -> &'a [f64],
        y: &[f64],
        active: &[bool; MAX_DIM],
        (predictions, norms): ([f64; MAX_DIM], [f64; MAX_DIM]),
        report: &mut UpdateReport,
    ) -> Result<(), IdentError> {
        let rows = model.outputs();
        let p = model.row_len();
        let robust = self.adaptation.robust;
        let gated = robust.excitation_threshold.is_some_and(|threshold| {
            self.has_previous
                && self
                    .previous
                    .chunks_exact(p)
                    .enumerate()
                    .all(|(row, before)| squared_distance(phi_row(row), before) < threshold)
        });

        // The updated rows go into `candidate` first, and replace θ only if all are finite.
        let leakage = robust.leakage.unwrap_or(0.0);
        let mut finite = true;
        let (theta, scales) = (model.parameters(), model.output_scale());
        let row_blocks = theta
            .chunks_exact(p)
            .zip(self.anchor.chunks_exact(p))
            .zip(self.candidate.chunks_exact_mut(p))
            .zip(scales.iter().zip(y))
            .zip(self.radius)
            .enumerate();
        for (row, ((((theta_row, anchor_row), candidate_row), (&scale, &y_row)), radius)) in
            row_blocks.filter(|&(row, _)| active[row])
        {
            let (prediction, norm_sq) = (predictions[row], norms[row]);
            let error = y_row / scale - prediction;
            let step = self.adaptation.learning_rate.step(norm_sq, row)?;
            report.prediction[row] = prediction * scale;
            report.error[row] = error;
            report.regressor_norm_sq[row] = norm_sq;
            report.step[row] = step;
            report.active[row] = true;
            if gated
                || robust
                    .dead_zone
                    .is_some_and(|zone| Float::abs(error) <= zone)
            {
                continue;
            }
            finite &= update_row(
                RowUpdate {
                    step,
                    error,
                    leakage,
                    radius,
                },
                theta_row,
                anchor_row,
                phi_row(row),
                candidate_row,
            );
            report.updated[row] = true;
        }
        if !finite {
            return Err(IdentError::NonFinite {
                what: "updated parameters",
            });
        }
        // The rows left alone are carried into `candidate`, which then becomes θ (the
        // buffers trade places: no copy of the updated rows).
        for row in (0..rows).filter(|&row| !report.updated[row]) {
            let block = row * p..(row + 1) * p;
            self.candidate[block.clone()].copy_from_slice(&model.parameters()[block]);
        }
        model.swap_parameters(&mut self.candidate);
        if robust.excitation_threshold.is_some() {
            for (row, previous) in self.previous.chunks_exact_mut(p).enumerate() {
                previous.copy_from_slice(phi_row(row));
            }
        }
        self.has_previous = true;
        Ok(())
    }
}

/// The projection radius of every row of `anchor` (rows of `row_len` entries).
fn radii(robust: &RobustAdaptation, anchor: &[f64], row_len: usize) -> [f64; MAX_DIM] {
    let mut radius = [0.0; MAX_DIM];
    for (r, row) in radius.iter_mut().zip(anchor.chunks_exact(row_len)) {
        *r = robust.radius(row);
    }
    radius
}

/// ‖a − b‖².
fn squared_distance(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum()
}

/// The constants of one row's update in [`update_row`].
#[derive(Clone, Copy)]
struct RowUpdate {
    /// μ_k of the row.
    step: f64,
    /// The scaled a-priori error e_k of the row.
    error: f64,
    /// σ of the σ-modification (0 without leakage).
    leakage: f64,
    /// The projection radius around θ₀.
    radius: f64,
}

/// Eq. 16 for one row, θ_{k+1} = θ_k + μ_k (e_k Φ_k − σ (θ_k − θ₀)), into `candidate`, then
/// moved onto the ball ‖θ − θ₀‖ ≤ radius if it lies outside; whether every entry of the
/// unprojected candidate is finite.
///
/// One pass computes the entries and ‖θ_{k+1} − θ₀‖² (in [`LANES`] independent partial
/// sums), which also tells their finiteness; the square root is taken only when the
/// candidate lies outside the ball.
///
/// Without leakage (σ = 0, the default) the entries are θ + μ (e Φ), which is what the full
/// formula gives then (σ (θ − θ₀) = 0 exactly), in a loop without the σ terms.
fn update_row(
    row: RowUpdate,
    theta: &[f64],
    anchor: &[f64],
    phi: &[f64],
    candidate: &mut [f64],
) -> bool {
    let (step, error, leakage) = (row.step, row.error, row.leakage);
    if leakage == 0.0 {
        update_row_by(
            |t: f64, _, f: f64| t + step * (error * f),
            row.radius,
            (theta, anchor, phi),
            candidate,
        )
    } else {
        update_row_by(
            |t: f64, a: f64, f: f64| t + step * (error * f - leakage * (t - a)),
            row.radius,
            (theta, anchor, phi),
            candidate,
        )
    }
}

/// [`update_row`] with the entry θ_{k+1} = `entry`(θ_k, θ₀, Φ_k).
#[inline(always)]
fn update_row_by(
    entry: impl Fn(f64, f64, f64) -> f64,
    radius: f64,
    (theta, anchor, phi): (&[f64], &[f64], &[f64]),
    candidate: &mut [f64],
) -> bool {
    let mut distance_sq = [0.0; LANES];
    let (c_lanes, c_rest) = candidate.as_chunks_mut::<LANES>();
    let (t_lanes, t_rest) = theta.as_chunks::<LANES>();
    let (a_lanes, a_rest) = anchor.as_chunks::<LANES>();
    let (f_lanes, f_rest) = phi.as_chunks::<LANES>();
    for (((c, t), a), f) in c_lanes.iter_mut().zip(t_lanes).zip(a_lanes).zip(f_lanes) {
        for lane in 0..LANES {
            c[lane] = entry(t[lane], a[lane], f[lane]);
            distance_sq[lane] += (c[lane] - a[lane]) * (c[lane] - a[lane]);
        }
    }
    for (lane, (((c, &t), &a), &f)) in c_rest
        .iter_mut()
        .zip(t_rest)
        .zip(a_rest)
        .zip(f_rest)
        .enumerate()
    {
        *c = entry(t, a, f);
        distance_sq[lane] += (*c - a) * (*c - a);
    }
    let distance_sq = (distance_sq[0] + distance_sq[1]) + (distance_sq[2] + distance_sq[3]);
    // A sum of squares is finite only if every entry is (θ₀ is finite); an infinite or NaN
    // sum is a non-finite entry or an overflow, told apart by looking.
    let finite = distance_sq.is_finite() || all_finite(candidate);
    // An overflowed ‖θ_{k+1} − θ₀‖² of finite entries lies outside any finite radius.
    if distance_sq > radius * radius || distance_sq == f64::INFINITY {
        let shrink = radius / Float::sqrt(distance_sq);
        for (c, &a) in candidate.iter_mut().zip(anchor) {
            *c = a + (*c - a) * shrink;
        }
    }
    finite
}
