//! Every controller of a scenario on the same plant, reference and events.

use rayon::prelude::*;

use crate::SimError;
use crate::harness::{RunOptions, simulate};
use crate::metrics::{self, EffortCells, Reading, RunSummary};
use crate::record::Record;
use crate::reference::Reference;
use umv_scenario::{Cells, Scenario};

/// One controller's run and its metrics.
#[derive(Debug, Clone)]
pub struct RunResult {
    /// The controller's name.
    pub controller: String,
    /// The recorded signals.
    pub record: Record,
    /// Whole-run metrics.
    pub summary: RunSummary,
    /// The scenario's tables for this run: `[table][window][channel]` windowed MSE.
    pub tables: Vec<Cells>,
    /// The same cells read as the running MSE at each window's end ([`Reading::Running`]).
    pub running_tables: Vec<Cells>,
    /// The command effort in each table's windows: `[table][window][command]`.
    pub effort: Vec<EffortCells>,
}

impl RunResult {
    /// The tuning objective: the sum of every table cell (NaN-free runs only; a run that
    /// failed or left a window empty scores +∞).
    pub fn objective(&self) -> f64 {
        let total: f64 = self.tables.iter().flatten().flatten().sum();
        if total.is_finite() && self.summary.completed {
            total
        } else {
            f64::INFINITY
        }
    }

    /// The run's tables under `reading`.
    pub fn cells(&self, reading: Reading) -> &[Cells] {
        match reading {
            Reading::Windowed => &self.tables,
            Reading::Running => &self.running_tables,
        }
    }
}

/// The runs of every controller of a scenario.
#[derive(Debug, Clone)]
pub struct Comparison {
    /// The runs, in the scenario's controller order.
    pub runs: Vec<RunResult>,
}

/// Runs one controller and computes its metrics.
///
/// # Errors
///
/// As [`simulate`].
pub fn run_one(
    scenario: &Scenario,
    name: &str,
    options: &RunOptions,
) -> Result<RunResult, SimError> {
    let spec = scenario.controller(name)?;
    let record = simulate(scenario, spec, options)?;
    Ok(evaluate(scenario, name, record))
}

/// The metrics of a recorded run.
pub fn evaluate(scenario: &Scenario, name: &str, record: Record) -> RunResult {
    let reference = Reference::new(&scenario.reference);
    let summary = metrics::summarise(&record, &reference, scenario.sample_period_s);
    let tables_read = |reading| {
        scenario
            .tables
            .iter()
            .map(|table| metrics::table_mse(&record, table, reading))
            .collect()
    };
    let tables = tables_read(Reading::Windowed);
    let running_tables = tables_read(Reading::Running);
    let effort = scenario
        .tables
        .iter()
        .map(|table| metrics::table_effort(&record, table, scenario.sample_period_s))
        .collect();
    RunResult {
        controller: name.to_string(),
        record,
        summary,
        tables,
        running_tables,
        effort,
    }
}

/// Runs every controller of the scenario (in parallel, one per core).
///
/// # Errors
///
/// The first controller that cannot be built or run.
pub fn compare(scenario: &Scenario, options: &RunOptions) -> Result<Comparison, SimError> {
    let runs = scenario
        .controllers
        .par_iter()
        .map(|spec| run_one(scenario, spec.name(), options))
        .collect::<Result<Vec<_>, _>>()?;
    Ok(Comparison { runs })
}
