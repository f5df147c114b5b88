//! What the command line's integration tests share: running the `umv` binary.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The workspace root.
pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// Runs `umv` with `args` in `folder`; it must succeed.
pub fn umv_in(folder: &Path, args: &[&str]) -> Output {
    let output = Command::new(env!("CARGO_BIN_EXE_umv"))
        .current_dir(folder)
        .args(args)
        .output()
        .expect("the umv binary runs");
    assert!(
        output.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&output.stderr)
    );
    output
}

/// Runs `umv` with `args` in the workspace root; it must succeed.
pub fn umv(args: &[&str]) -> Output {
    umv_in(&root(), args)
}

/// Runs `umv` with `args` in the workspace root; it must refuse (exit code 1). Returns what
/// it wrote to standard error.
pub fn refused(args: &[&str]) -> String {
    let output = Command::new(env!("CARGO_BIN_EXE_umv"))
        .current_dir(root())
        .args(args)
        .output()
        .expect("the umv binary runs");
    let stderr = String::from_utf8_lossy(&output.stderr).to_string();
    assert_eq!(output.status.code(), Some(1), "{args:?}: {stderr}");
    stderr
}

/// `path` as a command-line argument.
pub fn path_str(path: &Path) -> &str {
    path.to_str().expect("a UTF-8 path")
}
