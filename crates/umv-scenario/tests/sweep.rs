//! The `[sweep]` tables of the shipped sweep scenarios: each carries its base scenario
//! unchanged, and every malformed entry is refused under its own field.

use umv_scenario::{ControllerSpec, Scenario, ScenarioError};

use crate::support::{scenario, text};

#[test]
fn sweep_scenarios_carry_their_base_scenarios_unchanged() {
    for (sweep_file, base_file) in [
        ("rov_sweep.toml", "rov_realistic.toml"),
        ("usv_sweep.toml", "usv_realistic.toml"),
    ] {
        let mut swept = scenario(sweep_file);
        let base = scenario(base_file);
        assert!(swept.sweep.is_some() && base.sweep.is_none());
        let extras: Vec<String> = swept
            .controllers
            .iter()
            .map(|c| c.name().to_string())
            .filter(|name| base.controller(name).is_err())
            .collect();
        assert_eq!(
            extras,
            ["u-model-adaptive-mu0.3", "u-model-adaptive-kappa0.9"],
            "{sweep_file}"
        );
        // The variants differ from u-model-adaptive in the learning rate only.
        let reference = base.controller("u-model-adaptive").expect("exists");
        for extra in &extras {
            let mut variant = swept.controller(extra).expect("exists").clone();
            let (ControllerSpec::Umodel(variant_spec), ControllerSpec::Umodel(reference_spec)) =
                (&mut variant, reference)
            else {
                panic!("U-models")
            };
            variant_spec.name = reference_spec.name.clone();
            variant_spec.settings.adaptation.learning_rate =
                reference_spec.settings.adaptation.learning_rate;
            assert_eq!(&variant, reference, "{extra}");
        }
        swept
            .controllers
            .retain(|c| !extras.iter().any(|e| e == c.name()));
        swept.name = base.name.clone();
        swept.description = base.description.clone();
        swept.sweep = None;
        assert_eq!(swept, base, "{sweep_file} has drifted from {base_file}");
    }
}

/// The field a refused scenario text names.
fn refused_field(text: &str) -> String {
    match Scenario::from_toml(text, "bad.toml") {
        Err(ScenarioError::Invalid { field, .. }) => field,
        other => panic!("expected a refusal, got {other:?}"),
    }
}

#[test]
fn invalid_sweep_tables_name_the_field() {
    let text = text("rov_sweep.toml");
    let cases: [(&str, &str, &str); 9] = [
        (
            "error_bound = [0.5, 0.5, 0.5]",
            "error_bound = [0.5, 0.5]",
            "sweep.success.error_bound",
        ),
        (
            "settling_allowance_s = 15.0",
            "settling_allowance_s = -1.0",
            "sweep.success.settling_allowance_s",
        ),
        (
            "mass_scale = [0.7, 1.3]",
            "mass_scale = [0.0, 1.3]",
            "sweep.uncertainty.mass_scale",
        ),
        (
            "inertia_scale = [0.7, 1.3]",
            "inertia_scale = [1.3, 0.7]",
            "sweep.uncertainty.inertia_scale",
        ),
        (
            "label = \"thruster_dead\"\nprobability = 0.1",
            "label = \"thruster_dead\"\nprobability = 1.1",
            "sweep.faults[0].probability",
        ),
        (
            "thruster = [0, 3], efficiency = [0.0, 0.0]",
            "thruster = [0, 4], efficiency = [0.0, 0.0]",
            "sweep.faults[0].event",
        ),
        (
            "event = { time_s = [5.0, 35.0], kind = \"thruster_efficiency\", thruster = [0, 3], efficiency = [0.0, 0.0] }",
            "event = { time_s = [5.0, 45.0], kind = \"thruster_efficiency\", thruster = [0, 3], efficiency = [0.0, 0.0] }",
            "sweep.faults[0].event.time_s",
        ),
        (
            "label = \"payload\"",
            "label = \"current\"",
            "sweep.faults[8].label",
        ),
        (
            "kind = \"rov\"\nmass_scale",
            "kind = \"usv_paper\"\nmass_scale",
            "sweep.uncertainty",
        ),
    ];
    for (old, new, field) in cases {
        assert!(text.contains(old), "{old}");
        let got = refused_field(&text.replacen(old, new, 1));
        assert!(
            got.starts_with(field),
            "{new}: field `{got}`, expected `{field}`"
        );
    }
    let heavy = text.replace("probability = 0.1\n", "probability = 0.2\n");
    assert_eq!(refused_field(&heavy), "sweep.faults");
}
