//! The command line refuses nonsense before it computes: the exit code is 1, and the
//! message names the file, the field, the line and column, or the folder.

mod support;

use support::{path_str, refused, root, umv};

#[test]
fn zero_runs_and_a_controller_named_twice_are_refused() {
    let out = tempfile::tempdir().expect("a folder");
    let stderr = refused(&[
        "sweep",
        "scenarios/usv_sweep.toml",
        "--runs",
        "0",
        "--out",
        path_str(out.path()),
    ]);
    assert!(stderr.contains("--runs 0"), "{stderr}");
    let stderr = refused(&[
        "sweep",
        "scenarios/usv_sweep.toml",
        "--runs",
        "1",
        "--controllers",
        "pid,pid",
        "--out",
        path_str(out.path()),
    ]);
    assert!(stderr.contains("`pid` is named twice"), "{stderr}");
    assert!(
        std::fs::read_dir(out.path())
            .expect("the folder")
            .next()
            .is_none(),
        "nothing may be written before a refusal"
    );
}

#[test]
fn a_sweep_into_a_folder_another_sweep_holds_is_refused() {
    let out = tempfile::tempdir().expect("a folder");
    let _held = umv_report::HeldFolder::acquire(out.path(), &[]).expect("free");
    let stderr = refused(&[
        "sweep",
        "scenarios/usv_sweep.toml",
        "--runs",
        "1",
        "--controllers",
        "pid",
        "--out",
        path_str(out.path()),
    ]);
    assert!(stderr.contains("another process is writing"), "{stderr}");
}

#[test]
fn a_scenario_error_names_the_file_the_field_the_line_and_the_column() {
    let dir = tempfile::tempdir().expect("a folder");
    let text = std::fs::read_to_string(root().join("scenarios/usv_paper.toml"))
        .expect("the shipped scenario")
        .replacen("duration_s = 240.0", "duration_s = -1e300", 1);
    let line = text
        .lines()
        .position(|l| l.starts_with("duration_s"))
        .expect("the line")
        + 1;
    let file = dir.path().join("bad.toml");
    std::fs::write(&file, text).expect("written");
    let stderr = refused(&["compare", path_str(&file)]);
    let expected = format!("{}:{line}:14: `duration_s`: -1e300", file.display());
    assert!(stderr.contains(&expected), "{stderr}\nexpected {expected}");
}

#[test]
fn shards_of_different_sweeps_do_not_merge() {
    let out = tempfile::tempdir().expect("a folder");
    let shard = |runs: &str, index: &str| {
        umv(&[
            "sweep",
            "scenarios/usv_sweep.toml",
            "--runs",
            runs,
            "--shard",
            &format!("{index}/2"),
            "--controllers",
            "pid",
            "--out",
            path_str(out.path()),
        ]);
        out.path().join(format!("runs-shard-{index}-of-2.csv"))
    };
    let first = shard("4", "0");
    let second = shard("3", "1");
    let merged = out.path().join("merged");
    let stderr = refused(&[
        "sweep",
        "merge",
        path_str(&merged),
        path_str(&first),
        path_str(&second),
    ]);
    assert!(
        stderr.contains(path_str(&first)) && stderr.contains(path_str(&second)),
        "{stderr}"
    );
    assert!(
        stderr.contains("4 runs") && stderr.contains("3 runs"),
        "{stderr}"
    );
}

/// `umv report` loads every scenario before it runs any: a missing second file is named and
/// nothing is written.
#[test]
fn a_report_with_a_missing_scenario_is_refused_before_running() {
    let out = tempfile::tempdir().expect("a folder");
    let folder = out.path().join("report");
    let stderr = refused(&[
        "report",
        "scenarios/bluerov2_mission.toml",
        "scenarios/no_such_scenario.toml",
        "--out",
        path_str(&folder),
    ]);
    assert!(stderr.contains("no_such_scenario.toml"), "{stderr}");
    assert!(!folder.exists());
}
