//! Every controller of a scenario on the same plant, reference and events.

use rayon::prelude::*;

use crate::SimError;
use crate::harness::{RunOptions, observe};
use crate::metrics::{Scorer, Scores};
use crate::record::Record;
use umv_scenario::{ControllerSpec, Scenario};

/// One controller's recorded run and its metrics.
#[derive(Debug, Clone)]
pub struct RunResult {
    /// The controller's name.
    pub controller: String,
    /// The recorded signals.
    pub record: Record,
    /// The run's metrics.
    pub scores: Scores,
}

/// The runs of every controller of a scenario.
#[derive(Debug, Clone)]
pub struct Comparison {
    /// The runs, in the scenario's controller order.
    pub runs: Vec<RunResult>,
}

/// Runs one controller, recording every sample, and scores it.
///
/// # Errors
///
/// As [`crate::simulate`].
pub fn run_one(
    scenario: &Scenario,
    name: &str,
    options: &RunOptions,
) -> Result<RunResult, SimError> {
    let spec = scenario.controller(name)?;
    let mut watch = (Record::default(), Scorer::for_scenario(scenario));
    observe(scenario, spec, options, &mut watch)?;
    let (record, scorer) = watch;
    Ok(RunResult {
        controller: name.to_string(),
        record,
        scores: scorer.finish(),
    })
}

/// Runs one controller and scores it without keeping its time series: memory independent
/// of the run's length (what tuning, sweeps and checks use).
///
/// # Errors
///
/// As [`crate::simulate`].
pub fn score(
    scenario: &Scenario,
    spec: &ControllerSpec,
    options: &RunOptions,
) -> Result<Scores, SimError> {
    let mut scorer = Scorer::for_scenario(scenario);
    observe(scenario, spec, options, &mut scorer)?;
    Ok(scorer.finish())
}

/// The metrics of a recorded run (its record replayed through a [`Scorer`]).
pub fn evaluate(scenario: &Scenario, name: &str, record: Record) -> RunResult {
    let mut scorer = Scorer::for_scenario(scenario);
    record.replay(&mut scorer);
    RunResult {
        controller: name.to_string(),
        record,
        scores: scorer.finish(),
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
