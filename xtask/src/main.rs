//! Project automation for umv, run as `cargo xtask <task>`.
//!
//! - `verify`: formatting, clippy, every test (unit, integration, doc), rustdoc with
//!   warnings denied, the `no_std` build of the controller core, and the robustness-bound
//!   property tests again at a high case count. Stops at the first failing step and ends
//!   with one summary line counting test passes and failures.
//! - `docs`: builds the rustdoc and regenerates the documents that come from runs
//!   (docs/REPRODUCTION.md, the report of `umv reproduce`).
//! - `bench`: runs every criterion benchmark and prints a table of medians.

use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode, Stdio};

use anyhow::{Context, Result, bail};

/// Case count for the second, thorough run of the robustness-bound property tests.
const HIGH_PROPTEST_CASES: &str = "4096";

/// The property tests that `verify` reruns at [`HIGH_PROPTEST_CASES`]: (package, test target,
/// name filter). These are the energy relations of the paper's Section III and the
/// never-emit-NaN guarantees.
const ROBUSTNESS_TESTS: &[(&str, &str, &str)] = &[("umv-ident", "lib", "energy::")];

/// Crates that must build without the standard library (issue 8: the controller core goes
/// onto a microcontroller).
const NO_STD_CRATES: &[&str] = &["umv-ident", "umv-inverse", "umv-control"];

fn main() -> ExitCode {
    let task = std::env::args().nth(1).unwrap_or_default();
    let result = match task.as_str() {
        "verify" => verify(),
        "docs" => docs(),
        "bench" => bench(),
        _ => {
            eprintln!("usage: cargo xtask <verify|docs|bench>");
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
    test_step(root, "tests", &["test", "--workspace"], &[], tally)?;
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
            &[("PROPTEST_CASES", HIGH_PROPTEST_CASES)],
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
    )
}

fn bench() -> Result<()> {
    let root = workspace_root()?;
    step(&root, "benchmarks", &["bench", "--workspace"], &[])
}

/// Runs one cargo step, streaming its output; fails if it fails.
fn step(root: &Path, name: &str, args: &[&str], envs: &[(&str, &str)]) -> Result<()> {
    println!("==> {name}: cargo {}", args.join(" "));
    let status = cargo(root, args, envs)
        .status()
        .with_context(|| format!("could not start cargo for step `{name}`"))?;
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
    if !status.success() {
        bail!("step `{name}` failed ({status})");
    }
    Ok(())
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
    use super::Tally;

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
