//! A campaign's figures, m(Tr) and m(S) against its grid axes, and the
//! reading of its table.csv and campaign.toml.

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use swarm_results::campaign::read_table;
use swarm_results::{CAMPAIGN_FILE, CellRow, ResultsError, TABLE_CSV_FILE};

use super::{DrawResult, LEGEND_WIDTH, Mark, PlotError, draw_legend, font, number, titled};

pub(super) struct Campaign {
    name: String,
    runs: Option<i64>,
    /// The grid keys, from table.csv's header.
    axes: Vec<String>,
    cells: Vec<CellRow>,
}

/// The value of axis `a` of a cell.
fn setting(cell: &CellRow, a: usize) -> &str {
    cell.settings.get(a).map_or("", |(_, v)| v.as_str())
}

impl Campaign {
    pub(super) fn read(dir: &Path) -> Result<Self, PlotError> {
        let path = dir.join(TABLE_CSV_FILE);
        let (axes, cells) = read_table(&path).map_err(|e| {
            // A file given for the folder: its table cannot be there either.
            if e.is_not_found() || !dir.is_dir() {
                PlotError::NotACampaign {
                    dir: dir.to_path_buf(),
                }
            } else {
                PlotError::Results(e)
            }
        })?;
        // campaign.toml only titles the figures: the folder's name will do.
        let path = dir.join(CAMPAIGN_FILE);
        let mut name = dir.file_name().map_or_else(
            || "campaign".to_owned(),
            |n| n.to_string_lossy().into_owned(),
        );
        let mut runs = None;
        match std::fs::read_to_string(&path) {
            Ok(text) => {
                let toml: toml::Table = toml::from_str(&text).map_err(|e| {
                    PlotError::Results(ResultsError::bad_file(&path, e.to_string()))
                })?;
                if let Some(n) = toml.get("name").and_then(toml::Value::as_str) {
                    name = n.to_owned();
                }
                runs = toml.get("runs").and_then(toml::Value::as_integer);
            }
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
            Err(e) => return Err(PlotError::Results(ResultsError::read(&path, e))),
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
                let first = setting(&self.cells[0], a);
                self.cells.iter().any(|c| setting(c, a) != first)
            })
            .collect()
    }

    /// One panel per varying numeric axis, else one against the cells.
    pub(super) fn panels(&self) -> Vec<Panel> {
        let varying = self.varying_axes();
        let numeric: Vec<usize> = varying
            .iter()
            .copied()
            .filter(|&a| {
                self.cells
                    .iter()
                    .all(|c| parse_finite(setting(c, a)).is_some())
            })
            .collect();
        match (numeric.is_empty(), varying.last()) {
            // Several axes, none numeric: against the last one, its values
            // side by side, a line per combination of the others.
            (true, Some(&last)) if varying.len() >= 2 => {
                vec![self.panel_against_axis(last, &varying)]
            }
            (true, _) => vec![self.panel_against_cells(&varying)],
            (false, _) => numeric
                .iter()
                .map(|&axis| self.panel_against_axis(axis, &varying))
                .collect(),
        }
    }

    /// Whether some run lost a robot or split: then the campaign has a
    /// resilience figure (its table has the columns either way).
    pub(super) fn has_failures(&self) -> bool {
        self.cells
            .iter()
            .any(|c| c.deaths_mean.is_some_and(|d| d > 0.0) || c.split.is_some_and(|s| s > 0.0))
    }

    fn panel_against_axis(&self, axis: usize, varying: &[usize]) -> Panel {
        let values: Vec<f64> = self
            .cells
            .iter()
            .filter_map(|c| parse_finite(setting(c, axis)))
            .collect();
        // A grid like 0.01, 0.1, 1 reads best on a log scale; words stand
        // at 0, 1, 2, ... in the grid's order.
        let categorical = values.len() < self.cells.len();
        let mut words: Vec<&str> = Vec::new();
        if categorical {
            for cell in &self.cells {
                if !words.contains(&setting(cell, axis)) {
                    words.push(setting(cell, axis));
                }
            }
        }
        let min = values.iter().copied().fold(f64::INFINITY, f64::min);
        let max = values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let log = !categorical && min > 0.0 && max / min >= 10.0;
        let x_of = |shown: &str| -> f64 {
            if categorical {
                words.iter().position(|w| *w == shown).unwrap_or(0) as f64
            } else {
                let v = parse_finite(shown).unwrap_or(f64::NAN);
                if log { v.log10() } else { v }
            }
        };

        let others: Vec<usize> = varying.iter().copied().filter(|&a| a != axis).collect();
        let mut series: Vec<Series> = Vec::new();
        let mut ticks: Vec<(f64, String)> = Vec::new();
        for (index, cell) in self.cells.iter().enumerate() {
            let shown = setting(cell, axis);
            let x = x_of(shown);
            if !ticks.iter().any(|(t, _)| *t == x) {
                ticks.push((x, shown.to_owned()));
            }
            let name = others
                .iter()
                .map(|&a| format!("{}={}", self.axes[a], setting(cell, a)))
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
            joined: !categorical,
            ticks,
            series,
        }
    }

    fn panel_against_cells(&self, varying: &[usize]) -> Panel {
        let shown = |cell: &CellRow| {
            let values: Vec<&str> = varying.iter().map(|&a| setting(cell, a)).collect();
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
pub(super) struct Panel {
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
pub(super) enum Metric {
    Tr,
    Success,
    Split,
    Recovered,
    Stranded,
    /// Drawn on a log scale: its values span decades across caps.
    EnergyAfter,
}

impl Metric {
    /// The panels of the resilience figure, top to bottom.
    pub(super) const RESILIENCE: [Metric; 4] = [
        Metric::Split,
        Metric::Recovered,
        Metric::Stranded,
        Metric::EnergyAfter,
    ];

    /// (low, mean, high), when the cell has a mean; the resilience means
    /// have no interval.
    fn interval(self, cell: &CellRow) -> Option<(f64, f64, f64)> {
        let point = |v: Option<f64>| v.map(|v| (v, v, v));
        match self {
            Metric::Tr => {
                let mean = cell.tr_mean?;
                // The table's interval, cut to [0, T]; a table.csv written
                // before it had those columns: mean ± half-width.
                let half = cell.tr_half_width.unwrap_or(0.0);
                Some((
                    cell.tr_lo.unwrap_or(mean - half),
                    mean,
                    cell.tr_hi.unwrap_or(mean + half),
                ))
            }
            Metric::Success => {
                let mean = cell.success?;
                Some((
                    cell.success_lo.unwrap_or(mean),
                    mean,
                    cell.success_hi.unwrap_or(mean),
                ))
            }
            Metric::Split => point(cell.split),
            Metric::Recovered => point(cell.recovered),
            Metric::Stranded => point(cell.stranded_mean),
            Metric::EnergyAfter => {
                point(cell.energy_after_mean.filter(|e| *e > 0.0).map(f64::log10))
            }
        }
    }

    fn paper(self, cell: &CellRow) -> Option<f64> {
        match self {
            Metric::Tr => cell.paper_tr,
            Metric::Success => cell.paper_success,
            _ => None,
        }
    }

    pub(super) fn stem(self) -> &'static str {
        match self {
            Metric::Tr => "campaign-tr",
            Metric::Success => "campaign-success",
            _ => "campaign-resilience",
        }
    }

    fn y_desc(self) -> &'static str {
        match self {
            Metric::Tr => "m(Tr) (s)",
            Metric::Success => "m(S)",
            Metric::Split => "m(split)",
            Metric::Recovered => "m(recovered)",
            Metric::Stranded => "robots stranded",
            Metric::EnergyAfter => "energy after failure",
        }
    }

    fn what(self) -> &'static str {
        match self {
            Metric::Tr => "m(Tr) ± 95 %",
            Metric::Success => "m(S), 95 % Wilson interval",
            Metric::Split => "m(split), the runs that split",
            Metric::Recovered => "m(recovered), of the runs that split",
            Metric::Stranded => "robots stranded at the end, mean",
            Metric::EnergyAfter => "radar energy after the first failure, mean (log scale)",
        }
    }

    /// What a panel of this metric without a single value says.
    fn when_empty(self) -> &'static str {
        match self {
            Metric::Tr | Metric::Success => "no run completed: nothing to show",
            Metric::Split => "no split scores in this table",
            Metric::Recovered => "no run split: no recovery to score",
            Metric::Stranded => "no stranded robots scored in this table",
            Metric::EnergyAfter => "no run lost a robot or was jammed: no energy after a failure",
        }
    }

    fn is_share(self) -> bool {
        matches!(self, Metric::Success | Metric::Split | Metric::Recovered)
    }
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

pub(super) fn draw_campaign_panel<DB: DrawingBackend>(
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
    let values = || {
        campaign
            .cells
            .iter()
            .flat_map(|c| [metric.interval(c).map(|i| i.2), metric.paper(c)])
            .flatten()
    };
    let y_range = match metric {
        _ if metric.is_share() => -0.03..1.08,
        Metric::EnergyAfter => {
            let (lo, hi) = values().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
                (lo.min(v), hi.max(v))
            });
            if lo.is_finite() {
                lo.floor() - 0.1..hi.ceil() + 0.1
            } else {
                0.0..1.0
            }
        }
        _ => 0.0..values().fold(1.0, f64::max) * 1.12,
    };
    // On the log scale only the powers of ten are labelled.
    let y_label = |v: &f64| match metric {
        Metric::EnergyAfter if (v - v.round()).abs() < 1e-6 => number(&10f64.powf(v.round())),
        Metric::EnergyAfter => String::new(),
        _ => number(v),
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
    let (plot, caption) = titled(&plot, &title, &font(16), 15)?;
    let mut builder = ChartBuilder::on(&plot);
    if let Some(caption) = caption {
        builder.caption(caption, font(16)).margin(15);
    }
    let mut chart = builder
        .x_label_area_size(if crowded { 60 } else { 45 })
        .y_label_area_size(60)
        .build_cartesian_2d(x_range.clone(), y_range.clone())?;
    // The x labels are drawn below at the grid's own values instead.
    chart
        .configure_mesh()
        .disable_x_mesh()
        .x_labels(0)
        .x_desc(panel.x_desc.clone())
        .y_desc(metric.y_desc())
        .y_label_formatter(&y_label)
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
        let spread = if panel.joined { 0.012 } else { 0.025 };
        let dodge = (i as f64 - (n as f64 - 1.0) / 2.0) * spread * span;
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

    // A panel without a single value says why rather than stand empty.
    if !campaign.cells.iter().any(|c| metric.interval(c).is_some()) {
        let middle = (
            (x_range.start + x_range.end) / 2.0,
            (y_range.start + y_range.end) / 2.0,
        );
        let style = font(15).pos(Pos::new(HPos::Center, VPos::Center));
        chart.draw_series([Text::new(metric.when_empty(), middle, style)])?;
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
        _ => "ours: mean",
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
    use crate::plot::testing::{TempDir, check_files};
    use crate::plot::{SIZE_2D, plot_campaign};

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

    #[test]
    fn a_campaign_gives_tr_and_success_against_its_numeric_axis() {
        let dir = campaign_dir("campaign");
        let files = plot_campaign(&dir.0, None).expect("plots");
        // No run lost a robot or split: no resilience figure, though the
        // table has its columns.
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
    fn a_campaign_that_split_gets_a_resilience_figure_whose_empty_panels_say_so() {
        let dir = TempDir::new("campaign-split");
        // One run of 20 split at N = 10 under [R]; nobody died, nothing
        // was jammed: no energy after a failure to draw.
        dir.write(
            "table.csv",
            &format!(
                "{HEADER}\
                 controller.kind=P robots=5,P,5,20,0,1,0.83,1,81.3,2.5,0.014,0,0,,,1,70,0.1\n\
                 controller.kind=R robots=10,R,10,20,0,0,0,0.17,300,0,0.077,0,0.05,1,1,,,\n"
            ),
        );
        let name = "a-campaign-whose-name-is-long-enough-to-push-titles-out";
        dir.write("campaign.toml", &format!("name = \"{name}\"\nruns = 20\n"));
        let files = plot_campaign(&dir.0, None).expect("plots");
        check_files(
            &files,
            &[
                ("campaign-tr", SIZE_2D),
                ("campaign-success", SIZE_2D),
                ("campaign-resilience", (SIZE_2D.0, 4 * SIZE_2D.1)),
            ],
        );
        let svg = std::fs::read_to_string(dir.0.join("campaign-resilience.svg")).unwrap();
        assert!(
            svg.contains("no run lost a robot or was jammed"),
            "the empty energy panel says nothing"
        );
        // Every title is whole, on lines that fit beside the legend (as the
        // SVG's text is measured: 0.55 em a character).
        let doc = roxmltree::Document::parse(&svg).unwrap();
        let lines: Vec<&str> = doc
            .descendants()
            .filter(|n| n.has_tag_name("text"))
            .filter_map(|n| n.text())
            .map(str::trim)
            .collect();
        let title = |at: usize| lines[at..].join(" ");
        let energy = lines
            .iter()
            .position(|l| l.starts_with(name) && l.contains("energy"));
        let energy = energy.expect("the energy panel's title");
        assert!(
            title(energy).starts_with(&format!(
                "{name}: radar energy after the first failure, mean (log scale) \
                 against robots, J = 20 runs per cell"
            )),
            "{lines:?}"
        );
        let room = f64::from(SIZE_2D.0 - crate::plot::LEGEND_WIDTH - 30);
        for line in &lines[energy..energy + 2] {
            let width = 0.55 * 16.0 / 1.24 * line.chars().count() as f64;
            assert!(width <= room, "{line:?} is {width} px wide, room {room}");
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
    fn words_on_two_axes_are_plotted_against_the_last_with_a_resilience_figure() {
        let dir = TempDir::new("campaign-words");
        dir.write(
            "table.csv",
            "cell,controller,disruption,runs,failed,success,success_lo,success_hi,tr_mean,\
             tr_half_width,deaths_mean,split,recovered,stranded_mean,energy_after_mean\n\
             a,P,none,10,0,1,0.7,1,90,3,0,0,,0,\n\
             b,P,area 5 km,10,0,1,0.7,1,99,3,3,1,1,0,150.5\n\
             c,\"P, S_u 10\",none,10,0,1,0.7,1,91,3,0,0,,0,\n\
             d,\"P, S_u 10\",area 5 km,10,0,0.2,0.05,0.5,400,30,3,1,0.2,6.5,9000\n",
        );
        let files = plot_campaign(&dir.0, None).expect("plots");
        check_files(
            &files,
            &[
                ("campaign-tr", SIZE_2D),
                ("campaign-success", SIZE_2D),
                ("campaign-resilience", (SIZE_2D.0, 4 * SIZE_2D.1)),
            ],
        );
        let svg = std::fs::read_to_string(dir.0.join("campaign-resilience.svg")).unwrap();
        for expected in [
            "against disruption",
            "area 5 km",
            "S_u 10",
            "m(recovered)",
            "robots stranded",
            "log scale",
            // The energy axis is labelled in powers of ten.
            "\n1000\n",
        ] {
            assert!(svg.contains(expected), "lacks {expected}");
        }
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
}
