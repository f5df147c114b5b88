//! The identification file of `umv identify` and the file initialisation of a U-model.

use std::path::{Path, PathBuf};

use umv_scenario::{ControllerSpec, IdentifySpec, Initialisation, Scenario, ScenarioError};

use crate::support::bilinear;

const SPEC: &str = r#"
held_out_fraction = 0.3

[columns]
commands = ["u1", "u2"]
outputs = ["y1", "y2"]

[model]
outputs = 2
inputs = 2
degree = 1
free_response = { linear = { lags = 1, coupled = true }, bias = true }
"#;

/// `text` written to a file of its own in the system's temporary folder.
fn written(name: &str, text: &str) -> PathBuf {
    let path = std::env::temp_dir().join(format!("umv-{}-{name}", std::process::id()));
    std::fs::write(&path, text).expect("written");
    path
}

#[test]
fn an_identification_file_reads_with_defaults_and_validates() {
    let path = written("identify.toml", SPEC);
    let spec = IdentifySpec::from_file(&path).expect("valid");
    assert_eq!(spec.columns.time, "t_s");
    assert_eq!(spec.held_out_fraction, 0.3);
    assert_eq!(spec.model.as_ref().map(|m| m.inputs), Some(2));
    spec.validate().expect("valid");
}

#[test]
fn an_unknown_field_names_the_file_and_the_line() {
    let path = written(
        "unknown.toml",
        &SPEC.replace("held_out_fraction", "held_out"),
    );
    let err = IdentifySpec::from_file(&path).expect_err("an unknown field");
    let ScenarioError::Invalid {
        field, line_column, ..
    } = &err
    else {
        panic!("{err:?}");
    };
    assert_eq!(field, "held_out", "{err}");
    assert_eq!(line_column.map(|(line, _)| line), Some(2), "{err}");
    assert!(
        err.to_string().starts_with(&path.display().to_string()),
        "{err}"
    );
}

#[test]
fn each_inconsistent_identification_is_refused_by_field() {
    let path = written("base.toml", SPEC);
    let base = IdentifySpec::from_file(&path).expect("valid");
    let refused = |change: &dyn Fn(&mut IdentifySpec)| {
        let mut spec = base.clone();
        change(&mut spec);
        let err = spec.validate().expect_err("refused");
        (err.field, err.reason)
    };
    let (field, reason) = refused(&|s| s.columns.outputs[1] = "u1".into());
    assert_eq!(field, "columns");
    assert!(reason.contains("`u1` is named twice"), "{reason}");
    let (field, reason) = refused(&|s| s.columns.time = " ".into());
    assert_eq!(field, "columns");
    assert!(reason.contains("empty"), "{reason}");
    for fraction in [0.0, 1.0, f64::NAN] {
        let (field, _) = refused(&|s| s.held_out_fraction = fraction);
        assert_eq!(field, "held_out_fraction");
    }
    let (field, reason) = refused(&|s| {
        s.columns.commands.pop();
    });
    assert_eq!(field, "columns.commands");
    assert!(
        reason.contains("1 columns named, the model has 2 inputs"),
        "{reason}"
    );
    let (field, reason) = refused(&|s| s.model = None);
    assert_eq!(field, "model");
    assert!(reason.contains("no U-model structure"), "{reason}");
    let (field, _) = refused(&|s| {
        if let Some(model) = &mut s.model {
            model.degree = 0;
        }
    });
    assert_eq!(field, "model");
}

/// [`bilinear`] at 1 s with a U-model that starts from the file `PATH`.
fn file_scenario() -> String {
    bilinear(
        "1.0",
        r#"
[[controllers]]
kind = "umodel"
name = "u"
settings.model = { outputs = 2, inputs = 2, degree = 1 }
initialisation = { kind = "file", path = "PATH" }
"#,
    )
}

fn model_path(scenario: &Scenario) -> &Path {
    match &scenario.controllers[0] {
        ControllerSpec::Umodel(spec) => match &spec.initialisation {
            Initialisation::File { path } => path,
            other => panic!("{other:?}"),
        },
        other => panic!("{other:?}"),
    }
}

#[test]
fn a_model_path_is_relative_to_the_scenario_file() {
    let text = file_scenario().replace("PATH", "models/m.json");
    let mut scenario = Scenario::from_toml(&text, "t.toml").expect("valid");
    assert_eq!(model_path(&scenario), Path::new("models/m.json"));
    scenario.resolve_paths(Path::new("studies"));
    assert_eq!(model_path(&scenario), Path::new("studies/models/m.json"));
    let file = written("scenario.toml", &text);
    let scenario = Scenario::from_file(&file).expect("valid");
    let folder = file.parent().expect("a folder");
    assert_eq!(model_path(&scenario), folder.join("models/m.json"));

    let absolute = file_scenario().replace("PATH", "/data/m.json");
    let mut scenario = Scenario::from_toml(&absolute, "t.toml").expect("valid");
    scenario.resolve_paths(Path::new("studies"));
    assert_eq!(model_path(&scenario), Path::new("/data/m.json"));
}

#[test]
fn an_empty_model_path_is_refused() {
    let err =
        Scenario::from_toml(&file_scenario().replace("PATH", ""), "t.toml").expect_err("empty");
    let ScenarioError::Invalid { field, reason, .. } = &err else {
        panic!("{err:?}");
    };
    assert_eq!(field, "controllers[0].initialisation.path");
    assert!(reason.contains("must name a model file"), "{reason}");
}
