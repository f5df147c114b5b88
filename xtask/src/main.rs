//! Project automation for umv, run as `cargo xtask <task>`.
//!
//! - `verify`: formatting, clippy, every test (unit, integration, doc), rustdoc with
//!   warnings denied, the `no_std` build of the controller core, and the robustness-bound
//!   property tests again at a high case count. Stops at the first failing step and ends
//!   with one summary line counting test passes and failures.
//! - `docs`: builds the rustdoc and regenerates the documents that come from runs
//!   (docs/REPRODUCTION.md, the report of `umv reproduce`; docs/BLUEROV2.md, that of
//!   `umv report` on the BlueROV2 scenarios).
//! - `bench`: runs every criterion benchmark and prints a table of medians.
//! - `mutants`: mutation testing with cargo-mutants (`cargo install cargo-mutants
//!   --locked`) of umv-ident, umv-inverse and the U-model's IMC step, one job at a time.
//!   Slow (hours on two cores), so not part of `verify`; arguments after `mutants` go to
//!   cargo-mutants, e.g. `--file crates/umv-inverse/src/limits.rs` to run one file.

use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode, Stdio};
use std::time::{Instant, SystemTime};

use anyhow::{Context, Result, bail};

/// The seed of every property test in `verify`, so that a CI run is reproducible (a plain
/// `cargo test` draws new cases every time, to keep exploring). Closed-loop properties that
/// are not theorems (adaptive tracking within a time, recovery after a dropout) can have
/// counterexamples that a new seed finds; those found are reported in docs/ROBUSTNESS.md.
const PROPTEST_SEED: &str = "20261214";

/// Case count for the second, thorough run of the robustness-bound property tests.
const HIGH_PROPTEST_CASES: &str = "4096";

/// The property tests that `verify` reruns at [`HIGH_PROPTEST_CASES`]: (package, test target,
/// name filter). These are the energy relations of the paper's Section III and the
/// never-emit-NaN guarantees.
const ROBUSTNESS_TESTS: &[(&str, &str, &str)] = &[("umv-ident", "lib", "energy::")];

/// The files `mutants` mutates by default: all of umv-ident and umv-inverse, and the IMC
/// step of umv-control (the controller and the innovation gate it calls).
const MUTANT_FILES: &[&str] = &[
    "crates/umv-ident/src/*.rs",
    "crates/umv-inverse/src/*.rs",
    "crates/umv-control/src/umodel.rs",
    "crates/umv-control/src/gate.rs",
];

/// Crates that must build without the standard library: the controller core must run on a
/// vehicle's own microcontroller.
const NO_STD_CRATES: &[&str] = &["umv-ident", "umv-inverse", "umv-control"];

fn main() -> ExitCode {
    let task = std::env::args().nth(1).unwrap_or_default();
    let result = match task.as_str() {
        "verify" => verify(),
        "docs" => docs(),
        "bench" => bench(),
        "mutants" => mutants(),
        _ => {
            eprintln!("usage: cargo xtask <verify|docs|bench|mutants>");
            return ExitCode::from(2);
        }
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(err) => {
            eprintln!("xtask {task}: {err:#}");
            ExitCode::FAILURE
        }
    }
}

/// Test counts gathered from `cargo test` output.
#[derive(Debug, Default, Clone, Copy)]
struct Tally {
    passed: u64,
    failed: u64,
    ignored: u64,
}

impl Tally {
    /// Adds the counts of one `test result: ok. 3 passed; 0 failed; 1 ignored; …` line.
    fn add_result_line(&mut self, line: &str) {
        let Some(rest) = line.trim().strip_prefix("test result: ") else {
            return;
        };
        for part in rest.split([';', '.']) {
            let mut words = part.split_whitespace();
            if let (Some(n), Some(what)) = (words.next(), words.next()) {
                let Ok(n) = n.parse::<u64>() else { continue };
                match what {
                    "passed" => self.passed += n,
                    "failed" => self.failed += n,
                    "ignored" => self.ignored += n,
                    _ => {}
                }
            }
        }
    }
}

fn verify() -> Result<()> {
    let root = workspace_root()?;
    let mut tally = Tally::default();
    let outcome = verify_steps(&root, &mut tally);
    let status = if outcome.is_ok() { "ok" } else { "FAILED" };
    println!(
        "verify {status}: {} tests passed, {} failed, {} ignored",
        tally.passed, tally.failed, tally.ignored
    );
    outcome
}

fn verify_steps(root: &Path, tally: &mut Tally) -> Result<()> {
    step(root, "format", &["fmt", "--all", "--", "--check"], &[])?;
    step(
        root,
        "clippy",
        &[
            "clippy",
            "--workspace",
            "--all-targets",
            "--",
            "-D",
            "warnings",
        ],
        &[],
    )?;
    test_step(
        root,
        "tests",
        &["test", "--workspace"],
        &[("PROPTEST_RNG_SEED", PROPTEST_SEED)],
        tally,
    )?;
    step(
        root,
        "rustdoc",
        &["doc", "--workspace", "--no-deps"],
        &[("RUSTDOCFLAGS", "-D warnings")],
    )?;
    let mut no_std = vec!["build", "--no-default-features"];
    for krate in NO_STD_CRATES {
        no_std.extend(["-p", krate]);
    }
    step(root, "no_std build", &no_std, &[])?;
    for (package, target, filter) in ROBUSTNESS_TESTS {
        test_step(
            root,
            &format!("robustness properties ({package}, {HIGH_PROPTEST_CASES} cases)"),
            &["test", "-p", package, "--test", target, "--", filter],
            &[
                ("PROPTEST_CASES", HIGH_PROPTEST_CASES),
                ("PROPTEST_RNG_SEED", PROPTEST_SEED),
            ],
            tally,
        )?;
    }
    Ok(())
}

fn docs() -> Result<()> {
    let root = workspace_root()?;
    step(
        &root,
        "rustdoc",
        &["doc", "--workspace", "--no-deps"],
        &[("RUSTDOCFLAGS", "-D warnings")],
    )?;
    step(
        &root,
        "reproduction report (docs/REPRODUCTION.md)",
        &[
            "run",
            "--release",
            "-p",
            "umv-cli",
            "--",
            "reproduce",
            "--out",
            "results",
            "--docs",
            "docs/REPRODUCTION.md",
        ],
        &[],
    )?;
    step(
        &root,
        "BlueROV2 report (docs/BLUEROV2.md)",
        &[
            "run",
            "--release",
            "-p",
            "umv-cli",
            "--",
            "report",
            "scenarios/bluerov2_mission.toml",
            "scenarios/bluerov2_current.toml",
            "--title",
            "BlueROV2 Heavy missions",
            "--out",
            "results/bluerov2",
            "--docs",
            "docs/BLUEROV2.md",
        ],
        &[],
    )
}

/// Runs every criterion benchmark (arguments after `bench` go to the benchmark binaries, e.g.
/// a name filter), then prints one table of the median of each benchmark that ran, read from
/// criterion's `<target>/criterion/**/new/{benchmark,estimates}.json`.
fn bench() -> Result<()> {
    let root = workspace_root()?;
    let started = SystemTime::now();
    let filters: Vec<String> = std::env::args().skip(2).collect();
    let mut args = vec!["bench", "--workspace"];
    if !filters.is_empty() {
        args.push("--");
        args.extend(filters.iter().map(String::as_str));
    }
    step(&root, "benchmarks", &args, &[])?;
    let target =
        std::env::var_os("CARGO_TARGET_DIR").map_or_else(|| root.join("target"), PathBuf::from);
    let mut rows = Vec::new();
    collect_medians(&target.join("criterion"), started, &mut rows)?;
    if rows.is_empty() {
        bail!("no criterion estimates were written by this run");
    }
    rows.sort_by(|a, b| a.0.cmp(&b.0));
    let width = rows
        .iter()
        .map(|(name, _)| name.chars().count())
        .max()
        .unwrap_or(0);
    println!("\n| {:<width$} | median |", "benchmark");
    println!("|{}|-------:|", "-".repeat(width + 2));
    for (name, median_ns) in &rows {
        println!("| {name:<width$} | {} |", format_duration(*median_ns));
    }
    Ok(())
}

/// Runs cargo-mutants on [`MUTANT_FILES`] (or on the `--file` globs given after `mutants`),
/// testing each mutant with its own package's tests, one job at a time (the machine is
/// shared); its report goes to `mutants.out/` (`caught.txt`, `missed.txt`, …).
fn mutants() -> Result<()> {
    let root = workspace_root()?;
    let extra: Vec<String> = std::env::args().skip(2).collect();
    let mut args = vec!["mutants", "--jobs", "1"];
    for package in ["umv-ident", "umv-inverse", "umv-control"] {
        args.extend(["--package", package]);
    }
    let has_files = extra
        .iter()
        .any(|a| a == "-f" || a == "--file" || a.starts_with("--file="));
    if !has_files {
        for file in MUTANT_FILES {
            args.extend(["--file", file]);
        }
    }
    args.extend(extra.iter().map(String::as_str));
    step(&root, "mutation testing", &args, &[])
}

/// Finds every `new/estimates.json` under `dir` written since `since`, with its benchmark's
/// full id, as (id, median in ns).
fn collect_medians(dir: &Path, since: SystemTime, rows: &mut Vec<(String, f64)>) -> Result<()> {
    let entries = std::fs::read_dir(dir).with_context(|| format!("reading {}", dir.display()))?;
    for entry in entries {
        let path = entry?.path();
        if !path.is_dir() {
            continue;
        }
        let estimates = path.join("estimates.json");
        if path.file_name().is_some_and(|name| name == "new") && estimates.is_file() {
            let written = std::fs::metadata(&estimates)?.modified()?;
            if written < since {
                continue;
            }
            let read = |file: &Path| {
                std::fs::read_to_string(file).with_context(|| format!("reading {}", file.display()))
            };
            let id = full_id(&read(&path.join("benchmark.json"))?)
                .with_context(|| format!("no full_id in {}", path.display()))?;
            let median = median_point_estimate(&read(&estimates)?)
                .with_context(|| format!("no median in {}", estimates.display()))?;
            rows.push((id, median));
        } else {
            collect_medians(&path, since, rows)?;
        }
    }
    Ok(())
}

/// `full_id` of criterion's benchmark.json.
fn full_id(json: &str) -> Option<String> {
    let benchmark: serde_json::Value = serde_json::from_str(json).ok()?;
    Some(benchmark.get("full_id")?.as_str()?.to_string())
}

/// `median.point_estimate` of criterion's estimates.json, in ns.
fn median_point_estimate(json: &str) -> Option<f64> {
    let estimates: serde_json::Value = serde_json::from_str(json).ok()?;
    estimates.get("median")?.get("point_estimate")?.as_f64()
}

/// A duration in ns with a readable unit.
fn format_duration(ns: f64) -> String {
    if ns < 1e3 {
        format!("{ns:.1} ns")
    } else if ns < 1e6 {
        format!("{:.2} µs", ns / 1e3)
    } else if ns < 1e9 {
        format!("{:.2} ms", ns / 1e6)
    } else {
        format!("{:.3} s", ns / 1e9)
    }
}

/// Runs one cargo step, streaming its output; fails if it fails.
fn step(root: &Path, name: &str, args: &[&str], envs: &[(&str, &str)]) -> Result<()> {
    println!("==> {name}: cargo {}", args.join(" "));
    let started = Instant::now();
    let status = cargo(root, args, envs)
        .status()
        .with_context(|| format!("could not start cargo for step `{name}`"))?;
    report_duration(name, started);
    if !status.success() {
        bail!("step `{name}` failed ({status})");
    }
    Ok(())
}

/// Runs a cargo test step, streaming its output and counting the results.
fn test_step(
    root: &Path,
    name: &str,
    args: &[&str],
    envs: &[(&str, &str)],
    tally: &mut Tally,
) -> Result<()> {
    println!("==> {name}: cargo {}", args.join(" "));
    let started = Instant::now();
    let mut child = cargo(root, args, envs)
        .stdout(Stdio::piped())
        .spawn()
        .with_context(|| format!("could not start cargo for step `{name}`"))?;
    let stdout = child
        .stdout
        .take()
        .context("cargo test stdout was not captured")?;
    for line in BufReader::new(stdout).lines() {
        let line = line.context("reading cargo test output")?;
        println!("{line}");
        tally.add_result_line(&line);
    }
    let status = child.wait().context("waiting for cargo test")?;
    report_duration(name, started);
    if !status.success() {
        bail!("step `{name}` failed ({status})");
    }
    Ok(())
}

/// Prints how long a step took, so that a CI log shows where its time goes.
fn report_duration(name: &str, started: Instant) {
    println!("<== {name}: {:.0} s", started.elapsed().as_secs_f64());
}

fn cargo(root: &Path, args: &[&str], envs: &[(&str, &str)]) -> Command {
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    let mut command = Command::new(cargo);
    command.current_dir(root).args(args);
    for (key, value) in envs {
        command.env(key, value);
    }
    command
}

fn workspace_root() -> Result<PathBuf> {
    let manifest = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    manifest
        .parent()
        .map(Path::to_path_buf)
        .context("xtask is not inside the workspace")
}

#[cfg(test)]
mod tests {
    use super::{Tally, format_duration, full_id, median_point_estimate};

    #[test]
    fn criterion_files_are_read() {
        let estimates = r#"{"mean":{"confidence_interval":{"confidence_level":0.95,"lower_bound":57.6,"upper_bound":65.3},"point_estimate":61.5,"standard_error":1.9},"median":{"confidence_interval":{"confidence_level":0.95,"lower_bound":53.5,"upper_bound":70.6},"point_estimate":57.5297961150102,"standard_error":4.09},"median_abs_dev":{"point_estimate":27.4}}"#;
        assert_eq!(median_point_estimate(estimates), Some(57.5297961150102));
        assert_eq!(
            median_point_estimate(r#"{"mean":{"point_estimate":1.0}}"#),
            None
        );
        let benchmark = r#"{"group_id":"sim/reproduce","function_id":"run (no files, no plots)","value_str":null,"throughput":null,"full_id":"sim/reproduce/run (no files, no plots)","directory_name":"sim_reproduce/run (no files, no plots)","title":"sim/reproduce/run (no files, no plots)"}"#;
        assert_eq!(
            full_id(benchmark).as_deref(),
            Some("sim/reproduce/run (no files, no plots)")
        );
        assert_eq!(format_duration(245.04), "245.0 ns");
        assert_eq!(format_duration(6_750.0), "6.75 µs");
        assert_eq!(format_duration(12_300_000.0), "12.30 ms");
        assert_eq!(format_duration(1_500_000_000.0), "1.500 s");
    }

    #[test]
    fn tally_reads_cargo_test_summary_lines() {
        let mut tally = Tally::default();
        tally.add_result_line(
            "test result: ok. 12 passed; 0 failed; 2 ignored; 0 measured; 0 filtered out; finished in 0.01s",
        );
        tally.add_result_line("test result: FAILED. 3 passed; 1 failed; 0 ignored; 0 measured");
        tally.add_result_line("running 4 tests");
        assert_eq!((tally.passed, tally.failed, tally.ignored), (15, 1, 2));
    }
}
