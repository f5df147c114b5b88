//! No result depends on the integration step: halving every integration step moves no
//! table cell of any shipped scenario by more than 0.1 % relative (or 1e-9 absolute), and
//! every run ends the same way, except in runs that a 1e-9 sensor bias moves as far
//! (umv_sim::step_check).

use umv_scenario::Scenario;
use umv_sim::reproduction::REPRODUCTION_SCENARIOS;
use umv_sim::step_check::{StepCheck, cells_agree, check_integration_step};
use umv_sim::{RunOptions, compare};

use crate::reproduction::reproduction;
use crate::support::shipped;

/// Every cell passes, or belongs to a run that a 1e-9 sensor bias moves as far (a
/// sensitive closed loop, reported as such): none depends on the integrator.
fn assert_passed(name: &str, check: &StepCheck) {
    assert!(check.cells > 0, "{name}: no cell compared");
    let dependent: Vec<_> = check.integration_dependent().collect();
    assert!(
        dependent.is_empty(),
        "{name}: results that depend on the integration step: {dependent:?} (cells {:?}, \
         outcomes changed {:?})",
        check.failures,
        check.outcome_changes
    );
    for (at, _, _) in &check.failures {
        assert!(
            check
                .moved
                .iter()
                .any(|run| run.controller == at.controller),
            "{name}: a moved cell of `{}` was not probed",
            at.controller
        );
    }
}

#[test]
fn the_reproduction_does_not_depend_on_the_integration_step() {
    for experiment in &reproduction().experiments {
        assert_passed(&experiment.scenario.name, &experiment.step_check);
    }
}

#[test]
fn the_other_shipped_scenarios_do_not_depend_on_the_integration_step() {
    let reproduced: Vec<&str> = REPRODUCTION_SCENARIOS
        .iter()
        .map(|(file, _)| file.trim_start_matches("scenarios/"))
        .collect();
    let mut checked = 0;
    for (path, text) in shipped() {
        if reproduced.iter().any(|file| path.ends_with(file)) {
            continue;
        }
        let scenario = Scenario::from_toml(&text, &path).unwrap_or_else(|err| panic!("{err}"));
        if scenario.tables.is_empty() {
            // No table, no cell to move (e.g. the identification scenario).
            continue;
        }
        let options = RunOptions::default();
        let baseline = compare(&scenario, &options).expect("runs");
        let check = check_integration_step(&scenario, &options, &baseline).expect("runs");
        assert_passed(&path, &check);
        checked += 1;
    }
    assert!(
        checked > 0,
        "every shipped scenario is in the reproduction?"
    );
}

#[test]
fn the_cell_tolerance_is_relative_or_absolute() {
    assert!(cells_agree(1.0, 1.0009));
    assert!(!cells_agree(1.0, 1.0011));
    assert!(cells_agree(1e-12, 5e-10));
    assert!(!cells_agree(1e-6, 2e-6));
    assert!(cells_agree(f64::INFINITY, f64::INFINITY));
    assert!(cells_agree(f64::NAN, f64::NAN));
    assert!(!cells_agree(f64::NAN, 1.0));
}
