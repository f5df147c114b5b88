//! Malformed scenarios are refused with the file, the dotted field path, the line and
//! column, and the offending value.

use umv_scenario::{Scenario, ScenarioError};

use crate::support::bilinear;

/// [`bilinear`] at 10 ms with two PID controllers.
fn base() -> String {
    bilinear(
        "0.01",
        r#"
[[controllers]]
kind = "pid"
name = "a"
channels = [{ kp = 1.0 }, { kp = 1.0 }]

[[controllers]]
kind = "pid"
name = "b"
channels = [{ kp = 1.0 }, { kp = 1.0 }]
"#,
    )
}

/// The refusal of `text`: (field, line and column, reason).
fn refusal(text: &str) -> (String, Option<(usize, usize)>, String) {
    match Scenario::from_toml(text, "t.toml") {
        Err(ScenarioError::Invalid {
            file,
            field,
            line_column,
            reason,
        }) => {
            assert_eq!(file, "t.toml");
            (field, line_column, reason)
        }
        other => panic!("expected a refusal, got {other:?}"),
    }
}

#[test]
fn the_base_scenario_is_valid() {
    Scenario::from_toml(&base(), "t.toml").expect("valid");
}

#[test]
fn a_missing_top_level_field_is_named_itself() {
    let text = base().replace("duration_s = 10.0\n", "");
    let (field, _, reason) = refusal(&text);
    assert_eq!(field, "duration_s");
    assert!(reason.contains("missing field"), "{reason}");
}

#[test]
fn an_unknown_key_in_the_second_controller_names_that_controller_and_its_line() {
    let text = base().replace("name = \"b\"\n", "name = \"b\"\nkq = 2.0\n");
    let (field, line_column, reason) = refusal(&text);
    assert_eq!(field, "controllers[1].kq", "{reason}");
    let line = text
        .lines()
        .position(|l| l.starts_with("kq"))
        .expect("the line")
        + 1;
    assert_eq!(line_column.map(|(l, _)| l), Some(line), "{field}: {reason}");
}

#[test]
fn a_value_out_of_range_names_the_field_its_line_and_value() {
    let text = base().replace("duration_s = 10.0", "duration_s = -1e300");
    let (field, line_column, reason) = refusal(&text);
    assert_eq!(field, "duration_s");
    assert_eq!(line_column, Some((4, 14)), "{reason}");
    assert!(reason.contains("-1e300"), "{reason}");
    assert!(reason.len() < 100, "{reason}");
}

#[test]
fn a_wrong_channel_count_names_the_controller() {
    let text = base().replacen(
        "channels = [{ kp = 1.0 }, { kp = 1.0 }]",
        "channels = [{ kp = 1.0 }]",
        2,
    );
    let (field, _, reason) = refusal(&text);
    assert_eq!(field, "controllers[0].channels", "{reason}");
}

#[test]
fn duplicate_and_empty_names_are_refused() {
    let text = base().replace("name = \"b\"", "name = \"a\"");
    assert_eq!(refusal(&text).0, "controllers[1].name");
    let text = base().replace("name = \"b\"", "name = \" \"");
    assert_eq!(refusal(&text).0, "controllers[1].name");
}

#[test]
fn a_syntax_error_has_a_line_and_column() {
    let text = base().replace("duration_s = 10.0", "duration_s = = 10.0");
    let (_, line_column, _) = refusal(&text);
    assert_eq!(line_column.map(|(l, _)| l), Some(4));
}

#[test]
fn an_event_outside_the_run_or_for_the_wrong_plant_is_refused() {
    let event =
        "\n[[events]]\nkind = \"current\"\ntime_s = 1.0\nspeed_mps = 0.1\ndirection_rad = 0.0\n";
    let text = base().replacen("\n[[controllers]]", &format!("{event}\n[[controllers]]"), 1);
    let (field, _, reason) = refusal(&text);
    assert_eq!(field, "events[0].kind", "{reason}");
}

#[test]
fn a_run_has_one_sample_per_sample_period() {
    let scenario = Scenario::from_toml(&base(), "t.toml").expect("valid");
    assert_eq!(scenario.samples(), 1000);
}

#[test]
fn malformed_files_name_the_file_the_field_and_the_reason() {
    let cases: [(&str, &str, &str, &str); 9] = [
        (
            "duration_s = 10.0",
            "duration_s = 10.0\nspeed = 3",
            "speed",
            "unknown field",
        ),
        (
            "sample_period_s = 0.01",
            "sample_period_s = -0.01",
            "sample_period_s",
            "positive",
        ),
        (
            "duration_s = 10.0",
            "duration_s = \"long\"",
            "duration_s",
            "invalid type",
        ),
        (
            "kind = \"bilinear\"",
            "kind = \"submarine\"",
            "plant",
            "unknown variant",
        ),
        (
            "values = [1.0] },\n    { times_s = [0.0], values = [1.0] },",
            "values = [1.0] },\n    { times_s = [0.0], values = [1.0, 2.0] },",
            "reference.channels[1]",
            "equally long",
        ),
        (
            "{ times_s = [0.0], values = [1.0] },",
            "{ times_s = [1.0], values = [1.0] },",
            "reference.channels[0].times_s",
            "start at 0",
        ),
        (
            "[{ kp = 1.0 }, { kp = 1.0 }]",
            "[{ kp = 1.0 }]",
            "controllers[0].channels",
            "channels",
        ),
        (
            "[{ kp = 1.0 }, { kp = 1.0 }]",
            "[{ kp = -1.0 }, { kp = 1.0 }]",
            "controllers[0].channels[0]",
            "kp",
        ),
        (
            "name = \"a\"",
            "name = \"a\"\ngain = 1",
            "controllers[0].gain",
            "unknown field",
        ),
    ];
    for (from, to, field, reason) in cases {
        assert!(base().contains(from), "fixture lacks {from}");
        let (got_field, _, got_reason) = refusal(&base().replacen(from, to, 1));
        assert!(
            got_field.contains(field),
            "`{to}`: field `{got_field}` should name `{field}` ({got_reason})"
        );
        assert!(
            got_reason.contains(reason),
            "`{to}`: reason `{got_reason}` should say `{reason}`"
        );
    }
}

#[test]
fn duplicate_controllers_and_bad_tables_are_refused() {
    let duplicate = format!(
        "{}\n[[controllers]]\nkind = \"pid\"\nname = \"a\"\nchannels = [{{ kp = 0.2 }}, {{ kp = 0.2 }}]\n",
        base()
    );
    let (field, _, reason) = refusal(&duplicate);
    assert_eq!(field, "controllers[2].name");
    assert!(reason.contains("unique"), "{reason}");

    let table = base().replacen(
        "[[controllers]]",
        "[[tables]]\nname = \"T\"\nchannels = [0]\nwindows_s = [[0.0, 20.0]]\n\n[[controllers]]",
        1,
    );
    let (field, _, reason) = refusal(&table);
    assert!(field.starts_with("tables[0].windows_s"), "{field}");
    assert!(reason.contains("duration_s"), "{reason}");
}

#[test]
fn an_unreadable_file_names_its_path() {
    let err =
        Scenario::from_file(std::path::Path::new("/no/such/scenario.toml")).expect_err("missing");
    assert!(matches!(err, ScenarioError::Io { .. }), "{err:?}");
    assert!(err.to_string().contains("/no/such/scenario.toml"), "{err}");
}

/// A U-model on `plant` (TOML lines of `[plant]`) commanding `commands` with a model of
/// `outputs` × `inputs`, tracking `tracked` reference channels.
fn commanded(plant: &str, tracked: usize, commands: &str, shape: (usize, usize)) -> String {
    let channels = "    { times_s = [0.0], values = [1.0] },\n".repeat(tracked);
    format!(
        r#"
name = "t"
sample_period_s = 0.01
duration_s = 10.0

[plant]
{plant}

[reference]
channels = [
{channels}]

[[controllers]]
kind = "umodel"
name = "u"
commands = "{commands}"
settings.model = {{ outputs = {}, inputs = {} }}
"#,
        shape.0, shape.1
    )
}

#[test]
fn a_yaw_moment_thrusters_or_an_earth_fixed_demand_on_a_surface_plant_are_refused_at_commands() {
    for commands in ["body_yaw", "thrusters", "earth", "earth_yaw"] {
        let (field, line_column, reason) =
            refusal(&commanded("kind = \"bilinear\"", 2, commands, (2, 2)));
        assert_eq!(field, "controllers[0].commands");
        assert!(line_column.is_some());
        assert!(
            reason.contains("6-DOF vehicle") && reason.contains("bilinear"),
            "{reason}"
        );
    }
}

#[test]
fn each_command_interface_of_the_rov_has_its_own_model_shape() {
    let rov = "kind = \"rov\"";
    for (commands, shape) in [
        ("body", (3, 3)),
        ("body_yaw", (4, 4)),
        ("thrusters", (3, 4)),
        ("earth", (3, 3)),
        ("earth_yaw", (4, 4)),
    ] {
        Scenario::from_toml(&commanded(rov, 3, commands, shape), "t.toml")
            .unwrap_or_else(|err| panic!("{commands}: {err}"));
        let (field, _, reason) = refusal(&commanded(rov, 3, commands, (3, 2)));
        assert_eq!(field, "controllers[0].settings.model", "{commands}");
        assert!(
            reason.contains(&format!("{} and {}", shape.0, shape.1)) && reason.contains(commands),
            "{reason}"
        );
    }
}

#[test]
fn a_six_dof_vehicle_may_track_the_heading_as_a_fourth_channel_and_no_more() {
    let rov = "kind = \"rov\"";
    let scenario =
        Scenario::from_toml(&commanded(rov, 4, "body", (3, 3)), "t.toml").expect("valid");
    assert_eq!(scenario.tracked(), 4);
    let (field, _, _) = refusal(&commanded(rov, 5, "body", (3, 3)));
    assert_eq!(field, "reference.channels");
    let (field, _, _) = refusal(&commanded("kind = \"bilinear\"", 3, "body", (2, 2)));
    assert_eq!(field, "reference.channels");
}
