//! The U-model internal-model-control (IMC) adaptive controller (Figs. 2–3).
//!
//! At sample k, with measurement y_k and reference r_k:
//!
//! ```text
//! E_k   = y_k − ŷ_{k|k−H}                       model mismatch (Eq. 19), per row ρ with H_ρ
//! θ     ← nLMS update from (Φ_{k−H}, y_k)        Eqs. 15–16
//! x_k   = F(r_k − E_k)                          IMC filter, the target for ŷ_{k+H}
//! u_k   = G⁻¹(x_k)                              Newton–Raphson on the frozen model (Eq. 17)
//! ```
//!
//! with G(u) = c_k + Σ_j B_j u^{∘j} the U-model's prediction of y_{k+H} and u_k limited. With a
//! perfect model the loop gives y = F r delayed by H, and a constant output disturbance is
//! removed by the mismatch feedback (Eq. 2). H = 1, F = identity, RBF-only free response,
//! θ = 0.1 and μ̄ = 0.3 is the paper's bare structure ([`UModelSettings::paper`]); why H > 1
//! and the filter: docs/DESIGN.md §§3 and 7.

use alloc::string::String;
use alloc::vec;
use alloc::vec::Vec;

use num_traits::Float;
use serde::{Deserialize, Serialize};
use umv_ident::{Adaptation, OnlineLearner, UModel, UModelConfig};
use umv_inverse::{InverseError, Limits, PolynomialModel, Solver, SolverSettings};

use crate::controller::{Controller, Diagnostics, check_len};
use crate::gate::{GateSettings, InnovationGate, Verdict};
use crate::validate::{non_negative, positive};
use crate::{CommandLimits, ControlError, MAX_CHANNELS};

/// An IMC filter state beyond this many output scales from zero counts as overflowing and
/// is re-initialised from the measurement (no vehicle output is a million scales out).
const STATE_BOUND_SCALED: f64 = 1e6;

/// The IMC filter F between the corrected reference r − E and the model's target.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum ImcFilter {
    /// F = 1: the paper's bare structure.
    #[default]
    Identity,
    /// A unit-gain first-order low-pass per channel, x_k = a x_{k−1} + (1 − a) v_k with
    /// a = exp(−h/τ); τ = 0 is the identity for that channel. The state starts at the first
    /// measurement, so a reference step is approached smoothly from where the vehicle is.
    FirstOrder {
        /// Time constant τ ≥ 0 of each output channel, s.
        time_constants_s: Vec<f64>,
    },
}

/// Everything that defines a U-model IMC controller but the sample period (which is the
/// loop's, as for every controller); plain data, so scenario files carry it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct UModelSettings {
    /// The model's structure (outputs = tracked channels, inputs = commands).
    pub model: UModelConfig,
    /// The nLMS learning-rate rule and robust options.
    #[serde(default)]
    pub adaptation: Adaptation,
    /// Whether the model adapts online (`false`: frozen at its initial parameters).
    #[serde(default = "default_true")]
    pub adaptive: bool,
    /// The IMC filter F.
    #[serde(default)]
    pub filter: ImcFilter,
    /// Settings of the Newton–Raphson inverse.
    #[serde(default)]
    pub solver: SolverSettings,
    /// The innovation gate on the mismatch E_k, in scaled output units.
    #[serde(default)]
    pub gate: GateSettings,
}

fn default_true() -> bool {
    true
}

impl UModelSettings {
    /// The paper's structure (Section IV-D.3): H = 1, N = 3, K = 5 RBF neurons, θ = 0.1, nLMS
    /// μ̄ = 0.3, no IMC filter.
    pub fn paper(model: UModelConfig) -> Self {
        Self {
            model,
            adaptation: Adaptation::paper(),
            adaptive: true,
            filter: ImcFilter::Identity,
            solver: SolverSettings::default(),
            gate: GateSettings::default(),
        }
    }

    /// Checks the model, the adaptation, the solver, the gate and the filter (one time
    /// constant ≥ 0 per output).
    ///
    /// # Errors
    ///
    /// As [`UModelController::new`], but for the dimensions of the command limits.
    pub fn validate(&self) -> Result<(), ControlError> {
        self.model.validate()?;
        self.adaptation.validate()?;
        self.solver.validate()?;
        self.gate.validate()?;
        // The filter's checks do not depend on the sample period.
        filter_poles(&self.filter, self.model.outputs, 1.0).map(drop)
    }
}

/// The U-model IMC controller. Builds once, then steps without allocating.
#[derive(Debug, Clone)]
pub struct UModelController {
    name: String,
    settings: UModelSettings,
    learner: OnlineLearner,
    /// θ at construction (or after [`UModelController::set_initial_parameters`]).
    initial_parameters: Vec<f64>,
    solver: Solver,
    polynomial: PolynomialModel,
    /// Whether `polynomial` holds the input coefficients of the current θ. They change
    /// only when the learner updates θ or θ is set or reset, so a frozen model's are
    /// loaded once, and each sample loads only the free response.
    coefficients_loaded: bool,
    limits: CommandLimits,
    /// The command limits in the model's scaled input units.
    scaled_limits: Limits,
    /// Filter pole a per channel (0 = identity).
    filter_pole: [f64; MAX_CHANNELS],
    filter_state: [f64; MAX_CHANNELS],
    filter_started: bool,
    /// y_{k−1}, to recognise a frozen sensor (valid when `measurement_seen`).
    previous_measurement: [f64; MAX_CHANNELS],
    measurement_seen: bool,
    gate: InnovationGate,
    /// Samples left before learning resumes after a re-centring (0: not suspended).
    learning_suspended: usize,
    last_command: Vec<f64>,
    candidate: Vec<f64>,
    diagnostics: Diagnostics,
}

impl UModelController {
    /// A controller with the given settings, sample period h (s) and command limits (one per
    /// model input).
    ///
    /// # Errors
    ///
    /// [`ControlError::Model`] for an invalid model or adaptation setting,
    /// [`ControlError::Inverse`] for invalid solver settings, [`ControlError::OutOfRange`]
    /// with the value for a sample period, filter time constant or gate setting out of
    /// range, and [`ControlError::Dimension`] when the limits or filter do not match the
    /// model's dimensions.
    pub fn new(
        settings: UModelSettings,
        sample_period_s: f64,
        limits: CommandLimits,
    ) -> Result<Self, ControlError> {
        let h = sample_period_s;
        positive("sample_period_s", h)?;
        let model = UModel::new(settings.model.clone())?;
        let (r, n) = (model.outputs(), model.inputs());
        if limits.len() != n {
            return Err(ControlError::Dimension {
                what: "command limits (one per model input)",
                expected: n,
                got: limits.len(),
            });
        }
        let filter_pole = filter_poles(&settings.filter, r, h)?;
        let scaled_limits = scale_limits(&limits, model.input_scale())?;
        let polynomial = PolynomialModel::new(r, n, model.layout().degree)?;
        let solver = Solver::new(settings.solver)?;
        let gate = InnovationGate::new(settings.gate, r)?;
        let initial_parameters = model.parameters().to_vec();
        let mut learner = OnlineLearner::new(model, settings.adaptation)?;
        learner.set_adapting(settings.adaptive);
        let mut last_command = vec![0.0; n];
        limits.zero_command(&mut last_command);
        Ok(Self {
            name: String::from("u-model"),
            candidate: last_command.clone(),
            last_command,
            settings,
            learner,
            initial_parameters,
            solver,
            polynomial,
            coefficients_loaded: false,
            limits,
            scaled_limits,
            filter_pole,
            filter_state: [0.0; MAX_CHANNELS],
            filter_started: false,
            previous_measurement: [0.0; MAX_CHANNELS],
            measurement_seen: false,
            gate,
            learning_suspended: 0,
            diagnostics: Diagnostics::default(),
        })
    }

    /// Renames the controller in reports (e.g. `"u-model-paper"`).
    #[must_use]
    pub fn with_name(mut self, name: impl Into<String>) -> Self {
        self.name = name.into();
        self
    }

    /// The settings it was built with.
    pub fn settings(&self) -> &UModelSettings {
        &self.settings
    }

    /// The online model.
    pub fn learner(&self) -> &OnlineLearner {
        &self.learner
    }

    /// The command limits.
    pub fn limits(&self) -> &CommandLimits {
        &self.limits
    }

    /// The innovation gate on the mismatch.
    pub fn gate(&self) -> &InnovationGate {
        &self.gate
    }

    /// Starts from given parameters (e.g. a batch fit of an excitation run,
    /// `umv_ident::fit_batch`) instead of the configured initial value; [`Controller::reset`]
    /// returns to them, and leakage and projection are anchored on them.
    ///
    /// # Errors
    ///
    /// [`ControlError::Model`] for a wrong length or non-finite entries; nothing changes
    /// then.
    pub fn set_initial_parameters(&mut self, theta: &[f64]) -> Result<(), ControlError> {
        self.learner.set_parameters(theta)?;
        self.coefficients_loaded = false;
        self.initial_parameters.copy_from_slice(theta);
        Ok(())
    }

    /// Advances the filter and returns the target of channel `i` for corrected reference `v`.
    /// A state that is not finite or beyond [`STATE_BOUND_SCALED`] output scales is
    /// re-initialised from the measurement `y`.
    fn filter(&mut self, i: usize, v: f64, y: f64, output_scale: f64) -> f64 {
        let a = self.filter_pole[i];
        let mut x = a * self.filter_state[i] + (1.0 - a) * v;
        if !x.is_finite() || Float::abs(x / output_scale) > STATE_BOUND_SCALED {
            x = y;
        }
        self.filter_state[i] = x;
        x
    }

    /// Judges y_k by its mismatch against the model's prediction, in scaled output units.
    fn judge(&mut self, measurement: &[f64]) -> Verdict {
        let predicted = self.learner.next_prediction();
        let scales = self.learner.model().output_scale();
        let innovations: [Option<f64>; MAX_CHANNELS] = core::array::from_fn(|i| {
            let (prediction, (&y, &scale)) =
                (predicted[i]?, measurement.iter().zip(scales).nth(i)?);
            Some((y - prediction) / scale)
        });
        self.gate.judge(&innovations[..measurement.len()])
    }

    /// Loads the frozen model's polynomial in u_k into the inverse's model, row by row: row
    /// ρ's constant is the free response c_ρ and its coefficients are the input part
    /// [B_{1,ρ} | … | B_{N,ρ}] of θ_ρ (Eq. 12); only the constants when the coefficients
    /// loaded before are still θ's.
    fn load_polynomial(&mut self) -> Result<(), InverseError> {
        let free_response = self.learner.free_response_scaled();
        if self.coefficients_loaded {
            debug_assert!(
                self.loaded_coefficients_are_thetas(),
                "the inverse's B_j are not θ's"
            );
            let constant = umv_inverse::Vector::from_fn(|row, _| {
                free_response.get(row).copied().unwrap_or(0.0)
            });
            return self.polynomial.set_constant(&constant);
        }
        let model = self.learner.model();
        let free = model.layout().free_len();
        for (row, &c) in free_response.iter().enumerate() {
            let coefficients = model.row_parameters(row).get(free..).unwrap_or(&[]);
            self.polynomial.set_row(row, c, coefficients)?;
        }
        self.coefficients_loaded = true;
        Ok(())
    }

    /// Whether the inverse's coefficients B_j are, bit for bit, the input part of θ (what
    /// `coefficients_loaded` claims; checked in debug builds, so every test of an adapting
    /// controller checks it at every sample).
    fn loaded_coefficients_are_thetas(&self) -> bool {
        let model = self.learner.model();
        let layout = model.layout();
        (1..=layout.degree).all(|power| {
            self.polynomial.coefficient(power).is_some_and(|b| {
                (0..layout.outputs).all(|row| {
                    (0..layout.inputs).all(|input| {
                        b[(row, input)].to_bits()
                            == model.input_coefficient(power, row, input).to_bits()
                    })
                })
            })
        })
    }

    /// Solves G(u) = x from the warm start (the previous command, as the paper; the centre of
    /// the limits for a wide model, see [`Controller::step`]). When that stops above the
    /// residual tolerance (the target is out of reach, or the warm start sits on a flat part
    /// or a local extremum of the polynomial, where Newton stalls), it solves again from the
    /// centre of the limits, unless it started there, and keeps the better of the two. Both
    /// solves together take at most the settings' `sample_budget` steps: the restart gets
    /// what the first left. A model linear in u (N = 1) is not restarted once its solve has
    /// converged: ½‖G(u) − x‖² is then a convex quadratic on a convex box, so every
    /// converged stop is at its minimum, and a restart could only find the same value again
    /// (where B_1 is singular, possibly at another minimiser, which the rule below took
    /// whenever round-off made its residual the smaller: the command jumped between
    /// equally good solutions). Also returns whether the budget ran out.
    fn invert(
        &self,
        target: &umv_inverse::Vector,
        warm_start: &umv_inverse::Vector,
    ) -> Result<(umv_inverse::Vector, umv_inverse::SolveReport, bool), InverseError> {
        let settings = self.solver.settings();
        let budget = settings.sample_budget;
        let first = self.solver.solve_within(
            &self.polynomial,
            target,
            warm_start,
            &self.scaled_limits,
            budget,
        )?;
        let convex = self.polynomial.degree() == 1;
        if first.1.residual_norm <= settings.residual_tolerance || (convex && first.1.converged) {
            return Ok((first.0, first.1, false));
        }
        let left = budget.saturating_sub(first.1.iterations);
        let mut centre = umv_inverse::Vector::zeros();
        self.scaled_limits.project(&mut centre);
        if left == 0 || *warm_start == centre {
            return Ok((first.0, first.1, left == 0 && !first.1.converged));
        }
        let second = self.solver.solve_within(
            &self.polynomial,
            target,
            &centre,
            &self.scaled_limits,
            left,
        )?;
        let iterations = first.1.iterations + second.1.iterations;
        let exhausted = iterations >= budget && !second.1.converged;
        let (u, report) = if second.1.residual_norm < first.1.residual_norm {
            second
        } else {
            first
        };
        Ok((
            u,
            umv_inverse::SolveReport {
                iterations,
                ..report
            },
            exhausted,
        ))
    }

    /// Holds the last safe command (a non-finite measurement or reference, or a gated
    /// measurement: `measurement_usable = false` lets the learner treat it as missing).
    fn hold(&mut self, measurement_usable: bool, command: &mut [f64]) {
        if !measurement_usable {
            self.learner.observe_missing();
        }
        // The held command is what the plant receives, so it is what Φ_k must carry.
        let _committed = self.learner.commit(&self.last_command);
        command.copy_from_slice(&self.last_command);
    }

    /// Admits y_k past the innovation gate (a stale measurement, one that repeats the
    /// previous one exactly, is not judged), restarting the signals after a re-centring and
    /// suspending learning while the gate warms up again. `None` for a gated sample (held
    /// like a missing one), else whether y_k is stale.
    fn admit(&mut self, measurement: &[f64]) -> Option<bool> {
        let stale =
            self.measurement_seen && *measurement == self.previous_measurement[..measurement.len()];
        // A gated sample is held like a missing one: it reaches neither the model nor the
        // mismatch. A stale one is not judged (a frozen sensor's mismatch drifts; it is not
        // learned from anyway).
        let verdict = if stale {
            Verdict::Accepted
        } else {
            self.judge(measurement)
        };
        self.diagnostics.rejected_samples = self.gate.rejected();
        self.diagnostics.flags.gate_recentred = verdict == Verdict::Recentred;
        if !verdict.passes() {
            self.diagnostics.flags.gated = true;
            return None;
        }
        if verdict == Verdict::Recentred {
            // The measurement jumped and stayed: nothing built on the samples before the
            // jump (the output history, the regressors, the filter state) describes the
            // new level. Restart from it as at the first sample, keeping θ.
            self.learner.clear_signals();
            self.filter_started = false;
            // Learn again only from pairs (Φ_{k−H}, y_k) whose regressor was formed after the
            // gate was judging again: H samples to refill the history (no prediction, so no
            // judgement, before), WARM_UP to warm the gate, H for the pair. Otherwise a
            // return of the jump in that time is learned from unjudged.
            let horizon = self.learner.model().max_horizon();
            self.learning_suspended = 2 * horizon + crate::gate::WARM_UP;
        }
        if self.settings.adaptive {
            self.learner.set_adapting(self.learning_suspended == 0);
        }
        self.learning_suspended = self.learning_suspended.saturating_sub(1);
        self.previous_measurement[..measurement.len()].copy_from_slice(measurement);
        self.measurement_seen = true;
        self.diagnostics.flags.stale_input = stale;
        Some(stale)
    }

    /// Hands y_k to the learner (which learns from the pair (Φ_{k−H}, y_k) unless y_k is
    /// stale) and returns the mismatch E_k = y_k − ŷ_{k|k−H} per row (0 where no prediction
    /// is due yet or it overflows), with the learner's diagnostics.
    fn observe(&mut self, measurement: &[f64], stale: bool) -> [f64; MAX_CHANNELS] {
        let r = measurement.len();
        // Learn from y_k and form the free response of Φ_k. An update that would make the
        // parameters non-finite is refused inside the learner (they stay as they were). A
        // measurement that repeats the previous one exactly is taken as a frozen sensor: it
        // drives the loop, but the model learns neither from it nor from regressors built on
        // it.
        let observed = if stale {
            self.learner.observe_stale(measurement)
        } else {
            self.learner.observe(measurement)
        };
        let mut mismatch = [0.0; MAX_CHANNELS];
        if let Ok(observation) = &observed {
            for (i, prediction) in observation.prediction[..r].iter().enumerate() {
                if let Some(prediction) = prediction {
                    // An overflowing mismatch (only after a re-centring) is no correction.
                    mismatch[i] = measurement[i] - prediction;
                    if !mismatch[i].is_finite() {
                        mismatch[i] = 0.0;
                    }
                    self.diagnostics.model_output[i] = *prediction;
                }
            }
            if let Some(update) = &observation.update {
                self.diagnostics.flags.adapted = update.updated[..r].iter().any(|&u| u);
                self.coefficients_loaded &= !self.diagnostics.flags.adapted;
                for i in 0..r {
                    self.diagnostics.learning_rate[i] = update.step[i];
                    self.diagnostics.regressor_norm_sq[i] = update.regressor_norm_sq[i];
                }
                self.diagnostics.flags.learning_rate_bound_violated = !update.all_within_bound();
            }
        }
        mismatch
    }

    /// Inverts the frozen polynomial for `target` from `warm_start` (the last command where
    /// the inverse fails), limits the result into `command` and completes Φ_k with it.
    fn solve_into(
        &mut self,
        target: &umv_inverse::Vector,
        warm_start: &umv_inverse::Vector,
        command: &mut [f64],
    ) {
        let solved = self
            .load_polynomial()
            .and_then(|()| self.invert(target, warm_start));
        match solved {
            Ok((u_scaled, report, exhausted)) => {
                let input_scale = self.learner.model().input_scale();
                for (i, out) in self.candidate.iter_mut().enumerate() {
                    *out = u_scaled[i] * input_scale[i];
                }
                self.diagnostics.solver_iterations = report.iterations;
                self.diagnostics.solver_residual = report.residual_norm;
                self.diagnostics.flags.inverse_budget_exhausted = exhausted;
            }
            Err(_) => {
                self.candidate.copy_from_slice(&self.last_command);
                self.diagnostics.flags.inverse_fallback = true;
            }
        }
        let clipped = self
            .limits
            .apply(&self.candidate, &self.last_command, command);
        self.diagnostics.flags.saturated = clipped;
        self.last_command.copy_from_slice(command);
        // The applied command completes Φ_k; it is finite and inside the limits.
        let _committed = self.learner.commit(command);
    }
}

impl Controller for UModelController {
    fn name(&self) -> &str {
        &self.name
    }

    fn reference_dim(&self) -> usize {
        self.learner.model().outputs()
    }

    fn measurement_dim(&self) -> usize {
        self.learner.model().outputs()
    }

    fn command_dim(&self) -> usize {
        self.learner.model().inputs()
    }

    fn step(
        &mut self,
        reference: &[f64],
        measurement: &[f64],
        command: &mut [f64],
    ) -> Result<(), ControlError> {
        let (r, n) = (self.reference_dim(), self.command_dim());
        check_len("reference", reference, r)?;
        check_len("measurement", measurement, r)?;
        check_len("command", command, n)?;
        self.diagnostics = Diagnostics {
            channels: r,
            ..Diagnostics::default()
        };

        let measurement_finite = measurement.iter().all(|v| v.is_finite());
        if !measurement_finite {
            self.diagnostics.flags.non_finite_input = true;
            self.hold(false, command);
            return Ok(());
        }
        let Some(stale) = self.admit(measurement) else {
            self.hold(false, command);
            return Ok(());
        };
        let mismatch = self.observe(measurement, stale);
        if !reference.iter().all(|v| v.is_finite()) {
            self.diagnostics.flags.non_finite_input = true;
            self.hold(true, command);
            return Ok(());
        }

        if !self.filter_started {
            self.filter_state[..r].copy_from_slice(measurement);
            self.filter_started = true;
        }
        let model = self.learner.model();
        let mut target = umv_inverse::Vector::zeros();
        let mut warm_start = umv_inverse::Vector::zeros();
        if n > r {
            // A wide model (more commands than outputs, e.g. thruster forces to a position)
            // has a null space that the minimum-norm steps never move along: from the
            // previous command, whatever it held there (put there by the limits) would stay
            // from sample to sample. From the centre of the limits the steps give the
            // minimum-norm command, with every limit inside the solve (docs/DESIGN.md §6.1).
            self.scaled_limits.project(&mut warm_start);
        } else {
            for (i, (&u, &scale)) in self
                .last_command
                .iter()
                .zip(model.input_scale())
                .enumerate()
            {
                warm_start[i] = u / scale;
            }
        }
        let output_scale: [f64; MAX_CHANNELS] =
            core::array::from_fn(|i| model.output_scale().get(i).copied().unwrap_or(1.0));
        for i in 0..r {
            let v = reference[i] - mismatch[i];
            let x = self.filter(i, v, measurement[i], output_scale[i]);
            target[i] = x / output_scale[i];
        }

        self.solve_into(&target, &warm_start, command);
        Ok(())
    }

    fn reset(&mut self) {
        self.learner.clear_signals();
        // The initial parameters were validated when they were set.
        let _restored = self.learner.set_parameters(&self.initial_parameters);
        self.coefficients_loaded = false;
        self.limits.zero_command(&mut self.last_command);
        self.filter_started = false;
        self.filter_state = [0.0; MAX_CHANNELS];
        self.measurement_seen = false;
        self.gate.reset();
        self.learning_suspended = 0;
        self.learner.set_adapting(self.settings.adaptive);
        self.diagnostics = Diagnostics::default();
    }

    fn diagnostics(&self) -> Option<&Diagnostics> {
        Some(&self.diagnostics)
    }
}

/// Filter poles a = exp(−h/τ) per channel.
fn filter_poles(
    filter: &ImcFilter,
    channels: usize,
    sample_period_s: f64,
) -> Result<[f64; MAX_CHANNELS], ControlError> {
    let mut poles = [0.0; MAX_CHANNELS];
    if let ImcFilter::FirstOrder { time_constants_s } = filter {
        if time_constants_s.len() != channels {
            return Err(ControlError::Dimension {
                what: "filter.time_constants_s (one per output)",
                expected: channels,
                got: time_constants_s.len(),
            });
        }
        for (pole, &tau) in poles.iter_mut().zip(time_constants_s) {
            non_negative("filter.time_constants_s", tau)?;
            *pole = if tau > 0.0 {
                Float::exp(-sample_period_s / tau)
            } else {
                0.0
            };
        }
    }
    Ok(poles)
}

/// The command limits divided by the model's input scales.
fn scale_limits(limits: &CommandLimits, input_scale: &[f64]) -> Result<Limits, ControlError> {
    let n = limits.len();
    let mut lower = [0.0; MAX_CHANNELS];
    let mut upper = [0.0; MAX_CHANNELS];
    // An unlimited bound divided by a small scale overflows: it stays the largest finite.
    for i in 0..n {
        lower[i] = (limits.lower()[i] / input_scale[i]).max(f64::MIN);
        upper[i] = (limits.upper()[i] / input_scale[i]).min(f64::MAX);
    }
    Ok(Limits::new(&lower[..n], &upper[..n])?)
}

#[cfg(test)]
mod tests {
    use super::*;
    use umv_ident::RbfConfig;

    /// The debug check behind `coefficients_loaded` can fail: after θ changes behind the
    /// controller's back (the learner's parameters set directly, the flag left as it was),
    /// the loaded B_j are no longer θ's.
    #[test]
    fn the_coefficient_check_sees_a_theta_that_moved() {
        let settings = UModelSettings::paper(UModelConfig::paper(2, 2, RbfConfig::paper_usv()));
        let limits = CommandLimits::new(vec![-1.0; 2], vec![1.0; 2]).expect("valid");
        let mut controller = UModelController::new(settings, 0.1, limits).expect("valid");
        let mut command = [0.0; 2];
        controller
            .step(&[0.5, 0.5], &[0.0, 0.0], &mut command)
            .expect("steps");
        assert!(controller.coefficients_loaded);
        assert!(controller.loaded_coefficients_are_thetas());
        let mut theta = controller.learner().model().parameters().to_vec();
        let last = theta.len() - 1;
        theta[last] += 1.0;
        controller.learner.set_parameters(&theta).expect("finite");
        assert!(!controller.loaded_coefficients_are_thetas());
    }
}
