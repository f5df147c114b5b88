//! The reproduction's files: `figures::write` writes every promised file and each parses;
//! the committed docs/REPRODUCTION.md is the report of the default run (regenerate it with
//! `cargo xtask docs`).

use std::sync::OnceLock;

use umv_report::figures;
use umv_report::report::report_markdown;
use umv_sim::reproduction::{self, Reproduction};

/// One reproduction shared by the tests of this module.
fn reproduction() -> &'static Reproduction {
    static RUN: OnceLock<Reproduction> = OnceLock::new();
    RUN.get_or_init(|| reproduction::run().expect("the paper's scenarios run"))
}

#[test]
fn every_promised_file_exists_and_parses() {
    let out = tempfile::tempdir().expect("temporary folder");
    let written = figures::write(reproduction(), out.path(), true).expect("writes");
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
fn the_committed_reproduction_report_is_current() {
    let committed = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/REPRODUCTION.md"),
    )
    .expect("docs/REPRODUCTION.md exists (cargo xtask docs writes it)");
    let current = report_markdown(reproduction(), "../results/");
    assert!(
        committed == current,
        "docs/REPRODUCTION.md is stale: run `cargo xtask docs` and commit it"
    );
}
