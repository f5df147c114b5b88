//! An output folder held by one writer at a time, with no debris from earlier writers.

use std::fs::{File, TryLockError};
use std::path::{Path, PathBuf};

use crate::ReportError;

/// The name every temporary file of [`crate::output::write_atomic`] starts with.
pub const TEMP_PREFIX: &str = ".umv-partial-";

/// The lock file inside a held folder.
pub const LOCK_FILE: &str = ".umv.lock";

/// A folder held for writing: created if needed, checked writable, locked against a second
/// writer (an advisory lock on [`LOCK_FILE`] that the operating system releases when the
/// process ends, however it ends), and cleared of the temporary files a killed writer left,
/// at start and again when dropped (on every exit path that unwinds).
#[derive(Debug)]
pub struct HeldFolder {
    path: PathBuf,
    /// Holds the lock while alive.
    _lock: File,
    /// Subfolders cleared too.
    subfolders: Vec<PathBuf>,
}

impl HeldFolder {
    /// Takes `path` (and the `subfolders` inside it, e.g. `records`) for writing.
    ///
    /// # Errors
    ///
    /// [`ReportError::Io`] if the folder cannot be created or written, [`ReportError::Busy`]
    /// if another process holds it.
    pub fn acquire(path: &Path, subfolders: &[&str]) -> Result<Self, ReportError> {
        std::fs::create_dir_all(path).map_err(|err| ReportError::io(path, err))?;
        let lock_path = path.join(LOCK_FILE);
        let lock = File::options()
            .create(true)
            .truncate(false)
            .write(true)
            .open(&lock_path)
            .map_err(|err| ReportError::io(&lock_path, err))?;
        match lock.try_lock() {
            Ok(()) => {}
            Err(TryLockError::WouldBlock) => {
                return Err(ReportError::Busy {
                    path: path.to_path_buf(),
                });
            }
            Err(TryLockError::Error(err)) => return Err(ReportError::io(&lock_path, err)),
        }
        let held = Self {
            path: path.to_path_buf(),
            _lock: lock,
            subfolders: subfolders.iter().map(|s| path.join(s)).collect(),
        };
        held.clear_debris()?;
        Ok(held)
    }

    /// The folder.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Removes every temporary file of an interrupted write from the folder and its
    /// subfolders.
    fn clear_debris(&self) -> Result<(), ReportError> {
        for folder in std::iter::once(&self.path).chain(&self.subfolders) {
            let Ok(entries) = std::fs::read_dir(folder) else {
                continue;
            };
            for entry in entries.flatten() {
                if entry.file_name().to_string_lossy().starts_with(TEMP_PREFIX) {
                    let path = entry.path();
                    std::fs::remove_file(&path).map_err(|err| ReportError::io(&path, err))?;
                }
            }
        }
        Ok(())
    }
}

impl Drop for HeldFolder {
    fn drop(&mut self) {
        // Best effort: a folder that cannot be cleared now is cleared at the next start.
        let _ = self.clear_debris();
    }
}

#[cfg(test)]
mod tests {
    use super::{HeldFolder, TEMP_PREFIX};
    use crate::ReportError;

    #[test]
    fn a_second_writer_is_refused_while_the_first_holds_the_folder() {
        let dir = tempfile::tempdir().expect("a temporary folder");
        let first = HeldFolder::acquire(dir.path(), &[]).expect("free");
        let second = HeldFolder::acquire(dir.path(), &[]);
        assert!(
            matches!(second, Err(ReportError::Busy { .. })),
            "{second:?}"
        );
        drop(first);
        HeldFolder::acquire(dir.path(), &[]).expect("free again");
    }

    #[test]
    fn debris_of_a_killed_writer_is_removed_at_the_next_start() {
        let dir = tempfile::tempdir().expect("a temporary folder");
        let records = dir.path().join("records");
        std::fs::create_dir_all(&records).expect("records");
        let debris = [
            dir.path().join(format!("{TEMP_PREFIX}abc")),
            records.join(format!("{TEMP_PREFIX}def")),
        ];
        let kept = dir.path().join("runs.csv");
        for path in debris.iter().chain([&kept]) {
            std::fs::write(path, b"x").expect("a file");
        }
        let held = HeldFolder::acquire(dir.path(), &["records"]).expect("free");
        assert!(debris.iter().all(|path| !path.exists()));
        assert!(kept.exists());
        drop(held);
    }

    #[test]
    fn an_unwritable_folder_is_refused_before_anything_runs() {
        let dir = tempfile::tempdir().expect("a temporary folder");
        let file = dir.path().join("a-file");
        std::fs::write(&file, b"x").expect("a file");
        // A folder cannot be created inside a file.
        let refused = HeldFolder::acquire(&file.join("out"), &[]);
        assert!(
            matches!(refused, Err(ReportError::Io { .. })),
            "{refused:?}"
        );
    }
}
