//! `run` → `identify` → `run` on simulated data: a closed-loop run's log identifies the
//! U-model structure of the shipped `scenarios/usv_identify.toml`, and the scenario runs
//! again from the model file, named in a scenario (`initialisation = { kind = "file", ... }`)
//! or on the command line (`--model-file`).

use std::path::Path;

mod support;

use support::{path_str, refused, umv, umv_in};

#[path = "../../../xtask/src/identify_workflow.rs"]
mod identify_workflow;
use identify_workflow::{IDENTIFY_SCENARIO, IDENTIFY_WORKFLOW};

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

/// The workflow's `identify` command with its log, scenario and model file replaced.
fn identify_command(log: &Path, scenario: &Path, model: &Path) -> Vec<String> {
    let identify = IDENTIFY_WORKFLOW[1];
    let (logged, fitted) = (identify[1], value_of(identify, "--out"));
    identify
        .iter()
        .map(|&arg| match arg {
            _ if arg == logged => path_str(log),
            IDENTIFY_SCENARIO => path_str(scenario),
            _ if arg == fitted => path_str(model),
            _ => arg,
        })
        .map(String::from)
        .collect()
}

/// The value that follows `flag` in a workflow command.
fn value_of<'a>(args: &[&'a str], flag: &str) -> &'a str {
    let at = args
        .iter()
        .position(|arg| *arg == flag)
        .unwrap_or_else(|| panic!("{args:?} has no {flag}"));
    args[at + 1]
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
    // The commands of docs/IDENTIFY.md, run in a temporary folder laid out as the workspace.
    let dir = tempfile::tempdir().expect("a folder");
    let scenario_copy = dir.path().join(IDENTIFY_SCENARIO);
    std::fs::create_dir_all(scenario_copy.parent().expect("a folder")).expect("created");
    std::fs::copy(SCENARIO, &scenario_copy).expect("copied");
    let &[run, identify, rerun] = IDENTIFY_WORKFLOW else {
        panic!("the workflow is run, identify, run");
    };
    let in_dir = |args: &[&str]| umv_in(dir.path(), args);
    let runs = dir.path().join(value_of(run, "--out"));
    let output = in_dir(run);
    let mut printed = vec![String::from_utf8_lossy(&output.stdout).to_string()];
    assert!(
        printed[0].contains("commands rudder_rad,thruster_cmd, outputs psi_rad,u_mps"),
        "{}",
        printed[0]
    );

    let model = dir.path().join(value_of(identify, "--out"));
    let output = in_dir(identify);
    let table = String::from_utf8_lossy(&output.stdout).to_string();
    printed.push(table.clone());
    assert!(table.contains("12000 rows at h = 0.01 s"), "{table}");
    // The figure of the held-out part: an SVG with a panel per output.
    let figure = std::fs::read_to_string(dir.path().join(value_of(identify, "--plot")))
        .expect("identify --plot writes its figure");
    assert!(figure.trim_start().starts_with("<svg"), "not an SVG");
    for caption in ["(a) ψ, predicted 0.2 s ahead", "(b) u, predicted 2 s ahead"] {
        assert!(figure.contains(caption), "the figure lacks `{caption}`");
    }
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
    let beside = model
        .strip_prefix(&runs)
        .expect("the model is written beside the runs");
    std::fs::write(
        &second,
        scenario(&format!(
            r#"{{ kind = "file", path = "{}" }}"#,
            beside.display()
        )),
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
    let output = in_dir(rerun);
    let again = std::fs::read(
        dir.path()
            .join(value_of(rerun, "--out"))
            .join("usv_identify_u-model.csv"),
    )
    .expect("a record");
    assert!(
        again == record,
        "--model-file and the scenario's file differ"
    );
    printed.push(String::from_utf8_lossy(&output.stdout).to_string());
    assert_documented(&printed);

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

/// Checks that docs/IDENTIFY.md shows every line the workflow's commands `printed` (run in a
/// folder laid out as the workspace, as `cargo xtask docs identify` runs them there).
fn assert_documented(printed: &[String]) {
    let doc = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../docs/IDENTIFY.md"
    ))
    .expect("docs/IDENTIFY.md");
    for line in printed.iter().flat_map(|text| text.lines()) {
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
    let model = dir.path().join("m.json");
    let identify = identify_command(&log, &scenario_file, &model);
    let stderr = refused(&identify.iter().map(String::as_str).collect::<Vec<_>>());
    let expected = format!("{}:3: column `psi_rad`: `NaN` is not finite", log.display());
    assert!(stderr.contains(&expected), "{stderr}\nexpected {expected}");
    assert!(!model.exists(), "no model file after a refusal");

    // The columns from an identification file instead: one the log lacks.
    let spec = dir.path().join("identify.toml");
    std::fs::write(
        &spec,
        "[columns]\ncommands = [\"rudder_rad\", \"thruster_cmd\"]\noutputs = [\"psi_rad\", \"r_radps\"]\n",
    )
    .expect("written");
    let stderr = refused(&[
        "identify",
        path_str(&log),
        "--spec",
        path_str(&spec),
        "--scenario",
        path_str(&scenario_file),
        "--controller",
        "u-model",
        "--out",
        path_str(&model),
    ]);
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
    let refused_with = |model: Option<String>| {
        let file = dir.path().join("model.json");
        match model {
            Some(text) => std::fs::write(&file, text).expect("written"),
            None => drop(std::fs::remove_file(&file)),
        }
        let stderr = refused(&[
            "run",
            path_str(&scenario_file),
            "--out",
            path_str(&dir.path().join("runs")),
        ]);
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
    let stderr = refused_with(Some(model_json("[20, 100]", 0.01)));
    assert!(
        stderr.contains("its structure differs from `settings.model`"),
        "{stderr}"
    );
    let stderr = refused_with(Some(model_json("[20, 200]", 0.1)));
    assert!(
        stderr.contains("fitted at a sample period of 0.1 s, the scenario's is 0.01 s"),
        "{stderr}"
    );
    let stderr = refused_with(Some(
        model_json("[20, 200]", 0.01).replace("0.01, ", "1e300, "),
    ));
    assert!(stderr.contains("out of range"), "{stderr}");
    let stderr = refused_with(Some("{ not json".into()));
    assert!(stderr.contains("not a saved U-model"), "{stderr}");
    refused_with(None);

    let stderr = refused(&[
        "run",
        SCENARIO,
        "--controller",
        "pid",
        "--model-file",
        "m.json",
        "--out",
        path_str(&dir.path().join("runs")),
    ]);
    assert!(
        stderr.contains("--model-file: `pid` is not a U-model controller"),
        "{stderr}"
    );
}
