//! Figure 2: the robots' trajectories (3D, or a planar run's in x-y), a
//! dot per tick, final positions highlighted.

use plotters::coord::{CoordTranslate, Shift};
use plotters::prelude::*;
use swarm_results::TrajectoryRow;

use super::{Cube, Run, chart_2d, chart_3d, to_chart, to_plane};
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
    let cube = Cube::around(run.tracks.values().flat_map(|t| live(t)), 1.0);
    let s = &run.summary;
    let title = format!(
        "Figure 2: trajectories, N = {}, {}, {}",
        s.robots,
        s.controllers_in_words(),
        run.outcome()
    );
    let samples: usize = run.tracks.values().map(Vec::len).sum();
    if run.planar() {
        draw_tracks(&mut chart_2d(&plot, &title, &cube)?, run, to_plane)?;
    } else {
        draw_tracks(&mut chart_3d(&plot, &title, &cube)?, run, to_chart)?;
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

/// A track's live positions.
fn live(track: &[TrajectoryRow]) -> Vec<[f64; 3]> {
    track
        .iter()
        .filter(|s| s.alive)
        .map(TrajectoryRow::position_km)
        .collect()
}

/// Every robot's track on `chart` (3D, or a planar run's x-y), a point
/// of the run placed on it by `to`.
fn draw_tracks<DB, CT, P>(
    chart: &mut ChartContext<'_, DB, CT>,
    run: &Run,
    to: impl Fn([f64; 3]) -> P,
) -> DrawResult
where
    DB: DrawingBackend,
    DB::ErrorType: 'static,
    CT: CoordTranslate<From = P>,
    P: Clone + 'static,
{
    let samples: usize = run.tracks.values().map(Vec::len).sum();
    for (&robot, track) in &run.tracks {
        let colour = run.colour(robot);
        let points: Vec<P> = live(track).into_iter().map(&to).collect();
        chart.draw_series(LineSeries::new(
            points.clone(),
            colour.mix(0.6).stroke_width(1),
        ))?;
        if samples <= MAX_TICK_MARKERS {
            chart.draw_series(
                points
                    .iter()
                    .map(|p| Circle::new(p.clone(), 2, colour.filled())),
            )?;
        }
        let Some(last) = points.last().cloned() else {
            continue;
        };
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
    Ok(())
}
