//! Fixtures shared by the test files: the scenario files shipped in `scenarios/`.

use std::path::PathBuf;

use umv_scenario::Scenario;

/// The repository's `scenarios/` folder.
fn folder() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../scenarios")
}

/// Every scenario file shipped in `scenarios/`: (path, text), sorted by path.
pub fn shipped() -> Vec<(String, String)> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(folder())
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

/// The text of the shipped scenario `file` (e.g. `rov_paper.toml`).
pub fn text(file: &str) -> String {
    std::fs::read_to_string(folder().join(file)).expect("a shipped scenario")
}

/// The shipped scenario `file`, parsed and validated.
pub fn scenario(file: &str) -> Scenario {
    Scenario::from_file(&folder().join(file)).unwrap_or_else(|err| panic!("{err}"))
}
