//! The `run` → `identify` → `run` workflow of docs/IDENTIFY.md, in one place for its two
//! users: `cargo xtask docs identify` runs it from the workspace root and writes what it
//! prints into the document, and umv-cli's integration test (`tests/identify.rs`, which
//! includes this file by `#[path]`) runs it in a temporary folder laid out as the workspace
//! and checks that the document shows what it printed. Plain data, no dependencies.

/// The scenario the workflow runs, relative to the workspace root.
pub const IDENTIFY_SCENARIO: &str = "scenarios/usv_identify.toml";

/// The arguments of each `umv` command, run from the workspace root in this order: a
/// logged run, the identification of its PID log, and the U-model's run from the model
/// file.
pub const IDENTIFY_WORKFLOW: &[&[&str]] = &[
    &[
        "run",
        IDENTIFY_SCENARIO,
        "--out",
        "results/identify",
        "--log-csv",
    ],
    &[
        "identify",
        "results/identify/usv_identify_pid_log.csv",
        "--scenario",
        IDENTIFY_SCENARIO,
        "--controller",
        "u-model",
        "--commands",
        "rudder_rad,thruster_cmd",
        "--outputs",
        "psi_rad,u_mps",
        "--out",
        "results/identify/usv_identify_model.json",
        "--plot",
        "results/identify/usv_identify_fit.svg",
    ],
    &[
        "run",
        IDENTIFY_SCENARIO,
        "--controller",
        "u-model",
        "--model-file",
        "results/identify/usv_identify_model.json",
        "--out",
        "results/identify/from-file",
    ],
];
