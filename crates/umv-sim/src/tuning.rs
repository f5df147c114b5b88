//! The documented tuning procedure that gives every controller the same chance.
//!
//! **Objective**: the sum of every cell of the scenario's tables (the windowed MSE the paper
//! reports), on the nominal scenario and on the same scenario with every reference step's
//! direction alternated (5 → 10 m becomes 5 → 0 m), so that no gain can profit from the
//! scenario's fixed schedule, e.g. by drifting towards the next waypoint before it is
//! commanded; a run that fails or leaves a window empty scores +∞.
//!
//! **Effort budget**: where the scenario states one (`effort_budget`: a peak and optionally
//! an RMS bound per command channel over a whole run), the search minimises that objective
//! *subject to* the budget: a [`Score`] is the summed relative excess of the evaluated
//! runs' peak and RMS commands over their bounds, then the objective, compared in that order. A
//! controller that starts beyond the budget is first brought within it; within it, only
//! the MSE counts. In the paper's unlimited mode this makes the tuned comparison one at
//! equal effort instead of a gain race. A controller whose
//! initialisation draws an excitation run (a batch-fitted U-model) is scored on both
//! scenarios with each of [`EXCITATION_DRAWS`] seeds (the scenario's and the next ones), so
//! that its constants cannot profit from one particular draw either: tuned on the
//! scenario's seed alone, the ROV's U-model tracked in the unlimited mode for that seed
//! (summed MSE 1.29) and for none of the next nine (8.9·10⁶ to 10¹²⁹).
//!
//! **Search**: a deterministic coordinate pattern search in log space. Starting from the
//! controller's settings in the scenario, each free constant in turn is multiplied and then
//! divided by a factor (2 at first); the first trial that lowers the objective is kept. When
//! a full sweep over the constants improves nothing, the factor is square-rooted; the search
//! stops when the factor falls below 1.02 or the evaluation budget is spent. Constants that
//! are zero in the start (e.g. a PID's unused integral gain) stay zero. Once converged the
//! search restarts from its best point with the initial factor, as long as the last descent
//! improved anything, so that every controller spends the same budget unless a full descent
//! finds nothing to improve; the evaluations used are recorded with the result.
//!
//! **Free constants**: FLC — error, rate and output gains per channel (the form and the
//! rule table are the start's: an incremental channel's output gain is a rate, which the
//! search scales like any other gain); SMC — bandwidth γ,
//! switching gain K and boundary layer Φ per channel; PID — k_p, k_i, k_d per channel;
//! U-model — the IMC filter's time constant per channel, the horizon H_ρ per output row
//! (rounded to an integer) and the RBF width when the model has an RBF term. Every controller gets the
//! same budget ([`DEFAULT_BUDGET`] evaluations).

use rayon::prelude::*;

use crate::SimError;
use crate::harness::RunOptions;
use crate::observer::Progress;
use umv_control::ImcFilter;
use umv_ident::Horizon;
use umv_scenario::{ControllerSpec, Initialisation, Scenario, TuningRecord};

/// The evaluation budget every controller gets.
pub const DEFAULT_BUDGET: usize = 400;

/// How many excitation draws score a batch-initialised controller (see the module docs).
pub const EXCITATION_DRAWS: u64 = 3;

/// The factor the search starts with.
const INITIAL_FACTOR: f64 = 2.0;

/// The factor below which the search stops.
const FINAL_FACTOR: f64 = 1.02;

/// The time constant a U-model's IMC filter starts from when the scenario gives none, s.
const DEFAULT_FILTER_TIME_CONSTANT_S: f64 = 0.5;

/// What [`tune`] found.
#[derive(Debug, Clone)]
pub struct Tuned {
    /// The tuned controller, named `<start>-tuned`, with its [`TuningRecord`].
    pub spec: ControllerSpec,
    /// The score of the starting settings.
    pub start: Score,
    /// The score reached.
    pub best: Score,
}

/// The free constants of a controller, in search order.
fn constants(spec: &ControllerSpec) -> Vec<f64> {
    match spec {
        ControllerSpec::Fuzzy(spec) => spec
            .channels
            .iter()
            .flat_map(|c| [c.error_gain, c.rate_gain, c.output_gain])
            .collect(),
        ControllerSpec::SlidingMode(spec) => spec
            .channels
            .iter()
            .flat_map(|c| [c.bandwidth, c.switching_gain, c.boundary_layer])
            .collect(),
        ControllerSpec::Pid(spec) => spec
            .channels
            .iter()
            .flat_map(|c| [c.kp, c.ki, c.kd])
            .collect(),
        ControllerSpec::Umodel(spec) => {
            let settings = &spec.settings;
            let mut values = match &settings.filter {
                ImcFilter::FirstOrder { time_constants_s } => time_constants_s.clone(),
                ImcFilter::Identity => vec![DEFAULT_FILTER_TIME_CONSTANT_S; settings.model.outputs],
            };
            let model = &settings.model;
            values.extend((0..model.outputs).map(|row| model.horizon.of(row) as f64));
            if let Some(rbf) = &model.free_response.rbf {
                values.push(rbf.width_or_spacing());
            }
            values
        }
    }
}

/// `spec` with its free constants replaced by `values` (same order as [`constants`]).
fn with_constants(spec: &ControllerSpec, values: &[f64]) -> ControllerSpec {
    let mut spec = spec.clone();
    match &mut spec {
        ControllerSpec::Fuzzy(spec) => {
            for (c, v) in spec.channels.iter_mut().zip(values.chunks_exact(3)) {
                (c.error_gain, c.rate_gain, c.output_gain) = (v[0], v[1], v[2]);
            }
        }
        ControllerSpec::SlidingMode(spec) => {
            for (c, v) in spec.channels.iter_mut().zip(values.chunks_exact(3)) {
                (c.bandwidth, c.switching_gain, c.boundary_layer) = (v[0], v[1], v[2]);
            }
        }
        ControllerSpec::Pid(spec) => {
            for (c, v) in spec.channels.iter_mut().zip(values.chunks_exact(3)) {
                (c.kp, c.ki, c.kd) = (v[0], v[1], v[2]);
            }
        }
        ControllerSpec::Umodel(spec) => {
            let settings = &mut spec.settings;
            let channels = settings.model.outputs;
            settings.filter = ImcFilter::FirstOrder {
                time_constants_s: values[..channels].to_vec(),
            };
            settings.model.horizon = Horizon::PerRow(
                values[channels..2 * channels]
                    .iter()
                    .map(|h| (h.round() as usize).max(1))
                    .collect(),
            );
            if let (Some(rbf), Some(&width)) = (
                settings.model.free_response.rbf.as_mut(),
                values.get(2 * channels),
            ) {
                rbf.width = Some(width);
            }
        }
    }
    spec
}

/// What the search compares: how far the commands exceed the scenario's effort budget
/// (0 within it, and always 0 without a budget), then the objective.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Score {
    /// The summed relative excess over the budget of the evaluated runs
    /// ([`umv_scenario::EffortBudget::excess`]; 0 when every run is within it).
    pub excess: f64,
    /// The summed table MSE over the evaluated runs (+∞ for a failed run).
    pub objective: f64,
}

impl Score {
    /// The score of a controller that cannot be built or run.
    pub const FAILED: Score = Score {
        excess: f64::INFINITY,
        objective: f64::INFINITY,
    };

    /// Whether `self` is better than `other`: a smaller excess over the budget, or the same
    /// excess (in particular both within the budget) and a lower objective. The search thus
    /// first brings a controller within the budget, then minimises its MSE subject to it.
    pub fn better_than(&self, other: &Score) -> bool {
        if self.excess != other.excess {
            return self.excess < other.excess;
        }
        self.objective < other.objective
    }
}

/// The score of one controller: the summed table MSE on the scenario and on its
/// [`alternated`] twin, for each of [`EXCITATION_DRAWS`] seeds when its initialisation
/// draws an excitation run (once otherwise), and the largest excess of those runs' peak and
/// RMS commands over the scenario's effort budget.
///
/// # Errors
///
/// When the controller cannot be built (a run that fails scores +∞ instead).
pub fn score(scenario: &Scenario, spec: &ControllerSpec) -> Result<Score, SimError> {
    let draws = match spec {
        ControllerSpec::Umodel(spec)
            if matches!(spec.initialisation, Initialisation::Batch { .. }) =>
        {
            EXCITATION_DRAWS
        }
        _ => 1,
    };
    let twins = [scenario.clone(), alternated(scenario)];
    let mut total = Score {
        excess: 0.0,
        objective: 0.0,
    };
    for draw in 0..draws {
        for twin in &twins {
            let scenario = Scenario {
                seed: twin.seed.wrapping_add(draw),
                ..twin.clone()
            };
            let scores = crate::compare::score(&scenario, spec, &RunOptions::default())?;
            if let Some(budget) = &scenario.effort_budget {
                let (peak, rms): (Vec<f64>, Vec<f64>) = scores
                    .run_effort
                    .iter()
                    .map(|effort| (effort.peak, effort.rms))
                    .unzip();
                total.excess += budget.excess(&peak, &rms);
            }
            total.objective += scores.objective();
        }
    }
    Ok(total)
}

/// The scenario with the direction of every reference step after the first alternated:
/// values v₀, v₁, v₂, … become v₀, v₀ − (v₁ − v₀), v₀ − (v₁ − v₀) + (v₂ − v₁), ….
pub fn alternated(scenario: &Scenario) -> Scenario {
    let mut twin = scenario.clone();
    for channel in &mut twin.reference.channels {
        let original = channel.values.clone();
        for i in 1..original.len() {
            let step = original[i] - original[i - 1];
            let sign = if i % 2 == 1 { -1.0 } else { 1.0 };
            channel.values[i] = channel.values[i - 1] + sign * step;
        }
    }
    twin
}

/// Tunes controller `start` of the scenario with `budget` evaluations; `progress` is told
/// the evaluations used (of `budget`) and the best objective after every step of the
/// search.
///
/// # Errors
///
/// [`umv_scenario::ScenarioError::UnknownController`] (as [`SimError::Scenario`]), or a controller that cannot be built at its start.
pub fn tune(
    scenario: &Scenario,
    start: &str,
    budget: usize,
    progress: &dyn Progress,
) -> Result<Tuned, SimError> {
    let start_spec = scenario.controller(start)?.clone();
    let mut values = constants(&start_spec);
    let free: Vec<usize> = (0..values.len()).filter(|&i| values[i] > 0.0).collect();
    let score_of = |values: &[f64]| -> Score {
        score(scenario, &with_constants(&start_spec, values)).unwrap_or(Score::FAILED)
    };
    let start_score = score_of(&values);
    let mut best = start_score;
    let mut evaluations = 1;
    let mut factor = INITIAL_FACTOR;
    let mut improved_since_restart = false;
    progress.advance(evaluations, budget, Some(best.objective));
    while evaluations + 2 <= budget {
        let mut improved = false;
        for &i in &free {
            if evaluations + 2 > budget {
                break;
            }
            let trials: Vec<Vec<f64>> = [factor, 1.0 / factor]
                .iter()
                .map(|f| {
                    let mut trial = values.clone();
                    trial[i] *= f;
                    trial
                })
                .collect();
            let scores: Vec<Score> = trials.par_iter().map(|trial| score_of(trial)).collect();
            evaluations += 2;
            if let Some((trial, &found)) = trials
                .into_iter()
                .zip(&scores)
                .find(|(_, found)| found.better_than(&best))
            {
                values = trial;
                best = found;
                improved = true;
            }
            progress.advance(evaluations, budget, Some(best.objective));
        }
        improved_since_restart |= improved;
        if !improved {
            factor = factor.sqrt();
        }
        if factor < FINAL_FACTOR {
            // Converged at this scale: restart from the best point with the initial factor
            // while the last descent found anything, so that every controller can use the
            // same budget; a descent that found nothing would repeat itself.
            if !improved_since_restart || free.is_empty() {
                break;
            }
            factor = INITIAL_FACTOR;
            improved_since_restart = false;
        }
    }
    let record = TuningRecord {
        start: start.to_string(),
        evaluations,
        objective: best.objective,
        budget_excess: best.excess,
    };
    let spec = with_constants(&start_spec, &values).renamed(format!("{start}-tuned"), Some(record));
    Ok(Tuned {
        spec,
        start: start_score,
        best,
    })
}
