//! The error type of umv-report.

use std::path::PathBuf;

use thiserror::Error;

/// What can go wrong writing or reading results.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum ReportError {
    /// A file could not be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The operating-system error.
        source: std::io::Error,
    },
    /// A result could not be encoded or drawn.
    #[error("{path}: {reason}")]
    Output {
        /// The file.
        path: PathBuf,
        /// Why.
        reason: String,
    },
    /// A results file read back (e.g. a sweep shard's CSV) is malformed or does not fit
    /// with the others.
    #[error("{path}: {reason}")]
    Results {
        /// The file.
        path: PathBuf,
        /// What is wrong with it.
        reason: String,
    },
    /// A log read for identification is malformed.
    #[error("{path}:{line}: {}{reason}", in_column(column.as_deref()))]
    Log {
        /// The file.
        path: PathBuf,
        /// The offending line, 1-based (the header is line 1).
        line: u64,
        /// The offending column, when one is.
        column: Option<String>,
        /// What is wrong, with the offending value.
        reason: String,
    },
    /// Another process is writing into the folder.
    #[error(
        "{path}: another process is writing into this folder (it holds {path}/.umv.lock); \
         wait for it or choose another folder"
    )]
    Busy {
        /// The folder.
        path: PathBuf,
    },
}

impl ReportError {
    /// An I/O error on `path`.
    pub fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        Self::Io {
            path: path.into(),
            source,
        }
    }
}

/// "column `name`: " when a column is known.
fn in_column(column: Option<&str>) -> String {
    column.map_or_else(String::new, |name| format!("column `{name}`: "))
}
