//! The reproduction's files: `figures::write` writes every promised file and each parses;
//! the committed docs/REPRODUCTION.md is the report of the default run (regenerate it with
//! `cargo xtask docs`).

use std::sync::OnceLock;

use umv_report::figures;
use umv_report::report::report_markdown;
use umv_sim::reproduction::{self, Reproduction};

/// One reproduction shared by the tests of this binary.
pub fn reproduction() -> &'static Reproduction {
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
    // The energy study's figure (Eq. 42 on a model with a known θ*).
    assert!(
        written.contains(&out.path().join(figures::ENERGY_FIGURE)),
        "{} not written",
        figures::ENERGY_FIGURE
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

/// Every verdict the report prints is the one its own numbers give under the stated rule
/// (recomputed here from the runs' cells, the tolerance and the floors): a cell is a tie
/// within 2 % relative or with both values within 5 % above the floor, a claim holds when
/// every cell holds and does not hold when any cell does not.
#[test]
fn every_verdict_is_recomputed_from_the_runs_numbers() {
    use umv_report::report::{Comparison, ROLES, reading_label, role_controller};
    use umv_sim::metrics::Reading;
    let report = report_markdown(reproduction(), "../results/");
    let mut checked = 0;
    let mut unequal_marked = 0;
    for experiment in &reproduction().experiments {
        let heading = format!("## `{}` (", experiment.scenario.name);
        let section = report
            .split("\n## ")
            .find(|s| format!("## {s}").starts_with(&heading))
            .expect("a section per experiment");
        for (t, table) in experiment.scenario.tables.iter().enumerate() {
            for claim in &table.claims {
                let mut lines = section
                    .lines()
                    .skip_while(|l| !l.starts_with(&format!("- *{}*", claim.text)))
                    .skip(1);
                for (reading, line) in Reading::BOTH.into_iter().zip(lines.by_ref()) {
                    assert!(
                        line.starts_with(&format!("  - {}: ", reading_label(reading))),
                        "{line}"
                    );
                    for comparison in Comparison::ALL {
                        let label = comparison.label();
                        let value = |role: &str, w: usize, c: usize| {
                            let name = role_controller(role, comparison);
                            experiment
                                .comparison
                                .runs
                                .iter()
                                .find(|run| run.controller == name)
                                .map(|run| run.scores.cells(reading)[t][w][c])
                        };
                        let mut any_against = false;
                        let mut any_tie = false;
                        let mut evaluated = true;
                        for (w, c) in table.claim_cells(claim) {
                            let claimed = value(&claim.role, w, c);
                            let rival = ROLES
                                .iter()
                                .filter(|r| **r != claim.role)
                                .map(|r| value(r, w, c))
                                .collect::<Option<Vec<f64>>>()
                                .map(|v| v.into_iter().fold(f64::INFINITY, f64::min));
                            let (Some(c_value), Some(b)) = (claimed, rival) else {
                                evaluated = false;
                                break;
                            };
                            let floor = experiment
                                .floor(t, reading)
                                .map(|f| f[w][c])
                                .filter(|f| f.is_finite());
                            let relative = if c_value.is_finite() && b.is_finite() {
                                (b - c_value) / b.max(c_value)
                            } else if c_value.is_finite() {
                                1.0
                            } else if b.is_finite() {
                                -1.0
                            } else {
                                0.0
                            };
                            let at_floor = |v: f64| floor.is_some_and(|f| v <= 1.05 * f);
                            if relative.abs() <= 0.02 || (at_floor(c_value) && at_floor(b)) {
                                any_tie = true;
                            } else if relative < 0.0 {
                                any_against = true;
                            }
                        }
                        if !evaluated {
                            continue;
                        }
                        let word = if any_against {
                            "does not hold"
                        } else if any_tie {
                            "tie"
                        } else {
                            "holds"
                        };
                        let printed = line
                            .split(label)
                            .nth(1)
                            .expect("each comparison is on the line");
                        assert!(
                            printed.starts_with(&format!("**{word}**")),
                            "{} / {}: expected {word}, printed {printed}",
                            experiment.scenario.name,
                            claim.text
                        );
                        // This comparison's part of the line, up to the next one's label.
                        let own = Comparison::ALL
                            .iter()
                            .filter_map(|other| printed.find(other.label()))
                            .fold(printed.len(), usize::min);
                        let marked = printed[..own].contains("at unequal effort");
                        let unequal = comparison != Comparison::Fair
                            && largest_rms_ratio(&experiment.comparison.runs, comparison) > 2.0;
                        assert_eq!(
                            marked,
                            unequal,
                            "{} / {} / {label}: printed {}",
                            experiment.scenario.name,
                            claim.text,
                            &printed[..own]
                        );
                        unequal_marked += usize::from(marked);
                        checked += 1;
                    }
                }
            }
        }
    }
    assert!(checked > 0, "no verdict checked");
    // The unlimited experiments have comparisons at unequal effort (e.g. usv3_paper's
    // U-model commanding 10⁴ N·m against the baselines' < 1 N·m).
    assert!(unequal_marked > 0, "no verdict marked as at unequal effort");
}

/// The largest ratio of whole-run RMS command, over the command channels and the pairs of
/// the paper's three roles in `comparison` (computed from the runs' effort, not the report).
fn largest_rms_ratio(
    runs: &[umv_sim::RunResult],
    comparison: umv_report::report::Comparison,
) -> f64 {
    use umv_report::report::{ROLES, role_controller};
    let compared: Vec<_> = ROLES
        .iter()
        .filter_map(|role| {
            let name = role_controller(role, comparison);
            runs.iter().find(|run| run.controller == name)
        })
        .collect();
    let mut largest = 1.0f64;
    for a in &compared {
        for b in &compared {
            for (i, name) in a.record.command_names.iter().enumerate() {
                let Some(j) = b.record.command_names.iter().position(|n| n == name) else {
                    continue;
                };
                let (x, y) = (a.scores.run_effort[i].rms, b.scores.run_effort[j].rms);
                if x.is_finite() && y.is_finite() && x > 0.0 {
                    largest = largest.max(if y > 0.0 { x / y } else { f64::INFINITY });
                }
            }
        }
    }
    largest
}
