//! The paper's figures from a run's `--out` folder (Figures 2, 3 and 4,
//! and the connectivity timeline), and a campaign's m(Tr) and m(S) against
//! its grid axes, each as SVG and PNG drawn with `plotters`.
//!
//! Only the files a run or a campaign writes are read (summary.json,
//! trajectory.csv, connectivity.csv; table.csv, campaign.toml), never this
//! crate's types, so a folder written by another build still plots.
//!
//! SVG text is laid out by whoever views the file, so SVG needs no font
//! here; PNG text is drawn from DejaVu Sans (Debian's fonts-dejavu-core),
//! which is why a missing font fails only the PNG files. The same input
//! gives the same bytes: nothing here reads a clock or hashes.

use std::collections::BTreeMap;
use std::error::Error;
use std::ops::Range;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

/// Debian's fonts-dejavu-core: the font PNG text is drawn with.
pub const FONT_PATH: &str = "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf";
/// The family every text style names; registered from [`FONT_PATH`].
const FONT: &str = "sans-serif";

const SIZE_3D: (u32, u32) = (900, 700);
const SIZE_2D: (u32, u32) = (900, 500);
/// Width of the legend column on the right of every figure.
const LEGEND_WIDTH: u32 = 190;
/// Above this many samples a trajectory plot draws lines only: a marker
/// per tick would make an SVG of tens of megabytes and show nothing more.
const MAX_TICK_MARKERS: usize = 50_000;
/// The paper's anchor (MODEL.md), for summaries that do not name theirs.
const PAPER_ANCHOR: u32 = 1;

#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    #[error("{} is not a run's output folder: no {file}", dir.display())]
    NotARun { dir: PathBuf, file: &'static str },
    #[error("{} is not a campaign's folder: no table.csv", dir.display())]
    NotACampaign { dir: PathBuf },
    #[error("cannot read {}: {source}", path.display())]
    Read {
        path: PathBuf,
        source: std::io::Error,
    },
    /// `row` counts lines from 1, the header being row 1, as an editor does.
    #[error("bad row {row} of {}: {reason}", path.display())]
    BadRow {
        path: PathBuf,
        row: usize,
        reason: String,
    },
    #[error("bad {}: {reason}", path.display())]
    BadFile { path: PathBuf, reason: String },
    #[error(
        "cannot draw PNG text: no usable font at {} ({reason}); install Debian's \
         fonts-dejavu-core (the SVG figures were written)",
        path.display()
    )]
    Font { path: PathBuf, reason: String },
    #[error("cannot draw {}: {reason}", path.display())]
    Draw { path: PathBuf, reason: String },
    #[error("cannot write {}: {source}", path.display())]
    Write {
        path: PathBuf,
        source: std::io::Error,
    },
}

/// Draws a run's figures into `dir` (the run's --out folder) unless `out`
/// names another folder; returns the files written, the SVGs first:
/// `figure2-trajectories`, `figure3-final-positions`, `figure4-final-ranges`
/// and, when `connectivity.csv` exists, `connectivity`, each `.svg` and
/// `.png`.
pub fn plot_run(dir: &Path, out: Option<&Path>) -> Result<Vec<PathBuf>, PlotError> {
    let run = Run::read(dir)?;
    let mut figures = vec![
        Figure::Trajectories(&run),
        Figure::FinalPositions(&run),
        Figure::FinalRanges(&run),
    ];
    if let Some(timeline) = &run.connectivity {
        figures.push(Figure::Connectivity(&run, timeline));
    }
    render(&figures, out.unwrap_or(dir))
}

/// A campaign's figures: m(Tr) with its 95 % interval (`campaign-tr`) and
/// m(S) with its Wilson interval (`campaign-success`), each `.svg` and
/// `.png`, one panel per numeric grid axis (stacked, 500 px each), one line
/// per combination of the other axes' values, the paper's values as hollow
/// markers. Without a numeric axis, one panel against the cells.
pub fn plot_campaign(dir: &Path, out: Option<&Path>) -> Result<Vec<PathBuf>, PlotError> {
    let campaign = Campaign::read(dir)?;
    let figures = [
        Figure::Campaign(&campaign, Metric::Tr),
        Figure::Campaign(&campaign, Metric::Success),
    ];
    render(&figures, out.unwrap_or(dir))
}

// ---------------------------------------------------------------- a run

/// What the figures need of `summary.json`; other fields are ignored.
#[derive(Debug, serde::Deserialize)]
struct Summary {
    success: bool,
    rendezvous_time_s: Option<f64>,
    controller: String,
    robots: u32,
    #[serde(default)]
    final_ranges_km: BTreeMap<String, f64>,
    #[serde(default)]
    deaths: Vec<Death>,
    /// Not in today's summaries: the paper's anchor unless named (0: none).
    #[serde(default = "paper_anchor")]
    anchor: u32,
    /// δ, when a summary carries it: then Figure 3 shows the rendezvous ball.
    #[serde(default)]
    rendezvous_km: Option<f64>,
}

fn paper_anchor() -> u32 {
    PAPER_ANCHOR
}

#[derive(Debug, serde::Deserialize)]
struct Death {
    tick: u64,
    robot: u32,
}

/// One row of trajectory.csv.
#[derive(Debug, Clone, Copy)]
struct Sample {
    tick: u64,
    position_km: [f64; 3],
    alive: bool,
}

/// One row of connectivity.csv.
#[derive(Debug, Clone, Copy)]
struct Components {
    tick: u64,
    weak: u32,
    strong: u32,
}

struct Run {
    summary: Summary,
    /// Each robot's samples in tick order.
    tracks: BTreeMap<u32, Vec<Sample>>,
    last_tick: u64,
    connectivity: Option<Vec<Components>>,
}

impl Run {
    fn read(dir: &Path) -> Result<Self, PlotError> {
        let not_a_run = |file| PlotError::NotARun {
            dir: dir.to_path_buf(),
            file,
        };
        let path = dir.join("trajectory.csv");
        let trajectory = read_if_exists(&path)?.ok_or_else(|| not_a_run("trajectory.csv"))?;
        let (tracks, last_tick) = parse_trajectory(&path, &trajectory)?;

        let path = dir.join("summary.json");
        let summary = read_if_exists(&path)?.ok_or_else(|| not_a_run("summary.json"))?;
        let summary: Summary = serde_json::from_str(&summary).map_err(|e| PlotError::BadFile {
            path: path.clone(),
            reason: e.to_string(),
        })?;
        if let Some(key) = summary
            .final_ranges_km
            .keys()
            .find(|k| k.parse::<u32>().is_err())
        {
            return Err(PlotError::BadFile {
                path,
                reason: format!("final_ranges_km has the key {key:?}, not a robot id"),
            });
        }

        let path = dir.join("connectivity.csv");
        let connectivity = match read_if_exists(&path)? {
            Some(text) => Some(parse_connectivity(&path, &text)?),
            None => None,
        };
        Ok(Self {
            summary,
            tracks,
            last_tick,
            connectivity,
        })
    }

    /// Robots alive at the last tick, with their positions then.
    fn final_live(&self) -> Vec<(u32, [f64; 3])> {
        self.tracks
            .iter()
            .filter_map(|(&robot, track)| {
                let last = track.last()?;
                (last.alive && last.tick == self.last_tick).then_some((robot, last.position_km))
            })
            .collect()
    }

    fn is_anchor(&self, robot: u32) -> bool {
        self.summary.anchor != 0 && robot == self.summary.anchor
    }

    fn colour(&self, robot: u32) -> RGBColor {
        if self.is_anchor(robot) {
            BLACK
        } else {
            robot_colour(robot)
        }
    }

    fn label(&self, robot: u32) -> String {
        if self.is_anchor(robot) {
            format!("robot {robot} (anchor)")
        } else {
            format!("robot {robot}")
        }
    }

    fn outcome(&self) -> String {
        let s = &self.summary;
        match (s.success, s.rendezvous_time_s) {
            (true, Some(t)) => format!("rendezvous at t = {t} s"),
            _ => "no rendezvous".to_owned(),
        }
    }
}

fn parse_trajectory(
    path: &Path,
    text: &str,
) -> Result<(BTreeMap<u32, Vec<Sample>>, u64), PlotError> {
    let table = CsvTable::parse(
        path,
        text,
        &["tick", "robot", "x_km", "y_km", "z_km", "range_km", "alive"],
    )?;
    let mut tracks: BTreeMap<u32, Vec<Sample>> = BTreeMap::new();
    for row in table.rows() {
        let sample = Sample {
            tick: row.number("tick")?,
            position_km: [row.real("x_km")?, row.real("y_km")?, row.real("z_km")?],
            alive: row.flag("alive")?,
        };
        // Checked although unused: a garbled range means a garbled row.
        row.real("range_km")?;
        let track = tracks.entry(row.number("robot")?).or_default();
        if track.last().is_some_and(|last| last.tick >= sample.tick) {
            return Err(row.error("ticks of a robot must increase"));
        }
        track.push(sample);
    }
    let last_tick = tracks
        .values()
        .filter_map(|t| t.last())
        .map(|s| s.tick)
        .max()
        .ok_or_else(|| PlotError::BadFile {
            path: path.to_path_buf(),
            reason: "no rows".to_owned(),
        })?;
    Ok((tracks, last_tick))
}

fn parse_connectivity(path: &Path, text: &str) -> Result<Vec<Components>, PlotError> {
    let table = CsvTable::parse(
        path,
        text,
        &["tick", "alive", "weak_components", "strong_components"],
    )?;
    let mut timeline: Vec<Components> = Vec::with_capacity(table.records.len());
    for row in table.rows() {
        let c = Components {
            tick: row.number("tick")?,
            weak: row.number("weak_components")?,
            strong: row.number("strong_components")?,
        };
        let _: u32 = row.number("alive")?;
        if timeline.last().is_some_and(|last| last.tick >= c.tick) {
            return Err(row.error("ticks must increase"));
        }
        timeline.push(c);
    }
    Ok(timeline)
}

// ----------------------------------------------------------- a campaign

/// One row of table.csv: a cell's settings and scores (None: empty field).
struct Cell {
    /// The value of each grid axis, in the campaign's axis order.
    settings: Vec<String>,
    success: Option<f64>,
    success_lo: Option<f64>,
    success_hi: Option<f64>,
    tr_mean: Option<f64>,
    tr_half_width: Option<f64>,
    paper_success: Option<f64>,
    paper_tr: Option<f64>,
}

struct Campaign {
    name: String,
    runs: Option<i64>,
    /// The grid keys, from table.csv's header (between `cell` and `runs`).
    axes: Vec<String>,
    cells: Vec<Cell>,
}

impl Campaign {
    fn read(dir: &Path) -> Result<Self, PlotError> {
        let path = dir.join("table.csv");
        let text = read_if_exists(&path)?.ok_or_else(|| PlotError::NotACampaign {
            dir: dir.to_path_buf(),
        })?;
        let table = CsvTable::parse(
            &path,
            &text,
            &[
                "cell",
                "runs",
                "success",
                "success_lo",
                "success_hi",
                "tr_mean",
                "tr_half_width",
            ],
        )?;
        let first = table.column["cell"];
        let runs = table.column["runs"];
        if first != 0 {
            return Err(PlotError::BadRow {
                path,
                row: 1,
                reason: "the header must start with `cell`, the grid keys, then `runs`".into(),
            });
        }
        let axes = table.header[1..runs].to_vec();
        let mut cells = Vec::with_capacity(table.records.len());
        for row in table.rows() {
            cells.push(Cell {
                settings: row.fields[1..runs].to_vec(),
                success: row.optional("success")?,
                success_lo: row.optional("success_lo")?,
                success_hi: row.optional("success_hi")?,
                tr_mean: row.optional("tr_mean")?,
                tr_half_width: row.optional("tr_half_width")?,
                paper_success: row.optional("paper_success")?,
                paper_tr: row.optional("paper_tr")?,
            });
        }
        if cells.is_empty() {
            return Err(PlotError::BadFile {
                path,
                reason: "no rows".to_owned(),
            });
        }

        // campaign.toml only titles the figures: the folder's name will do.
        let path = dir.join("campaign.toml");
        let mut name = dir.file_name().map_or_else(
            || "campaign".to_owned(),
            |n| n.to_string_lossy().into_owned(),
        );
        let mut runs = None;
        if let Some(text) = read_if_exists(&path)? {
            let toml: toml::Table = toml::from_str(&text).map_err(|e| PlotError::BadFile {
                path: path.clone(),
                reason: e.to_string(),
            })?;
            if let Some(n) = toml.get("name").and_then(toml::Value::as_str) {
                name = n.to_owned();
            }
            runs = toml.get("runs").and_then(toml::Value::as_integer);
        }
        Ok(Self {
            name,
            runs,
            axes,
            cells,
        })
    }

    /// The axes whose values differ between cells (an axis with one value
    /// is a constant: nothing to plot against, nothing to tell lines apart).
    fn varying_axes(&self) -> Vec<usize> {
        (0..self.axes.len())
            .filter(|&a| {
                let first = &self.cells[0].settings[a];
                self.cells.iter().any(|c| &c.settings[a] != first)
            })
            .collect()
    }

    /// One panel per varying numeric axis, else one against the cells.
    fn panels(&self) -> Vec<Panel> {
        let varying = self.varying_axes();
        let numeric: Vec<usize> = varying
            .iter()
            .copied()
            .filter(|&a| {
                self.cells
                    .iter()
                    .all(|c| parse_finite(&c.settings[a]).is_some())
            })
            .collect();
        if numeric.is_empty() {
            return vec![self.panel_against_cells(&varying)];
        }
        numeric
            .iter()
            .map(|&axis| self.panel_against_axis(axis, &varying))
            .collect()
    }

    fn panel_against_axis(&self, axis: usize, varying: &[usize]) -> Panel {
        let values: Vec<f64> = self
            .cells
            .iter()
            .filter_map(|c| parse_finite(&c.settings[axis]))
            .collect();
        // A grid like 0.01, 0.1, 1 reads best on a log scale.
        let min = values.iter().copied().fold(f64::INFINITY, f64::min);
        let max = values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let log = min > 0.0 && max / min >= 10.0;
        let to_x = |v: f64| if log { v.log10() } else { v };

        let others: Vec<usize> = varying.iter().copied().filter(|&a| a != axis).collect();
        let mut series: Vec<Series> = Vec::new();
        let mut ticks: Vec<(f64, String)> = Vec::new();
        for (index, cell) in self.cells.iter().enumerate() {
            let shown = &cell.settings[axis];
            let x = to_x(parse_finite(shown).unwrap_or(f64::NAN));
            if !ticks.iter().any(|(t, _)| *t == x) {
                ticks.push((x, shown.clone()));
            }
            let name = others
                .iter()
                .map(|&a| format!("{}={}", self.axes[a], cell.settings[a]))
                .collect::<Vec<_>>()
                .join(", ");
            match series.iter_mut().find(|s| s.name == name) {
                Some(s) => s.points.push((x, index)),
                None => series.push(Series {
                    name,
                    points: vec![(x, index)],
                }),
            }
        }
        for s in &mut series {
            s.points.sort_by(|a, b| a.0.total_cmp(&b.0));
            if s.name.is_empty() {
                s.name = "ours".to_owned();
            }
        }
        let key = &self.axes[axis];
        Panel {
            x_desc: format!("{key}{}{}", unit(key), if log { ", log scale" } else { "" }),
            against: key.clone(),
            joined: true,
            ticks,
            series,
        }
    }

    fn panel_against_cells(&self, varying: &[usize]) -> Panel {
        let shown = |cell: &Cell| {
            let values: Vec<&str> = varying.iter().map(|&a| cell.settings[a].as_str()).collect();
            if values.is_empty() {
                "all".to_owned()
            } else {
                values.join(" ")
            }
        };
        let keys: Vec<&str> = varying.iter().map(|&a| self.axes[a].as_str()).collect();
        Panel {
            x_desc: if keys.is_empty() {
                "cell".to_owned()
            } else {
                format!("cell ({})", keys.join(", "))
            },
            against: "cell".to_owned(),
            joined: false,
            ticks: self
                .cells
                .iter()
                .enumerate()
                .map(|(i, c)| (i as f64, shown(c)))
                .collect(),
            series: vec![Series {
                name: "ours".to_owned(),
                points: (0..self.cells.len()).map(|i| (i as f64, i)).collect(),
            }],
        }
    }
}

/// A unit for an axis named the way scenario keys are (`_km`, `_s`).
fn unit(key: &str) -> &'static str {
    if key.ends_with("_km") {
        " (km)"
    } else if key.ends_with("_s") {
        " (s)"
    } else {
        ""
    }
}

fn parse_finite(text: &str) -> Option<f64> {
    text.trim().parse::<f64>().ok().filter(|v| v.is_finite())
}

/// One chart of a campaign figure.
struct Panel {
    x_desc: String,
    /// What the panel's x is, for its title.
    against: String,
    /// Whether a line joins each series' points: along a numeric axis,
    /// not between cells.
    joined: bool,
    /// Labels at the data's x values only, so every tick is a grid value.
    ticks: Vec<(f64, String)>,
    series: Vec<Series>,
}

/// One line: (x, index of the cell) in x order.
struct Series {
    name: String,
    points: Vec<(f64, usize)>,
}

#[derive(Debug, Clone, Copy)]
enum Metric {
    Tr,
    Success,
}

impl Metric {
    /// (low, mean, high), when the cell has a mean.
    fn interval(self, cell: &Cell) -> Option<(f64, f64, f64)> {
        match self {
            Metric::Tr => {
                let mean = cell.tr_mean?;
                let half = cell.tr_half_width.unwrap_or(0.0);
                Some((mean - half, mean, mean + half))
            }
            Metric::Success => {
                let mean = cell.success?;
                Some((
                    cell.success_lo.unwrap_or(mean),
                    mean,
                    cell.success_hi.unwrap_or(mean),
                ))
            }
        }
    }

    fn paper(self, cell: &Cell) -> Option<f64> {
        match self {
            Metric::Tr => cell.paper_tr,
            Metric::Success => cell.paper_success,
        }
    }

    fn stem(self) -> &'static str {
        match self {
            Metric::Tr => "campaign-tr",
            Metric::Success => "campaign-success",
        }
    }

    fn y_desc(self) -> &'static str {
        match self {
            Metric::Tr => "m(Tr) (s)",
            Metric::Success => "m(S)",
        }
    }

    fn what(self) -> &'static str {
        match self {
            Metric::Tr => "m(Tr) ± 95 %",
            Metric::Success => "m(S), 95 % Wilson interval",
        }
    }
}

// ------------------------------------------------------------------ CSV

/// A CSV record: the line it starts on (from 1) and its fields.
type Record = (usize, Vec<String>);

/// A CSV file with a header, its columns looked up by name.
struct CsvTable<'p> {
    path: &'p Path,
    header: Vec<String>,
    column: BTreeMap<String, usize>,
    /// Every row but the header.
    records: Vec<Record>,
}

/// One row of a [`CsvTable`], to read its fields by column name.
struct CsvRow<'t> {
    table: &'t CsvTable<'t>,
    line: usize,
    fields: &'t [String],
}

impl<'p> CsvTable<'p> {
    /// Parses `text`, requiring the `required` columns and as many fields
    /// in every row as in the header.
    fn parse(path: &'p Path, text: &str, required: &[&str]) -> Result<Self, PlotError> {
        let bad = |row, reason| PlotError::BadRow {
            path: path.to_path_buf(),
            row,
            reason,
        };
        let mut records = csv_records(text).map_err(|(line, reason)| bad(line, reason))?;
        if records.is_empty() {
            return Err(PlotError::BadFile {
                path: path.to_path_buf(),
                reason: "empty, not even a header".to_owned(),
            });
        }
        let (header_line, header) = records.remove(0);
        let column: BTreeMap<String, usize> = header
            .iter()
            .enumerate()
            .map(|(i, name)| (name.clone(), i))
            .collect();
        if let Some(missing) = required.iter().find(|c| !column.contains_key(**c)) {
            return Err(bad(
                header_line,
                format!("the header has no column `{missing}`"),
            ));
        }
        if let Some((line, fields)) = records.iter().find(|(_, f)| f.len() != header.len()) {
            return Err(bad(
                *line,
                format!(
                    "{} fields where the header has {} (truncated?)",
                    fields.len(),
                    header.len()
                ),
            ));
        }
        Ok(Self {
            path,
            header,
            column,
            records,
        })
    }

    fn rows(&self) -> impl Iterator<Item = CsvRow<'_>> {
        self.records.iter().map(|(line, fields)| CsvRow {
            table: self,
            line: *line,
            fields,
        })
    }
}

impl CsvRow<'_> {
    fn error(&self, reason: impl Into<String>) -> PlotError {
        PlotError::BadRow {
            path: self.table.path.to_path_buf(),
            row: self.line,
            reason: reason.into(),
        }
    }

    fn field(&self, name: &str) -> Option<&str> {
        self.table
            .column
            .get(name)
            .map(|&i| self.fields[i].as_str())
    }

    fn number<T: std::str::FromStr>(&self, name: &str) -> Result<T, PlotError> {
        let text = self.field(name).unwrap_or("");
        text.trim()
            .parse()
            .map_err(|_| self.error(format!("{name} is {text:?}, not a valid number")))
    }

    /// A finite number: a position or range that is not is no recording.
    fn real(&self, name: &str) -> Result<f64, PlotError> {
        let value: f64 = self.number(name)?;
        if value.is_finite() {
            Ok(value)
        } else {
            Err(self.error(format!("{name} is {value}, not a finite number")))
        }
    }

    /// An empty field (or a missing optional column) is None.
    fn optional(&self, name: &str) -> Result<Option<f64>, PlotError> {
        match self.field(name).map(str::trim) {
            None | Some("") => Ok(None),
            Some(_) => self.number(name).map(Some),
        }
    }

    fn flag(&self, name: &str) -> Result<bool, PlotError> {
        match self.field(name).map(str::trim) {
            Some("1") => Ok(true),
            Some("0") => Ok(false),
            other => Err(self.error(format!("{name} is {other:?}, not 0 or 1"))),
        }
    }
}

/// RFC 4180 records, each with the line it starts on (from 1): fields are
/// split on commas; a quoted field may hold commas, doubled quotes and line
/// breaks. Blank lines are skipped; CRLF is accepted.
fn csv_records(text: &str) -> Result<Vec<Record>, (usize, String)> {
    let mut records = Vec::new();
    let mut fields = Vec::new();
    let mut field = String::new();
    let (mut line, mut record_line) = (1, 1);
    let mut in_quotes = false;
    let mut quoted = false;
    let mut chars = text.chars().peekable();
    while let Some(c) = chars.next() {
        if in_quotes {
            match c {
                '"' if chars.peek() == Some(&'"') => {
                    chars.next();
                    field.push('"');
                }
                '"' => in_quotes = false,
                _ => {
                    if c == '\n' {
                        line += 1;
                    }
                    field.push(c);
                }
            }
            continue;
        }
        match c {
            '"' if field.is_empty() && !quoted => (in_quotes, quoted) = (true, true),
            '"' => return Err((line, "a quote inside an unquoted field".to_owned())),
            ',' => {
                fields.push(std::mem::take(&mut field));
                quoted = false;
            }
            '\r' if chars.peek() == Some(&'\n') => {}
            '\n' => {
                fields.push(std::mem::take(&mut field));
                let blank = fields.len() == 1 && fields[0].is_empty() && !quoted;
                if !blank {
                    records.push((record_line, std::mem::take(&mut fields)));
                }
                fields.clear();
                quoted = false;
                line += 1;
                record_line = line;
            }
            _ if quoted => return Err((line, "text after a closing quote".to_owned())),
            _ => field.push(c),
        }
    }
    if in_quotes {
        return Err((record_line, "a quoted field is not closed".to_owned()));
    }
    if !field.is_empty() || !fields.is_empty() || quoted {
        fields.push(field);
        records.push((record_line, fields));
    }
    Ok(records)
}

fn read_if_exists(path: &Path) -> Result<Option<String>, PlotError> {
    match std::fs::read_to_string(path) {
        Ok(text) => Ok(Some(text)),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(None),
        Err(source) => Err(PlotError::Read {
            path: path.to_path_buf(),
            source,
        }),
    }
}

// ------------------------------------------------------------ rendering

type DrawResult = Result<(), Box<dyn Error>>;

/// Every figure this module draws; one `draw` serves both backends.
enum Figure<'a> {
    Trajectories(&'a Run),
    FinalPositions(&'a Run),
    FinalRanges(&'a Run),
    Connectivity(&'a Run, &'a [Components]),
    Campaign(&'a Campaign, Metric),
}

impl Figure<'_> {
    fn stem(&self) -> &'static str {
        match self {
            Figure::Trajectories(_) => "figure2-trajectories",
            Figure::FinalPositions(_) => "figure3-final-positions",
            Figure::FinalRanges(_) => "figure4-final-ranges",
            Figure::Connectivity(..) => "connectivity",
            Figure::Campaign(_, metric) => metric.stem(),
        }
    }

    fn size(&self) -> (u32, u32) {
        match self {
            Figure::Trajectories(_) | Figure::FinalPositions(_) => SIZE_3D,
            Figure::FinalRanges(_) | Figure::Connectivity(..) => SIZE_2D,
            Figure::Campaign(campaign, _) => {
                let panels = campaign.panels().len() as u32;
                (SIZE_2D.0, SIZE_2D.1 * panels.max(1))
            }
        }
    }

    fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> DrawResult
    where
        DB::ErrorType: 'static,
    {
        area.fill(&WHITE)?;
        match self {
            Figure::Trajectories(run) => draw_trajectories(area, run),
            Figure::FinalPositions(run) => draw_final_positions(area, run),
            Figure::FinalRanges(run) => draw_final_ranges(area, run),
            Figure::Connectivity(run, timeline) => draw_connectivity(area, run, timeline),
            Figure::Campaign(campaign, metric) => {
                let panels = campaign.panels();
                let areas = area.split_evenly((panels.len(), 1));
                for (panel, area) in panels.iter().zip(&areas) {
                    draw_campaign_panel(area, campaign, panel, *metric)?;
                }
                Ok(())
            }
        }
    }
}

/// Writes every figure as SVG, then (once the font is known to load) as PNG.
fn render(figures: &[Figure], out: &Path) -> Result<Vec<PathBuf>, PlotError> {
    std::fs::create_dir_all(out).map_err(|source| PlotError::Write {
        path: out.to_path_buf(),
        source,
    })?;
    let mut written = Vec::with_capacity(2 * figures.len());
    for figure in figures {
        written.push(write_svg(figure, out)?);
    }
    load_font()?;
    for figure in figures {
        written.push(write_png(figure, out)?);
    }
    Ok(written)
}

fn write_svg(figure: &Figure, out: &Path) -> Result<PathBuf, PlotError> {
    let path = out.join(format!("{}.svg", figure.stem()));
    let mut text = String::new();
    {
        let area = SvgText(SVGBackend::with_string(&mut text, figure.size())).into_drawing_area();
        figure
            .draw(&area)
            .and_then(|()| Ok(area.present()?))
            .map_err(|e| draw_error(&path, &*e))?;
    }
    write_atomic(&path, text.as_bytes())?;
    Ok(path)
}

fn write_png(figure: &Figure, out: &Path) -> Result<PathBuf, PlotError> {
    let path = out.join(format!("{}.png", figure.stem()));
    let (width, height) = figure.size();
    let mut pixels = vec![0u8; 3 * width as usize * height as usize];
    {
        let area = BitMapBackend::with_buffer(&mut pixels, (width, height)).into_drawing_area();
        figure
            .draw(&area)
            .and_then(|()| Ok(area.present()?))
            .map_err(|e| draw_error(&path, &*e))?;
    }
    // Encoded here rather than by plotters so that the file is written like
    // every other output: to a temporary name, then renamed.
    let mut png = Vec::new();
    let encoded = (|| {
        let mut encoder = png::Encoder::new(&mut png, width, height);
        encoder.set_color(png::ColorType::Rgb);
        encoder.set_depth(png::BitDepth::Eight);
        let mut writer = encoder.write_header()?;
        writer.write_image_data(&pixels)?;
        writer.finish()
    })();
    encoded.map_err(|e| draw_error(&path, &e))?;
    write_atomic(&path, &png)?;
    Ok(path)
}

fn draw_error(path: &Path, e: &dyn Error) -> PlotError {
    PlotError::Draw {
        path: path.to_path_buf(),
        reason: e.to_string(),
    }
}

fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), PlotError> {
    let name = path
        .file_name()
        .map_or_else(Default::default, |n| n.to_string_lossy());
    let tmp = path.with_file_name(format!(".{name}.tmp"));
    std::fs::write(&tmp, bytes)
        .and_then(|()| std::fs::rename(&tmp, path))
        .map_err(|source| PlotError::Write {
            path: path.to_path_buf(),
            source,
        })
}

/// Registers DejaVu Sans as [`FONT`], once per process.
fn load_font() -> Result<(), PlotError> {
    static LOADED: OnceLock<Result<(), String>> = OnceLock::new();
    LOADED
        .get_or_init(|| register_font_file(Path::new(FONT_PATH)))
        .clone()
        .map_err(|reason| PlotError::Font {
            path: FONT_PATH.into(),
            reason,
        })
}

/// Reads and registers a font file as [`FONT`], or says why it cannot.
/// plotters keeps fonts as `'static` bytes, hence the leak.
fn register_font_file(path: &Path) -> Result<(), String> {
    let bytes = std::fs::read(path).map_err(|e| e.to_string())?;
    plotters::style::register_font(FONT, FontStyle::Normal, Box::leak(bytes.into_boxed_slice()))
        .map_err(|_| "not a font file plotters can read".to_owned())
}

/// Apart, because its backend traits' methods share names with the
/// style traits the figures use.
mod svg_text {
    use plotters::prelude::{DrawingBackend, SVGBackend};
    use plotters_backend::{
        BackendColor, BackendCoord, BackendStyle, BackendTextStyle, DrawingErrorKind,
    };

    /// The SVG backend with text sizes estimated from the font size alone
    /// (plotters would ask the font file): the viewer lays SVG text out with
    /// its own fonts anyway, and so the SVG needs no font here and comes out
    /// the same on every machine.
    pub(super) struct SvgText<'a>(pub(super) SVGBackend<'a>);

    impl DrawingBackend for SvgText<'_> {
        type ErrorType = std::io::Error;

        fn get_size(&self) -> (u32, u32) {
            self.0.get_size()
        }

        fn ensure_prepared(&mut self) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
            self.0.ensure_prepared()
        }

        fn present(&mut self) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
            self.0.present()
        }

        fn draw_pixel(
            &mut self,
            point: BackendCoord,
            color: BackendColor,
        ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
            self.0.draw_pixel(point, color)
        }

        fn draw_line<S: BackendStyle>(
            &mut self,
            from: BackendCoord,
            to: BackendCoord,
            style: &S,
        ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
            self.0.draw_line(from, to, style)
        }

        fn draw_rect<S: BackendStyle>(
            &mut self,
            upper_left: BackendCoord,
            bottom_right: BackendCoord,
            style: &S,
            fill: bool,
        ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
            self.0.draw_rect(upper_left, bottom_right, style, fill)
        }

        fn draw_path<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
            &mut self,
            path: I,
            style: &S,
        ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
            self.0.draw_path(path, style)
        }

        fn draw_circle<S: BackendStyle>(
            &mut self,
            center: BackendCoord,
            radius: u32,
            style: &S,
            fill: bool,
        ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
            self.0.draw_circle(center, radius, style, fill)
        }

        fn fill_polygon<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
            &mut self,
            vert: I,
            style: &S,
        ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
            self.0.fill_polygon(vert, style)
        }

        fn draw_text<S: BackendTextStyle>(
            &mut self,
            text: &str,
            style: &S,
            pos: BackendCoord,
        ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
            self.0.draw_text(text, style, pos)
        }

        fn estimate_text_size<S: BackendTextStyle>(
            &self,
            text: &str,
            style: &S,
        ) -> Result<(u32, u32), DrawingErrorKind<Self::ErrorType>> {
            // The SVG's font-size is plotters' size / 1.24 (as in plotters-svg);
            // a sans-serif glyph is about 0.55 of it wide on average.
            let em = style.size() / 1.24;
            let width = 0.55 * em * text.chars().count() as f64;
            Ok((width.ceil() as u32, em.ceil() as u32))
        }

        fn blit_bitmap(
            &mut self,
            pos: BackendCoord,
            size: (u32, u32),
            src: &[u8],
        ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
            self.0.blit_bitmap(pos, size, src)
        }
    }
}

use svg_text::SvgText;

// ------------------------------------------------------------- drawing

fn font(size: u32) -> TextStyle<'static> {
    TextStyle::from((FONT, size).into_font()).color(&BLACK)
}

/// Marks of a legend entry.
enum Mark {
    Line(RGBColor),
    Dashed(RGBColor),
    Dot(RGBColor, u32),
    Hollow(RGBColor),
    Square(RGBColor),
    Cross(RGBColor),
    Bar(RGBColor),
}

/// Draws a legend down the column `area`, from `top`; a label may hold
/// line breaks.
fn draw_legend<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    top: i32,
    entries: &[(Mark, String)],
) -> DrawResult
where
    DB::ErrorType: 'static,
{
    let style = font(13).pos(Pos::new(HPos::Left, VPos::Center));
    let mut y = top;
    for (mark, label) in entries {
        let (x, mid) = (8, (18, y));
        match *mark {
            Mark::Line(c) => {
                area.draw(&PathElement::new([(x, y), (x + 20, y)], c.stroke_width(2)))?
            }
            Mark::Dashed(c) => {
                for dx in [0, 8, 16] {
                    area.draw(&PathElement::new(
                        [(x + dx, y), (x + dx + 4, y)],
                        c.stroke_width(2),
                    ))?;
                }
            }
            Mark::Dot(c, r) => area.draw(&Circle::new(mid, r, c.filled()))?,
            Mark::Hollow(c) => area.draw(&Circle::new(mid, 5, c.stroke_width(2)))?,
            Mark::Square(c) => {
                area.draw(&Rectangle::new([(13, y - 5), (23, y + 5)], c.filled()))?
            }
            Mark::Cross(c) => area.draw(&Cross::new(mid, 5, c.stroke_width(2)))?,
            Mark::Bar(c) => area.draw(&Rectangle::new([(12, y - 7), (24, y + 7)], c.filled()))?,
        }
        for line in label.lines() {
            area.draw(&Text::new(line.to_owned(), (x + 28, y), style.clone()))?;
            y += 16;
        }
        y += 4;
    }
    Ok(())
}

/// A cube around `points` (km), equal on every axis so that distances look
/// the same in every direction, at least `min_side` wide.
struct Cube {
    x: Range<f64>,
    y: Range<f64>,
    z: Range<f64>,
}

impl Cube {
    fn around(points: impl Iterator<Item = [f64; 3]>, min_side: f64) -> Self {
        let mut lo = [f64::INFINITY; 3];
        let mut hi = [f64::NEG_INFINITY; 3];
        for p in points {
            for i in 0..3 {
                lo[i] = lo[i].min(p[i]);
                hi[i] = hi[i].max(p[i]);
            }
        }
        if lo[0] > hi[0] {
            (lo, hi) = ([0.0; 3], [0.0; 3]);
        }
        let side = (0..3).map(|i| hi[i] - lo[i]).fold(min_side, f64::max) * 1.1;
        let range = |i: usize| {
            let mid = (lo[i] + hi[i]) / 2.0;
            mid - side / 2.0..mid + side / 2.0
        };
        Self {
            x: range(0),
            y: range(1),
            z: range(2),
        }
    }
}

/// plotters' 3D charts stand on their y axis; ours on z.
fn to_chart([x, y, z]: [f64; 3]) -> (f64, f64, f64) {
    (x, z, y)
}

type Chart3d<'a, DB> = ChartContext<
    'a,
    DB,
    plotters::coord::cartesian::Cartesian3d<
        plotters::coord::types::RangedCoordf64,
        plotters::coord::types::RangedCoordf64,
        plotters::coord::types::RangedCoordf64,
    >,
>;

/// A 3D chart of `cube` seen from a fixed angle, with its axes and their
/// titles drawn.
fn chart_3d<'a, DB: DrawingBackend>(
    area: &'a DrawingArea<DB, Shift>,
    title: &str,
    cube: &Cube,
) -> Result<Chart3d<'a, DB>, Box<dyn Error>>
where
    DB::ErrorType: 'static,
{
    let mut chart = ChartBuilder::on(area)
        .caption(title, font(18))
        .margin(20)
        .build_cartesian_3d(cube.x.clone(), cube.z.clone(), cube.y.clone())?;
    chart.with_projection(|mut p| {
        p.yaw = 0.6;
        p.pitch = 0.35;
        p.scale = 0.8;
        p.into_matrix()
    });
    chart
        .configure_axes()
        .x_formatter(&number)
        .y_formatter(&number)
        .z_formatter(&number)
        .label_style(font(12))
        .light_grid_style(BLACK.mix(0.08))
        .bold_grid_style(BLACK.mix(0.2))
        .max_light_lines(1)
        .draw()?;
    // plotters' 3D axes have no titles: put them beyond the labelled edges
    // (seen from this angle: x along the front, y along the right, z up
    // the front left).
    let (x, y, z) = (&cube.x, &cube.y, &cube.z);
    let side = x.end - x.start;
    let titles = [
        (
            "x (km)",
            [(x.start + x.end) / 2.0, y.end + 0.22 * side, z.start],
        ),
        (
            "y (km)",
            [x.end + 0.22 * side, (y.start + y.end) / 2.0, z.start],
        ),
        ("z (km)", [x.start, y.end, z.end + 0.1 * side]),
    ];
    let style = font(14).pos(Pos::new(HPos::Center, VPos::Center));
    chart.draw_series(
        titles
            .iter()
            .map(|(t, p)| Text::new(t.to_string(), to_chart(*p), style.clone())),
    )?;
    Ok(chart)
}

fn draw_trajectories<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, run: &Run) -> DrawResult
where
    DB::ErrorType: 'static,
{
    let (plot, side) = area.split_horizontally(area.dim_in_pixel().0 - LEGEND_WIDTH);
    let live = |track: &[Sample]| -> Vec<[f64; 3]> {
        track
            .iter()
            .filter(|s| s.alive)
            .map(|s| s.position_km)
            .collect()
    };
    let cube = Cube::around(run.tracks.values().flat_map(|t| live(t)), 1.0);
    let s = &run.summary;
    let title = format!(
        "Figure 2: trajectories, N = {}, [{}], {}",
        s.robots,
        s.controller,
        run.outcome()
    );
    let mut chart = chart_3d(&plot, &title, &cube)?;
    let samples: usize = run.tracks.values().map(Vec::len).sum();
    for (&robot, track) in &run.tracks {
        let colour = run.colour(robot);
        let points: Vec<_> = live(track).into_iter().map(to_chart).collect();
        chart.draw_series(LineSeries::new(
            points.clone(),
            colour.mix(0.6).stroke_width(1),
        ))?;
        if samples <= MAX_TICK_MARKERS {
            chart.draw_series(points.iter().map(|&p| Circle::new(p, 2, colour.filled())))?;
        }
        let Some(&last) = points.last() else { continue };
        let survived = track.last().is_some_and(|s| s.alive);
        if !survived {
            chart.draw_series([Cross::new(last, 6, colour.stroke_width(2))])?;
        } else if run.is_anchor(robot) {
            chart.draw_series([
                EmptyElement::at(last) + Rectangle::new([(-6, -6), (6, 6)], colour.filled())
            ])?;
        } else {
            chart.draw_series([Circle::new(last, 6, colour.filled())])?;
        }
    }

    let mut legend: Vec<(Mark, String)> = Vec::new();
    if run.tracks.len() <= 20 {
        for &robot in run.tracks.keys() {
            legend.push((Mark::Line(run.colour(robot)), run.label(robot)));
        }
    } else {
        legend.push((
            Mark::Line(run.colour(2)),
            format!("{} robots,\none colour each", run.tracks.len()),
        ));
    }
    if samples <= MAX_TICK_MARKERS {
        legend.push((Mark::Dot(BLACK, 2), "position each tick".to_owned()));
    }
    legend.push((Mark::Dot(BLACK, 6), "final position".to_owned()));
    if s.anchor != 0 {
        legend.push((Mark::Square(BLACK), format!("anchor (robot {})", s.anchor)));
    }
    if !s.deaths.is_empty() {
        legend.push((
            Mark::Cross(BLACK),
            "destroyed: its last\nlive position".to_owned(),
        ));
    }
    draw_legend(&side, 60, &legend)
}

fn draw_final_positions<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, run: &Run) -> DrawResult
where
    DB::ErrorType: 'static,
{
    let (plot, side) = area.split_horizontally(area.dim_in_pixel().0 - LEGEND_WIDTH);
    let live = run.final_live();
    let centre = if live.is_empty() {
        [0.0; 3]
    } else {
        let n = live.len() as f64;
        [0, 1, 2].map(|i| live.iter().map(|(_, p)| p[i]).sum::<f64>() / n)
    };
    // The ball has diameter δ: when the robots have met, all of them lie
    // within about it.
    let ball = run
        .summary
        .rendezvous_km
        .filter(|d| *d > 0.0 && !live.is_empty());
    let mut min_side = 1.0;
    if let Some(delta) = ball {
        min_side = f64::max(min_side, delta);
    }
    let cube = Cube::around(live.iter().map(|(_, p)| *p), min_side);
    let title = format!(
        "Figure 3: final positions of the {} live robots (of {}), {}",
        live.len(),
        run.summary.robots,
        run.outcome()
    );
    let mut chart = chart_3d(&plot, &title, &cube)?;
    if let Some(delta) = ball {
        let r = delta / 2.0;
        let circle = |plane: usize| {
            (0..=72).map(move |k| {
                let (sin, cos) = (f64::from(k) * 5.0).to_radians().sin_cos();
                let mut p = centre;
                p[plane] += r * cos;
                p[(plane + 1) % 3] += r * sin;
                to_chart(p)
            })
        };
        for plane in 0..3 {
            chart.draw_series(LineSeries::new(circle(plane), BLACK.mix(0.35)))?;
        }
    }
    let label = font(12);
    for &(robot, p) in &live {
        let colour = run.colour(robot);
        let at = to_chart(p);
        if run.is_anchor(robot) {
            chart.draw_series([EmptyElement::at(at)
                + Rectangle::new([(-6, -6), (6, 6)], colour.filled())
                + Text::new(robot.to_string(), (8, -14), label.clone())])?;
        } else {
            chart.draw_series([EmptyElement::at(at)
                + Circle::new((0, 0), 6, colour.filled())
                + Text::new(robot.to_string(), (8, -14), label.clone())])?;
        }
    }

    let mut legend = vec![(
        Mark::Dot(BLACK, 6),
        "final position,\nlabelled by id".to_owned(),
    )];
    if run.summary.anchor != 0 {
        legend.push((
            Mark::Square(BLACK),
            format!("anchor (robot {})", run.summary.anchor),
        ));
    }
    if let Some(delta) = ball {
        legend.push((
            Mark::Line(RGBColor(160, 160, 160)),
            format!("ball of diameter\nδ = {delta} km\naround the centroid"),
        ));
    }
    draw_legend(&side, 60, &legend)
}

/// Labels only at whole numbers (robot ids, ticks), none between.
fn whole(v: &f64) -> String {
    if (v - v.round()).abs() < 1e-6 {
        format!("{}", v.round())
    } else {
        String::new()
    }
}

/// A tick label: whole numbers without a decimal point, others to three
/// decimals at most.
fn number(v: &f64) -> String {
    if (v - v.round()).abs() < 1e-9 {
        format!("{}", v.round())
    } else {
        let text = format!("{v:.3}");
        text.trim_end_matches('0').to_owned()
    }
}

/// One colour per robot: matplotlib's ten for the first robots (black is
/// the anchor's), then plotters' 99.
fn robot_colour(robot: u32) -> RGBColor {
    const TEN: [RGBColor; 10] = [
        RGBColor(31, 119, 180),
        RGBColor(255, 127, 14),
        RGBColor(44, 160, 44),
        RGBColor(214, 39, 40),
        RGBColor(148, 103, 189),
        RGBColor(140, 86, 75),
        RGBColor(227, 119, 194),
        RGBColor(127, 127, 127),
        RGBColor(188, 189, 34),
        RGBColor(23, 190, 207),
    ];
    let i = (robot as usize).saturating_sub(1);
    match TEN.get(i) {
        Some(&c) => c,
        None => {
            let (r, g, b) = Palette99::COLORS[i % Palette99::COLORS.len()];
            RGBColor(r, g, b)
        }
    }
}

fn draw_final_ranges<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, run: &Run) -> DrawResult
where
    DB::ErrorType: 'static,
{
    let (plot, side) = area.split_horizontally(area.dim_in_pixel().0 - LEGEND_WIDTH);
    let ranges: Vec<(u32, f64)> = run
        .summary
        .final_ranges_km
        .iter()
        .filter_map(|(id, km)| Some((id.parse().ok()?, *km)))
        .collect::<BTreeMap<u32, f64>>()
        .into_iter()
        .collect();
    let last_id = ranges.last().map_or(1, |r| r.0);
    let top = ranges.iter().map(|r| r.1).fold(1.0, f64::max) * 1.15;
    let dead: Vec<u32> = run.summary.deaths.iter().map(|d| d.robot).collect();
    let mut chart = ChartBuilder::on(&plot)
        .caption("Figure 4: final radar range S_i of each robot", font(18))
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(60)
        .build_cartesian_2d(0.4..f64::from(last_id) + 0.6, 0.0..top)?;
    chart
        .configure_mesh()
        .disable_x_mesh()
        .x_labels((last_id as usize).min(25) + 1)
        .x_label_formatter(&whole)
        .x_desc("robot id")
        .y_desc("final range S_i (km)")
        .y_label_formatter(&number)
        .label_style(font(12))
        .axis_desc_style(font(14))
        .light_line_style(BLACK.mix(0.04))
        .draw()?;
    let colour = |id: u32| {
        if dead.contains(&id) {
            RGBColor(170, 170, 170)
        } else if run.is_anchor(id) {
            BLACK
        } else {
            BLUE
        }
    };
    chart.draw_series(ranges.iter().map(|&(id, km)| {
        let x = f64::from(id);
        Rectangle::new([(x - 0.35, 0.0), (x + 0.35, km)], colour(id).filled())
    }))?;
    if ranges.len() <= 30 {
        let style = font(11).pos(Pos::new(HPos::Center, VPos::Bottom));
        chart.draw_series(ranges.iter().map(|&(id, km)| {
            EmptyElement::at((f64::from(id), km))
                + Text::new(format!("{km}"), (0, -3), style.clone())
        }))?;
    }
    let mut legend = vec![(Mark::Bar(BLUE), "live robot".to_owned())];
    if run.summary.anchor != 0 {
        legend.push((
            Mark::Bar(BLACK),
            format!("anchor (robot {})", run.summary.anchor),
        ));
    }
    if !dead.is_empty() {
        legend.push((
            Mark::Bar(RGBColor(170, 170, 170)),
            "destroyed\n(range when it died)".to_owned(),
        ));
    }
    draw_legend(&side, 60, &legend)
}

fn draw_connectivity<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    run: &Run,
    timeline: &[Components],
) -> DrawResult
where
    DB::ErrorType: 'static,
{
    let (plot, side) = area.split_horizontally(area.dim_in_pixel().0 - LEGEND_WIDTH);
    let first = timeline.first().map_or(0, |c| c.tick) as f64;
    let last = timeline.last().map_or(1, |c| c.tick).max(1) as f64;
    let most = timeline
        .iter()
        .map(|c| c.weak.max(c.strong))
        .max()
        .unwrap_or(1);
    // Room above the lines for the death labels.
    let top = f64::from(most) * 1.25 + 1.0;
    let mut chart = ChartBuilder::on(&plot)
        .caption(
            "Connectivity of the true graph among the live robots",
            font(18),
        )
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(50)
        .build_cartesian_2d(first..last, 0.0..top)?;
    chart
        .configure_mesh()
        .x_desc("tick")
        .x_label_formatter(&number)
        .y_desc("components")
        .y_label_formatter(&whole)
        .label_style(font(12))
        .axis_desc_style(font(14))
        .light_line_style(BLACK.mix(0.04))
        .draw()?;
    let step = |value: fn(&Components) -> u32| {
        let mut points = Vec::with_capacity(2 * timeline.len());
        for (i, c) in timeline.iter().enumerate() {
            if i > 0 {
                points.push((c.tick as f64, f64::from(value(&timeline[i - 1]))));
            }
            points.push((c.tick as f64, f64::from(value(c))));
        }
        points
    };
    // Strong dashed over weak, so that both show where they are equal.
    let strong = RGBColor(230, 90, 20);
    chart.draw_series(LineSeries::new(step(|c| c.weak), BLUE.stroke_width(3)))?;
    chart.draw_series(DashedLineSeries::new(
        step(|c| c.strong),
        6,
        4,
        strong.stroke_width(2),
    ))?;

    // One marker per tick at which robots died, its label written along
    // it, so that markers a few ticks apart keep their labels apart.
    let mut deaths: BTreeMap<u64, Vec<u32>> = BTreeMap::new();
    for d in &run.summary.deaths {
        deaths.entry(d.tick).or_default().push(d.robot);
    }
    let grey = RGBColor(110, 110, 110);
    let style = font(11)
        .pos(Pos::new(HPos::Right, VPos::Top))
        .transform(FontTransform::Rotate270)
        .color(&grey);
    for (&tick, robots) in &deaths {
        let x = tick as f64;
        chart.draw_series(DashedLineSeries::new(
            [(x, 0.0), (x, top)],
            4,
            3,
            grey.stroke_width(1),
        ))?;
        let ids: Vec<String> = robots.iter().map(u32::to_string).collect();
        let label = if ids.len() == 1 {
            format!("robot {}", ids[0])
        } else {
            format!("robots {}", ids.join(", "))
        };
        chart
            .draw_series([EmptyElement::at((x, top)) + Text::new(label, (2, 4), style.clone())])?;
    }
    let mut legend = vec![
        (Mark::Line(BLUE), "weak components".to_owned()),
        (Mark::Dashed(strong), "strong components".to_owned()),
    ];
    if !deaths.is_empty() {
        legend.push((Mark::Dashed(grey), "a robot destroyed".to_owned()));
    }
    draw_legend(&side, 60, &legend)
}

/// A series' name in the legend: one `key=value` a line, a long key cut
/// to its last part (the x label and the title have it whole).
fn legend_label(name: &str) -> String {
    name.split(", ")
        .map(|pair| match pair.split_once('=') {
            Some((key, value)) if pair.chars().count() > 24 => {
                let short = key.rsplit('.').next().unwrap_or(key);
                format!("{short}={value}")
            }
            _ => pair.to_owned(),
        })
        .collect::<Vec<_>>()
        .join("\n")
}

/// Colours for a campaign's lines, apart from the paper's black.
fn series_colour(i: usize) -> RGBColor {
    const COLOURS: [RGBColor; 6] = [
        RGBColor(31, 119, 180),
        RGBColor(214, 39, 40),
        RGBColor(44, 160, 44),
        RGBColor(148, 103, 189),
        RGBColor(255, 127, 14),
        RGBColor(23, 190, 207),
    ];
    COLOURS[i % COLOURS.len()]
}

fn draw_campaign_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    campaign: &Campaign,
    panel: &Panel,
    metric: Metric,
) -> DrawResult
where
    DB::ErrorType: 'static,
{
    let (plot, side) = area.split_horizontally(area.dim_in_pixel().0 - LEGEND_WIDTH);
    let xs: Vec<f64> = panel.ticks.iter().map(|t| t.0).collect();
    let lo = xs.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = xs.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let span = if hi > lo { hi - lo } else { 1.0 };
    let x_range = lo - 0.1 * span..hi + 0.1 * span;
    let y_range = match metric {
        Metric::Success => -0.03..1.08,
        Metric::Tr => {
            let top = campaign
                .cells
                .iter()
                .flat_map(|c| [metric.interval(c).map(|i| i.2), metric.paper(c)])
                .flatten()
                .fold(1.0, f64::max);
            0.0..top * 1.12
        }
    };
    let runs = campaign
        .runs
        .map_or_else(String::new, |j| format!(", J = {j} runs per cell"));
    let title = format!(
        "{}: {} against {}{runs}",
        campaign.name,
        metric.what(),
        panel.against
    );
    let crowded = panel.ticks.len() > 6;
    let mut chart = ChartBuilder::on(&plot)
        .caption(title, font(16))
        .margin(15)
        .x_label_area_size(if crowded { 60 } else { 45 })
        .y_label_area_size(60)
        .build_cartesian_2d(x_range, y_range.clone())?;
    // The x labels are drawn below at the grid's own values instead.
    chart
        .configure_mesh()
        .disable_x_mesh()
        .x_labels(0)
        .x_desc(panel.x_desc.clone())
        .y_desc(metric.y_desc())
        .y_label_formatter(&number)
        .label_style(font(12))
        .axis_desc_style(font(14))
        .light_line_style(BLACK.mix(0.04))
        .draw()?;
    let tick_style = font(12).pos(Pos::new(HPos::Center, VPos::Top));
    for (i, (x, label)) in panel.ticks.iter().enumerate() {
        let dy = if crowded && i % 2 == 1 { 20 } else { 6 };
        chart.draw_series([EmptyElement::at((*x, y_range.start))
            + PathElement::new([(0, 0), (0, 5)], BLACK)
            + Text::new(label.clone(), (0, dy), tick_style.clone())])?;
    }

    // Lines side by side at one x are shifted apart a little, so that
    // their intervals do not hide one another.
    let n = panel.series.len();
    let mut any_paper = false;
    for (i, series) in panel.series.iter().enumerate() {
        let colour = series_colour(i);
        let dodge = (i as f64 - (n as f64 - 1.0) / 2.0) * 0.012 * span;
        let points: Vec<(f64, (f64, f64, f64))> = series
            .points
            .iter()
            .filter_map(|&(x, cell)| Some((x + dodge, metric.interval(&campaign.cells[cell])?)))
            .collect();
        if panel.joined {
            chart.draw_series(LineSeries::new(
                points.iter().map(|&(x, (_, mean, _))| (x, mean)),
                colour.stroke_width(2),
            ))?;
        }
        chart.draw_series(points.iter().map(|&(x, (lo, mean, hi))| {
            ErrorBar::new_vertical(x, lo, mean, hi, colour.filled().stroke_width(2), 8)
        }))?;
        let paper: Vec<(f64, f64)> = series
            .points
            .iter()
            .filter_map(|&(x, cell)| Some((x + dodge, metric.paper(&campaign.cells[cell])?)))
            .collect();
        any_paper |= !paper.is_empty();
        chart.draw_series(
            paper
                .iter()
                .map(|&p| Circle::new(p, 6, colour.stroke_width(2))),
        )?;
    }

    // One series is ours alone: its line is the legend's first entry.
    let single = panel.series.len() == 1;
    let mut legend: Vec<(Mark, String)> = Vec::new();
    if !single {
        for (i, s) in panel.series.iter().enumerate() {
            legend.push((Mark::Line(series_colour(i)), legend_label(&s.name)));
        }
    }
    let interval = match metric {
        Metric::Tr => "ours: mean and\n95 % interval",
        Metric::Success => "ours: mean and\nWilson 95 % interval",
    };
    let mark = match (single, panel.joined) {
        (true, true) => Mark::Line(series_colour(0)),
        (true, false) => Mark::Dot(series_colour(0), 4),
        (false, _) => Mark::Dot(BLACK, 4),
    };
    legend.push((mark, interval.to_owned()));
    if any_paper {
        legend.push((Mark::Hollow(BLACK), "paper".to_owned()));
    }
    draw_legend(&side, 50, &legend)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A folder of its own under the system's temporary folder, removed
    /// when dropped.
    struct TempDir(PathBuf);

    impl TempDir {
        fn new(name: &str) -> Self {
            let path =
                std::env::temp_dir().join(format!("swarm-plot-{}-{name}", std::process::id()));
            let _ = std::fs::remove_dir_all(&path);
            std::fs::create_dir_all(&path).expect("temporary folder");
            Self(path)
        }

        fn write(&self, name: &str, contents: &str) {
            std::fs::write(self.0.join(name), contents).expect("write fixture");
        }
    }

    impl Drop for TempDir {
        fn drop(&mut self) {
            let _ = std::fs::remove_dir_all(&self.0);
        }
    }

    const SUMMARY: &str = r#"{
        "success": true, "rendezvous_time_s": 4.0, "controller": "P", "robots": 3,
        "final_ranges_km": {"1": 5.0, "2": 10.0, "3": 15.0},
        "deaths": [{"tick": 2, "robot": 3, "cause": "scheduled", "how": "killed"}]
    }"#;

    /// 3 robots, 5 ticks; robot 3 is destroyed at tick 2.
    fn trajectory() -> String {
        let mut text = "tick,robot,x_km,y_km,z_km,range_km,alive\n".to_owned();
        for tick in 0..5u32 {
            let t = f64::from(tick);
            for (robot, start) in [
                (1, [1.0, 1.0, 1.0]),
                (2, [9.0, 2.0, 5.0]),
                (3, [4.0, 8.0, 2.0]),
            ] {
                // Everyone but the anchor (robot 1) walks towards it.
                let p: Vec<String> = start
                    .iter()
                    .map(|&c: &f64| {
                        let c = if robot == 1 {
                            c
                        } else {
                            c + (1.0 - c) * t / 5.0
                        };
                        format!("{c:.9}")
                    })
                    .collect();
                let alive = u8::from(robot != 3 || tick < 2);
                text += &format!("{tick},{robot},{},5.000000000,{alive}\n", p.join(","));
            }
        }
        text
    }

    /// Splits at tick 2 and recovers at tick 3.
    const CONNECTIVITY: &str = "tick,alive,weak_components,strong_components\n\
        0,3,1,2\n1,3,1,2\n2,2,2,2\n3,2,1,1\n4,2,1,1\n";

    fn run_dir(name: &str) -> TempDir {
        let dir = TempDir::new(name);
        dir.write("summary.json", SUMMARY);
        dir.write("trajectory.csv", &trajectory());
        dir.write("connectivity.csv", CONNECTIVITY);
        dir
    }

    const HEADER: &str = "cell,controller.kind,robots,runs,failed,success,success_lo,success_hi,\
        tr_mean,tr_half_width,tc_mean,deaths_mean,split,recovered,ttr_mean,\
        paper_success,paper_tr,paper_tc\n";

    fn campaign_dir(name: &str) -> TempDir {
        let dir = TempDir::new(name);
        dir.write(
            "table.csv",
            &format!(
                "{HEADER}\
                 controller.kind=P robots=5,P,5,20,0,1,0.83,1,81.3,2.5,0.014,0,0,,,1,70,0.1\n\
                 controller.kind=P robots=10,P,10,20,0,1,0.83,1,91.0,2.3,0.023,0,0,,,1,85,1\n\
                 controller.kind=R robots=5,R,5,20,0,0,0,0.16,300,0,0.047,0,0,,,0,300,\n\
                 controller.kind=R robots=10,R,10,20,1,0,0,0.17,300,0,0.077,0,0,,,,,\n"
            ),
        );
        dir.write("campaign.toml", "name = \"t\"\nruns = 20\nseed = 1\n");
        dir
    }

    /// Every file exists, PNGs are PNGs of `size`, SVGs are well-formed XML
    /// of `size`.
    fn check_files(files: &[PathBuf], expected: &[(&str, (u32, u32))]) {
        let names: Vec<String> = files
            .iter()
            .map(|f| f.file_name().unwrap().to_string_lossy().into_owned())
            .collect();
        for (stem, (width, height)) in expected {
            for ext in ["svg", "png"] {
                let name = format!("{stem}.{ext}");
                let file = files
                    .iter()
                    .zip(&names)
                    .find(|(_, n)| **n == name)
                    .unwrap_or_else(|| panic!("{name} not among {names:?}"))
                    .0;
                let bytes = std::fs::read(file).expect("written file");
                assert!(!bytes.is_empty(), "{name} is empty");
                if ext == "png" {
                    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "{name}");
                    assert_eq!(&bytes[12..16], b"IHDR", "{name}");
                    let be = |at: usize| u32::from_be_bytes(bytes[at..at + 4].try_into().unwrap());
                    assert_eq!((be(16), be(20)), (*width, *height), "{name}");
                } else {
                    let text = String::from_utf8(bytes).expect("UTF-8 SVG");
                    let doc = roxmltree::Document::parse(&text)
                        .unwrap_or_else(|e| panic!("{name} is not XML: {e}"));
                    let root = doc.root_element();
                    assert_eq!(root.tag_name().name(), "svg", "{name}");
                    assert_eq!(root.attribute("width"), Some(width.to_string().as_str()));
                    assert_eq!(root.attribute("height"), Some(height.to_string().as_str()));
                }
            }
        }
        assert_eq!(files.len(), 2 * expected.len(), "{names:?}");
    }

    #[test]
    fn a_run_gives_every_figure_as_svg_and_png() {
        let dir = run_dir("run");
        let files = plot_run(&dir.0, None).expect("plots");
        assert!(files.iter().all(|f| f.parent() == Some(dir.0.as_path())));
        check_files(
            &files,
            &[
                ("figure2-trajectories", SIZE_3D),
                ("figure3-final-positions", SIZE_3D),
                ("figure4-final-ranges", SIZE_2D),
                ("connectivity", SIZE_2D),
            ],
        );
        // The connectivity figure marks the death with the robot's id.
        let svg = std::fs::read_to_string(dir.0.join("connectivity.svg")).unwrap();
        assert!(svg.contains("robot 3"), "no death label");
    }

    #[test]
    fn a_run_plots_into_another_folder_the_same_bytes_each_time() {
        let dir = run_dir("run-out");
        // Without connectivity.csv, and with δ: no connectivity figure, a ball.
        std::fs::remove_file(dir.0.join("connectivity.csv")).unwrap();
        dir.write(
            "summary.json",
            &SUMMARY.replace("\"robots\": 3", "\"robots\": 3, \"rendezvous_km\": 3.0"),
        );
        let (a, b) = (TempDir::new("out-a"), TempDir::new("out-b"));
        let first = plot_run(&dir.0, Some(&a.0)).expect("plots");
        let second = plot_run(&dir.0, Some(&b.0)).expect("plots");
        check_files(
            &first,
            &[
                ("figure2-trajectories", SIZE_3D),
                ("figure3-final-positions", SIZE_3D),
                ("figure4-final-ranges", SIZE_2D),
            ],
        );
        for (x, y) in first.iter().zip(&second) {
            assert_eq!(
                std::fs::read(x).unwrap(),
                std::fs::read(y).unwrap(),
                "{x:?}"
            );
        }
        assert!(!dir.0.join("figure2-trajectories.svg").exists());
        let svg = std::fs::read_to_string(a.0.join("figure3-final-positions.svg")).unwrap();
        assert!(svg.contains("δ = 3 km"), "no ball");
    }

    #[test]
    fn a_campaign_gives_tr_and_success_against_its_numeric_axis() {
        let dir = campaign_dir("campaign");
        let files = plot_campaign(&dir.0, None).expect("plots");
        check_files(
            &files,
            &[("campaign-tr", SIZE_2D), ("campaign-success", SIZE_2D)],
        );
        let svg = std::fs::read_to_string(dir.0.join("campaign-tr.svg")).unwrap();
        for expected in [
            "controller.kind=P",
            "controller.kind=R",
            "against robots",
            "paper",
        ] {
            assert!(svg.contains(expected), "lacks {expected}");
        }
    }

    #[test]
    fn a_campaign_without_a_numeric_axis_is_plotted_against_its_cells() {
        let dir = TempDir::new("campaign-cells");
        dir.write(
            "table.csv",
            "cell,failure,runs,failed,success,success_lo,success_hi,tr_mean,tr_half_width\n\
             failure=none,none,10,0,1,0.7,1,90,3\n\
             \"failure=1 random, then 2\",\"1 random, then 2\",10,0,0.5,0.2,0.8,150,20\n",
        );
        let files = plot_campaign(&dir.0, None).expect("plots");
        check_files(
            &files,
            &[("campaign-tr", SIZE_2D), ("campaign-success", SIZE_2D)],
        );
        let svg = std::fs::read_to_string(dir.0.join("campaign-success.svg")).unwrap();
        assert!(svg.contains("1 random, then 2"), "no cell label");
    }

    #[test]
    fn two_numeric_axes_stack_two_panels() {
        let dir = TempDir::new("campaign-two-axes");
        dir.write(
            "table.csv",
            "cell,radar.noise_km,robots,runs,success,success_lo,success_hi,tr_mean,tr_half_width\n\
             a,0.01,5,10,1,0.7,1,90,3\n\
             b,1.0,5,10,1,0.7,1,99,3\n\
             c,0.01,10,10,1,0.7,1,91,3\n\
             d,1.0,10,10,0.9,0.6,0.98,113,9\n",
        );
        let files = plot_campaign(&dir.0, None).expect("plots");
        let tall = (SIZE_2D.0, 2 * SIZE_2D.1);
        check_files(&files, &[("campaign-tr", tall), ("campaign-success", tall)]);
    }

    #[test]
    fn a_folder_without_a_trajectory_is_not_a_run() {
        let dir = TempDir::new("no-trajectory");
        dir.write("summary.json", SUMMARY);
        let err = plot_run(&dir.0, None).unwrap_err().to_string();
        assert!(err.contains(&dir.0.display().to_string()), "{err}");
        assert!(
            err.contains("not a run's output folder: no trajectory.csv"),
            "{err}"
        );
    }

    #[test]
    fn a_garbled_or_truncated_row_is_named_with_its_file() {
        for (row, bad) in [
            (4, "1,3,4.0,8.0,abc,5.0,1"),
            (4, "1,3,4.0"),
            (4, "1,3,4.0,8.0,2.0,5.0,yes"),
        ] {
            let dir = run_dir("garbled");
            let mut lines: Vec<String> = trajectory().lines().map(str::to_owned).collect();
            lines[row - 1] = bad.to_owned();
            dir.write("trajectory.csv", &lines.join("\n"));
            let err = plot_run(&dir.0, None).unwrap_err().to_string();
            let path = dir.0.join("trajectory.csv").display().to_string();
            assert!(err.contains(&format!("bad row {row} of {path}")), "{err}");
        }
    }

    #[test]
    fn a_folder_without_a_table_is_not_a_campaign() {
        let dir = TempDir::new("no-table");
        dir.write("campaign.toml", "name = \"t\"\n");
        let err = plot_campaign(&dir.0, None).unwrap_err().to_string();
        assert!(err.contains(&dir.0.display().to_string()), "{err}");
        assert!(
            err.contains("not a campaign's folder: no table.csv"),
            "{err}"
        );
    }

    #[test]
    fn csv_fields_follow_rfc_4180() {
        let text = "a,b\r\n\"x, y\",\"say \"\"hi\"\"\"\n\n\"two\nlines\",\n3,";
        let records = csv_records(text).expect("valid");
        assert_eq!(
            records,
            [
                (1, vec!["a".to_owned(), "b".to_owned()]),
                (2, vec!["x, y".to_owned(), "say \"hi\"".to_owned()]),
                (4, vec!["two\nlines".to_owned(), String::new()]),
                (6, vec!["3".to_owned(), String::new()]),
            ]
        );
        assert_eq!(csv_records("a,\"b\n").unwrap_err().0, 1);
        assert_eq!(csv_records("a\nb\"c\n").unwrap_err().0, 2);
        assert_eq!(csv_records("\"a\"b\n").unwrap_err().0, 1);
    }

    #[test]
    fn a_missing_or_bad_font_is_named() {
        let missing = Path::new("/no/such/folder/DejaVuSans.ttf");
        let reason = register_font_file(missing).unwrap_err();
        assert!(reason.contains("No such file"), "{reason}");
        let err = PlotError::Font {
            path: missing.to_path_buf(),
            reason,
        }
        .to_string();
        assert!(err.contains("/no/such/folder/DejaVuSans.ttf"), "{err}");
        assert!(err.contains("fonts-dejavu-core"), "{err}");

        let dir = TempDir::new("bad-font");
        dir.write("font.ttf", "not a font");
        let reason = register_font_file(&dir.0.join("font.ttf")).unwrap_err();
        assert!(reason.contains("not a font file"), "{reason}");
    }

    /// SVG text sizes never ask a font, so SVG works without one: here a
    /// family no test registers.
    #[test]
    fn svg_needs_no_font() {
        let mut text = String::new();
        {
            let area = SvgText(SVGBackend::with_string(&mut text, (300, 200))).into_drawing_area();
            let style = || TextStyle::from(("no-such-font", 14).into_font());
            let mut chart = ChartBuilder::on(&area)
                .caption("caption", style())
                .x_label_area_size(30)
                .y_label_area_size(30)
                .build_cartesian_2d(0.0..1.0, 0.0..1.0)
                .expect("chart");
            chart
                .configure_mesh()
                .label_style(style())
                .x_desc("x")
                .draw()
                .expect("mesh");
            area.present().expect("present");
        }
        assert!(text.contains("no-such-font"));
        roxmltree::Document::parse(&text).expect("XML");
    }
}
