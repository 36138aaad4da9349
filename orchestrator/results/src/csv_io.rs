//! Reading a CSV file into serde rows, with errors that name the file and
//! the row; writing rows as they come.

use std::io::Write;
use std::marker::PhantomData;
use std::path::{Path, PathBuf};

use serde::Serialize;
use serde::de::DeserializeOwned;

use crate::ResultsError;

/// Every row of `path` (a header, then records) as `T`, matched to `T`'s
/// fields by column name; unknown columns are ignored.
pub(crate) fn read_rows<T: DeserializeOwned>(path: &Path) -> Result<Vec<T>, ResultsError> {
    let (_, rows) = read_rows_with_header(path)?;
    Ok(rows)
}

/// [`read_rows`], refused at the first row whose `key` is not in order:
/// below the previous row's, or equal to it too when `strictly`; `reason`
/// says what the order is.
pub(crate) fn read_rows_in_order<T: DeserializeOwned, K: PartialOrd>(
    path: &Path,
    key: impl Fn(&T) -> K,
    strictly: bool,
    reason: &str,
) -> Result<Vec<T>, ResultsError> {
    let rows: Vec<T> = read_rows(path)?;
    let out_of_order = |k: usize| {
        let (before, now) = (key(&rows[k - 1]), key(&rows[k]));
        now < before || (strictly && now == before)
    };
    if let Some(k) = (1..rows.len()).find(|&k| out_of_order(k)) {
        return Err(ResultsError::BadRow {
            path: path.to_path_buf(),
            row: k as u64 + 2,
            reason: reason.into(),
        });
    }
    Ok(rows)
}

/// [`read_rows`], and the header.
pub(crate) fn read_rows_with_header<T: DeserializeOwned>(
    path: &Path,
) -> Result<(Vec<String>, Vec<T>), ResultsError> {
    let file = std::fs::File::open(path).map_err(|e| ResultsError::read(path, e))?;
    let mut reader = csv::ReaderBuilder::new().from_reader(std::io::BufReader::new(file));
    let bad = |e: csv::Error| {
        let row = e.position().map_or(1, |p| p.line());
        match e.into_kind() {
            csv::ErrorKind::Io(source) => ResultsError::read(path, source),
            csv::ErrorKind::UnequalLengths {
                expected_len, len, ..
            } => ResultsError::BadRow {
                path: path.to_path_buf(),
                row,
                reason: format!("{len} fields where the header has {expected_len} (truncated?)"),
            },
            csv::ErrorKind::Deserialize { err, .. } => ResultsError::BadRow {
                path: path.to_path_buf(),
                row,
                reason: err.to_string(),
            },
            other => ResultsError::BadRow {
                path: path.to_path_buf(),
                row,
                reason: format!("{other:?}"),
            },
        }
    };
    let header: Vec<String> = reader
        .headers()
        .map_err(bad)?
        .iter()
        .map(str::to_owned)
        .collect();
    if header.iter().all(String::is_empty) {
        return Err(ResultsError::bad_file(path, "empty, not even a header"));
    }
    let rows = reader
        .deserialize()
        .collect::<Result<Vec<T>, _>>()
        .map_err(bad)?;
    Ok((header, rows))
}

/// A CSV writer over `out` that writes exactly the records it is given.
pub(crate) fn writer<W: Write>(out: W) -> csv::Writer<W> {
    csv::WriterBuilder::new()
        .has_headers(false)
        .from_writer(out)
}

/// A row of one of the run's CSV files.
pub trait CsvRow: Serialize {
    /// Its columns, in order.
    const HEADER: &'static [&'static str];
}

/// Writes rows of `R` as ticks arrive, under `R`'s header.
pub struct RowWriter<R, W: Write> {
    path: PathBuf,
    csv: csv::Writer<W>,
    rows: PhantomData<fn(&R)>,
}

impl<R: CsvRow, W: Write> RowWriter<R, W> {
    /// Writes the header into `out`; `path` names it in errors.
    pub fn new(path: &Path, out: W) -> Result<Self, ResultsError> {
        let mut csv = writer(out);
        csv.write_record(R::HEADER)
            .map_err(|e| ResultsError::write(path, io_error(e)))?;
        Ok(Self {
            path: path.to_path_buf(),
            csv,
            rows: PhantomData,
        })
    }

    pub fn write(&mut self, row: &R) -> Result<(), ResultsError> {
        self.csv
            .serialize(row)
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

/// A csv writer's error as an I/O error (it only fails writing).
pub(crate) fn io_error(e: csv::Error) -> std::io::Error {
    match e.into_kind() {
        csv::ErrorKind::Io(e) => e,
        other => std::io::Error::other(format!("{other:?}")),
    }
}
