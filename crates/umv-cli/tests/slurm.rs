//! The Slurm scripts of docs/slurm run as a job array would run them (the array's variables
//! set by hand): the merged shards are byte for byte the unsharded sweep, and the merge
//! refuses to run with a shard missing.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// Runs `docs/slurm/<script>` with bash, the sweep's settings and `extra` in its
/// environment.
fn script(name: &str, out: &Path, extra: &[(&str, &str)]) -> Output {
    Command::new("bash")
        .arg(root().join("docs/slurm").join(name))
        .current_dir(root())
        .env("UMV", env!("CARGO_BIN_EXE_umv"))
        .env("SCENARIO", "scenarios/usv_sweep.toml")
        .env("RUNS", "3")
        .env("SEED", "7")
        .env("CONTROLLERS", "pid")
        .env("OUT", out)
        .envs(extra.iter().copied())
        .output()
        .expect("bash runs")
}

fn succeeded(output: &Output) -> bool {
    if !output.status.success() {
        eprintln!("{}", String::from_utf8_lossy(&output.stderr));
    }
    output.status.success()
}

#[test]
fn the_job_array_and_its_merge_reproduce_the_unsharded_sweep() {
    let folder = tempfile::tempdir().expect("a folder");
    let sharded = folder.path().join("sharded");
    for task in ["0", "1"] {
        let shard = script(
            "sweep_shard.sh",
            &sharded,
            &[
                ("SLURM_ARRAY_TASK_ID", task),
                ("SLURM_ARRAY_TASK_COUNT", "2"),
            ],
        );
        assert!(succeeded(&shard), "shard {task}");
    }
    let missing = script("sweep_merge.sh", &sharded, &[("SHARDS", "3")]);
    assert!(!missing.status.success(), "a merge with a shard missing");
    assert!(
        String::from_utf8_lossy(&missing.stderr).contains("expected 3 shard files"),
        "{}",
        String::from_utf8_lossy(&missing.stderr)
    );
    assert!(succeeded(&script(
        "sweep_merge.sh",
        &sharded,
        &[("SHARDS", "2")]
    )));
    let whole = folder.path().join("whole");
    let unsharded = Command::new(env!("CARGO_BIN_EXE_umv"))
        .current_dir(root())
        .args([
            "sweep",
            "scenarios/usv_sweep.toml",
            "--runs",
            "3",
            "--seed",
            "7",
        ])
        .args(["--controllers", "pid", "--out"])
        .arg(&whole)
        .output()
        .expect("umv runs");
    assert!(succeeded(&unsharded));
    let read = |folder: &Path| std::fs::read(folder.join("runs.csv")).expect("runs.csv");
    assert_eq!(read(&sharded), read(&whole));
}

#[test]
fn a_shard_outside_a_job_array_is_refused() {
    let folder = tempfile::tempdir().expect("a folder");
    let output = script("sweep_shard.sh", folder.path(), &[]);
    assert!(!output.status.success());
    assert!(
        String::from_utf8_lossy(&output.stderr).contains("job array"),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
}
