//! runs.jsonl as a campaign appends to it: each run's line written and
//! synced before the run is counted, and a line that could not be written
//! whole cut off again, so that the file holds whole records only.

use std::io::Write;
use std::path::{Path, PathBuf};

use swarm_results::{ResultsError, RunRecord};

pub(crate) struct RecordsLog {
    path: PathBuf,
    file: std::fs::File,
    /// The length of the records written.
    len: u64,
}

impl RecordsLog {
    /// Opens `path` to append, created if needed.
    pub fn open(path: &Path) -> Result<Self, ResultsError> {
        let file = std::fs::OpenOptions::new()
            .create(true)
            .append(true)
            .open(path)
            .map_err(|e| ResultsError::write(path, e))?;
        let len = file
            .metadata()
            .map_err(|e| ResultsError::read(path, e))?
            .len();
        Ok(Self {
            path: path.to_owned(),
            file,
            len,
        })
    }

    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Appends `record`'s line, durably; on failure (a full disk) the file
    /// is cut back to its whole records.
    pub fn append(&mut self, record: &RunRecord) -> std::io::Result<()> {
        let line = record.to_json_line() + "\n";
        if let Err(e) = self
            .file
            .write_all(line.as_bytes())
            .and_then(|()| self.file.sync_data())
        {
            let _ = self.file.set_len(self.len);
            return Err(e);
        }
        self.len += line.len() as u64;
        Ok(())
    }
}
