//! Fixtures shared by the test files: the scenario files shipped in `scenarios/`.

use std::path::PathBuf;

use umv_scenario::Scenario;

/// The repository's `scenarios/` folder.
fn folder() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../scenarios")
}

/// Every scenario file shipped in `scenarios/`, sorted.
pub fn shipped() -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(folder())
        .expect("the scenarios folder")
        .map(|entry| entry.expect("an entry").path())
        .filter(|path| path.extension().is_some_and(|e| e == "toml"))
        .collect();
    files.sort();
    files
}

/// The text of the shipped scenario `file` (e.g. `rov_sweep.toml`).
pub fn text(file: &str) -> String {
    std::fs::read_to_string(folder().join(file)).expect("a shipped scenario")
}

/// The shipped scenario `file`, parsed and validated.
pub fn scenario(file: &str) -> Scenario {
    Scenario::from_file(&folder().join(file)).unwrap_or_else(|err| panic!("{err}"))
}

/// A two-channel scenario of the bilinear check plant, 10 s long at `sample_period_s` (as
/// the file writes it), ending with `controllers` (its `[[controllers]]` tables): the
/// fixture of the refusal and identification tests.
pub fn bilinear(sample_period_s: &str, controllers: &str) -> String {
    format!(
        r#"
name = "t"
sample_period_s = {sample_period_s}
duration_s = 10.0

[plant]
kind = "bilinear"

[reference]
channels = [
    {{ times_s = [0.0], values = [1.0] }},
    {{ times_s = [0.0], values = [1.0] }},
]
{controllers}"#
    )
}
