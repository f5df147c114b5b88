//! The integration-step check: every result must be a property of the controller and the
//! plant, not of the integrator. A comparison is rerun with every integration step halved
//! ([`RunOptions::integration_refinement`] = 2) and each table cell of each run is compared
//! with its first value:
//!
//! ```text
//! a cell passes when |a − b| ≤ 1e-9 or |a − b| ≤ 1e-3 · max(|a|, |b|)
//! ```
//!
//! (0.1 % relative, or 1e-9 absolute for cells near zero), and a run must end the same way
//! at both steps (complete, or fail at both).
//!
//! A run that moves can move for two reasons: its integration is not converged, or its
//! closed loop amplifies any perturbation (a high-gain switching loop, an adaptive loop
//! running away), so that no integrator could make its cells reproducible. The check tells
//! them apart by rerunning each run that moved at its own step with a sensor bias of
//! [`PERTURBATION`] on every tracked channel from t = 0: a run that this moves by at
//! least a third as much as halving the step did, or by at least [`CHAOTIC_CHANGE`]
//! whatever halving did, is **sensitive** (its cells are reproducible only to that change,
//! whatever the integrator: a chaotic run moves further the larger the perturbation, and an
//! integration error at a runaway's magnitudes is far larger than the bias); any other is
//! **integration dependent**, a defect of the plant's integration.

use rayon::prelude::*;

use crate::SimError;
use crate::compare::{Comparison, score};
use crate::harness::RunOptions;
use crate::metrics::Scores;
use umv_scenario::{EventSpec, Scenario};

/// Relative tolerance of a cell under a halved integration step.
pub const STEP_RELATIVE_TOLERANCE: f64 = 1e-3;

/// Absolute tolerance of a cell under a halved integration step.
pub const STEP_ABSOLUTE_TOLERANCE: f64 = 1e-9;

/// The sensor bias (in each tracked channel's unit) that probes a run's sensitivity.
pub const PERTURBATION: f64 = 1e-9;

/// A relative cell change under the [`PERTURBATION`] that makes a run sensitive whatever
/// halving the step did: 10 × [`STEP_RELATIVE_TOLERANCE`]. A run that a 1e-9 bias moves by
/// 1 % cannot have its cells reproduced to the tolerance by any integrator (e.g.
/// `u-model-paper` spinning the 3-DOF vessel at thousands of rad/s in `usv3_paper`, moved
/// 11 % by the bias and 58 % by the halved step); a run whose integration is merely
/// unconverged moves by about the bias.
pub const CHAOTIC_CHANGE: f64 = 0.01;

/// A run that moved under the halved step, and how far a [`PERTURBATION`] moves it.
#[derive(Debug, Clone, PartialEq)]
pub struct MovedRun {
    /// The controller's name.
    pub controller: String,
    /// Its largest relative cell change under the halved step.
    pub halved_change: f64,
    /// Its largest relative cell change under the perturbation, at the original step.
    pub perturbed_change: f64,
}

impl MovedRun {
    /// Whether the perturbation moves it at least a third as much as the halved step did,
    /// or by at least [`CHAOTIC_CHANGE`].
    #[must_use]
    pub fn sensitive(&self) -> bool {
        self.perturbed_change >= self.halved_change / 3.0 || self.perturbed_change >= CHAOTIC_CHANGE
    }
}

/// A scored run: the controller's name and its scores.
pub type ScoredRun = (String, Scores);

/// Where a cell is: controller, table, window and channel indices.
#[derive(Debug, Clone, PartialEq)]
pub struct CellAt {
    /// The controller's name.
    pub controller: String,
    /// Index of the table in the scenario.
    pub table: usize,
    /// Index of the window in the table.
    pub window: usize,
    /// Index of the channel in the table's channels.
    pub channel: usize,
}

/// The outcome of the integration-step check of one comparison.
#[derive(Debug, Clone, PartialEq)]
pub struct StepCheck {
    /// Cells compared.
    pub cells: usize,
    /// The largest relative change |a − b| / max(|a|, |b|) over the cells (0 when none),
    /// with where it was and the two values (at the step, at the halved step).
    pub largest: Option<(CellAt, f64, f64, f64)>,
    /// Cells outside both tolerances, with their two values.
    pub failures: Vec<(CellAt, f64, f64)>,
    /// Runs that completed at one step and failed at the other: (controller, failure at
    /// the step, failure at the halved step).
    pub outcome_changes: Vec<(String, Option<String>, Option<String>)>,
    /// Every run with a failed cell or a changed outcome, with its sensitivity.
    pub moved: Vec<MovedRun>,
}

impl StepCheck {
    /// Whether every cell and every run's outcome passed.
    #[must_use]
    pub fn passed(&self) -> bool {
        self.failures.is_empty() && self.outcome_changes.is_empty()
    }

    /// The runs that moved and are not sensitive: results that depend on the integrator.
    pub fn integration_dependent(&self) -> impl Iterator<Item = &MovedRun> {
        self.moved.iter().filter(|run| !run.sensitive())
    }

    /// The largest relative change (0 when no cell was compared).
    #[must_use]
    pub fn largest_relative_change(&self) -> f64 {
        self.largest
            .as_ref()
            .map_or(0.0, |(_, change, _, _)| *change)
    }
}

/// Whether two values of a cell agree within the tolerances (two equal infinities, or two
/// NaN, as for two runs that both left a window empty, also agree).
#[must_use]
pub fn cells_agree(a: f64, b: f64) -> bool {
    let difference = (a - b).abs();
    a == b
        || (a.is_nan() && b.is_nan())
        || difference <= STEP_ABSOLUTE_TOLERANCE
        || difference <= STEP_RELATIVE_TOLERANCE * a.abs().max(b.abs())
}

/// Compares `baseline` (the scenario's comparison at its own step, with `options`) with
/// the same comparison at half the integration step.
///
/// # Errors
///
/// As [`crate::compare()`].
pub fn check_integration_step(
    scenario: &Scenario,
    options: &RunOptions,
    baseline: &Comparison,
) -> Result<StepCheck, SimError> {
    let halved = RunOptions {
        integration_refinement: 2 * options.integration_refinement.max(1),
        ..options.clone()
    };
    let scored = |options: &RunOptions| {
        scenario
            .controllers
            .par_iter()
            .map(|spec| score(scenario, spec, options).map(|s| (spec.name().to_string(), s)))
            .collect::<Result<Vec<_>, SimError>>()
    };
    let baseline: Vec<ScoredRun> = baseline
        .runs
        .iter()
        .map(|run| (run.controller.clone(), run.scores.clone()))
        .collect();
    let refined = scored(&halved)?;
    let mut check = compare_cells(&baseline, &refined);
    let mut moved: Vec<&str> = check
        .failures
        .iter()
        .map(|(at, _, _)| at.controller.as_str())
        .chain(
            check
                .outcome_changes
                .iter()
                .map(|(name, _, _)| name.as_str()),
        )
        .collect();
    moved.sort_unstable();
    moved.dedup();
    let perturbed = RunOptions {
        extra_events: options
            .extra_events
            .iter()
            .cloned()
            .chain(
                (0..scenario.reference.channels.len()).map(|channel| EventSpec::SensorBias {
                    time_s: 0.0,
                    channel,
                    bias: PERTURBATION,
                }),
            )
            .collect(),
        ..options.clone()
    };
    let pairs: Vec<(&ScoredRun, &ScoredRun)> = baseline
        .iter()
        .zip(&refined)
        .filter(|((name, _), _)| moved.contains(&name.as_str()))
        .collect();
    check.moved = pairs
        .par_iter()
        .map(|(base, halved_run)| {
            let perturbed_run = (
                base.0.clone(),
                score(scenario, scenario.controller(&base.0)?, &perturbed)?,
            );
            let change = |other: &ScoredRun| {
                compare_cells(std::slice::from_ref(*base), std::slice::from_ref(other))
                    .largest_relative_change()
            };
            Ok(MovedRun {
                controller: base.0.clone(),
                halved_change: change(halved_run),
                perturbed_change: change(&perturbed_run),
            })
        })
        .collect::<Result<_, SimError>>()?;
    Ok(check)
}

/// The check of two sets of scored runs (controller, scores) of the same scenario, in the
/// same order (see [`check_integration_step`]).
#[must_use]
pub fn compare_cells(baseline: &[ScoredRun], refined: &[ScoredRun]) -> StepCheck {
    let mut check = StepCheck {
        cells: 0,
        largest: None,
        failures: Vec::new(),
        outcome_changes: Vec::new(),
        moved: Vec::new(),
    };
    for ((controller, a), (_, b)) in baseline.iter().zip(refined) {
        if a.failure.is_some() != b.failure.is_some() {
            check
                .outcome_changes
                .push((controller.clone(), a.failure.clone(), b.failure.clone()));
        }
        for (table, (cells_a, cells_b)) in a.tables.iter().zip(&b.tables).enumerate() {
            for (window, (row_a, row_b)) in cells_a.iter().zip(cells_b).enumerate() {
                for (channel, (&x, &y)) in row_a.iter().zip(row_b).enumerate() {
                    check.cells += 1;
                    let at = CellAt {
                        controller: controller.clone(),
                        table,
                        window,
                        channel,
                    };
                    let change = if x == y || (x.is_nan() && y.is_nan()) {
                        0.0
                    } else {
                        (x - y).abs() / x.abs().max(y.abs())
                    };
                    let larger = check
                        .largest
                        .as_ref()
                        .is_none_or(|(_, largest, _, _)| change > *largest || change.is_nan());
                    if larger {
                        check.largest = Some((at.clone(), change, x, y));
                    }
                    if !cells_agree(x, y) {
                        check.failures.push((at, x, y));
                    }
                }
            }
        }
    }
    check
}
