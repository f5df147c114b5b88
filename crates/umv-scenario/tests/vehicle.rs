//! Described vehicles in scenarios: a vehicle file is read relative to the scenario and held
//! inline; every malformed vehicle is refused naming the file (the scenario's or the vehicle
//! file's), the field and the reason.

use std::path::PathBuf;

use umv_plant::VehicleDescription;
use umv_scenario::{EventSpec, PlantSpec, Scenario, ScenarioError};

/// A scenario with the vehicle `plant` (TOML lines of `[plant]`) and three tracked channels.
fn with_plant(plant: &str) -> String {
    format!(
        r#"
name = "v"
sample_period_s = 0.01
duration_s = 10.0

[plant]
kind = "vehicle"
{plant}

[reference]
channels = [
    {{ times_s = [0.0], values = [1.0] }},
    {{ times_s = [0.0], values = [1.0] }},
    {{ times_s = [0.0], values = [1.0] }},
]

[[controllers]]
kind = "pid"
name = "pid"
channels = [{{ kp = 1.0 }}, {{ kp = 1.0 }}, {{ kp = 1.0 }}]
"#
    )
}

/// Where the test scenarios "lie": this crate's folder, two levels below `vehicles/`.
fn scenario_path() -> String {
    format!("{}/t.toml", env!("CARGO_MANIFEST_DIR"))
}

const BLUEROV2: &str = "file = \"../../vehicles/bluerov2_heavy.toml\"";

/// The refusal of `text` read from [`scenario_path`]: (file, field, reason).
fn refusal(text: &str) -> (String, String, String) {
    match Scenario::from_toml(text, &scenario_path()) {
        Err(ScenarioError::Invalid {
            file,
            field,
            reason,
            ..
        }) => (file, field, reason),
        other => panic!("expected a refusal, got {other:?}"),
    }
}

/// The text of the shipped BlueROV2 Heavy file.
fn bluerov2_file() -> String {
    std::fs::read_to_string(
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../vehicles/bluerov2_heavy.toml"),
    )
    .expect("the shipped vehicle")
}

/// A scenario holding the BlueROV2 Heavy's file, edited by `edit`, inline as
/// `[plant.description]`.
fn inline_bluerov2(edit: impl Fn(String) -> String) -> String {
    let description: toml::Table = toml::from_str(&edit(bluerov2_file())).expect("TOML");
    let mut plant = toml::Table::new();
    plant.insert("kind".into(), "vehicle".into());
    plant.insert("description".into(), description.into());
    let mut root = toml::Table::new();
    root.insert("plant".into(), plant.into());
    let rest = with_plant("").replace("[plant]\nkind = \"vehicle\"\n", "");
    format!("{rest}\n{}", toml::to_string(&root).expect("TOML"))
}

#[test]
fn a_vehicle_file_is_read_relative_to_the_scenario_and_held_inline() {
    let scenario = Scenario::from_toml(&with_plant(BLUEROV2), &scenario_path())
        .unwrap_or_else(|e| panic!("{e}"));
    let PlantSpec::Vehicle(spec) = &scenario.plant else {
        panic!("a vehicle")
    };
    assert_eq!(spec.file, None);
    let mut preset = VehicleDescription::bluerov2_heavy();
    let loaded = spec.description.clone().expect("read");
    assert_eq!(loaded.thrusters.len(), 8);
    // The file's geometry is the preset's to rounding (tested in umv-plant).
    for (l, p) in loaded.thrusters.iter().zip(&mut preset.thrusters) {
        p.position_m = l.position_m;
        p.direction = l.direction;
    }
    assert_eq!(loaded, preset);
    assert_eq!(scenario.plant.thrusters(), 8);
    // Written back, the scenario is self-contained: it reads the same from anywhere.
    let text = scenario.to_toml().expect("TOML");
    let again = Scenario::from_toml(&text, "elsewhere/round-trip.toml").expect("valid");
    assert_eq!(again, scenario);
    // The same vehicle inline.
    let inline = Scenario::from_toml(&inline_bluerov2(|text| text), "t.toml")
        .unwrap_or_else(|e| panic!("{e}"));
    let PlantSpec::Vehicle(inline) = &inline.plant else {
        panic!("a vehicle")
    };
    assert_eq!(inline.description.as_ref(), Some(&loaded));
}

#[test]
fn a_missing_vehicle_file_names_the_scenarios_field() {
    let (file, field, reason) = refusal(&with_plant("file = \"no/such/vehicle.toml\""));
    assert_eq!(file, scenario_path());
    assert_eq!(field, "plant.file");
    assert!(reason.contains("no/such/vehicle.toml"), "{reason}");
}

#[test]
fn a_bad_vehicle_file_names_the_vehicle_file_its_field_and_line() {
    let folder = std::env::temp_dir().join(format!("umv-vehicle-test-{}", std::process::id()));
    std::fs::create_dir_all(&folder).expect("a temporary folder");
    let original = std::fs::read_to_string(
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../vehicles/bluerov2_heavy.toml"),
    )
    .expect("the shipped vehicle");
    let cases = [
        // A zero thrust direction.
        (
            "direction = [0.0, 0.0, -1.0]",
            "direction = [0.0, 0.0, 0.0]",
            "thrusters[4].direction",
            "norm",
        ),
        // Negative damping.
        (
            "quadratic = [141.0,",
            "quadratic = [-141.0,",
            "damping",
            "-141",
        ),
        // A mass matrix that is not positive definite.
        (
            "mass_kg = 13.5",
            "mass_kg = -13.5",
            "rigid_body.mass_kg",
            "-13.5",
        ),
        // An unknown key, with its line.
        (
            "substeps = 1",
            "substeps = 1\nspin = 2",
            "spin",
            "unknown field",
        ),
    ];
    for (i, (from, to, expected_field, expected_reason)) in cases.into_iter().enumerate() {
        assert!(original.contains(from), "{from}");
        let vehicle = folder.join(format!("bad{i}.toml"));
        std::fs::write(&vehicle, original.replacen(from, to, 1)).expect("written");
        let scenario = folder.join(format!("s{i}.toml"));
        std::fs::write(&scenario, with_plant(&format!("file = \"bad{i}.toml\""))).expect("written");
        match Scenario::from_file(&scenario) {
            Err(ScenarioError::Invalid {
                file,
                field,
                reason,
                line_column,
            }) => {
                assert_eq!(file, vehicle.display().to_string());
                assert_eq!(field, expected_field, "{reason}");
                assert!(reason.contains(expected_reason), "{field}: {reason}");
                assert!(line_column.is_some(), "{field}: a line");
            }
            other => panic!("expected a refusal, got {other:?}"),
        }
    }
    std::fs::remove_dir_all(&folder).expect("cleaned up");
}

#[test]
fn an_inline_vehicle_is_checked_under_plant_description() {
    // The vertical thrusters turned horizontal: nothing produces heave.
    let text = inline_bluerov2(|text| {
        text.replace(
            "direction = [0.0, 0.0, -1.0]",
            "direction = [1.0, 0.0, 0.0]",
        )
    });
    let (_, field, reason) = refusal(&text);
    assert_eq!(field, "plant.description.allocated_dofs", "{reason}");
    assert!(reason.contains("heave"), "{reason}");
    // Without yaw the heading loop has nothing to command.
    let text = inline_bluerov2(|text| {
        text.replace(
            "allocated_dofs = [\"surge\", \"sway\", \"heave\", \"roll\", \"pitch\", \"yaw\"]",
            "allocated_dofs = [\"surge\", \"sway\", \"heave\", \"roll\", \"pitch\"]",
        )
    });
    let (_, field, reason) = refusal(&text);
    assert_eq!(field, "plant.description.allocated_dofs");
    assert!(reason.contains("`yaw`"), "{reason}");
}

#[test]
fn overrides_and_faults_are_checked_against_the_vehicle() {
    // 35 N is beyond the T200 curve's reach (30.6 N).
    let (_, field, reason) = refusal(&with_plant(&format!("{BLUEROV2}\nthrust_limit_n = 35.0")));
    assert_eq!(field, "plant.thrust_limit_n");
    assert!(reason.contains("35"), "{reason}");
    let (_, field, _) = refusal(&with_plant(&format!("{BLUEROV2}\nthrust_limit_n = -1.0")));
    assert_eq!(field, "plant.thrust_limit_n");
    let (_, field, _) = refusal(&with_plant(&format!(
        "{BLUEROV2}\ndemand_limits_n = [40.0, 0.0, 80.0]"
    )));
    assert_eq!(field, "plant.demand_limits_n[1]");
    let both = inline_bluerov2(|text| text).replacen(
        "kind = \"vehicle\"",
        &format!("kind = \"vehicle\"\n{BLUEROV2}"),
        1,
    );
    let (_, field, reason) = refusal(&both);
    assert_eq!(field, "plant.file");
    assert!(reason.contains("not both"), "{reason}");
    // Thruster 7 exists, 8 does not.
    let fault = |thruster: usize| {
        with_plant(BLUEROV2).replacen(
            "\n[reference]",
            &format!(
                "\n[[events]]\nkind = \"thruster_efficiency\"\ntime_s = 1.0\nthruster = {thruster}\nefficiency = 0.0\n\n[reference]"
            ),
            1,
        )
    };
    let scenario = Scenario::from_toml(&fault(7), &scenario_path()).expect("valid");
    assert!(matches!(
        scenario.events[0],
        EventSpec::ThrusterEfficiency { thruster: 7, .. }
    ));
    let (_, field, reason) = refusal(&fault(8));
    assert_eq!(field, "events[0].thruster");
    assert!(reason.contains("8 thrusters"), "{reason}");
}
