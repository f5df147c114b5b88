//! Every shipped scenario parses, validates, and survives a TOML round trip unchanged.

use std::path::PathBuf;

use umv_scenario::Scenario;

fn shipped() -> Vec<PathBuf> {
    let folder = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../scenarios");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&folder)
        .expect("the scenarios folder")
        .map(|entry| entry.expect("an entry").path())
        .filter(|path| path.extension().is_some_and(|e| e == "toml"))
        .collect();
    files.sort();
    files
}

#[test]
fn every_shipped_scenario_validates_and_round_trips() {
    let files = shipped();
    assert!(files.len() >= 9, "{files:?}");
    for path in files {
        let scenario = Scenario::from_file(&path).unwrap_or_else(|err| panic!("{err}"));
        let text = scenario.to_toml().expect("TOML");
        let again = Scenario::from_toml(&text, "round trip").unwrap_or_else(|err| panic!("{err}"));
        assert_eq!(again, scenario, "{}", path.display());
    }
}
