//! `connectivity.csv`: the components of the true directed graph among the
//! live robots at every tick.

use std::io::Write;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::{ResultsError, csv_io};

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct ConnectivityRow {
    pub tick: u64,
    pub alive: u32,
    pub weak_components: u32,
    pub strong_components: u32,
}

impl ConnectivityRow {
    pub const HEADER: [&'static str; 4] = ["tick", "alive", "weak_components", "strong_components"];
}

/// Writes connectivity rows as ticks arrive.
pub struct ConnectivityWriter<W: Write> {
    path: PathBuf,
    csv: csv::Writer<W>,
}

impl<W: Write> ConnectivityWriter<W> {
    pub fn new(path: &Path, out: W) -> Result<Self, ResultsError> {
        let mut csv = csv_io::writer(out);
        csv.write_record(ConnectivityRow::HEADER)
            .map_err(|e| ResultsError::write(path, csv_io::io_error(e)))?;
        Ok(Self {
            path: path.to_path_buf(),
            csv,
        })
    }

    pub fn write(&mut self, row: &ConnectivityRow) -> Result<(), ResultsError> {
        self.csv
            .serialize(row)
            .map_err(|e| ResultsError::write(&self.path, csv_io::io_error(e)))
    }

    pub fn into_inner(self) -> Result<W, ResultsError> {
        let path = self.path;
        self.csv
            .into_inner()
            .map_err(|e| ResultsError::write(&path, e.into_error()))
    }
}

/// Reads a connectivity timeline; ticks must increase.
pub fn read(path: &Path) -> Result<Vec<ConnectivityRow>, ResultsError> {
    let rows: Vec<ConnectivityRow> = csv_io::read_rows(path)?;
    if let Some(k) = (1..rows.len()).find(|&k| rows[k].tick <= rows[k - 1].tick) {
        return Err(ResultsError::BadRow {
            path: path.to_path_buf(),
            row: k as u64 + 2,
            reason: "ticks must increase".into(),
        });
    }
    Ok(rows)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_are_written_and_read_back() {
        let rows = [
            ConnectivityRow {
                tick: 0,
                alive: 9,
                weak_components: 1,
                strong_components: 1,
            },
            ConnectivityRow {
                tick: 1,
                alive: 8,
                weak_components: 2,
                strong_components: 3,
            },
        ];
        let mut w = ConnectivityWriter::new(Path::new("c.csv"), Vec::new()).unwrap();
        for row in &rows {
            w.write(row).unwrap();
        }
        let text = String::from_utf8(w.into_inner().unwrap()).unwrap();
        assert_eq!(
            text,
            "tick,alive,weak_components,strong_components\n0,9,1,1\n1,8,2,3\n"
        );
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("connectivity.csv");
        std::fs::write(&path, &text).unwrap();
        assert_eq!(read(&path).unwrap(), rows);
        std::fs::write(&path, text + "1,8,2,3\n").unwrap();
        let err = read(&path).unwrap_err().to_string();
        assert!(
            err.contains("bad row 4") && err.contains("increase"),
            "{err}"
        );
    }
}
