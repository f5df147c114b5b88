//! `run` → `identify` → `run` on simulated data: a closed-loop run's log identifies the
//! U-model structure of the shipped `scenarios/usv_identify.toml`, and the scenario runs
//! again from the model file, named in a scenario (`initialisation = { kind = "file", ... }`)
//! or on the command line (`--model-file`).

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The scenario of docs/IDENTIFY.md: the paper's USV under PID with measurement noise, and
/// a U-model whose free response is linear in every output and its velocity plus a bias
/// (coupled), linear in the input: the span of the ARX baseline of its orders.
const SCENARIO: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../scenarios/usv_identify.toml"
);

/// The U-model's initialisation in [`SCENARIO`]: a batch fit of open-loop excitation.
const BATCH: &str = r#"initialisation = { kind = "batch", duration_s = 60.0, excitation = { kind = "random_steps", amplitude = [0.6, 2.0], min_hold_s = 1.0, max_hold_s = 5.0 } }"#;

/// [`SCENARIO`] with the U-model's `initialisation = {initialisation}`.
fn scenario(initialisation: &str) -> String {
    let text = std::fs::read_to_string(SCENARIO).expect("the shipped scenario");
    assert!(text.contains(BATCH), "{SCENARIO} no longer has {BATCH}");
    text.replace(BATCH, &format!("initialisation = {initialisation}"))
}

/// The measurement noise standard deviation of [`SCENARIO`] (the same on ψ, rad, and u, m/s).
fn noise_std() -> f64 {
    let scenario = umv_scenario::Scenario::from_file(Path::new(SCENARIO)).expect("valid");
    assert!(
        scenario.noise_std.len() == 2 && scenario.noise_std[0] == scenario.noise_std[1],
        "{:?}",
        scenario.noise_std
    );
    scenario.noise_std[0]
}

fn umv(args: &[&str]) -> Output {
    let output = Command::new(env!("CARGO_BIN_EXE_umv"))
        .args(args)
        .output()
        .expect("the umv binary runs");
    assert!(
        output.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&output.stderr)
    );
    output
}

fn path_str(path: &Path) -> &str {
    path.to_str().expect("a UTF-8 path")
}

/// The (U-model, ARX) held-out RMS of output `name` from `umv identify`'s table.
fn rms_of(table: &str, name: &str) -> (f64, f64) {
    let row = table
        .lines()
        .find(|line| line.trim_start_matches('|').trim().starts_with(name))
        .unwrap_or_else(|| panic!("no row for {name} in\n{table}"));
    let cells: Vec<&str> = row.split('|').map(str::trim).collect();
    let number = |i: usize| cells[i].parse::<f64>().unwrap_or_else(|_| panic!("{row}"));
    (number(3), number(4))
}

#[test]
fn a_logged_run_identifies_a_model_that_runs_again() {
    // The commands of docs/IDENTIFY.md, in a temporary folder laid out as the workspace.
    let dir = tempfile::tempdir().expect("a folder");
    let runs = dir.path().join("results/identify");
    let output = umv(&["run", SCENARIO, "--out", path_str(&runs), "--log-csv"]);
    let mut printed = vec![String::from_utf8_lossy(&output.stdout).to_string()];
    assert!(
        printed[0].contains("commands rudder_rad,thruster_cmd, outputs psi_rad,u_mps"),
        "{}",
        printed[0]
    );
    let log: PathBuf = runs.join("usv_identify_pid_log.csv");

    let model = runs.join("usv_identify_model.json");
    let output = umv(&[
        "identify",
        path_str(&log),
        "--scenario",
        SCENARIO,
        "--controller",
        "u-model",
        "--commands",
        "rudder_rad,thruster_cmd",
        "--outputs",
        "psi_rad,u_mps",
        "--out",
        path_str(&model),
    ]);
    let table = String::from_utf8_lossy(&output.stdout).to_string();
    printed.push(table.clone());
    assert!(table.contains("12000 rows at h = 0.01 s"), "{table}");
    let noise = noise_std();
    for name in ["psi_rad", "u_mps"] {
        let (umodel, arx) = rms_of(&table, name);
        // The target y_{k+H} carries its own measurement noise, independent of everything
        // measured up to k: no predictor's RMS can be below it (a fit that saw the held-out
        // targets, or a log of the noise-free outputs, could be).
        assert!(
            umodel >= 0.9 * noise,
            "{name}: {umodel} below the noise {noise}\n{table}"
        );
        // The U-model's regressor spans exactly the ARX baseline's (y, Δy of every output,
        // u, 1): the two least-squares fits, made by independent code, predict alike; the
        // table prints five significant digits.
        assert!(
            (umodel / arx - 1.0).abs() < 1e-4,
            "{name}: U-model {umodel}, ARX {arx}\n{table}"
        );
    }

    // The scenario with the U-model starting from the file, named in the scenario (relative
    // to it) ...
    let second = runs.join("second.toml");
    std::fs::write(
        &second,
        scenario(r#"{ kind = "file", path = "usv_identify_model.json" }"#),
    )
    .expect("written");
    let from_scenario = dir.path().join("from-scenario");
    let output = umv(&[
        "run",
        path_str(&second),
        "--controller",
        "u-model",
        "--out",
        path_str(&from_scenario),
    ]);
    let stdout = String::from_utf8_lossy(&output.stdout);
    assert!(stdout.contains("u-model: 12000 samples"), "{stdout}");
    let record = std::fs::read(from_scenario.join("usv_identify_u-model.csv")).expect("a record");
    let from_file = tracking_mse(&record);

    // ... or on the command line: the same run, to the byte.
    let from_option = runs.join("from-file");
    let output = umv(&[
        "run",
        SCENARIO,
        "--controller",
        "u-model",
        "--model-file",
        path_str(&model),
        "--out",
        path_str(&from_option),
    ]);
    let again = std::fs::read(from_option.join("usv_identify_u-model.csv")).expect("a record");
    assert!(
        again == record,
        "--model-file and the scenario's file differ"
    );
    printed.push(String::from_utf8_lossy(&output.stdout).to_string());
    assert_documented(&printed, dir.path());

    // The same structure batch-fitted on 60 s of open-loop excitation of the true plant
    // (the scenario's own initialisation, run by the first command): the model identified
    // from the noisy closed-loop log must control about as well, within half again its
    // summed MSE.
    let record = std::fs::read(runs.join("usv_identify_u-model.csv")).expect("a record");
    let from_excitation = tracking_mse(&record);
    assert!(
        from_file <= 1.5 * from_excitation,
        "summed tracking MSE {from_file} from the log's model, {from_excitation} from the excitation's"
    );
}

/// Checks that docs/IDENTIFY.md shows what the workflow's commands `printed` (run in
/// `folder` as `cargo xtask docs identify` runs them in the workspace): every line, with the
/// folder's path taken out.
fn assert_documented(printed: &[String], folder: &Path) {
    let doc = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../docs/IDENTIFY.md"
    ))
    .expect("docs/IDENTIFY.md");
    let prefix = format!("{}/", folder.display());
    for line in printed.iter().flat_map(|text| text.lines()) {
        let line = line.replace(&prefix, "");
        assert!(
            doc.lines().any(|documented| documented == line),
            "docs/IDENTIFY.md is stale (run `cargo xtask docs identify`): it lacks\n{line}"
        );
    }
}

/// The summed tracking MSE of ψ and u of a record CSV, after checking that the run went to
/// its end with every signal finite (the model outputs, NaN until the first prediction at
/// the horizon, aside).
fn tracking_mse(record: &[u8]) -> f64 {
    let text = std::str::from_utf8(record).expect("UTF-8");
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().expect("a header").split(',').collect();
    let rows: Vec<Vec<f64>> = lines
        .map(|line| {
            line.split(',')
                .map(|cell| cell.parse().expect("a number"))
                .collect()
        })
        .collect();
    assert_eq!(rows.len(), 12_000);
    for (name, column) in header.iter().zip(0..) {
        assert!(
            name.starts_with("model_") || rows.iter().all(|row| row[column].is_finite()),
            "`{name}` is not finite"
        );
    }
    let column = |name: &str| header.iter().position(|h| *h == name).expect("a column");
    ["psi_rad", "u_mps"]
        .iter()
        .map(|channel| {
            let (r, y) = (column(&format!("ref_{channel}")), column(channel));
            rows.iter()
                .map(|row| (row[r] - row[y]).powi(2))
                .sum::<f64>()
                / rows.len() as f64
        })
        .sum()
}

#[test]
fn a_malformed_log_is_refused_naming_the_line_and_the_column() {
    let dir = tempfile::tempdir().expect("a folder");
    let scenario_file = dir.path().join("s.toml");
    std::fs::write(&scenario_file, scenario(r#"{ kind = "configured" }"#)).expect("written");
    let log = dir.path().join("log.csv");
    std::fs::write(
        &log,
        "t_s,rudder_rad,thruster_cmd,psi_rad,u_mps\n0,0,0,0,0\n0.01,0,0,NaN,0\n",
    )
    .expect("written");
    let output = Command::new(env!("CARGO_BIN_EXE_umv"))
        .args([
            "identify",
            path_str(&log),
            "--scenario",
            path_str(&scenario_file),
            "--controller",
            "u-model",
            "--commands",
            "rudder_rad,thruster_cmd",
            "--outputs",
            "psi_rad,u_mps",
            "--out",
            path_str(&dir.path().join("m.json")),
        ])
        .output()
        .expect("the umv binary runs");
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(1), "{stderr}");
    let expected = format!("{}:3: column `psi_rad`: `NaN` is not finite", log.display());
    assert!(stderr.contains(&expected), "{stderr}\nexpected {expected}");
    assert!(
        !dir.path().join("m.json").exists(),
        "no model file after a refusal"
    );

    // The columns from an identification file instead: one the log lacks.
    let spec = dir.path().join("identify.toml");
    std::fs::write(
        &spec,
        "[columns]\ncommands = [\"rudder_rad\", \"thruster_cmd\"]\noutputs = [\"psi_rad\", \"r_radps\"]\n",
    )
    .expect("written");
    let output = Command::new(env!("CARGO_BIN_EXE_umv"))
        .args(["identify", path_str(&log), "--spec", path_str(&spec)])
        .args([
            "--scenario",
            path_str(&scenario_file),
            "--controller",
            "u-model",
        ])
        .args(["--out", path_str(&dir.path().join("m.json"))])
        .output()
        .expect("the umv binary runs");
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(1), "{stderr}");
    let expected = format!(
        "{}:1: column `r_radps`: not in the header (it has: t_s, rudder_rad, thruster_cmd, psi_rad, u_mps)",
        log.display()
    );
    assert!(stderr.contains(&expected), "{stderr}\nexpected {expected}");
}

/// A model file of [`SCENARIO`]'s U-model structure with `horizon` and
/// `sample_period_s`, every parameter 0.01 (2 rows of 7).
fn model_json(horizon: &str, sample_period_s: f64) -> String {
    format!(
        r#"{{
  "config": {{
    "outputs": 2, "inputs": 2, "degree": 1,
    "free_response": {{ "linear": {{ "lags": 0, "difference_scale": [0.001, 0.001], "coupled": true }}, "bias": true }},
    "horizon": {horizon}, "input_scale": [0.6, 2.0], "output_scale": [0.5, 1.0], "initial_parameter": 0.0
  }},
  "parameters": [{}],
  "sample_period_s": {sample_period_s}
}}"#,
        vec!["0.01"; 14].join(", ")
    )
}

#[test]
fn a_model_file_that_does_not_fit_the_scenario_is_refused() {
    let dir = tempfile::tempdir().expect("a folder");
    let scenario_file = dir.path().join("s.toml");
    std::fs::write(
        &scenario_file,
        scenario(r#"{ kind = "file", path = "model.json" }"#),
    )
    .expect("written");
    let refused = |model: Option<String>| {
        let file = dir.path().join("model.json");
        match model {
            Some(text) => std::fs::write(&file, text).expect("written"),
            None => drop(std::fs::remove_file(&file)),
        }
        let output = Command::new(env!("CARGO_BIN_EXE_umv"))
            .args(["run", path_str(&scenario_file), "--out"])
            .arg(dir.path().join("runs"))
            .output()
            .expect("the umv binary runs");
        let stderr = String::from_utf8_lossy(&output.stderr).to_string();
        assert_eq!(output.status.code(), Some(1), "{stderr}");
        assert!(
            stderr.contains("`controllers[1]`: controller `u-model`: initialisation.path"),
            "{stderr}"
        );
        stderr
    };
    // The file fits: the run goes ahead.
    std::fs::write(dir.path().join("model.json"), model_json("[20, 200]", 0.01)).expect("written");
    let output = umv(&[
        "run",
        path_str(&scenario_file),
        "--controller",
        "pid",
        "--out",
        path_str(&dir.path().join("runs")),
    ]);
    assert!(output.status.success());
    let stderr = refused(Some(model_json("[20, 100]", 0.01)));
    assert!(
        stderr.contains("its structure differs from `settings.model`"),
        "{stderr}"
    );
    let stderr = refused(Some(model_json("[20, 200]", 0.1)));
    assert!(
        stderr.contains("fitted at a sample period of 0.1 s, the scenario's is 0.01 s"),
        "{stderr}"
    );
    let stderr = refused(Some(
        model_json("[20, 200]", 0.01).replace("0.01, ", "1e300, "),
    ));
    assert!(stderr.contains("out of range"), "{stderr}");
    let stderr = refused(Some("{ not json".into()));
    assert!(stderr.contains("not a saved U-model"), "{stderr}");
    refused(None);

    let output = Command::new(env!("CARGO_BIN_EXE_umv"))
        .args([
            "run",
            SCENARIO,
            "--controller",
            "pid",
            "--model-file",
            "m.json",
        ])
        .args(["--out", path_str(&dir.path().join("runs"))])
        .output()
        .expect("the umv binary runs");
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains("--model-file: `pid` is not a U-model controller"),
        "{stderr}"
    );
}
