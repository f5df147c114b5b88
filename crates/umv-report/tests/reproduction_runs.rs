//! The paper's reproduction, run once: the runs are finite; the U-model converges on the
//! bilinear check plant and does not drift on the USV; our USV U-models track whatever
//! excitation their batch fit draws. The same reproduction as the tests of what it writes
//! (`reproduction`), computed once per test binary.

use umv_scenario::{PlantSpec, Scenario, Usv3DofSpec};
use umv_sim::{RunOptions, run_one};

use crate::reproduction::reproduction;
use crate::support::scenario;

#[test]
fn runs_that_complete_record_finite_signals() {
    for experiment in &reproduction().experiments {
        for run in &experiment.comparison.runs {
            if run.record.failure.is_none() {
                assert!(
                    run.record.all_finite(),
                    "{} / {}: a completed run recorded a non-finite signal",
                    experiment.scenario.name,
                    run.controller
                );
            }
            // Whatever the plant did, every command the controller sent was finite.
            assert!(run.record.command.iter().all(|u| u.is_finite()));
        }
    }
}

/// On the bilinear check plant, where the U-model's structure fits, the U-model learning
/// online from θ = 0.1 converges: the last window's MSE is below the first's on both outputs.
#[test]
fn the_u_model_learning_from_scratch_converges_on_the_bilinear_plant() {
    let experiment = reproduction()
        .experiments
        .iter()
        .find(|e| e.scenario.name == "bilinear")
        .expect("bilinear experiment");
    let run = &experiment.comparison.runs[0];
    assert_eq!(run.controller, "u-model");
    let windows = &run.scores.tables[0];
    let (first_window, last_window) = (&windows[0], &windows[windows.len() - 1]);
    for (channel, (&first, &last)) in first_window.iter().zip(last_window).enumerate() {
        assert!(
            last < first / 10.0,
            "y{}: {first:e} then {last:e}",
            channel + 1
        );
    }
}

/// On the USV our U-model (batch-initialised) does not drift: the heading MSE of the last
/// window stays within a factor of the first's, and small in absolute terms. (No U-model
/// learning from θ = 0.1 online works on the USV in our runs, so the literal "last window
/// below the first" holds only where learning happens: the bilinear check above.)
///
/// On the coupled 3-DOF vessel this holds in the realistic mode only: in the paper's
/// unlimited mode the inverse of our frozen linear model runs away on the surge (and
/// `u-model-tuned`, which its search could not bring within the effort budget, on the
/// heading too), as the report shows.
#[test]
fn our_u_model_does_not_drift_on_the_usv() {
    for experiment in reproduction().experiments.iter().filter(|e| {
        matches!(
            &e.scenario.plant,
            PlantSpec::UsvPaper(_)
                | PlantSpec::Usv3Dof(Usv3DofSpec {
                    force_limits: Some(_),
                    ..
                })
        )
    }) {
        let heading = experiment
            .scenario
            .tables
            .iter()
            .position(|t| t.name == "Table 7")
            .expect("Table 7");
        for name in ["u-model", "u-model-adaptive", "u-model-tuned"] {
            let run = experiment
                .comparison
                .runs
                .iter()
                .find(|run| run.controller == name)
                .expect("controller present");
            let windows = &run.scores.tables[heading];
            let (first, last) = (windows[0][0], windows[windows.len() - 1][0]);
            assert!(
                last.is_finite() && last < 10.0 * first.max(1e-6) && last < 1e-3,
                "{} / {name}: heading MSE {first:e} in the first window, {last:e} in the last",
                experiment.scenario.name
            );
        }
    }
}

/// Our USV U-models track whatever excitation run their batch fit draws: over the seeds
/// 1–12 (the seed draws the excitation and nothing else in these scenarios), the summed MSE
/// of Tables 7 and 8 stays below 0.05, about 3× the seed-1 run's. With a 1 s surge filter
/// `u-model` failed it for 6 of these 12 seeds (summed MSE 0.48–2.5), so it checks the
/// filter choice in the scenario files and the tuning over several draws, not one lucky
/// draw.
#[test]
fn our_usv_u_models_track_whatever_excitation_the_fit_draws() {
    let base = scenario("usv_realistic.toml");
    for seed in 1..=12 {
        let scenario = Scenario {
            seed,
            ..base.clone()
        };
        for name in ["u-model", "u-model-adaptive", "u-model-tuned"] {
            let run = run_one(&scenario, name, &RunOptions::default()).expect("the run");
            let total = run.scores.objective();
            assert!(
                total < 0.05,
                "seed {seed}, {name}: summed table MSE {total:e}"
            );
        }
    }
}

/// In the paper's unlimited mode the tuned comparison is one at equal effort: every tuned
/// controller of a scenario with an effort budget whose search ended within it (its record
/// states no excess) keeps its peak command within the budget on every channel, on the
/// scenario and on the alternated twin it was also tuned on, and the budget binds it (on
/// some channel of one of the two its peak is within 15 % of the bound: the bound, not the
/// search, stopped its gains). One whose record states an excess (the report says it is not
/// at equal effort) is scored over the budget by that excess.
#[test]
fn the_effort_budget_binds_every_tuned_controller_in_the_unlimited_mode() {
    let mut checked = 0;
    for experiment in &reproduction().experiments {
        let scenario = &experiment.scenario;
        let Some(budget) = &scenario.effort_budget else {
            continue;
        };
        let twin = umv_sim::tuning::alternated(scenario);
        for run in &experiment.comparison.runs {
            if !run.controller.ends_with("-tuned") {
                continue;
            }
            let twin_run = run_one(&twin, &run.controller, &RunOptions::default())
                .expect("the tuned controller runs on the twin");
            let usage: Vec<f64> = [&run.scores, &twin_run.scores]
                .iter()
                .flat_map(|scores| {
                    budget
                        .peak
                        .iter()
                        .zip(&scores.run_effort)
                        .map(|(bound, effort)| effort.peak / bound)
                })
                .collect();
            let name = format!("{} / {}", scenario.name, run.controller);
            let recorded_excess = scenario
                .controller(&run.controller)
                .ok()
                .and_then(|spec| spec.tuning())
                .map_or(0.0, |record| record.budget_excess);
            if recorded_excess > 0.0 {
                // Over the budget on some of the runs it was scored on (its excitation draws
                // and their twins), by the excess recorded.
                let spec = scenario.controller(&run.controller).expect("present");
                let excess = umv_sim::tuning::score(scenario, spec)
                    .expect("scores")
                    .excess;
                assert!(
                    (excess - recorded_excess).abs() <= 1e-9 * recorded_excess,
                    "{name}: recorded excess {recorded_excess}, scored {excess}"
                );
                continue;
            }
            assert!(
                usage.iter().all(|u| *u <= 1.0 + 1e-12),
                "{name}: peak over the budget {usage:?}"
            );
            assert!(
                usage.iter().any(|u| *u >= 0.85),
                "{name}: the budget does not bind {usage:?}"
            );
            checked += 1;
        }
    }
    assert!(checked >= 8, "only {checked} tuned runs under a budget");
}
