//! A run's figures (Figures 2, 3 and 4, and the connectivity timeline)
//! and the reading of a run's `--out` folder they are drawn from.

use std::collections::BTreeMap;
use std::error::Error;
use std::ops::Range;
use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::files::{CsvTable, read_if_exists};
use super::{DrawResult, LEGEND_WIDTH, Mark, PlotError, draw_legend, font, number};

/// Above this many samples a trajectory plot draws lines only: a marker
/// per tick would make an SVG of tens of megabytes and show nothing more.
const MAX_TICK_MARKERS: usize = 50_000;
/// The paper's anchor (MODEL.md), for summaries that do not name theirs.
const PAPER_ANCHOR: u32 = 1;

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
pub(super) struct Components {
    tick: u64,
    weak: u32,
    strong: u32,
}

pub(super) struct Run {
    summary: Summary,
    /// Each robot's samples in tick order.
    tracks: BTreeMap<u32, Vec<Sample>>,
    last_tick: u64,
    pub(super) connectivity: Option<Vec<Components>>,
}

impl Run {
    pub(super) fn read(dir: &Path) -> Result<Self, PlotError> {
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

pub(super) fn draw_trajectories<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    run: &Run,
) -> DrawResult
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

pub(super) fn draw_final_positions<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    run: &Run,
) -> DrawResult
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

pub(super) fn draw_final_ranges<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    run: &Run,
) -> DrawResult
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

pub(super) fn draw_connectivity<DB: DrawingBackend>(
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

#[cfg(test)]
mod tests {
    use crate::plot::testing::{TempDir, check_files};
    use crate::plot::{SIZE_2D, SIZE_3D, plot_run};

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
}
