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
        for line in text.lines().skip(1) {
            for value in line.split(',') {
                let _: f64 = value.parse().unwrap();
            }
        }
    }
}
