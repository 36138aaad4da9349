//! A campaign's files: one [`RunRecord`] per line of `runs.jsonl`, and one
//! [`CellRow`] per cell of `table.csv`.

use std::io::Write;
use std::path::Path;

use serde::{Deserialize, Serialize};
use serde_json::{Map, Value};

use crate::{ResultsError, Summary, csv_io};

/// A finished run of a campaign, completed or not. As a line of
/// `runs.jsonl`: every field of the run's summary at the top level (its
/// `seed` among them), plus `cell`, `cell_index`, `run` and `status`; a
/// failed run's line holds those, `seed` and its `reason`. Keys are sorted,
/// so the same record is the same line.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunRecord {
    /// The grid keys and their values for this run's cell.
    pub cell: Map<String, Value>,
    /// The cell's position in the campaign's list of cells.
    pub cell_index: usize,
    /// The run's index j within its cell, from 0.
    pub run: u32,
    #[serde(flatten)]
    pub outcome: RunOutcome,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "status", rename_all = "lowercase")]
pub enum RunOutcome {
    Completed(Box<Summary>),
    /// The run could not complete (a process of the run died, a stall).
    Failed {
        seed: u64,
        reason: String,
        /// Whose fault it was. Records written before it was have none:
        /// read as they were then (a resume keeps them).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        fault: Option<Fault>,
    },
}

/// Why a run could not complete, as `fault` in its record.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Fault {
    /// A robot's own program (an `[[agent]]`) could not start or ended
    /// before it was ready: the robots under test, and a run again would
    /// fail alike.
    Robots,
    /// Anything outside the robots: a start failure, the world's or the
    /// radar's death, a lost domain, a stall, an output that could not be
    /// written. `--resume` runs it again, so that a fault of the machine
    /// cannot bias a table.
    Infrastructure,
}

/// A campaign's failed runs by fault, and the first of each's reason.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Failures {
    /// Failed outside the robots (`--resume` runs them again).
    pub infrastructure: usize,
    pub infrastructure_reason: Option<String>,
    /// Failed with the robots' own programs (or by an older binary, whose
    /// records say no fault).
    pub robots: usize,
    pub robots_reason: Option<String>,
}

impl Failures {
    pub fn of<'a>(records: impl IntoIterator<Item = &'a RunRecord>) -> Self {
        let mut failures = Self::default();
        for record in records {
            if let RunOutcome::Failed { reason, fault, .. } = &record.outcome {
                let (count, first) = match fault {
                    Some(Fault::Infrastructure) => (
                        &mut failures.infrastructure,
                        &mut failures.infrastructure_reason,
                    ),
                    _ => (&mut failures.robots, &mut failures.robots_reason),
                };
                *count += 1;
                first.get_or_insert_with(|| reason.clone());
            }
        }
        failures
    }

    /// What a scheduler is told, when any run failed: `N runs failed: M
    /// outside the robots (the first: …), K with the robots' programs (…)`.
    pub fn describe(&self) -> Option<String> {
        let total = self.infrastructure + self.robots;
        let mut parts = Vec::new();
        if self.infrastructure > 0 {
            parts.push(format!(
                "{} outside the robots (the first: {})",
                self.infrastructure,
                self.infrastructure_reason
                    .as_deref()
                    .unwrap_or("no reason recorded")
            ));
        }
        if self.robots > 0 {
            parts.push(format!(
                "{} with the robots' own programs (the first: {})",
                self.robots,
                self.robots_reason
                    .as_deref()
                    .unwrap_or("no reason recorded")
            ));
        }
        (total > 0).then(|| {
            format!(
                "{total} run{} failed: {}",
                if total == 1 { "" } else { "s" },
                parts.join("; ")
            )
        })
    }
}

impl RunRecord {
    /// Whether `--resume` runs it again: it failed outside the robots.
    pub fn failed_outside_the_robots(&self) -> bool {
        matches!(
            self.outcome,
            RunOutcome::Failed {
                fault: Some(Fault::Infrastructure),
                ..
            }
        )
    }

    pub fn completed(&self) -> Option<&Summary> {
        match &self.outcome {
            RunOutcome::Completed(summary) => Some(summary),
            RunOutcome::Failed { .. } => None,
        }
    }

    /// The run's seed: the same for run j of every cell.
    pub fn seed(&self) -> u64 {
        match &self.outcome {
            RunOutcome::Completed(summary) => summary.seed,
            RunOutcome::Failed { seed, .. } => *seed,
        }
    }

    /// The record as one line of JSON (no newline), keys sorted.
    pub fn to_json_line(&self) -> String {
        // Through a Value, whose objects keep their keys sorted.
        let value = serde_json::to_value(self).expect("a record always serialises");
        serde_json::to_string(&value).expect("a value always serialises")
    }

    /// Reads a line written by [`to_json_line`](Self::to_json_line).
    pub fn from_json_line(line: &str) -> Result<Self, String> {
        serde_json::from_str(line).map_err(|e| e.to_string())
    }
}

/// One of a campaign's own metrics (`metrics = [...]`) over one cell: the
/// mean of the completed runs whose summary has the field, with its 95 %
/// interval; none when no run has it.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct MetricCell {
    /// The summary field's dotted path, as the campaign file names it.
    pub name: String,
    /// The completed runs that have it.
    pub runs: usize,
    pub mean: Option<f64>,
    pub lo: Option<f64>,
    pub hi: Option<f64>,
}

/// One cell of a campaign's table: its settings and its scores. A missing
/// score (no completed run, or no paper value) is `None`, an empty field.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CellRow {
    /// The cell's label, e.g. `controller.kind=P robots=5`.
    pub cell: String,
    /// (grid key, value as shown), one per axis, in axis order: the
    /// columns between `cell` and `runs`.
    #[serde(skip)]
    pub settings: Vec<(String, String)>,
    /// What ran the cell's robots, in words (`Summary::controllers_in_words`),
    /// when an `[[agent]]` ran some: `table.md`'s `controllers` column. Not
    /// in `table.csv`, whose columns stay the axes' and the scores'.
    #[serde(skip)]
    pub controllers: Option<String>,
    /// Runs that completed.
    pub runs: usize,
    /// Runs that could not complete (0 when a table has no such column).
    #[serde(default)]
    pub failed: usize,
    /// m(S) and its 95 % Wilson interval.
    pub success: Option<f64>,
    pub success_lo: Option<f64>,
    pub success_hi: Option<f64>,
    /// m(Tr), failures counted as T, the half-width of its normal 95 %
    /// interval (1.96·sd/√n), and that interval cut to [0, T]: the bounds
    /// `table.md` shows.
    pub tr_mean: Option<f64>,
    pub tr_half_width: Option<f64>,
    #[serde(default)]
    pub tr_lo: Option<f64>,
    #[serde(default)]
    pub tr_hi: Option<f64>,
    /// m(Tc).
    pub tc_mean: Option<f64>,
    /// Mean robots destroyed per run.
    pub deaths_mean: Option<f64>,
    /// m(split), m(recovered), mean time to recover (s).
    pub split: Option<f64>,
    pub recovered: Option<f64>,
    pub ttr_mean: Option<f64>,
    /// Mean late commands and missed ticks per run, over all its robots
    /// (realtime).
    pub late_mean: Option<f64>,
    pub missed_mean: Option<f64>,
    /// Means over the runs of their resilience (the summary's): the
    /// largest component's smallest share, the time split, the robots
    /// stranded, and the radar energy after the first failure (over the
    /// runs that had one).
    #[serde(default)]
    pub share_min_mean: Option<f64>,
    #[serde(default)]
    pub time_split_mean: Option<f64>,
    #[serde(default)]
    pub stranded_mean: Option<f64>,
    #[serde(default)]
    pub energy_after_mean: Option<f64>,
    pub paper_success: Option<f64>,
    pub paper_tr: Option<f64>,
    pub paper_tc: Option<f64>,
    /// The campaign's own metrics, in its file's order: in `table.csv`
    /// three columns each after the scores (`NAME mean`, `NAME lo`, `NAME
    /// hi`), not read back.
    #[serde(skip)]
    pub metrics: Vec<MetricCell>,
    /// With a score command (`[task] score`): the completed runs whose
    /// score failed (their summary says `task.score_error`), counted apart
    /// from the runs that failed. In `table.csv` the last column,
    /// `failed_scores`, not read back.
    #[serde(skip)]
    pub failed_scores: Option<usize>,
}

impl CellRow {
    /// The columns after the settings, in file order.
    pub const SCORES: [&'static str; 23] = [
        "runs",
        "failed",
        "success",
        "success_lo",
        "success_hi",
        "tr_mean",
        "tr_half_width",
        "tr_lo",
        "tr_hi",
        "tc_mean",
        "deaths_mean",
        "split",
        "recovered",
        "ttr_mean",
        "late_mean",
        "missed_mean",
        "share_min_mean",
        "time_split_mean",
        "stranded_mean",
        "energy_after_mean",
        "paper_success",
        "paper_tr",
        "paper_tc",
    ];

    fn fields(&self) -> Vec<String> {
        let number = |v: Option<f64>| {
            v.filter(|v| !v.is_nan())
                .map_or_else(String::new, |v| v.to_string())
        };
        let mut fields = vec![self.cell.clone()];
        fields.extend(self.settings.iter().map(|(_, value)| value.clone()));
        fields.push(self.runs.to_string());
        fields.push(self.failed.to_string());
        fields.extend(
            [
                self.success,
                self.success_lo,
                self.success_hi,
                self.tr_mean,
                self.tr_half_width,
                self.tr_lo,
                self.tr_hi,
                self.tc_mean,
                self.deaths_mean,
                self.split,
                self.recovered,
                self.ttr_mean,
                self.late_mean,
                self.missed_mean,
                self.share_min_mean,
                self.time_split_mean,
                self.stranded_mean,
                self.energy_after_mean,
                self.paper_success,
                self.paper_tr,
                self.paper_tc,
            ]
            .map(number),
        );
        for m in &self.metrics {
            fields.extend([m.mean, m.lo, m.hi].map(number));
        }
        fields.extend(self.failed_scores.map(|n| n.to_string()));
        fields
    }
}

/// `table.csv`: a header (`cell`, the grid keys, [`CellRow::SCORES`], then
/// `NAME mean`, `NAME lo` and `NAME hi` for each of the campaign's own
/// metrics, in the rows' order, and `failed_scores` with a score command)
/// and a row per cell, numbers at full precision.
pub fn write_table(
    path: &Path,
    out: impl Write,
    axes: &[String],
    rows: &[CellRow],
) -> Result<(), ResultsError> {
    let err = |e| ResultsError::write(path, csv_io::io_error(e));
    let mut csv = csv_io::writer(out);
    let metrics: Vec<String> = rows
        .first()
        .map(|r| r.metrics.as_slice())
        .unwrap_or_default()
        .iter()
        .flat_map(|m| ["mean", "lo", "hi"].map(|what| format!("{} {what}", m.name)))
        .collect();
    let scored = rows.first().is_some_and(|r| r.failed_scores.is_some());
    let header = std::iter::once("cell")
        .chain(axes.iter().map(String::as_str))
        .chain(CellRow::SCORES)
        .chain(metrics.iter().map(String::as_str))
        .chain(scored.then_some("failed_scores"));
    csv.write_record(header).map_err(err)?;
    for row in rows {
        csv.write_record(row.fields()).map_err(err)?;
    }
    csv.flush().map_err(|e| ResultsError::write(path, e))
}

/// Reads `table.csv`: the grid keys (the columns between `cell` and the
/// first score, in file order) and the rows; the campaign's own metrics,
/// after the scores, are not read back.
pub fn read_table(path: &Path) -> Result<(Vec<String>, Vec<CellRow>), ResultsError> {
    let (header, mut rows): (Vec<String>, Vec<CellRow>) = csv_io::read_rows_with_header(path)?;
    let axes: Vec<(usize, String)> = header
        .iter()
        .enumerate()
        .take_while(|(_, name)| !CellRow::SCORES.contains(&name.as_str()))
        .filter(|(_, name)| *name != "cell")
        .map(|(i, name)| (i, name.clone()))
        .collect();
    if !axes.is_empty() {
        // The settings are the rows' text in the axes' columns.
        let file = std::fs::File::open(path).map_err(|e| ResultsError::read(path, e))?;
        let mut reader = csv::Reader::from_reader(std::io::BufReader::new(file));
        for (row, record) in rows.iter_mut().zip(reader.records()) {
            let record = record.map_err(|e| ResultsError::bad_file(path, e.to_string()))?;
            row.settings = axes
                .iter()
                .map(|(i, key)| (key.clone(), record.get(*i).unwrap_or("").to_owned()))
                .collect();
        }
    }
    if rows.is_empty() {
        return Err(ResultsError::bad_file(path, "no rows"));
    }
    Ok((axes.into_iter().map(|(_, key)| key).collect(), rows))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::summary::tests::example;

    #[test]
    fn records_are_one_sorted_line_and_read_back_equal() {
        let completed = RunRecord {
            cell: Map::from_iter([("robots".to_string(), Value::from(5))]),
            cell_index: 3,
            run: 9,
            outcome: RunOutcome::Completed(Box::new(example())),
        };
        let line = completed.to_json_line();
        assert!(!line.contains('\n'));
        assert!(
            line.starts_with("{\"alive\":2,\"anchor\":2,\"cell\":{\"robots\":5},\"cell_index\":3,"),
            "{line}"
        );
        assert!(line.contains("\"status\":\"completed\""), "{line}");
        assert_eq!(line.matches("\"seed\"").count(), 1, "{line}");
        assert_eq!(RunRecord::from_json_line(&line).unwrap(), completed);
        assert_eq!(completed.seed(), 7);

        // An older binary's failure, without a fault: read and written as it was.
        let older = "{\"cell\":{\"robots\":5},\"cell_index\":3,\"reason\":\"robot 3 died\",\"run\":9,\"seed\":11,\"status\":\"failed\"}";
        let failed = RunRecord {
            outcome: RunOutcome::Failed {
                seed: 11,
                reason: "robot 3 died".into(),
                fault: None,
            },
            ..completed.clone()
        };
        assert_eq!(failed.to_json_line(), older);
        assert_eq!(RunRecord::from_json_line(older).unwrap(), failed);
        assert!(!failed.failed_outside_the_robots());
        for (fault, name, again) in [
            (Fault::Robots, "robots", false),
            (Fault::Infrastructure, "infrastructure", true),
        ] {
            let record = RunRecord {
                outcome: RunOutcome::Failed {
                    seed: 11,
                    reason: "the radar died".into(),
                    fault: Some(fault),
                },
                ..completed.clone()
            };
            let line = record.to_json_line();
            assert!(line.contains(&format!("\"fault\":\"{name}\"")), "{line}");
            assert_eq!(RunRecord::from_json_line(&line).unwrap(), record);
            assert_eq!(record.failed_outside_the_robots(), again);
        }
        assert!(!completed.failed_outside_the_robots());
        assert!(RunRecord::from_json_line("{\"status\":\"odd\"}").is_err());
    }

    fn row(cell: &str, kind: &str, success: Option<f64>) -> CellRow {
        CellRow {
            cell: cell.into(),
            settings: vec![
                ("controller.kind".into(), kind.into()),
                ("grid".into(), "[1, 2]".into()),
            ],
            controllers: None,
            runs: 4,
            failed: 1,
            success,
            success_lo: Some(0.3006),
            success_hi: Some(1.0),
            tr_mean: Some(135.0),
            tr_half_width: Some(108.1),
            tr_lo: Some(26.9),
            tr_hi: Some(243.1),
            tc_mean: None,
            deaths_mean: Some(0.0),
            split: Some(0.0),
            recovered: None,
            ttr_mean: None,
            late_mean: Some(0.5),
            missed_mean: None,
            share_min_mean: None,
            time_split_mean: None,
            stranded_mean: None,
            energy_after_mean: None,
            paper_success: Some(1.0),
            paper_tr: Some(70.0),
            paper_tc: None,
            metrics: Vec::new(),
            failed_scores: None,
        }
    }

    #[test]
    fn the_table_quotes_what_needs_it_and_reads_back_by_name() {
        let rows = vec![
            row("controller.kind=P grid=[1, 2]", "P", Some(0.75)),
            row("controller.kind=R", "R", None),
        ];
        let axes = vec!["controller.kind".to_string(), "grid".to_string()];
        let mut text = Vec::new();
        write_table(Path::new("t.csv"), &mut text, &axes, &rows).unwrap();
        let text = String::from_utf8(text).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(
            lines[0],
            "cell,controller.kind,grid,runs,failed,success,success_lo,success_hi,tr_mean,\
             tr_half_width,tr_lo,tr_hi,tc_mean,deaths_mean,split,recovered,ttr_mean,late_mean,missed_mean,\
             share_min_mean,time_split_mean,stranded_mean,energy_after_mean,paper_success,paper_tr,paper_tc"
        );
        assert_eq!(
            lines[1],
            "\"controller.kind=P grid=[1, 2]\",P,\"[1, 2]\",4,1,0.75,0.3006,1,135,108.1,26.9,243.1,,0,0,,,0.5,,,,,,1,70,"
        );
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("table.csv");
        std::fs::write(&path, &text).unwrap();
        let (read_axes, read_rows) = read_table(&path).unwrap();
        assert_eq!(read_axes, axes);
        assert_eq!(read_rows, rows);
    }

    #[test]
    fn a_table_without_its_columns_or_rows_is_refused_by_name() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("table.csv");
        std::fs::write(&path, "cell,robots\nx,5\n").unwrap();
        let err = read_table(&path).unwrap_err().to_string();
        assert!(err.contains("table.csv") && err.contains("runs"), "{err}");
        let mut text = Vec::new();
        write_table(Path::new("t.csv"), &mut text, &[], &[]).unwrap();
        std::fs::write(&path, text).unwrap();
        let err = read_table(&path).unwrap_err().to_string();
        assert!(err.contains("no rows"), "{err}");
    }
}
