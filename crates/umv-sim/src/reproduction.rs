//! The reproduction of the paper's experiments (`umv reproduce`): its two experiments, each
//! in the paper's mode (no thrust or rudder limit) and a realistic one, the USV experiment
//! again on the coupled 3-DOF vessel of Eqs. 71–76 in both modes, and the bilinear check
//! plant, with every controller and the physical floors; and the energy study of Eq. 42 on
//! a model with a known θ* ([`crate::energy`]). Running only: `umv_report` writes
//! the files.

use rayon::prelude::*;
use umv_scenario::{Cells, PlantSpec, Scenario};

use crate::SimError;
use crate::ablation::{Ablation, BASELINES, TRACKING_FACTOR, ablate};
use crate::compare::{Comparison, compare};
use crate::energy::{self, EnergyStudy};
use crate::floor::{Axis, rov_floor, zero_floor_table};
use crate::harness::RunOptions;
use crate::metrics::Reading;
use crate::step_check::{StepCheck, check_integration_step};
use crate::vehicle::{Vehicle, description_of, rov_demand_limits};
use umv_control::UNLIMITED_BOUND;

/// The reproduction's scenario files, compiled in so `reproduce` works from any folder:
/// (file name, contents). The paper's two experiments in its mode and the realistic one;
/// its USV experiment on the coupled 3-DOF vessel (`umv_plant::Usv3Dof`), where the paper's
/// claim of a coupled controller can be tested, in both modes; then the bilinear check
/// plant of DESIGN.md, on which the U-model learns online from θ = 0.1.
pub const REPRODUCTION_SCENARIOS: [(&str, &str); 7] = [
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
        "scenarios/usv3_paper.toml",
        include_str!("../../../scenarios/usv3_paper.toml"),
    ),
    (
        "scenarios/usv3_realistic.toml",
        include_str!("../../../scenarios/usv3_realistic.toml"),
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

/// The axes of a thrust-limited 6-DOF vehicle's floor, each with its command limit (None
/// for another plant, or for unlimited thrusters): Table 2's for the paper's ROV; a described
/// vehicle's own mass and damping, heave with |W − B| added to its limit (the net weight
/// helps one way: the floor stays below what either direction allows).
///
/// # Errors
///
/// As [`Vehicle::new`] and [`Vehicle::command_limits`].
pub fn floor_axes(scenario: &Scenario) -> Result<Option<Vec<Axis>>, SimError> {
    match &scenario.plant {
        PlantSpec::Rov(rov) => Ok(rov.thrust_limit_n.map(|limit| {
            let limits = rov_demand_limits(limit);
            (0..3).map(|i| Axis::paper_rov(i, limits[i])).collect()
        })),
        PlantSpec::Vehicle(spec) => {
            let limits = Vehicle::new(&scenario.plant, None)?.command_limits(&scenario.plant)?;
            if limits.upper().iter().any(|l| *l >= UNLIMITED_BOUND) {
                return Ok(None);
            }
            let description = description_of(spec)?;
            let net_weight = (description.weight_n - description.buoyancy_n).abs();
            (0..3)
                .map(|i| {
                    let extra = if i == 2 { net_weight } else { 0.0 };
                    Ok(Axis::described(&description, i, limits.upper()[i] + extra)?)
                })
                .collect::<Result<Vec<_>, SimError>>()
                .map(Some)
        }
        _ => Ok(None),
    }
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
    /// the thrust-limited ROV, the right-half-plane-zero limit of the USV's surge speed
    /// (none for the 3-DOF vessel: see [`run_experiment`]).
    pub floors: Vec<Option<Cells>>,
    /// The same floors under the running reading ([`Reading::Running`]).
    pub running_floors: Vec<Option<Cells>>,
    /// The same comparison at half the integration step, cell by cell.
    pub step_check: StepCheck,
    /// The ablation of `u-model-paper` against `u-model`, where the scenario has both and
    /// `u-model` tracks there.
    pub ablation: Option<Ablation>,
    /// Where the scenario has both but `u-model` does not track (its summed table MSE above
    /// [`TRACKING_FACTOR`] times the better paper baseline's, the bar a variant must meet):
    /// (its summed MSE, that bar). An ablation that takes parts from a design which fails
    /// there has no reference to measure them against, so it is not run.
    pub ablation_skipped: Option<(f64, f64)>,
}

impl Experiment {
    /// The floor of table `t` under `reading`, where one is known.
    pub fn floor(&self, t: usize, reading: Reading) -> Option<&Cells> {
        let floors = match reading {
            Reading::Windowed => &self.floors,
            Reading::Running => &self.running_floors,
        };
        floors.get(t).and_then(Option::as_ref)
    }
}

/// The whole reproduction.
#[derive(Debug, Clone)]
pub struct Reproduction {
    /// The experiments, in [`REPRODUCTION_SCENARIOS`] order.
    pub experiments: Vec<Experiment>,
    /// The energy study of Eq. 42 on a model with a known θ* ([`crate::energy`]); `None` in
    /// a report of other scenarios (`umv report`).
    pub energy: Option<EnergyStudy>,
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
    Ok(Reproduction {
        experiments,
        energy: Some(energy::run()?),
    })
}

/// The controllers the reproduction ablates: the paper's structure and ours.
pub const ABLATED: (&str, &str) = ("u-model-paper", "u-model");

/// Runs one scenario's comparison, its floors, its integration-step check and its
/// ablation (where `u-model` tracks: see [`Experiment::ablation_skipped`]).
///
/// # Errors
///
/// As [`compare`].
pub fn run_experiment(scenario: Scenario, file: &str) -> Result<Experiment, SimError> {
    let options = RunOptions::default();
    let comparison = compare(&scenario, &options)?;
    let step_check = check_integration_step(&scenario, &options, &comparison)?;
    let axes = floor_axes(&scenario)?;
    let floors_read = |reading| {
        scenario
            .tables
            .iter()
            .map(|table| match &scenario.plant {
                // The floor of each axis alone under its demand limit.
                PlantSpec::Rov(_) | PlantSpec::Vehicle(_) => axes
                    .as_ref()
                    .map(|axes| rov_floor(&scenario, table, axes, reading)),
                // The surge speed (channel 1) goes through Eq. 81, with its zero at s = +0.566.
                PlantSpec::UsvPaper(_) if table.channels.contains(&USV_SURGE) => Some(
                    zero_floor_table(&scenario, table, (USV_SURGE, eq81_zero()), reading),
                ),
                // None known: unlimited, both channels are minimum phase (the floor is zero);
                // limited, the Coriolis coupling of Eqs. 74–76 voids the per-axis bound
                // (umv_report says so under the tables).
                PlantSpec::Usv3Dof(_) => None,
                _ => None,
            })
            .collect()
    };
    let objective = |name: &str| {
        comparison
            .runs
            .iter()
            .find(|run| run.controller == name)
            .map(|run| run.scores.objective())
    };
    let bar = BASELINES
        .iter()
        .filter_map(|name| objective(name))
        .reduce(f64::min)
        .map(|best| TRACKING_FACTOR * best);
    let (mut ablation, mut ablation_skipped) = (None, None);
    if let (Ok(_), Some(ours), Some(bar)) =
        (scenario.controller(ABLATED.0), objective(ABLATED.1), bar)
    {
        if ours <= bar {
            ablation = Some(ablate(&scenario, ABLATED.0, ABLATED.1, &options)?);
        } else {
            ablation_skipped = Some((ours, bar));
        }
    }
    let floors = floors_read(Reading::Windowed);
    let running_floors = floors_read(Reading::Running);
    Ok(Experiment {
        scenario,
        file: file.to_string(),
        comparison,
        floors,
        running_floors,
        step_check,
        ablation,
        ablation_skipped,
    })
}
