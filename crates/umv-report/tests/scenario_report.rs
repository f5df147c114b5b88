//! The committed docs/BLUEROV2.md is the report `umv report` writes for the three BlueROV2
//! scenarios (regenerate it with `cargo xtask docs`).

use umv_report::report::scenarios_markdown;
use umv_scenario::Scenario;
use umv_sim::reproduction::{Reproduction, run_experiment};

/// The command docs/BLUEROV2.md says wrote it (and `cargo xtask docs` runs).
const COMMAND: &str = "cargo run --release -- report scenarios/bluerov2_mission.toml \
                       scenarios/bluerov2_current.toml scenarios/bluerov2_turns.toml \
                       --title \"BlueROV2 Heavy missions\" --out results/bluerov2 \
                       --docs docs/BLUEROV2.md";

#[test]
fn the_committed_bluerov2_report_is_current() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let experiments = [
        "bluerov2_mission.toml",
        "bluerov2_current.toml",
        "bluerov2_turns.toml",
    ]
    .iter()
    .map(|file| {
        let scenario =
            Scenario::from_file(&root.join("scenarios").join(file)).expect("the shipped scenario");
        run_experiment(scenario, &format!("scenarios/{file}")).expect("runs")
    })
    .collect();
    let reproduction = Reproduction {
        experiments,
        energy: None,
    };
    let current = scenarios_markdown(
        "BlueROV2 Heavy missions",
        COMMAND,
        &reproduction,
        "../results/bluerov2/",
    );
    let committed = std::fs::read_to_string(root.join("docs/BLUEROV2.md"))
        .expect("docs/BLUEROV2.md exists (cargo xtask docs writes it)");
    assert!(
        committed == current,
        "docs/BLUEROV2.md is stale: run `cargo xtask docs` and commit it"
    );
}
