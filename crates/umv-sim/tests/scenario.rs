//! Scenario files: the shipped ones parse and round-trip; malformed ones fail with the file,
//! the field and the reason.

use umv_sim::{Scenario, SimError};

/// Every scenario file shipped in `scenarios/`.
pub fn shipped() -> Vec<(String, String)> {
    let folder = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios");
    let mut files: Vec<_> = std::fs::read_dir(&folder)
        .expect("scenarios folder")
        .filter_map(Result::ok)
        .map(|entry| entry.path())
        .filter(|path| path.extension().is_some_and(|e| e == "toml"))
        .collect();
    files.sort();
    files
        .into_iter()
        .map(|path| {
            let text = std::fs::read_to_string(&path).expect("readable");
            (path.display().to_string(), text)
        })
        .collect()
}

#[test]
fn shipped_scenarios_parse_and_round_trip() {
    let files = shipped();
    assert!(
        files.len() >= 4,
        "expected the paper's four scenarios at least"
    );
    for (file, text) in files {
        let scenario = Scenario::from_toml(&text, &file).unwrap_or_else(|err| panic!("{err}"));
        let again = Scenario::from_toml(&scenario.to_toml().expect("serialises"), &file)
            .unwrap_or_else(|err| panic!("{file} round trip: {err}"));
        assert_eq!(again, scenario, "{file} round trip");
    }
}

const MINIMAL: &str = r#"
name = "minimal"
sample_period_s = 0.01
duration_s = 1.0

[plant]
kind = "bilinear"

[reference]
channels = [
    { times_s = [0.0], values = [0.1] },
    { times_s = [0.0], values = [0.2] },
]

[[controllers]]
kind = "pid"
name = "pid"
channels = [{ kp = 0.1 }, { kp = 0.1 }]
"#;

fn error_of(text: &str) -> (String, String, String) {
    match Scenario::from_toml(text, "bad.toml") {
        Err(SimError::Scenario {
            file,
            field,
            reason,
        }) => (file, field, reason),
        Err(other) => panic!("expected a scenario error, got {other}"),
        Ok(_) => panic!("accepted:\n{text}"),
    }
}

#[test]
fn the_minimal_scenario_is_valid() {
    let scenario = Scenario::from_toml(MINIMAL, "minimal.toml").expect("valid");
    assert_eq!(scenario.samples(), 100);
}

#[test]
fn malformed_files_name_the_file_the_field_and_the_reason() {
    let cases: [(&str, &str, &str, &str); 9] = [
        (
            "duration_s = 1.0",
            "duration_s = 1.0\nspeed = 3",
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
            "duration_s = 1.0",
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
            "values = [0.2] },",
            "values = [0.2, 0.3] },",
            "reference.channels[1]",
            "equally long",
        ),
        (
            "{ times_s = [0.0], values = [0.1] },",
            "{ times_s = [1.0], values = [0.1] },",
            "reference.channels[0].times_s",
            "start at 0",
        ),
        (
            "[{ kp = 0.1 }, { kp = 0.1 }]",
            "[{ kp = 0.1 }]",
            "controllers[0] (pid)",
            "channels",
        ),
        (
            "[{ kp = 0.1 }, { kp = 0.1 }]",
            "[{ kp = -0.1 }, { kp = 0.1 }]",
            "controllers[0] (pid)",
            "kp",
        ),
        (
            "name = \"pid\"",
            "name = \"pid\"\ngain = 1",
            "controllers",
            "unknown field",
        ),
    ];
    for (from, to, field, reason) in cases {
        assert!(MINIMAL.contains(from), "fixture lacks {from}");
        let (file, got_field, got_reason) = error_of(&MINIMAL.replacen(from, to, 1));
        assert_eq!(file, "bad.toml");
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
        "{MINIMAL}\n[[controllers]]\nkind = \"pid\"\nname = \"pid\"\nchannels = [{{ kp = 0.2 }}, {{ kp = 0.2 }}]\n"
    );
    let (_, field, reason) = error_of(&duplicate);
    assert_eq!(field, "controllers[1].name");
    assert!(reason.contains("unique"));

    let table = MINIMAL.replace(
        "[[controllers]]",
        "[[tables]]\nname = \"T\"\nchannels = [0]\nwindows_s = [[0.0, 2.0]]\n\n[[controllers]]",
    );
    let (_, field, reason) = error_of(&table);
    assert_eq!(field, "tables[0].windows_s");
    assert!(reason.contains("duration_s"));
}

#[test]
fn an_unreadable_file_names_its_path() {
    let err =
        Scenario::from_file(std::path::Path::new("/no/such/scenario.toml")).expect_err("missing");
    assert!(err.to_string().contains("/no/such/scenario.toml"), "{err}");
}
