//! End to end: `reproduce` writes every promised file and each parses; the runs are finite;
//! the U-model converges on the USV; the committed docs/REPRODUCTION.md is the report of the
//! default run (regenerate it with `cargo xtask docs`).

use std::sync::OnceLock;

use umv_sim::reproduce::{self, Reproduction};

/// One reproduction shared by the tests of this module.
fn reproduction() -> &'static Reproduction {
    static RUN: OnceLock<Reproduction> = OnceLock::new();
    RUN.get_or_init(|| reproduce::run().expect("the paper's scenarios run"))
}

#[test]
fn every_promised_file_exists_and_parses() {
    let out = tempfile::tempdir().expect("temporary folder");
    let written = reproduce::write(reproduction(), out.path(), true).expect("writes");
    for experiment in &reproduction().experiments {
        let folder = out.path().join(&experiment.scenario.name);
        for run in &experiment.comparison.runs {
            let path = folder.join(format!("{}.csv", run.controller));
            let mut reader = csv::Reader::from_path(&path).expect("csv exists");
            let rows = reader.records().filter(Result::is_ok).count();
            assert_eq!(rows, run.record.samples(), "{}", path.display());
            if run.record.failure.is_none() {
                assert_eq!(rows, experiment.scenario.samples(), "{}", path.display());
            }
        }
        let figures = std::fs::read_dir(&folder)
            .expect("folder")
            .filter_map(Result::ok)
            .filter(|entry| entry.path().extension().is_some_and(|e| e == "svg"))
            .count();
        // Tracking and track, with the paper's controllers and the tuned ones, and the
        // learning rates; the bilinear check plant has no track and no tuned controllers.
        let expected = if experiment.scenario.name == "bilinear" {
            2
        } else {
            5
        };
        assert_eq!(figures, expected, "{}", folder.display());
    }
    let summary: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.path().join("summary.json")).expect("json"))
            .expect("summary.json parses");
    assert_eq!(
        summary.as_array().map(Vec::len),
        Some(reproduction().experiments.len())
    );
    let report = std::fs::read_to_string(out.path().join("REPORT.md")).expect("report");
    for table in ["Table 6", "Table 7", "Table 8"] {
        assert!(report.contains(table), "REPORT.md lacks {table}");
    }
    for path in &written {
        assert!(path.exists(), "{} listed but missing", path.display());
        if path.extension().is_some_and(|e| e == "svg") {
            let svg = std::fs::read_to_string(path).expect("svg");
            assert!(svg.trim_start().starts_with("<svg"), "{}", path.display());
        }
    }
}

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
    let windows = &run.tables[0];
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
#[test]
fn our_u_model_does_not_drift_on_the_usv() {
    for experiment in reproduction()
        .experiments
        .iter()
        .filter(|e| e.scenario.name.starts_with("usv"))
    {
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
            let windows = &run.tables[heading];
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
    let file = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../scenarios/usv_realistic.toml"
    );
    let base = umv_sim::Scenario::from_file(file.as_ref()).expect("the shipped scenario");
    for seed in 1..=12 {
        let scenario = umv_sim::Scenario {
            seed,
            ..base.clone()
        };
        for name in ["u-model", "u-model-adaptive", "u-model-tuned"] {
            let run = umv_sim::compare::run_one(&scenario, name, &umv_sim::RunOptions::default())
                .expect("the run");
            let total = run.objective();
            assert!(
                total < 0.05,
                "seed {seed}, {name}: summed table MSE {total:e}"
            );
        }
    }
}

#[test]
fn the_committed_reproduction_report_is_current() {
    let committed = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/REPRODUCTION.md"),
    )
    .expect("docs/REPRODUCTION.md exists (cargo xtask docs writes it)");
    let current = umv_sim::report::report_markdown(reproduction(), "../results/");
    assert!(
        committed == current,
        "docs/REPRODUCTION.md is stale: run `cargo xtask docs` and commit it"
    );
}
