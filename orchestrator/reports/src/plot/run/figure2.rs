//! Figure 2: the robots' 3D trajectories, a dot per tick, final positions
//! highlighted.

use plotters::coord::Shift;
use plotters::prelude::*;
use swarm_results::TrajectoryRow;

use super::{Cube, Run, chart_3d, to_chart};
use crate::plot::{DrawResult, LEGEND_WIDTH, Mark, draw_legend};

/// Above this many samples a trajectory plot draws lines only: a marker
/// per tick would make an SVG of tens of megabytes and show nothing more.
const MAX_TICK_MARKERS: usize = 50_000;

pub(crate) fn draw_trajectories<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    run: &Run,
) -> DrawResult
where
    DB::ErrorType: 'static,
{
    let (plot, side) = area.split_horizontally(area.dim_in_pixel().0 - LEGEND_WIDTH);
    let live = |track: &[TrajectoryRow]| -> Vec<[f64; 3]> {
        track
            .iter()
            .filter(|s| s.alive)
            .map(TrajectoryRow::position_km)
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
