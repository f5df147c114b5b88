//! `umv reproduce`: the paper's two experiments, each in the paper's mode (no thrust or
//! rudder limit) and a realistic one, with every controller; CSV time series, a JSON summary,
//! SVG figures and `REPORT.md`.

use std::path::{Path, PathBuf};

use rayon::prelude::*;
use serde::Serialize;

use crate::compare::{Comparison, RunResult, compare};
use crate::floor::{rov_floor, zero_floor_table};
use crate::harness::RunOptions;
use crate::metrics::RunSummary;
use crate::output::{json, record_csv, write_atomic};
use crate::report::report_markdown;
use crate::scenario::{PlantSpec, Scenario, TuningRecord};
use crate::{SimError, plots};

/// The reproduction's scenario files, compiled in so `reproduce` works from any folder:
/// (file name, contents). The paper's two experiments in its mode and the realistic one,
/// then the bilinear check plant of DESIGN.md, on which the U-model learns online from
/// θ = 0.1.
pub const REPRODUCTION_SCENARIOS: [(&str, &str); 5] = [
    (
        "scenarios/rov_paper.toml",
        include_str!("../../../scenarios/rov_paper.toml"),
    ),
    (
        "scenarios/rov_realistic.toml",
        include_str!("../../../scenarios/rov_realistic.toml"),
    ),
    (
        "scenarios/usv_paper.toml",
        include_str!("../../../scenarios/usv_paper.toml"),
    ),
    (
        "scenarios/usv_realistic.toml",
        include_str!("../../../scenarios/usv_realistic.toml"),
    ),
    (
        "scenarios/bilinear.toml",
        include_str!("../../../scenarios/bilinear.toml"),
    ),
];

/// The paper USV's tracked channel that goes through Eq. 81 (surge speed).
const USV_SURGE: usize = 1;

/// The right-half-plane zero of Eq. 81, s = 16.28/28.77 ≈ 0.566 rad/s.
fn eq81_zero() -> f64 {
    umv_plant::TransferFunction::usv_thruster_eq81()
        .zeros()
        .iter()
        .map(|z| z.re)
        .fold(f64::NAN, f64::max)
}

/// One scenario of the reproduction with its runs.
#[derive(Debug, Clone)]
pub struct Experiment {
    /// The scenario.
    pub scenario: Scenario,
    /// The file it came from.
    pub file: String,
    /// Every controller's run.
    pub comparison: Comparison,
    /// Per table, a floor `[window][channel]` where one is known: the bang-bang response of
    /// the thrust-limited ROV, the right-half-plane-zero limit of the USV's surge speed.
    pub floors: Vec<Option<Vec<Vec<f64>>>>,
}

/// The whole reproduction.
#[derive(Debug, Clone)]
pub struct Reproduction {
    /// The experiments, in [`REPRODUCTION_SCENARIOS`] order.
    pub experiments: Vec<Experiment>,
}

/// Runs every experiment (no file is written).
///
/// # Errors
///
/// [`SimError`] when a scenario is invalid or a controller cannot be built.
pub fn run() -> Result<Reproduction, SimError> {
    let experiments = REPRODUCTION_SCENARIOS
        .par_iter()
        .map(|(file, text)| {
            let scenario = Scenario::from_toml(text, file)?;
            run_experiment(scenario, file)
        })
        .collect::<Result<Vec<_>, _>>()?;
    Ok(Reproduction { experiments })
}

/// Runs one scenario's comparison and its floors.
///
/// # Errors
///
/// As [`compare`].
pub fn run_experiment(scenario: Scenario, file: &str) -> Result<Experiment, SimError> {
    let comparison = compare(&scenario, &RunOptions::default())?;
    let floors = scenario
        .tables
        .iter()
        .map(|table| match &scenario.plant {
            PlantSpec::Rov(rov) => rov.thrust_limit_n.map(|limit| {
                // The demand limits of surge, sway and heave alone (issue 7: the physical floor).
                let axis = [
                    2.0 * limit,
                    std::f64::consts::SQRT_2 * limit,
                    std::f64::consts::SQRT_2 * limit,
                ];
                rov_floor(&scenario, table, &axis)
            }),
            // The surge speed (channel 1) goes through Eq. 81, with its zero at s = +0.566.
            PlantSpec::UsvPaper(_) if table.channels.contains(&USV_SURGE) => {
                Some(zero_floor_table(&scenario, table, USV_SURGE, eq81_zero()))
            }
            _ => None,
        })
        .collect();
    Ok(Experiment {
        scenario,
        file: file.to_string(),
        comparison,
        floors,
    })
}

/// The JSON summary of a run.
#[derive(Debug, Serialize)]
struct RunJson<'a> {
    controller: &'a str,
    completed: bool,
    failure: Option<&'a str>,
    objective: f64,
    tables: &'a [Vec<Vec<f64>>],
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
    paper: &'a std::collections::BTreeMap<String, Vec<Vec<f64>>>,
    floor: Option<&'a Vec<Vec<f64>>>,
}

/// Writes everything into `out`: per experiment a folder with one CSV per run and the
/// figures (when `plots`), plus `summary.json` and `REPORT.md` at the top. Returns the
/// files written.
///
/// # Errors
///
/// [`SimError::Io`] or [`SimError::Output`] naming the file.
pub fn write(
    reproduction: &Reproduction,
    out: &Path,
    with_plots: bool,
) -> Result<Vec<PathBuf>, SimError> {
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
            .collect::<Result<_, SimError>>()?;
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
                .zip(&experiment.floors)
                .map(|(table, floor)| TableJson {
                    name: &table.name,
                    channels: &table.channels,
                    windows_s: &table.windows_s,
                    paper: &table.paper,
                    floor: floor.as_ref(),
                })
                .collect(),
            runs: experiment
                .comparison
                .runs
                .iter()
                .map(|run| RunJson {
                    controller: &run.controller,
                    completed: run.summary.completed,
                    failure: run.record.failure.as_deref(),
                    objective: run.objective(),
                    tables: &run.tables,
                    summary: &run.summary,
                    tuning: scenario
                        .controller(&run.controller)
                        .ok()
                        .and_then(|spec| spec.tuning()),
                })
                .collect(),
        });
    }
    let summary = out.join("summary.json");
    write_atomic(&summary, &json(&summaries)?)?;
    written.push(summary);
    let report = out.join("REPORT.md");
    write_atomic(&report, report_markdown(reproduction, "").as_bytes())?;
    written.push(report);
    Ok(written)
}

/// The figures of one experiment (Figs. 6–11 of the paper): the tracking and track figures
/// twice, once with the paper's controllers and ours, once with the tuned ones, so neither is
/// crowded; the learning rates of the runs that adapt.
fn figures(experiment: &Experiment, folder: &Path) -> Result<Vec<PathBuf>, SimError> {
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
            (PlantSpec::Rov(_), Some(track)) => {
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
    /// The names for a plant: ROV figures 6, 7, 10; USV figures 8, 9, 11; the bilinear check
    /// plant has no track.
    pub fn of(plant: &PlantSpec) -> Self {
        match plant {
            PlantSpec::Rov(_) => Self {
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
