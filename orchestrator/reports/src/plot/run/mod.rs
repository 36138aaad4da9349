//! A run's figures (Figures 2, 3 and 4 of the paper, the connectivity
//! timeline, and when there the task's metrics and the radio), one file
//! each, and the reading of a run's `--out` folder they are drawn from: its
//! `summary.json`, `trajectory.csv` and (when there) `connectivity.csv`,
//! `task.csv` and `radio.csv`, through the results schema.

use std::collections::BTreeMap;
use std::error::Error;
use std::ops::Range;
use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use swarm_results::{
    CONNECTIVITY_FILE, ConnectivityRow, RADIO_FILE, RadioRow, ResultsError, SUMMARY_FILE, Summary,
    TASK_FILE, TRAJECTORY_FILE, TaskTable, TrajectoryRow,
};

use super::{PlotError, font, number, titled};

mod connectivity;
mod figure2;
mod figure3;
mod figure4;
mod radio;
mod scene;
mod task;

pub(super) use connectivity::draw_connectivity;
pub(super) use figure2::draw_trajectories;
pub(super) use figure3::draw_final_positions;
pub(super) use figure4::draw_final_ranges;
pub(super) use radio::{RADIO_PANEL_HEIGHT, draw_radio};
pub(super) use scene::draw_scene;
pub(super) use task::{PANEL_HEIGHT, draw_task};

pub(super) struct Run {
    summary: Summary,
    /// Each robot's rows in tick order.
    tracks: BTreeMap<u32, Vec<TrajectoryRow>>,
    last_tick: u64,
    pub(super) connectivity: Option<Vec<ConnectivityRow>>,
    /// `task.csv`, when the run's task was not the rendezvous.
    pub(super) task: Option<TaskTable>,
    /// `radio.csv`, when the run had a radio.
    pub(super) radio: Option<Vec<RadioRow>>,
}

impl Run {
    pub(super) fn read(dir: &Path) -> Result<Self, PlotError> {
        let not_a_run = |file| PlotError::NotARun {
            dir: dir.to_path_buf(),
            file,
        };
        let rows = swarm_results::trajectory::read(&dir.join(TRAJECTORY_FILE)).map_err(|e| {
            if e.is_not_found() {
                not_a_run(TRAJECTORY_FILE)
            } else {
                e.into()
            }
        })?;
        let mut tracks: BTreeMap<u32, Vec<TrajectoryRow>> = BTreeMap::new();
        let mut last_tick = 0;
        for row in rows {
            last_tick = last_tick.max(row.tick);
            tracks.entry(row.robot).or_default().push(row);
        }
        let summary = Summary::read(&dir.join(SUMMARY_FILE)).map_err(|e| {
            if e.is_not_found() {
                not_a_run(SUMMARY_FILE)
            } else {
                e.into()
            }
        })?;
        let connectivity = match swarm_results::connectivity::read(&dir.join(CONNECTIVITY_FILE)) {
            Ok(rows) => Some(rows),
            Err(e) if e.is_not_found() => None,
            Err(e) => return Err(e.into()),
        };
        let task = match swarm_results::task::read(&dir.join(TASK_FILE)) {
            Ok(table) => Some(table),
            Err(e) if e.is_not_found() => None,
            Err(e) => return Err(e.into()),
        };
        let radio = match swarm_results::radio::read(&dir.join(RADIO_FILE)) {
            Ok(rows) => Some(rows),
            Err(e) if e.is_not_found() => None,
            Err(e) => return Err(e.into()),
        };
        Ok(Self {
            summary,
            tracks,
            last_tick,
            connectivity,
            task,
            radio,
        })
    }

    /// A run from its recording (`swarm run --record`): the summary, the
    /// trajectory and the connectivity it holds are the files' own.
    pub(super) fn from_recording(recording: crate::recording::Recording) -> Self {
        let mut tracks: BTreeMap<u32, Vec<TrajectoryRow>> = BTreeMap::new();
        let mut last_tick = 0;
        for frame in &recording.frames {
            last_tick = last_tick.max(frame.tick);
            for row in frame.rows() {
                tracks.entry(row.robot).or_default().push(row);
            }
        }
        let connectivity = Some(recording.connectivity).filter(|rows| !rows.is_empty());
        let radio = Some(recording.radio).filter(|rows| !rows.is_empty());
        Self {
            summary: recording.summary,
            tracks,
            last_tick,
            connectivity,
            // A recording's /task is not read back (yet): plot the folder.
            task: None,
            radio,
        }
    }

    /// Robots alive at the last tick, with their positions then.
    fn final_live(&self) -> Vec<(u32, [f64; 3])> {
        self.tracks
            .iter()
            .filter_map(|(&robot, track)| {
                let last = track.last()?;
                (last.alive && last.tick == self.last_tick).then_some((robot, last.position_km()))
            })
            .collect()
    }

    /// A planar run's figures are drawn in the x-y plane.
    fn planar(&self) -> bool {
        self.summary.planar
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

    /// The run's result for a title: "no rendezvous" only when a
    /// rendezvous was asked for.
    fn outcome(&self) -> String {
        let s = &self.summary;
        if let Some(task) = s.task_summary() {
            let kind = task.kind();
            return match task.outcome().time_to_success_s {
                Some(t) => format!("{kind}: success at t = {t} s"),
                None => format!("{kind}: no success"),
            };
        }
        match (s.success, s.rendezvous_time_s) {
            (true, Some(t)) => format!("rendezvous at t = {t} s"),
            _ => "no rendezvous".to_owned(),
        }
    }
}

impl From<ResultsError> for PlotError {
    fn from(e: ResultsError) -> Self {
        PlotError::Results(e)
    }
}

/// A cube around `points` (km), equal on every axis so that distances look
/// the same in every direction, at least `min_side` wide.
pub(super) struct Cube {
    x: Range<f64>,
    y: Range<f64>,
    z: Range<f64>,
}

impl Cube {
    pub(super) fn around(points: impl Iterator<Item = [f64; 3]>, min_side: f64) -> Self {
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
pub(super) fn to_chart([x, y, z]: [f64; 3]) -> (f64, f64, f64) {
    (x, z, y)
}

pub(super) type Chart3d<'a, DB> = ChartContext<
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
pub(super) fn chart_3d<'a, DB: DrawingBackend>(
    area: &'a DrawingArea<DB, Shift>,
    title: &str,
    cube: &Cube,
) -> Result<Chart3d<'a, DB>, Box<dyn Error>>
where
    DB::ErrorType: 'static,
{
    let (area, caption) = titled(area, title, &font(18), 20)?;
    let mut builder = ChartBuilder::on(&area);
    if let Some(caption) = caption {
        builder.caption(caption, font(18)).margin(20);
    }
    let mut chart = builder.build_cartesian_3d(cube.x.clone(), cube.z.clone(), cube.y.clone())?;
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

/// A planar run's point on its x-y chart.
pub(super) fn to_plane([x, y, _]: [f64; 3]) -> (f64, f64) {
    (x, y)
}

pub(super) type Chart2d<'a, DB> = ChartContext<
    'a,
    DB,
    plotters::coord::cartesian::Cartesian2d<
        plotters::coord::types::RangedCoordf64,
        plotters::coord::types::RangedCoordf64,
    >,
>;

/// A planar run's chart: `cube`'s x and y seen from above, a km as long
/// on either axis (the shorter side of the plot gets the room its
/// pixels leave), with its axes and their titles drawn.
pub(super) fn chart_2d<'a, DB: DrawingBackend>(
    area: &'a DrawingArea<DB, Shift>,
    title: &str,
    cube: &Cube,
) -> Result<Chart2d<'a, DB>, Box<dyn Error>>
where
    DB::ErrorType: 'static,
{
    const MARGIN: u32 = 20;
    const X_LABELS: u32 = 45;
    const Y_LABELS: u32 = 60;
    // The title drawn here, so that the plot's own pixels are known before
    // its ranges are chosen.
    let (area, caption) = titled(area, title, &font(18), MARGIN)?;
    let area = match caption {
        Some(caption) => {
            let m = MARGIN as i32;
            area.margin(m, m, m, m).titled(&caption, font(18))?
        }
        None => area,
    };
    let (w, h) = area.dim_in_pixel();
    let (w, h) = (
        f64::from(w.saturating_sub(Y_LABELS + 2 * MARGIN).max(1)),
        f64::from(h.saturating_sub(X_LABELS + 2 * MARGIN).max(1)),
    );
    let side = cube.x.end - cube.x.start;
    let km_per_px = side / w.min(h);
    let widen = |r: &Range<f64>, px: f64| {
        let mid = (r.start + r.end) / 2.0;
        mid - km_per_px * px / 2.0..mid + km_per_px * px / 2.0
    };
    let mut chart = ChartBuilder::on(&area)
        .margin(MARGIN)
        .x_label_area_size(X_LABELS)
        .y_label_area_size(Y_LABELS)
        .build_cartesian_2d(widen(&cube.x, w), widen(&cube.y, h))?;
    chart
        .configure_mesh()
        .x_desc("x (km)")
        .y_desc("y (km)")
        .x_label_formatter(&number)
        .y_label_formatter(&number)
        .label_style(font(12))
        .axis_desc_style(font(14))
        .light_line_style(BLACK.mix(0.04))
        .bold_line_style(BLACK.mix(0.12))
        .draw()?;
    Ok(chart)
}

/// A step line of `value` over `rows`: each value held until the next tick.
pub(super) fn steps<R>(
    rows: &[R],
    tick: impl Fn(&R) -> u64,
    value: impl Fn(&R) -> f64,
) -> Vec<(f64, f64)> {
    let mut points = Vec::with_capacity(2 * rows.len());
    for (i, r) in rows.iter().enumerate() {
        let x = tick(r) as f64;
        if i > 0 {
            points.push((x, value(&rows[i - 1])));
        }
        points.push((x, value(r)));
    }
    points
}

/// The bands [from, to) of consecutive `ticks` (increasing), each tick
/// one wide: what a figure shades (jammed or silenced ticks).
pub(super) fn shaded_ticks(ticks: impl Iterator<Item = u64>) -> Vec<(f64, f64)> {
    let mut bands: Vec<(f64, f64)> = Vec::new();
    for tick in ticks {
        let x = tick as f64;
        match bands.last_mut() {
            Some((_, end)) if *end + 1.0 >= x => *end = x + 1.0,
            _ => bands.push((x, x + 1.0)),
        }
    }
    bands
}

/// Labels only at whole numbers (robot ids, ticks), none between.
pub(super) fn whole(v: &f64) -> String {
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

#[cfg(test)]
mod tests {
    use crate::plot::testing::{TempDir, check_files};
    use crate::plot::{SIZE_2D, SIZE_3D, plot_run};

    use super::RADIO_PANEL_HEIGHT;

    /// The summary of the run below, as summary.json.
    fn summary() -> String {
        let json = serde_json::json!({
            "success": true, "rendezvous_time_s": 4.0, "ticks": 4, "robots": 3, "alive": 2,
            "controller": "P", "seed": 1, "wall_s": 0.0, "startup_s": 0.0, "horizon_s": 300.0,
            "rendezvous_km": 3.0, "anchor": 1,
            "final_ranges_km": {"1": 5.0, "2": 10.0, "3": 15.0}, "radar_energy": {},
            "corrected_commands": {"nonfinite": 0, "overspeed": 0, "invalid_range": 0, "wrong_tick": 0, "flood": 0},
            "corrected_commands_by_robot": {},
            "deaths": [{"tick": 2, "robot": 3, "cause": "scheduled", "how": "killed"}],
            "no_cut_vertex_ticks": [], "split": false, "recovered": false,
            "time_to_recover_s": null, "splits": []
        });
        json.to_string()
    }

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
        dir.write("summary.json", &summary());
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
                ("scene", SIZE_3D),
                ("connectivity", SIZE_2D),
            ],
        );
        // The scene counts the links it draws.
        let scene = std::fs::read_to_string(dir.0.join("scene.svg")).unwrap();
        assert!(scene.contains("at this tick"), "no link count");
        // The connectivity figure marks the death with the robot's id.
        let svg = std::fs::read_to_string(dir.0.join("connectivity.svg")).unwrap();
        assert!(svg.contains("robot 3"), "no death label");
    }

    #[test]
    fn a_run_plots_into_another_folder_the_same_bytes_each_time() {
        let dir = run_dir("run-out");
        // Without connectivity.csv: no connectivity figure.
        std::fs::remove_file(dir.0.join("connectivity.csv")).unwrap();
        let (a, b) = (TempDir::new("out-a"), TempDir::new("out-b"));
        let first = plot_run(&dir.0, Some(&a.0)).expect("plots");
        let second = plot_run(&dir.0, Some(&b.0)).expect("plots");
        check_files(
            &first,
            &[
                ("figure2-trajectories", SIZE_3D),
                ("figure3-final-positions", SIZE_3D),
                ("figure4-final-ranges", SIZE_2D),
                ("scene", SIZE_3D),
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
    fn a_planar_run_is_drawn_in_x_and_y_and_titled_with_what_ran_it() {
        let dir = run_dir("planar-run");
        let mut summary: serde_json::Value = serde_json::from_str(&summary()).unwrap();
        summary["planar"] = true.into();
        summary["controllers"] = serde_json::json!([
            {"robot_agent": "static", "robots": [1]},
            {"program": "python3 flock.py", "robots": [2, 3]},
        ]);
        dir.write("summary.json", &summary.to_string());
        let flat: String = trajectory()
            .lines()
            .map(|line| {
                // z = 0 for every robot, as a planar run of a drawn start.
                let mut f: Vec<&str> = line.split(',').collect();
                if f[0] != "tick" {
                    f[4] = "0.000000000";
                }
                f.join(",") + "\n"
            })
            .collect();
        dir.write("trajectory.csv", &flat);
        let files = plot_run(&dir.0, None).expect("plots");
        check_files(
            &files,
            &[
                ("figure2-trajectories", SIZE_3D),
                ("figure3-final-positions", SIZE_3D),
                ("figure4-final-ranges", SIZE_2D),
                ("scene", SIZE_3D),
                ("connectivity", SIZE_2D),
            ],
        );
        let svg = |stem: &str| std::fs::read_to_string(dir.0.join(format!("{stem}.svg"))).unwrap();
        for stem in ["figure2-trajectories", "figure3-final-positions", "scene"] {
            let text = svg(stem);
            assert!(text.contains("x (km)") && text.contains("y (km)"), "{stem}");
            assert!(!text.contains("z (km)"), "{stem} has a z axis");
        }
        for stem in ["figure2-trajectories", "scene"] {
            let text = svg(stem);
            // (A long title wraps after a comma.)
            assert!(
                text.contains("python3 flock.py robots 2,"),
                "{stem}: {text}"
            );
            assert!(!text.contains("[P]"), "{stem}");
        }
        // The 3D run's figures keep their z axis and the paper's label.
        let solid = run_dir("solid-run");
        plot_run(&solid.0, None).expect("plots");
        let text = std::fs::read_to_string(solid.0.join("figure2-trajectories.svg")).unwrap();
        assert!(text.contains("z (km)") && text.contains("[P]"));
    }

    /// radio.csv of the run above: the radio graph splits at tick 1 (a
    /// radio silenced), a tick before the sensing graph, and rejoins at 3.
    const RADIO: &str = "tick,alive,links,weak_components,strong_components,largest_share,\
        silenced,sent,heard,lost,refused,late\n\
        0,3,6,1,1,1.0,0,3,0,0,0,0\n\
        1,3,2,2,2,0.667,1,3,4,1,0,0\n\
        2,2,0,2,2,0.5,0,2,1,1,1,0\n\
        3,2,2,1,1,1.0,0,2,2,0,0,0\n\
        4,2,2,1,1,1.0,0,2,2,0,0,0\n";

    const RADIO_SIZE: (u32, u32) = (SIZE_2D.0, 2 * RADIO_PANEL_HEIGHT);

    /// The texts of an SVG file, each trimmed.
    fn texts(path: &std::path::Path) -> Vec<String> {
        let svg = std::fs::read_to_string(path).unwrap();
        let doc = roxmltree::Document::parse(&svg).unwrap();
        doc.descendants()
            .filter(|n| n.has_tag_name("text"))
            .map(|n| n.text().unwrap_or("").trim().to_owned())
            .collect()
    }

    #[test]
    fn a_run_with_a_radio_gets_the_radio_figure_beside_the_sensing_graph() {
        let dir = run_dir("radio-run");
        dir.write("radio.csv", RADIO);
        let files = plot_run(&dir.0, None).expect("plots");
        check_files(
            &files,
            &[
                ("figure2-trajectories", SIZE_3D),
                ("figure3-final-positions", SIZE_3D),
                ("figure4-final-ranges", SIZE_2D),
                ("scene", SIZE_3D),
                ("connectivity", SIZE_2D),
                ("radio", RADIO_SIZE),
            ],
        );
        let texts = texts(&dir.0.join("radio.svg"));
        for label in [
            "Weak components of the radio and sensing graphs",
            "radio",
            "sensing",
            "Messages per tick",
            "sent",
            "heard",
            "lost",
            "refused",
            "radios silenced",
            "a robot destroyed",
        ] {
            assert!(
                texts.iter().any(|t| t == label),
                "no {label:?} in {texts:?}"
            );
        }
        // No message came late: no line for it.
        assert!(!texts.iter().any(|t| t == "late"));
        // The same bytes each time, into another folder as into the run's.
        let out = TempDir::new("radio-out");
        plot_run(&dir.0, Some(&out.0)).expect("plots");
        for name in ["radio.svg", "radio.png"] {
            assert_eq!(
                std::fs::read(dir.0.join(name)).unwrap(),
                std::fs::read(out.0.join(name)).unwrap(),
                "{name}"
            );
        }
    }

    #[test]
    fn a_radio_without_connectivity_csv_draws_the_radio_graph_alone() {
        let dir = run_dir("radio-alone");
        std::fs::remove_file(dir.0.join("connectivity.csv")).unwrap();
        let late = RADIO.replace("3,2,2,1,1,1.0,0,2,2,0,0,0", "3,2,2,1,1,1.0,0,2,1,0,0,1");
        dir.write("radio.csv", &late);
        let files = plot_run(&dir.0, None).expect("plots");
        check_files(
            &files,
            &[
                ("figure2-trajectories", SIZE_3D),
                ("figure3-final-positions", SIZE_3D),
                ("figure4-final-ranges", SIZE_2D),
                ("scene", SIZE_3D),
                ("radio", RADIO_SIZE),
            ],
        );
        let texts = texts(&dir.0.join("radio.svg"));
        let has = |label: &str| texts.iter().any(|t| t == label);
        assert!(has("radio") && !has("sensing"), "{texts:?}");
        // A message came late at tick 3: its line is drawn.
        assert!(has("late"), "{texts:?}");
    }

    #[test]
    fn a_bad_radio_csv_is_named() {
        let dir = run_dir("radio-bad");
        dir.write("radio.csv", &RADIO.replace("2,0,2,2,0.5", "2,0,2,two,0.5"));
        let err = plot_run(&dir.0, None).unwrap_err().to_string();
        let path = dir.0.join("radio.csv").display().to_string();
        assert!(err.contains(&path), "{err}");
    }

    #[test]
    fn a_folder_without_a_trajectory_is_not_a_run() {
        let dir = TempDir::new("no-trajectory");
        dir.write("summary.json", &summary());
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
