//! Every shipped scenario parses, validates, and survives a TOML round trip unchanged.

use umv_scenario::Scenario;

use crate::support::shipped;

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
