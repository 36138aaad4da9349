//! `task.csv`: a task's own metrics at every tick (MODEL.md "Tasks"),
//! `tick`, then one column per metric in the order the task names them
//! (`cohesion_radius_km,min_distance_km,...` for flocking). A value is
//! written as Rust's shortest text that reads back to the same f64, so the
//! same run gives the same bytes and nothing is rounded away (a deviation
//! energy is often far below 1e-9). Written only for a task other than the
//! paper's rendezvous.

use std::io::Write;
use std::path::{Path, PathBuf};

use crate::ResultsError;
use crate::csv_io::io_error;

/// Writes a task's metric rows as ticks arrive.
pub struct TaskWriter<W: Write> {
    path: PathBuf,
    csv: csv::Writer<W>,
    columns: usize,
}

impl<W: Write> TaskWriter<W> {
    /// Writes the header (`tick`, then `names`) into `out`; `path` names
    /// it in errors.
    pub fn new(path: &Path, out: W, names: &[&str]) -> Result<Self, ResultsError> {
        let mut csv = crate::csv_io::writer(out);
        let header = std::iter::once("tick").chain(names.iter().copied());
        csv.write_record(header)
            .map_err(|e| ResultsError::write(path, io_error(e)))?;
        Ok(Self {
            path: path.to_path_buf(),
            csv,
            columns: names.len(),
        })
    }

    /// The row of `tick`: one value per name, in their order.
    pub fn write(&mut self, tick: u64, values: &[f64]) -> Result<(), ResultsError> {
        debug_assert_eq!(values.len(), self.columns, "one value per metric");
        let row = std::iter::once(tick.to_string()).chain(values.iter().map(f64::to_string));
        self.csv
            .write_record(row)
            .map_err(|e| ResultsError::write(&self.path, io_error(e)))
    }

    /// The output, flushed.
    pub fn into_inner(self) -> Result<W, ResultsError> {
        let path = self.path;
        self.csv
            .into_inner()
            .map_err(|e| ResultsError::write(&path, e.into_error()))
    }
}

/// A `task.csv` read back: its metric names and each tick's values.
#[derive(Debug, Clone, PartialEq)]
pub struct TaskTable {
    pub names: Vec<String>,
    /// (tick, one value per name), ticks increasing.
    pub rows: Vec<(u64, Vec<f64>)>,
}

/// Reads a `task.csv`: a header starting `tick`, then rows of as many
/// numbers, ticks increasing.
pub fn read(path: &Path) -> Result<TaskTable, ResultsError> {
    let text = std::fs::read_to_string(path).map_err(|e| ResultsError::read(path, e))?;
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap_or_default().split(',').collect();
    if header.first() != Some(&"tick") || header.len() < 2 {
        return Err(ResultsError::bad_file(
            path,
            "its header is not tick then the task's metrics",
        ));
    }
    let bad = |row: u64, reason: String| ResultsError::BadRow {
        path: path.to_path_buf(),
        row,
        reason,
    };
    let mut rows: Vec<(u64, Vec<f64>)> = Vec::new();
    for (line, text) in (2u64..).zip(lines) {
        let fields: Vec<&str> = text.split(',').collect();
        if fields.len() != header.len() {
            return Err(bad(
                line,
                format!("{} fields, the header has {}", fields.len(), header.len()),
            ));
        }
        let tick: u64 = fields[0]
            .parse()
            .map_err(|_| bad(line, format!("tick {:?} is not a tick", fields[0])))?;
        if rows.last().is_some_and(|(last, _)| *last >= tick) {
            return Err(bad(line, "ticks must increase".into()));
        }
        let values = fields[1..]
            .iter()
            .map(|v| v.parse::<f64>().ok().filter(|v| v.is_finite()))
            .collect::<Option<Vec<f64>>>()
            .ok_or_else(|| bad(line, "a value is not a finite number".into()))?;
        rows.push((tick, values));
    }
    Ok(TaskTable {
        names: header[1..].iter().map(|n| (*n).to_owned()).collect(),
        rows,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_row_per_tick_under_the_tasks_names_every_value_exact() {
        let mut w = TaskWriter::new(Path::new("task.csv"), Vec::new(), &["a_km", "b"]).unwrap();
        w.write(0, &[1.5, 1e-12]).unwrap();
        w.write(1, &[0.1 + 0.2, 3.0]).unwrap();
        let text = String::from_utf8(w.into_inner().unwrap()).unwrap();
        assert_eq!(
            text,
            "tick,a_km,b\n0,1.5,0.000000000001\n1,0.30000000000000004,3\n"
        );
        let path = std::env::temp_dir().join(format!("swarm-task-{}.csv", std::process::id()));
        std::fs::write(&path, &text).unwrap();
        let table = read(&path);
        std::fs::write(&path, "tick,a\n0,1\n0,2\n").unwrap();
        let repeated = read(&path).unwrap_err().to_string();
        std::fs::remove_file(&path).unwrap();
        let table = table.unwrap();
        assert_eq!(table.names, ["a_km", "b"]);
        assert_eq!(
            table.rows,
            [(0, vec![1.5, 1e-12]), (1, vec![0.1 + 0.2, 3.0])]
        );
        assert!(repeated.contains("ticks must increase"), "{repeated}");
    }
}
