//! Online identification with a prediction horizon: pairing each regressor Φ_k with the
//! measurement y_{k+H} it predicts.

use alloc::vec;
use alloc::vec::Vec;

use crate::config::MAX_DIM;
use crate::history::OutputHistory;
use crate::learning_rate::Adaptation;
use crate::model::{check_finite, check_len};
use crate::nlms::{Nlms, UpdateReport};
use crate::{IdentError, UModel};

/// What [`OnlineLearner::observe`] found for the new measurement y_k (kept in the learner
/// and lent out: taking a measurement copies no report).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Observation {
    /// Per row ρ, the model's prediction ŷ_{k|k−H_ρ} = θ_k Φ_{k−H_ρ} of this measurement,
    /// physical units, with the parameters before this sample's update (`None` during the
    /// first H_ρ samples, or when Φ_{k−H_ρ} was made from a missing measurement).
    pub prediction: [Option<f64>; MAX_DIM],
    /// The update made from (Φ_{k−H}, y_k), if one was made.
    pub update: Option<UpdateReport>,
}

/// A U-model identified online (Fig. 3): at each sample the learner
///
/// 1. [`observe`](Self::observe)s y_k: updates every row ρ by nLMS from the pair
///    (Φ_{k−H_ρ}, y_k) taken from a preallocated ring, and forms the free part of Φ_k from
///    y_k and its history, in the ring slot that Φ_k will occupy;
/// 2. offers the free response c_k and the input coefficients B_j for the inverse (through
///    [`model`](Self::model) and [`free_response_scaled`](Self::free_response_scaled));
/// 3. [`commit`](Self::commit)s the chosen u_k: completes Φ_k with it where it lies, and
///    moves on to the next slot.
///
/// The ring holds H + 1 regressors (H the longest horizon): Φ_k under construction and the
/// H committed before it, so nothing is copied per sample, and each row reads its own past
/// regressor where it lies.
///
/// H = 1 is the paper's time indexing (y(t) from u(t−1)).
#[derive(Debug, Clone, PartialEq)]
pub struct OnlineLearner {
    model: UModel,
    nlms: Nlms,
    history: OutputHistory,
    /// Whether Φ_k was made from a missing measurement.
    current_missing: bool,
    /// Whether Φ_k was made from a stale measurement (or from a history that still holds a
    /// missing or stale one): it predicts, but is never learned from.
    current_stale: bool,
    /// How many of the next regressors still see a missing or stale output in their
    /// history window.
    unusable_history: usize,
    /// Samples since the last good measurement (missing or stale ones), and that
    /// measurement: the history bridges the gap when measurements resume.
    gap: usize,
    last_good: [f64; MAX_DIM],
    /// H + 1 regressors of r·P entries, slot after slot: Φ_k under construction in slot
    /// `head`, and Φ_{k−h} in slot (`head` − h) mod (H + 1) for h = 1..H, with whether each
    /// was made from a missing or a stale measurement.
    ring: Vec<f64>,
    /// Entries r·P of one regressor in the ring.
    len: usize,
    ring_missing: Vec<bool>,
    ring_stale: Vec<bool>,
    /// Committed regressors in the ring (at most H).
    ring_filled: usize,
    head: usize,
    /// The slot holding the newest free part: `head` once it is written for Φ_k, the slot
    /// of the last commit before (a commit without a measurement since carries it over).
    newest: usize,
    adapting: bool,
    /// The free response c_k (scaled), valid after `observe`.
    free: [f64; MAX_DIM],
    /// Commits so far (the index of the next sample).
    sample: u64,
    /// The sample at which the current input hold began, and the scaled input then.
    hold_start: u64,
    hold_input: [f64; MAX_DIM],
    /// The pairs of the next measurement, valid once [`next_prediction`](Self::next_prediction)
    /// has computed them (`pairs_valid`, cleared by anything that changes θ or the ring).
    pairs: PastPairs,
    pairs_valid: bool,
    /// What the last measurement taken found (its report is filled in place).
    observation: Observation,
}

/// What the rows learn from at the next measurement y_k: per row ρ, the slot of Φ_{k−H_ρ}
/// in the ring, whether it can predict y_k, and the scaled prediction θ_ρ Φ_{k−H_ρ} and
/// ‖Φ_{k−H_ρ}‖² (values of rows that cannot predict are never used).
#[derive(Debug, Clone, Copy, PartialEq)]
struct PastPairs {
    slots: [usize; MAX_DIM],
    predicted: [bool; MAX_DIM],
    predictions: [f64; MAX_DIM],
    norms: [f64; MAX_DIM],
}

impl OnlineLearner {
    /// A learner for `model`, adapting by `adaptation` (anchored at the model's current
    /// parameters).
    ///
    /// # Errors
    ///
    /// [`IdentError::OutOfRange`] for an invalid adaptation constant.
    pub fn new(model: UModel, adaptation: Adaptation) -> Result<Self, IdentError> {
        let nlms = Nlms::new(adaptation, &model)?;
        let depth = model.max_horizon() + 1;
        let len = model.layout().len();
        Ok(Self {
            history: model.new_history(),
            current_missing: true,
            current_stale: false,
            unusable_history: 0,
            gap: 0,
            last_good: [0.0; MAX_DIM],
            ring: vec![0.0; len * depth],
            len,
            ring_missing: vec![true; depth],
            ring_stale: vec![false; depth],
            ring_filled: 0,
            head: 0,
            newest: 0,
            adapting: true,
            free: [0.0; MAX_DIM],
            sample: 0,
            hold_start: 0,
            hold_input: [0.0; MAX_DIM],
            pairs: PastPairs {
                slots: [0; MAX_DIM],
                predicted: [false; MAX_DIM],
                predictions: [0.0; MAX_DIM],
                norms: [0.0; MAX_DIM],
            },
            pairs_valid: false,
            observation: Observation {
                prediction: [None; MAX_DIM],
                update: None,
            },
            nlms,
            model,
        })
    }

    /// The model being identified.
    pub fn model(&self) -> &UModel {
        &self.model
    }

    /// The update rule.
    pub fn nlms(&self) -> &Nlms {
        &self.nlms
    }

    /// Replaces the parameters (e.g. with a batch fit) and re-anchors leakage and projection
    /// on them.
    ///
    /// # Errors
    ///
    /// [`IdentError::Dimension`] or [`IdentError::NonFinite`]; nothing changes then.
    pub fn set_parameters(&mut self, theta: &[f64]) -> Result<(), IdentError> {
        self.pairs_valid = false;
        self.nlms.set_anchor(theta)?;
        self.model.set_parameters(theta)
    }

    /// Turns adaptation on or off (off: the model is frozen, predictions continue).
    pub fn set_adapting(&mut self, adapting: bool) {
        self.adapting = adapting;
    }

    /// Whether the learner adapts.
    pub fn is_adapting(&self) -> bool {
        self.adapting
    }

    /// Forgets every signal (history, ring, gate) and puts the parameters back at the
    /// model's initial value.
    pub fn reset(&mut self) {
        self.model.reset_parameters();
        self.clear_signals();
    }

    /// Forgets every signal but keeps the parameters.
    pub fn clear_signals(&mut self) {
        self.pairs_valid = false;
        self.history.clear();
        self.ring_missing.fill(true);
        self.ring_filled = 0;
        self.head = 0;
        self.current_missing = true;
        self.current_stale = false;
        self.unusable_history = 0;
        self.gap = 0;
        self.nlms.reset();
        self.sample = 0;
        self.hold_start = 0;
    }

    /// Takes the measurement y_k (physical units): learns from (Φ_{k−H}, y_k) and prepares
    /// the free part of Φ_k. What it found is lent out until the learner is used again
    /// (copy it, it is `Copy`, to keep it longer).
    ///
    /// # Errors
    ///
    /// [`IdentError::Dimension`] for a wrong length; [`IdentError::NonFinite`] for a
    /// non-finite y_k, after which nothing has changed (call
    /// [`observe_missing`](Self::observe_missing) to let time advance);
    /// errors of [`Nlms::update`], after which the parameters are unchanged but the sample
    /// is otherwise taken.
    pub fn observe(&mut self, y: &[f64]) -> Result<&Observation, IdentError> {
        self.take_measurement(y)?;
        Ok(&self.observation)
    }

    /// [`observe`](Self::observe), with what it found in `observation`.
    fn take_measurement(&mut self, y: &[f64]) -> Result<(), IdentError> {
        check_len("measurement", y, self.model.outputs())?;
        check_finite("measurement", y)?;
        self.prepare_pairs();
        self.pairs_valid = false;
        let rows = self.model.outputs();
        let mut active = [false; MAX_DIM];
        for row in (0..rows).filter(|&row| self.pairs.predicted[row]) {
            active[row] = self.adapting
                && self.hold_covers(self.model.horizon(row))
                && !self.ring_stale[self.pairs.slots[row]];
        }
        self.observation.prediction = self.pair_predictions();
        let learning = active.iter().any(|&a| a);
        let mut result = Ok(());
        if learning {
            let (ring, len, p) = (&self.ring, self.len, self.model.row_len());
            let pairs = &self.pairs;
            let report = self.observation.update.insert(UpdateReport::empty(rows));
            result = self.nlms.update_predicted(
                &mut self.model,
                |row| ring_row(ring, len, p, pairs.slots[row], row),
                y,
                &active,
                (pairs.predictions, pairs.norms),
                report,
            );
        }
        if !learning || result.is_err() {
            self.observation.update = None;
        }
        if self.gap > 0 && !self.history.is_empty() {
            self.history
                .push_bridging(y, &self.last_good[..rows], self.gap);
        } else {
            self.history.push(y);
        }
        self.last_good[..rows].copy_from_slice(y);
        self.gap = 0;
        self.current_missing = false;
        self.current_stale = self.unusable_history > 0;
        self.unusable_history = self.unusable_history.saturating_sub(1);
        self.prepare_free_response()?;
        result
    }

    /// The prediction ŷ_{k|k−H_ρ} = θ_ρ Φ_{k−H_ρ} of the next measurement per row, physical
    /// units, with the current parameters: what [`observe`](Self::observe) will report in
    /// [`Observation::prediction`] (bit for bit: `observe` takes the sums computed here),
    /// computed without taking the measurement (for gating it first). `None` where
    /// `observe` reports none.
    pub fn next_prediction(&mut self) -> [Option<f64>; MAX_DIM] {
        self.prepare_pairs();
        self.pair_predictions()
    }

    /// The predictions of `pairs` in physical units, `None` for the rows that cannot
    /// predict.
    fn pair_predictions(&self) -> [Option<f64>; MAX_DIM] {
        let pairs = &self.pairs;
        let rows = self.model.outputs();
        let scales = self.model.output_scale();
        core::array::from_fn(|row| {
            (row < rows && pairs.predicted[row]).then(|| pairs.predictions[row] * scales[row])
        })
    }

    /// Computes `pairs`, the pairs the rows learn from at the next measurement, unless
    /// they are valid (computed once per sample: [`next_prediction`](Self::next_prediction)
    /// keeps them for [`observe`](Self::observe)). Each row reads its block of its
    /// Φ_{k−H_ρ} in the ring slot where it lies.
    fn prepare_pairs(&mut self) {
        if self.pairs_valid {
            return;
        }
        let (rows, depth) = (self.model.outputs(), self.ring_missing.len());
        let mut slots = [0; MAX_DIM];
        let mut predicted = [false; MAX_DIM];
        for row in 0..rows {
            let horizon = self.model.horizon(row);
            // Φ_{k−H_ρ} was committed H_ρ samples ago: slot (head − H_ρ) mod (H + 1).
            let slot = if horizon <= self.head {
                self.head - horizon
            } else {
                self.head + depth - horizon
            };
            slots[row] = slot;
            predicted[row] = self.ring_filled >= horizon && !self.ring_missing[slot];
        }
        let (ring, len, p) = (&self.ring, self.len, self.model.row_len());
        // Rows without a usable past regressor get values from stale entries: never used.
        let (predictions, norms) = self
            .model
            .predictions_and_norms(|row| ring_row(ring, len, p, slots[row], row));
        self.pairs = PastPairs {
            slots,
            predicted,
            predictions,
            norms,
        };
        self.pairs_valid = true;
    }

    /// Takes a measurement that is finite but known to be stale (a frozen sensor repeating
    /// its last sample): predictions as [`observe`](Self::observe), but no update, and every
    /// regressor whose history holds it still predicts but is never learned from.
    ///
    /// # Errors
    ///
    /// As [`observe`](Self::observe).
    pub fn observe_stale(&mut self, y: &[f64]) -> Result<&Observation, IdentError> {
        let adapting = core::mem::replace(&mut self.adapting, false);
        let (gap, last_good) = (self.gap, self.last_good);
        // A stale sample is taken as it is, and the gap it belongs to goes on.
        self.gap = 0;
        let taken = self.take_measurement(y);
        self.adapting = adapting;
        self.gap = gap + 1;
        self.last_good = last_good;
        self.current_stale = true;
        self.unusable_history = self.history.depth().saturating_sub(1);
        taken.map(|()| &self.observation)
    }

    /// Whether the inputs applied over the last `horizon` samples stayed within the hold
    /// tolerance (always, without a tolerance).
    fn hold_covers(&self, horizon: usize) -> bool {
        self.nlms.adaptation().robust.hold_tolerance.is_none()
            || self.hold_start + horizon as u64 <= self.sample
    }

    /// Lets a sample pass without a usable measurement (sensor dropout): no update, the
    /// history repeats its newest entry, the regressor committed next is marked missing so
    /// it is never paired with a measurement, and those of the next samples whose history
    /// still holds the repeated entry are never learned from.
    pub fn observe_missing(&mut self) {
        if !self.history.is_empty() {
            let newest: [f64; MAX_DIM] = core::array::from_fn(|i| {
                if i < self.model.outputs() {
                    self.history.get(0, i)
                } else {
                    0.0
                }
            });
            self.history.push(&newest[..self.model.outputs()]);
        }
        self.current_missing = true;
        self.gap += 1;
        self.unusable_history = self.history.depth().saturating_sub(1);
        // The free response stays computable from the held history; errors cannot occur
        // here because the buffers were sized by the model.
        if !self.history.is_empty() {
            let _ = self.prepare_free_response();
        }
    }

    /// Writes the free part of Φ_k into slot `head` and computes the free response from it.
    fn prepare_free_response(&mut self) -> Result<(), IdentError> {
        let len = self.len;
        let current = &mut self.ring[self.head * len..(self.head + 1) * len];
        self.model.write_free_regressor(&self.history, current)?;
        self.newest = self.head;
        let rows = self.model.outputs();
        self.model
            .free_response_scaled(current, &mut self.free[..rows])
    }

    /// The scaled free response c_k,ρ = W_ρ φ(z_k,ρ) + A_ρ z_k + b_ρ of every row, for the
    /// inverse: the model's scaled prediction of y_{k+H} is `c + Σ_j B_j u_s^{∘j}`.
    pub fn free_response_scaled(&self) -> &[f64] {
        &self.free[..self.model.outputs()]
    }

    /// The newest regressor: Φ_k as committed, after [`commit`](Self::commit); Φ_{k+1}
    /// under construction once its free part is formed from y_{k+1} (by
    /// [`observe`](Self::observe) or [`observe_missing`](Self::observe_missing)), whose
    /// input part is written only at the next commit (until then it holds that of an older
    /// regressor: Φ_{k+1} is built where Φ_{k−H} lay).
    pub fn current_regressor(&self) -> &[f64] {
        let len = self.len;
        &self.ring[self.newest * len..(self.newest + 1) * len]
    }

    /// Takes the command u_k (physical units) that was applied: completes Φ_k with the input
    /// powers in its ring slot and moves on to the next slot. Without a measurement taken
    /// since the last commit, Φ_k carries that commit's free part.
    ///
    /// # Errors
    ///
    /// [`IdentError::Dimension`] for a wrong length and [`IdentError::NonFinite`] for a
    /// non-finite u_k (nothing changes then).
    pub fn commit(&mut self, u: &[f64]) -> Result<(), IdentError> {
        check_finite("input", u)?;
        let (len, slot) = (self.len, self.head);
        self.model
            .write_input_regressor(u, &mut self.ring[slot * len..(slot + 1) * len])?;
        if self.newest != slot {
            // No free part was formed for Φ_k: it carries the newest one.
            let (free, p, from) = (
                self.model.layout().free_len(),
                self.model.row_len(),
                self.newest * len,
            );
            for start in (0..len).step_by(p) {
                self.ring
                    .copy_within(from + start..from + start + free, slot * len + start);
            }
        }
        self.newest = slot;
        self.pairs_valid = false;
        if let Some(tolerance) = self.nlms.adaptation().robust.hold_tolerance {
            let scales = self.model.input_scale();
            let moved = u
                .iter()
                .zip(scales)
                .zip(&self.hold_input)
                .any(|((&ui, &scale), &held)| (ui / scale - held).abs() > tolerance);
            if self.sample == 0 || moved {
                self.hold_start = self.sample;
                for ((held, &ui), &scale) in self.hold_input.iter_mut().zip(u).zip(scales) {
                    *held = ui / scale;
                }
            }
        }
        self.sample += 1;
        self.ring_missing[slot] = self.current_missing;
        self.ring_stale[slot] = self.current_stale;
        self.head = if slot + 1 == self.ring_missing.len() {
            0
        } else {
            slot + 1
        };
        self.ring_filled = (self.ring_filled + 1).min(self.model.max_horizon());
        Ok(())
    }
}

/// Row `row` (P entries) of the regressor in ring slot `slot` (regressors of `len` entries).
fn ring_row(ring: &[f64], len: usize, p: usize, slot: usize, row: usize) -> &[f64] {
    let start = slot * len + row * p;
    &ring[start..start + p]
}
