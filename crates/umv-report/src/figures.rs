//! Writing a reproduction (`umv reproduce`): per experiment a folder with one CSV per run
//! and the figures named after the paper's (Figs. 6–11), `summary.json` and `REPORT.md`.

use std::path::{Path, PathBuf};

use rayon::prelude::*;
use serde::Serialize;
use umv_scenario::{Cells, PlantSpec, TuningRecord};
use umv_sim::RunResult;
use umv_sim::metrics::{EffortCells, Reading, RunSummary};
use umv_sim::reproduction::{Experiment, Reproduction};

use crate::ReportError;
use crate::output::{json, record_csv, write_atomic};
use crate::plots;
use crate::report::report_markdown;

/// The figure of the energy study (Eq. 42 on a model with a known θ*), relative to the
/// results folder.
pub const ENERGY_FIGURE: &str = "energy/eq42.svg";

/// The JSON summary of a run.
#[derive(Debug, Serialize)]
struct RunJson<'a> {
    controller: &'a str,
    completed: bool,
    failure: Option<&'a str>,
    objective: f64,
    /// `[table][window][channel]` windowed MSE.
    tables: &'a [Cells],
    /// The same cells read as the running MSE at each window's end.
    running_tables: &'a [Cells],
    /// `[table][window][command]`: RMS, peak and ∫u² dt of each command channel.
    effort: &'a [EffortCells],
    /// The command channels' names, in the order of `effort`'s last index.
    commands: &'a [&'a str],
    summary: &'a RunSummary,
    tuning: Option<&'a TuningRecord>,
}

/// The JSON summary of an experiment.
#[derive(Debug, Serialize)]
struct ExperimentJson<'a> {
    scenario: &'a str,
    file: &'a str,
    description: &'a str,
    tables: Vec<TableJson<'a>>,
    runs: Vec<RunJson<'a>>,
}

#[derive(Debug, Serialize)]
struct TableJson<'a> {
    name: &'a str,
    channels: &'a [usize],
    windows_s: &'a [[f64; 2]],
    paper: &'a std::collections::BTreeMap<String, Cells>,
    floor: Option<&'a Cells>,
    /// The floor under the running reading.
    running_floor: Option<&'a Cells>,
}

/// Writes everything into `out`: per experiment a folder with one CSV per run and the
/// figures (when `plots`), plus `summary.json` and `REPORT.md` (the reproduction report) at
/// the top. Returns the files written.
///
/// # Errors
///
/// [`ReportError::Io`] or [`ReportError::Output`] naming the file.
pub fn write(
    reproduction: &Reproduction,
    out: &Path,
    with_plots: bool,
) -> Result<Vec<PathBuf>, ReportError> {
    let mut written = write_runs(reproduction, out, with_plots)?;
    let report = out.join("REPORT.md");
    write_atomic(&report, report_markdown(reproduction, "").as_bytes())?;
    written.push(report);
    Ok(written)
}

/// Writes per experiment a folder with one CSV per run and the figures (when `plots`), the
/// energy study's figure [`ENERGY_FIGURE`] (when `plots` and the reproduction has one), and
/// `summary.json` at the top of `out`. Returns the files written.
///
/// # Errors
///
/// [`ReportError::Io`] or [`ReportError::Output`] naming the file.
pub fn write_runs(
    reproduction: &Reproduction,
    out: &Path,
    with_plots: bool,
) -> Result<Vec<PathBuf>, ReportError> {
    let mut written = Vec::new();
    let mut summaries = Vec::new();
    for experiment in &reproduction.experiments {
        let scenario = &experiment.scenario;
        let folder = out.join(&scenario.name);
        let csvs: Vec<PathBuf> = experiment
            .comparison
            .runs
            .par_iter()
            .map(|run| {
                let path = folder.join(format!("{}.csv", run.controller));
                write_atomic(&path, &record_csv(&run.record)?)?;
                Ok(path)
            })
            .collect::<Result<_, ReportError>>()?;
        written.extend(csvs);
        if with_plots {
            written.extend(figures(experiment, &folder)?);
        }
        summaries.push(ExperimentJson {
            scenario: &scenario.name,
            file: &experiment.file,
            description: &scenario.description,
            tables: scenario
                .tables
                .iter()
                .enumerate()
                .map(|(t, table)| TableJson {
                    name: &table.name,
                    channels: &table.channels,
                    windows_s: &table.windows_s,
                    paper: &table.paper,
                    floor: experiment.floor(t, Reading::Windowed),
                    running_floor: experiment.floor(t, Reading::Running),
                })
                .collect(),
            runs: experiment
                .comparison
                .runs
                .iter()
                .map(|run| RunJson {
                    controller: &run.controller,
                    completed: run.scores.summary.completed,
                    failure: run.record.failure.as_deref(),
                    objective: run.scores.objective(),
                    tables: &run.scores.tables,
                    running_tables: &run.scores.running_tables,
                    effort: &run.scores.effort,
                    commands: run.record.command_names,
                    summary: &run.scores.summary,
                    tuning: scenario
                        .controller(&run.controller)
                        .ok()
                        .and_then(|spec| spec.tuning()),
                })
                .collect(),
        });
    }
    if let (Some(energy), true) = (&reproduction.energy, with_plots) {
        let figure = out.join(ENERGY_FIGURE);
        plots::energy_eq42(energy, &figure)?;
        written.push(figure);
    }
    let summary = out.join("summary.json");
    write_atomic(&summary, &json(&summaries)?)?;
    written.push(summary);
    Ok(written)
}

/// The figures of one experiment (Figs. 6–11 of the paper): the tracking and track figures
/// twice, once with the paper's controllers and ours, once with the tuned ones, so neither is
/// crowded; the learning rates of the runs that adapt.
fn figures(experiment: &Experiment, folder: &Path) -> Result<Vec<PathBuf>, ReportError> {
    let scenario = &experiment.scenario;
    let runs = &experiment.comparison.runs;
    let (presets, tuned): (Vec<RunResult>, Vec<RunResult>) = runs
        .iter()
        .cloned()
        .partition(|run| !run.controller.ends_with("-tuned"));
    let names = FigureNames::of(&scenario.plant);
    let mut written = Vec::new();
    for (runs, suffix) in [(&presets, ""), (&tuned, "_tuned")] {
        if runs.is_empty() {
            continue;
        }
        let tracking = folder.join(format!("{}{suffix}.svg", names.tracking));
        plots::tracking_and_mse(scenario, runs, &tracking)?;
        written.push(tracking);
        let track = names
            .track
            .map(|track| folder.join(format!("{track}{suffix}.svg")));
        match (&scenario.plant, track) {
            (PlantSpec::Rov(_) | PlantSpec::Vehicle(_), Some(track)) => {
                plots::trajectory_3d(scenario, runs, &track)?;
                written.push(track);
            }
            (PlantSpec::UsvPaper(_) | PlantSpec::Usv3Dof(_), Some(track)) => {
                plots::track_xy(scenario, runs, &track)?;
                written.push(track);
            }
            _ => {}
        }
    }
    let rates = folder.join(format!("{}.svg", names.learning_rate));
    plots::learning_rates(scenario, runs, &rates)?;
    written.push(rates);
    Ok(written)
}

/// The file names (without `.svg`) of an experiment's figures, after the paper's figures.
#[derive(Debug, Clone, Copy)]
pub struct FigureNames {
    /// Tracking and running MSE (Fig. 6 or 8).
    pub tracking: &'static str,
    /// 3-D trajectory or x–y track (Fig. 7 or 9), for the vehicles that move in space.
    pub track: Option<&'static str>,
    /// Learning rates (Fig. 10 or 11).
    pub learning_rate: &'static str,
}

impl FigureNames {
    /// The names for a plant: ROV (and described vehicle) figures 6, 7, 10; USV figures 8,
    /// 9, 11; the bilinear check plant has no track.
    pub fn of(plant: &PlantSpec) -> Self {
        match plant {
            PlantSpec::Rov(_) | PlantSpec::Vehicle(_) => Self {
                tracking: "fig6_tracking_mse",
                track: Some("fig7_trajectory_3d"),
                learning_rate: "fig10_learning_rate",
            },
            PlantSpec::UsvPaper(_) | PlantSpec::Usv3Dof(_) => Self {
                tracking: "fig8_tracking_mse",
                track: Some("fig9_track_xy"),
                learning_rate: "fig11_learning_rate",
            },
            PlantSpec::Bilinear(_) => Self {
                tracking: "tracking_mse",
                track: None,
                learning_rate: "learning_rate",
            },
        }
    }
}
