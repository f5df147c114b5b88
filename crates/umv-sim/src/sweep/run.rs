//! Running a sweep: every selected controller, run after run, on its drawn plant and
//! fault; one [`RunRow`] per run and controller.

use rayon::prelude::*;
use umv_scenario::{
    CommandInterface, ControllerSpec, NO_FAULT, Scenario, ScenarioError, SweepSpec,
};

use super::draw::{Draw, draw, parameter_names};
use super::shard::Shard;
use crate::SimError;
use crate::controllers::{self, BoxedController};
use crate::harness::{RunOptions, run_loop};
use crate::metrics::Scorer;
use crate::observer::{Observer, Progress, RunShape, Sample};
use crate::record::Record;
use crate::reference::Reference;
use crate::vehicle::Vehicle;

/// What to sweep.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SweepOptions {
    /// Runs in the whole sweep (N).
    pub runs: usize,
    /// The sweep seed S.
    pub seed: u64,
    /// The share of the runs this process computes.
    pub shard: Shard,
    /// The controllers (empty: the spec's list, or every controller of the scenario).
    pub controllers: Vec<String>,
    /// Whether every run's time series is handed to the record sink of [`run`] (for
    /// looking into a few runs, e.g. run i alone with `runs = i + 1` and shard i/(i + 1)).
    pub keep_records: bool,
}

/// One run of one controller: what the CSV holds per row.
#[derive(Debug, Clone, PartialEq)]
pub struct RunRow {
    /// The scenario's name.
    pub scenario: String,
    /// The sweep seed S.
    pub sweep_seed: u64,
    /// Runs per controller in the whole sweep N (of which a shard computes some).
    pub sweep_runs: usize,
    /// The run index i.
    pub run: usize,
    /// The run seed s_i.
    pub seed: u64,
    /// The controller.
    pub controller: String,
    /// The drawn parameters (the table's `parameter_names`).
    pub parameters: Vec<f64>,
    /// The fault's label, or [`NO_FAULT`].
    pub fault: String,
    /// Its start, s (NaN without a fault).
    pub fault_time_s: f64,
    /// The drawn event as JSON (empty without a fault).
    pub fault_event: String,
    /// The run completed and every recorded signal is finite.
    pub completed: bool,
    /// The success criterion held: completed and `bound_ratio` ≤ 1.
    pub success: bool,
    /// The largest ratio over the tracked channels of the checked error to its bound.
    pub bound_ratio: f64,
    /// The sum of every table cell of the scenario (+∞ unless completed).
    pub table_mse: f64,
    /// MSE per tracked channel over the whole run.
    pub channel_mse: Vec<f64>,
    /// Largest |r − y| per tracked channel over the whole run.
    pub max_abs_error: Vec<f64>,
    /// Largest |r − y| per tracked channel outside the settling allowances.
    pub checked_abs_error: Vec<f64>,
    /// Samples with a clipped command or a saturated actuator.
    pub saturated_samples: usize,
    /// The same, as time, s.
    pub saturation_time_s: f64,
    /// Samples at which the controller held its command over a non-finite input.
    pub held_samples: usize,
    /// Why the run failed, if it did.
    pub failure: String,
}

/// Receives each run's row and time series as the run finishes (from any thread), when
/// [`SweepOptions::keep_records`] is set; an error stops the sweep.
pub type RecordSink<'a> = dyn Fn(&RunRow, &Record) -> Result<(), String> + Sync + 'a;

/// The rows of a sweep (or of a shard, or of merged shards) with their column names.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepTable {
    /// Names of the drawn parameters.
    pub parameter_names: Vec<String>,
    /// Names of the tracked channels, with units (e.g. `x_m`).
    pub channel_names: Vec<String>,
    /// The rows, by run index, then in the order of the controllers.
    pub rows: Vec<RunRow>,
}

impl SweepTable {
    /// The controllers, in the order of their first row.
    pub fn controllers(&self) -> Vec<&str> {
        let mut names: Vec<&str> = Vec::new();
        for row in &self.rows {
            if !names.contains(&row.controller.as_str()) {
                names.push(&row.controller);
            }
        }
        names
    }

    /// Runs per controller (the largest run index plus one).
    pub fn runs(&self) -> usize {
        self.rows.iter().map(|r| r.run).max().map_or(0, |r| r + 1)
    }
}

/// Largest |r − y| per tracked channel over the samples outside the settling allowances
/// (an [`Observer`], so that a sweep keeps no time series): a sample at t is checked when
/// t − s ≥ `allowance_s` for the latest s ≤ t among 0 and the reference's step times (of
/// every channel). NaN errors count as +∞.
#[derive(Debug, Clone)]
pub struct CheckedError {
    steps: Vec<f64>,
    allowance_s: f64,
    latest: usize,
    worst: Vec<f64>,
}

impl CheckedError {
    /// Checks against the steps of `reference`, `allowance_s` after each.
    pub fn new(reference: &Reference, allowance_s: f64) -> Self {
        let mut steps: Vec<f64> = (0..reference.channels())
            .flat_map(|channel| reference.step_times(channel).iter().copied())
            .chain([0.0])
            .collect();
        steps.sort_by(f64::total_cmp);
        Self {
            steps,
            allowance_s,
            latest: 0,
            worst: Vec::new(),
        }
    }

    /// The largest checked |r − y| per tracked channel of the run observed.
    pub fn worst(&self) -> &[f64] {
        &self.worst
    }
}

impl Observer for CheckedError {
    fn observe_start(&mut self, shape: &RunShape) {
        self.latest = 0;
        self.worst = vec![0.0; shape.tracked];
    }

    fn observe_sample(&mut self, sample: &Sample<'_>) {
        let t = sample.time_s;
        while self.latest + 1 < self.steps.len() && self.steps[self.latest + 1] <= t + 1e-9 {
            self.latest += 1;
        }
        if t - self.steps[self.latest] >= self.allowance_s - 1e-9 {
            for (channel, worst) in self.worst.iter_mut().enumerate() {
                let error = sample.reference[channel] - sample.output[channel];
                *worst = worst.max(if error.is_nan() {
                    f64::INFINITY
                } else {
                    error.abs()
                });
            }
        }
    }
}

/// A controller ready to be copied into every run.
enum Prototype<'a> {
    /// A U-model, built (and batch-fitted) once on the nominal plant.
    Umodel(Box<umv_control::UModelController>),
    /// A baseline, built per run (cheap, no fit).
    Spec(&'a ControllerSpec),
}

impl Prototype<'_> {
    fn instance(
        &self,
        scenario: &Scenario,
        nominal: &Vehicle,
    ) -> Result<BoxedController, SimError> {
        match self {
            Self::Umodel(controller) => Ok(Box::new(controller.as_ref().clone())),
            Self::Spec(spec) => controllers::build(scenario, spec, nominal, scenario.seed),
        }
    }
}

/// The controllers a sweep runs: `options.controllers`, else the spec's list, else every
/// controller of the scenario.
///
/// # Errors
///
/// [`umv_scenario::ScenarioError::UnknownController`] (as [`SimError::Scenario`]) for a name the scenario does not have.
pub fn selected_controllers<'a>(
    scenario: &'a Scenario,
    spec: &SweepSpec,
    options: &SweepOptions,
) -> Result<Vec<&'a ControllerSpec>, SimError> {
    let names = if options.controllers.is_empty() {
        &spec.controllers
    } else {
        &options.controllers
    };
    if names.is_empty() {
        return Ok(scenario.controllers.iter().collect());
    }
    let mut selected: Vec<&ControllerSpec> = Vec::with_capacity(names.len());
    for name in names {
        let spec = scenario.controller(name)?;
        if selected.iter().any(|s| s.name() == name) {
            return Err(SimError::Invalid {
                what: "sweep controllers".into(),
                reason: format!("`{name}` is named twice"),
            });
        }
        selected.push(spec);
    }
    Ok(selected)
}

/// The sweep spec of a scenario.
///
/// # Errors
///
/// [`SimError::Scenario`] when the scenario has no `[sweep]` table.
pub fn spec_of(scenario: &Scenario) -> Result<&SweepSpec, SimError> {
    scenario.sweep.as_ref().ok_or_else(|| {
        ScenarioError::invalid(
            &scenario.name,
            "sweep",
            "the scenario has no [sweep] table (see docs/ROBUSTNESS.md)",
        )
        .into()
    })
}

/// Runs this shard of the sweep on every core; tells `progress` after each run of each
/// controller, and `records` of each run's time series when `options.keep_records`. Rows
/// come back in run order, then in controller order.
///
/// # Errors
///
/// [`SimError::Observer`] when the record sink refuses a record, [`SimError::Scenario`]
/// without a `[sweep]` table, [`umv_scenario::ScenarioError::UnknownController`] (as [`SimError::Scenario`]),
/// and the errors of building a controller on the nominal plant. A run that fails (its
/// plant diverges or refuses a drawn value) is a row with `completed = false`, not an error.
pub fn run(
    scenario: &Scenario,
    options: &SweepOptions,
    progress: &dyn Progress,
    records: &RecordSink<'_>,
) -> Result<SweepTable, SimError> {
    let spec = spec_of(scenario)?;
    let selected = selected_controllers(scenario, spec, options)?;
    let nominal = Vehicle::new(&scenario.plant, None)?;
    let prototypes = selected
        .par_iter()
        .map(|spec| {
            let prototype = match spec {
                ControllerSpec::Umodel(umodel) => Prototype::Umodel(Box::new(
                    controllers::build_umodel(scenario, umodel, &nominal, scenario.seed)?,
                )),
                other => Prototype::Spec(other),
            };
            // Build once here so that a settings error stops the sweep before it starts.
            prototype.instance(scenario, &nominal)?;
            Ok((spec.name(), spec.commands(), prototype))
        })
        .collect::<Result<Vec<_>, SimError>>()?;
    let draws: Vec<Draw> = options
        .shard
        .runs(options.runs)
        .map(|run| draw(scenario, spec, options.seed, run))
        .collect();
    let items: Vec<(&Draw, &(&str, CommandInterface, Prototype))> = draws
        .iter()
        .flat_map(|draw| prototypes.iter().map(move |p| (draw, p)))
        .collect();
    let reference = Reference::new(&scenario.reference);
    let done = std::sync::atomic::AtomicUsize::new(0);
    let rows = items
        .par_iter()
        .map(|(draw, (name, commands, prototype))| {
            let controller = prototype.instance(scenario, &nominal)?;
            let (row, record) = run_draw(
                scenario,
                spec,
                &reference,
                (options.seed, options.runs),
                draw,
                (*name, *commands),
                (controller, options.keep_records),
            );
            if let Some(record) = &record {
                records(&row, record).map_err(|reason| SimError::Observer { reason })?;
            }
            let finished = done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
            progress.advance(finished, items.len(), None);
            Ok(row)
        })
        .collect::<Result<Vec<_>, SimError>>()?;
    Ok(SweepTable {
        parameter_names: parameter_names(spec),
        channel_names: nominal.signal_names()[..scenario.tracked()]
            .iter()
            .map(|s| (*s).to_string())
            .collect(),
        rows,
    })
}

/// One run of one controller under a draw: its row, scored as it runs, and its record
/// when `keep_record` (unless the run could not start or stopped with an error).
fn run_draw(
    scenario: &Scenario,
    spec: &SweepSpec,
    reference: &Reference,
    (sweep_seed, sweep_runs): (u64, usize),
    draw: &Draw,
    (name, commands): (&str, CommandInterface),
    (controller, keep_record): (BoxedController, bool),
) -> (RunRow, Option<Record>) {
    let tracked = scenario.tracked();
    let (fault, fault_time_s, fault_event) = match &draw.fault {
        Some((label, event)) => (
            label.clone(),
            event.time_s(),
            serde_json::to_string(event).unwrap_or_default(),
        ),
        None => (NO_FAULT.to_string(), f64::NAN, String::new()),
    };
    let mut row = RunRow {
        scenario: scenario.name.clone(),
        sweep_seed,
        sweep_runs,
        run: draw.run,
        seed: draw.seed,
        controller: name.to_string(),
        parameters: draw.parameters.clone(),
        fault,
        fault_time_s,
        fault_event,
        completed: false,
        success: false,
        bound_ratio: f64::INFINITY,
        table_mse: f64::INFINITY,
        channel_mse: vec![f64::NAN; tracked],
        max_abs_error: vec![f64::NAN; tracked],
        checked_abs_error: vec![f64::NAN; tracked],
        saturated_samples: 0,
        saturation_time_s: 0.0,
        held_samples: 0,
        failure: String::new(),
    };
    let options = RunOptions {
        uncertainty: None,
        extra_events: draw.fault.iter().map(|(_, e)| e.clone()).collect(),
        seed: Some(draw.seed),
        ..RunOptions::default()
    };
    let mut watch = (
        Scorer::for_scenario(scenario),
        CheckedError::new(reference, spec.success.settling_allowance_s),
    );
    let mut record = keep_record.then(Record::default);
    let ran = Vehicle::new(&draw.plant, draw.uncertainty.as_ref()).and_then(|vehicle| {
        let observer: &mut dyn Observer = match record.as_mut() {
            Some(record) => &mut (&mut watch, record),
            None => &mut watch,
        };
        run_loop(
            scenario,
            vehicle.with_commands(commands)?,
            controller,
            &options,
            draw.seed,
            observer,
        )
    });
    if let Err(err) = ran {
        row.failure = err.to_string();
        return (row, None);
    }
    let (scorer, checked) = watch;
    let scores = scorer.finish();
    let summary = &scores.summary;
    row.completed = summary.completed;
    row.table_mse = scores.objective();
    row.channel_mse = summary.channels.iter().map(|c| c.mse).collect();
    row.max_abs_error = summary.channels.iter().map(|c| c.max_abs_error).collect();
    // NaN-free: the checked errors count NaN as +∞, and the bounds are positive.
    row.bound_ratio = checked
        .worst()
        .iter()
        .zip(&spec.success.error_bound)
        .map(|(error, bound)| error / bound)
        .fold(0.0, f64::max);
    row.success = summary.completed && row.bound_ratio <= 1.0;
    row.checked_abs_error = checked.worst().to_vec();
    row.saturated_samples = summary.saturated_samples;
    row.saturation_time_s = summary.saturated_samples as f64 * scenario.sample_period_s;
    row.held_samples = summary.held_samples;
    row.failure = scores.failure.clone().unwrap_or_default();
    (row, record)
}
