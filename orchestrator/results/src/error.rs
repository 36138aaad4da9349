use std::path::PathBuf;

/// Why an output could not be written or an input read; every message
/// names the file (and the row, for a table).
#[derive(Debug, thiserror::Error)]
pub enum ResultsError {
    #[error("cannot write {}: {source}", path.display())]
    Write {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("cannot read {}: {source}", path.display())]
    Read {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// `row` counts lines from 1, the header being row 1, as an editor does.
    #[error("bad row {row} of {}: {reason}", path.display())]
    BadRow {
        path: PathBuf,
        row: u64,
        reason: String,
    },
    #[error("bad {}: {reason}", path.display())]
    BadFile { path: PathBuf, reason: String },
}

impl ResultsError {
    pub fn write(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        Self::Write {
            path: path.into(),
            source,
        }
    }

    pub fn read(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        Self::Read {
            path: path.into(),
            source,
        }
    }

    pub fn bad_file(path: impl Into<PathBuf>, reason: impl Into<String>) -> Self {
        Self::BadFile {
            path: path.into(),
            reason: reason.into(),
        }
    }

    /// Whether reading failed because the file does not exist.
    pub fn is_not_found(&self) -> bool {
        matches!(self, Self::Read { source, .. } if source.kind() == std::io::ErrorKind::NotFound)
    }
}
