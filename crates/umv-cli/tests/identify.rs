//! `run` → `identify` → `run` on simulated data: a closed-loop run's log identifies the
//! scenario's U-model structure, and the scenario runs again from the model file.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// Standard deviation of the measurement noise on ψ (rad) and u (m/s) in the logged run.
const NOISE_STD: f64 = 0.005;

/// The paper's USV with rudder and thruster limits, PID tracking a heading that steps every
/// 10 s and a speed that steps every 20 s, with measurement noise; and a U-model whose
/// free response is linear in every output and its velocity plus a bias (coupled), linear
/// in the input: the span of the ARX baseline of its orders. `initialisation` is the
/// U-model's.
fn scenario(initialisation: &str) -> String {
    format!(
        r#"
name = "usv_identify"
sample_period_s = 0.01
duration_s = 120.0
seed = 3
noise_std = [{NOISE_STD}, {NOISE_STD}]

[plant]
kind = "usv_paper"
params = {{ rudder_limit_rad = 0.6109, thruster_command_limit = 2.0 }}

[reference]
channels = [
    {{ times_s = [0.0, 10.0, 20.0, 30.0, 40.0, 50.0, 60.0, 70.0, 80.0, 90.0, 100.0, 110.0], values = [10.0, -5.0, 20.0, 0.0, 15.0, -10.0, 5.0, 25.0, -15.0, 10.0, 0.0, 20.0], unit = "degrees" }},
    {{ times_s = [0.0, 20.0, 40.0, 60.0, 80.0, 100.0], values = [0.3, 0.7, 0.2, 0.9, 0.5, 0.1] }},
]

[[controllers]]
kind = "pid"
name = "pid"
channels = [
    {{ kp = 3.0, ki = 0.01, kd = 2.0, derivative_filter_s = 0.05 }},
    {{ kp = 1.0, ki = 1.0, kd = 0.01 }},
]

[[controllers]]
kind = "umodel"
name = "u-model"
settings.model = {{ outputs = 2, inputs = 2, degree = 1, horizon = [20, 200], initial_parameter = 0.0, input_scale = [0.6, 2.0], output_scale = [0.5, 1.0], free_response = {{ linear = {{ difference_scale = [0.001, 0.001], coupled = true }}, bias = true }} }}
settings.filter = {{ kind = "first_order", time_constants_s = [0.3, 2.0] }}
settings.adaptive = false
initialisation = {initialisation}
"#
    )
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
    let dir = tempfile::tempdir().expect("a folder");
    let first = dir.path().join("first.toml");
    let batch = r#"{ kind = "batch", duration_s = 60.0, excitation = { kind = "random_steps", amplitude = [0.6, 2.0], min_hold_s = 1.0, max_hold_s = 5.0 } }"#;
    std::fs::write(&first, scenario(batch)).expect("written");
    let runs = dir.path().join("runs");
    let output = umv(&[
        "run",
        path_str(&first),
        "--controller",
        "pid",
        "--out",
        path_str(&runs),
        "--log-csv",
    ]);
    let stdout = String::from_utf8_lossy(&output.stdout);
    assert!(
        stdout.contains("commands rudder_rad,thruster_cmd, outputs psi_rad,u_mps"),
        "{stdout}"
    );
    let log: PathBuf = runs.join("usv_identify_pid_log.csv");

    let model = dir.path().join("model.json");
    let output = umv(&[
        "identify",
        path_str(&log),
        "--scenario",
        path_str(&first),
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
    assert!(table.contains("12000 rows at h = 0.01 s"), "{table}");
    for name in ["psi_rad", "u_mps"] {
        let (umodel, arx) = rms_of(&table, name);
        // The target y_{k+H} carries its own measurement noise, independent of everything
        // measured up to k: no predictor's RMS can be below it (a fit that saw the held-out
        // targets, or a log of the noise-free outputs, could be).
        assert!(umodel >= 0.9 * NOISE_STD, "{name}: {umodel} below the noise\n{table}");
        // The U-model's regressor spans exactly the ARX baseline's (y, Δy of every output,
        // u, 1): the two least-squares fits, made by independent code, predict alike; the
        // table prints five significant digits.
        assert!(
            (umodel / arx - 1.0).abs() < 1e-4,
            "{name}: U-model {umodel}, ARX {arx}\n{table}"
        );
    }

    // The same scenario with the U-model starting from the file (relative to the scenario).
    let second = dir.path().join("second.toml");
    std::fs::write(&second, scenario(r#"{ kind = "file", path = "model.json" }"#))
        .expect("written");
    let output = umv(&[
        "run",
        path_str(&second),
        "--controller",
        "u-model",
        "--out",
        path_str(&runs),
    ]);
    let stdout = String::from_utf8_lossy(&output.stdout);
    assert!(stdout.contains("u-model: 12000 samples"), "{stdout}");
    let from_file = tracking_mse(&runs.join("usv_identify_u-model.csv"));

    // The same structure batch-fitted on 60 s of open-loop excitation of the true plant
    // (the scenario's own initialisation): the model identified from the noisy closed-loop
    // log must control about as well, within half again its summed MSE.
    let batch = dir.path().join("batch");
    umv(&["run", path_str(&first), "--controller", "u-model", "--out", path_str(&batch)]);
    let from_excitation = tracking_mse(&batch.join("usv_identify_u-model.csv"));
    assert!(
        from_file <= 1.5 * from_excitation,
        "summed tracking MSE {from_file} from the log's model, {from_excitation} from the excitation's"
    );
}

/// The summed tracking MSE of ψ and u of a record CSV, after checking that the run went to
/// its end with every signal finite (the model outputs, NaN until the first prediction at
/// the horizon, aside).
fn tracking_mse(path: &Path) -> f64 {
    let text = std::fs::read_to_string(path).expect("a record");
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().expect("a header").split(',').collect();
    let rows: Vec<Vec<f64>> = lines
        .map(|line| {
            line.split(',')
                .map(|cell| cell.parse().expect("a number"))
                .collect()
        })
        .collect();
    assert_eq!(rows.len(), 12_000, "{}", path.display());
    for (name, column) in header.iter().zip(0..) {
        assert!(
            name.starts_with("model_") || rows.iter().all(|row| row[column].is_finite()),
            "{}: `{name}` is not finite",
            path.display()
        );
    }
    let column = |name: &str| header.iter().position(|h| *h == name).expect("a column");
    ["psi_rad", "u_mps"]
        .iter()
        .map(|channel| {
            let (r, y) = (column(&format!("ref_{channel}")), column(channel));
            rows.iter().map(|row| (row[r] - row[y]).powi(2)).sum::<f64>() / rows.len() as f64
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
    assert!(!dir.path().join("m.json").exists(), "no model file after a refusal");
}
