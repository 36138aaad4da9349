//! `connectivity.csv`: the components of the true directed graph among the
//! live robots at every tick.

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::ResultsError;
use crate::csv_io::{self, CsvRow, RowWriter};

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ConnectivityRow {
    pub tick: u64,
    pub alive: u32,
    pub weak_components: u32,
    pub strong_components: u32,
    /// The largest weak component's share of the live robots (absent, 0,
    /// in files written before it).
    #[serde(default)]
    pub largest_share: f64,
    /// Live robots inside an active jam (absent, 0, in files written
    /// before jams).
    #[serde(default)]
    pub jammed: u32,
}

impl CsvRow for ConnectivityRow {
    const HEADER: &'static [&'static str] = &[
        "tick",
        "alive",
        "weak_components",
        "strong_components",
        "largest_share",
        "jammed",
    ];
}

/// Writes connectivity rows as ticks arrive.
pub type ConnectivityWriter<W> = RowWriter<ConnectivityRow, W>;

/// Reads a connectivity timeline; ticks must increase.
pub fn read(path: &Path) -> Result<Vec<ConnectivityRow>, ResultsError> {
    csv_io::read_rows_in_order(
        path,
        |r: &ConnectivityRow| r.tick,
        true,
        "ticks must increase",
    )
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
                largest_share: 1.0,
                jammed: 0,
            },
            ConnectivityRow {
                tick: 1,
                alive: 8,
                weak_components: 2,
                strong_components: 3,
                largest_share: 0.625,
                jammed: 0,
            },
        ];
        let mut w = ConnectivityWriter::new(Path::new("c.csv"), Vec::new()).unwrap();
        for row in &rows {
            w.write(row).unwrap();
        }
        let text = String::from_utf8(w.into_inner().unwrap()).unwrap();
        assert_eq!(
            text,
            "tick,alive,weak_components,strong_components,largest_share,jammed\n0,9,1,1,1.0,0\n1,8,2,3,0.625,0\n"
        );
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("connectivity.csv");
        std::fs::write(&path, &text).unwrap();
        assert_eq!(read(&path).unwrap(), rows);
        std::fs::write(&path, text + "1,8,2,3,0.625,0\n").unwrap();
        // A file written before largest_share reads with it at 0.
        let old = dir.path().join("old.csv");
        std::fs::write(
            &old,
            "tick,alive,weak_components,strong_components\n0,9,1,1\n",
        )
        .unwrap();
        assert_eq!(read(&old).unwrap()[0].largest_share, 0.0);
        assert_eq!(read(&old).unwrap()[0].jammed, 0);
        let err = read(&path).unwrap_err().to_string();
        assert!(
            err.contains("bad row 4") && err.contains("increase"),
            "{err}"
        );
    }
}
