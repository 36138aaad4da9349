//! The paper's figures from a run's `--out` folder (Figures 2, 3 and 4,
//! the connectivity timeline, the task's metrics and the radio), and a
//! campaign's m(Tr) and m(S) against its grid axes, each as SVG and PNG
//! drawn with `plotters`.
//!
//! Only the files a run or a campaign writes are read (summary.json,
//! trajectory.csv, connectivity.csv, task.csv, radio.csv; table.csv,
//! campaign.toml), through the
//! results schema: the figures depend on nothing else.
//!
//! SVG text is laid out by whoever views the file, so SVG needs no font
//! here; PNG text is drawn from DejaVu Sans (Debian's fonts-dejavu-core),
//! which is why a missing font fails only the PNG files. The same input
//! gives the same bytes: nothing here reads a clock or hashes.

use std::error::Error;
use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

mod backend;
mod campaign;
mod files;
mod png_text;
mod run;

use campaign::{Campaign, Metric, draw_campaign_panel};
use files::render;
use run::{
    PANEL_HEIGHT, RADIO_PANEL_HEIGHT, Run, draw_connectivity, draw_final_positions,
    draw_final_ranges, draw_radio, draw_scene, draw_task, draw_trajectories,
};

/// Debian's fonts-dejavu-core: the font PNG text is drawn with.
pub const FONT_PATH: &str = "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf";
/// The family every text style names: what SVG text asks the viewer for;
/// PNG text is drawn from [`FONT_PATH`] whatever the family.
const FONT: &str = "sans-serif";

const SIZE_3D: (u32, u32) = (900, 700);
const SIZE_2D: (u32, u32) = (900, 500);
/// Width of the legend column on the right of every figure.
const LEGEND_WIDTH: u32 = 190;

#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    #[error("{} is not a run's output folder: no {file}", dir.display())]
    NotARun { dir: PathBuf, file: &'static str },
    #[error("{} is not a campaign's folder: no table.csv", dir.display())]
    NotACampaign { dir: PathBuf },
    /// A file of the folder cannot be read or is not what it should be,
    /// or a figure cannot be written.
    #[error(transparent)]
    Results(swarm_results::ResultsError),
    /// A recording given instead of a folder cannot be read.
    #[error(transparent)]
    Recording(#[from] crate::recording::RecordingError),
    #[error(
        "cannot draw PNG text: no usable font at {} ({reason}); install Debian's \
         fonts-dejavu-core (the SVG figures were written)",
        path.display()
    )]
    Font { path: PathBuf, reason: String },
    #[error("cannot draw {}: {reason}", path.display())]
    Draw { path: PathBuf, reason: String },
}

/// Draws a run's figures into `dir` (the run's --out folder) unless `out`
/// names another folder; returns the files written, the SVGs first:
/// `figure2-trajectories`, `figure3-final-positions`, `figure4-final-ranges`,
/// `scene`, when `connectivity.csv` exists, `connectivity`, and when
/// `task.csv` exists (a task other than the rendezvous), `task`, and when
/// `radio.csv` exists (a run with `[radio]`), `radio`, each `.svg` and
/// `.png`. `dir` may instead be a run's recording (`R.mcap`, from `swarm
/// run --record`): the same figures from it alone (but `task`, which it
/// does not read back), into the folder `R` beside it unless `out` names
/// another.
pub fn plot_run(dir: &Path, out: Option<&Path>) -> Result<Vec<PathBuf>, PlotError> {
    // A file, or a name that says it is a recording even if it is missing
    // (its error then names it as one).
    if dir.is_file() || dir.extension().is_some_and(|e| e == "mcap") {
        let run = Run::from_recording(crate::recording::read(dir)?);
        let beside = dir.with_extension("");
        return render(&run_figures(&run), out.unwrap_or(&beside));
    }
    let run = Run::read(dir)?;
    render(&run_figures(&run), out.unwrap_or(dir))
}

/// A run's figures, in the order they are written.
fn run_figures(run: &Run) -> Vec<Figure<'_>> {
    let mut figures = vec![
        Figure::Trajectories(run),
        Figure::FinalPositions(run),
        Figure::FinalRanges(run),
        Figure::Scene(run),
    ];
    if let Some(timeline) = &run.connectivity {
        figures.push(Figure::Connectivity(run, timeline));
    }
    if let Some(table) = &run.task {
        figures.push(Figure::Task(run, table));
    }
    if let Some(radio) = &run.radio {
        figures.push(Figure::Radio(run, radio));
    }
    figures
}

/// A campaign's figures: m(Tr) with its 95 % interval (`campaign-tr`) and
/// m(S) with its Wilson interval (`campaign-success`), each `.svg` and
/// `.png`, one panel per numeric grid axis (stacked, 500 px each), one line
/// per combination of the other axes' values, the paper's values as hollow
/// markers. Without a numeric axis, one panel against the last axis (its
/// values side by side) when there are several, else against the cells.
/// A campaign whose runs lose robots or split also gets
/// `campaign-resilience`: m(split), m(recovered), the robots stranded and
/// the radar energy after the first failure (log scale), stacked, against
/// the first panel's axis.
pub fn plot_campaign(dir: &Path, out: Option<&Path>) -> Result<Vec<PathBuf>, PlotError> {
    let campaign = Campaign::read(dir)?;
    let mut figures = vec![
        Figure::Campaign(&campaign, Metric::Tr),
        Figure::Campaign(&campaign, Metric::Success),
    ];
    if campaign.has_failures() {
        figures.push(Figure::Resilience(&campaign));
    }
    render(&figures, out.unwrap_or(dir))
}

// ------------------------------------------------------------ rendering

type DrawResult = Result<(), Box<dyn Error>>;

/// Every figure this module draws; one `draw` serves both backends.
enum Figure<'a> {
    Trajectories(&'a Run),
    FinalPositions(&'a Run),
    FinalRanges(&'a Run),
    Connectivity(&'a Run, &'a [swarm_results::ConnectivityRow]),
    Task(&'a Run, &'a swarm_results::TaskTable),
    Radio(&'a Run, &'a [swarm_results::RadioRow]),
    Scene(&'a Run),
    Campaign(&'a Campaign, Metric),
    Resilience(&'a Campaign),
}

impl Figure<'_> {
    fn stem(&self) -> &'static str {
        match self {
            Figure::Trajectories(_) => "figure2-trajectories",
            Figure::FinalPositions(_) => "figure3-final-positions",
            Figure::FinalRanges(_) => "figure4-final-ranges",
            Figure::Connectivity(..) => "connectivity",
            Figure::Task(..) => "task",
            Figure::Radio(..) => "radio",
            Figure::Scene(_) => "scene",
            Figure::Campaign(_, metric) => metric.stem(),
            Figure::Resilience(_) => Metric::Split.stem(),
        }
    }

    fn size(&self) -> (u32, u32) {
        match self {
            Figure::Trajectories(_) | Figure::FinalPositions(_) | Figure::Scene(_) => SIZE_3D,
            Figure::FinalRanges(_) | Figure::Connectivity(..) => SIZE_2D,
            Figure::Task(_, table) => (SIZE_2D.0, PANEL_HEIGHT * table.names.len().max(1) as u32),
            Figure::Radio(..) => (SIZE_2D.0, 2 * RADIO_PANEL_HEIGHT),
            Figure::Campaign(campaign, _) => {
                let panels = campaign.panels().len() as u32;
                (SIZE_2D.0, SIZE_2D.1 * panels.max(1))
            }
            Figure::Resilience(_) => (SIZE_2D.0, SIZE_2D.1 * Metric::RESILIENCE.len() as u32),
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
            Figure::Task(run, table) => draw_task(area, run, table),
            Figure::Radio(run, radio) => draw_radio(area, run, radio),
            Figure::Scene(run) => draw_scene(area, run),
            Figure::Campaign(campaign, metric) => {
                let panels = campaign.panels();
                let areas = area.split_evenly((panels.len(), 1));
                for (panel, area) in panels.iter().zip(&areas) {
                    draw_campaign_panel(area, campaign, panel, *metric)?;
                }
                Ok(())
            }
            Figure::Resilience(campaign) => {
                let panel = &campaign.panels()[0];
                let areas = area.split_evenly((Metric::RESILIENCE.len(), 1));
                for (metric, area) in Metric::RESILIENCE.iter().zip(&areas) {
                    draw_campaign_panel(area, campaign, panel, *metric)?;
                }
                Ok(())
            }
        }
    }
}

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

/// The area a chart goes in, and the caption still to draw on it.
type Titled<DB> = (DrawingArea<DB, Shift>, Option<String>);

/// Where a chart goes under its title. When `title` fits on one line
/// across `area` inside `margin`, that is `area` itself and the title is
/// handed back for plotters' caption (`margin` still to apply); else the
/// title is drawn here, wrapped at spaces onto as many centred lines as it
/// needs, and the area inside the margin below it is handed back with no
/// caption (and no margin) left to apply.
fn titled<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    title: &str,
    style: &TextStyle,
    margin: u32,
) -> Result<Titled<DB>, Box<dyn Error>>
where
    DB::ErrorType: 'static,
{
    let room = area.dim_in_pixel().0.saturating_sub(2 * margin);
    let fits = |text: &str| {
        area.estimate_text_size(text, style)
            .is_ok_and(|(width, _)| width <= room)
    };
    if fits(title) {
        return Ok((area.clone(), Some(title.to_owned())));
    }
    let m = margin as i32;
    let mut rest = area.margin(m, m, m, m);
    for line in wrap_words(title, fits) {
        rest = rest.titled(&line, style.clone())?;
    }
    Ok((rest, None))
}

/// `text` cut into lines that each `fit`, as few as can be: after its
/// commas when every clause fits a line, else at any space; a word too long
/// for a line of its own gets one anyway.
fn wrap_words(text: &str, fits: impl Fn(&str) -> bool) -> Vec<String> {
    let clauses: Vec<&str> = text.split_inclusive(", ").map(str::trim_end).collect();
    let pieces: Vec<&str> = if clauses.iter().all(|c| fits(c)) {
        clauses
    } else {
        text.split(' ').collect()
    };
    let mut lines: Vec<String> = Vec::new();
    let mut line = String::new();
    for piece in pieces {
        let longer = if line.is_empty() {
            piece.to_owned()
        } else {
            format!("{line} {piece}")
        };
        if line.is_empty() || fits(&longer) {
            line = longer;
        } else {
            lines.push(std::mem::replace(&mut line, piece.to_owned()));
        }
    }
    lines.push(line);
    lines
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

#[cfg(test)]
mod tests {
    use super::wrap_words;

    #[test]
    fn a_long_title_is_wrapped_after_its_commas_or_at_spaces_into_lines_that_fit() {
        let title = "study-delay: radar energy after the first failure, mean (log scale) \
                     against delay.mean_ms, J = 40 runs per cell";
        // Every clause fits: the lines break after commas.
        let wide = |line: &str| line.chars().count() <= 95;
        assert_eq!(
            wrap_words(title, wide),
            [
                "study-delay: radar energy after the first failure, mean (log scale) \
                 against delay.mean_ms,",
                "J = 40 runs per cell"
            ]
        );
        // The first clause is too long for a line: at spaces, as few lines
        // as can be (no line could take the next one's first word).
        let narrow = |line: &str| line.chars().count() <= 40;
        let lines = wrap_words(title, narrow);
        assert!(lines.len() > 2, "{lines:?}");
        assert!(lines.iter().all(|l| narrow(l)), "{lines:?}");
        assert_eq!(lines.join(" "), title, "words lost or moved");
        for pair in lines.windows(2) {
            let first = pair[1].split(' ').next().unwrap();
            assert!(!narrow(&format!("{} {first}", pair[0])), "{lines:?}");
        }
        // What fits stays one line; a word wider than a line gets its own.
        assert_eq!(wrap_words("a short title", narrow), ["a short title"]);
        let long = "x".repeat(50);
        assert_eq!(
            wrap_words(&format!("a {long} b"), narrow),
            ["a", long.as_str(), "b"]
        );
    }
}

/// What the tests of every part share: a temporary folder and a check of
/// the files written.
#[cfg(test)]
mod testing {
    use std::path::PathBuf;

    /// A folder of its own under the system's temporary folder, removed
    /// when dropped.
    pub(super) struct TempDir(pub(super) PathBuf);

    impl TempDir {
        pub(super) fn new(name: &str) -> Self {
            let path =
                std::env::temp_dir().join(format!("swarm-plot-{}-{name}", std::process::id()));
            let _ = std::fs::remove_dir_all(&path);
            std::fs::create_dir_all(&path).expect("temporary folder");
            Self(path)
        }

        pub(super) fn write(&self, name: &str, contents: &str) {
            std::fs::write(self.0.join(name), contents).expect("write fixture");
        }
    }

    impl Drop for TempDir {
        fn drop(&mut self) {
            let _ = std::fs::remove_dir_all(&self.0);
        }
    }

    /// Every file exists, PNGs are PNGs of `size`, SVGs are well-formed XML
    /// of `size`.
    pub(super) fn check_files(files: &[PathBuf], expected: &[(&str, (u32, u32))]) {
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
}
