//! The scene: the live robots and the detection links of the true graph at
//! one tick (the run's middle one), as Foxglove's 3D panel draws `/robots`
//! and `/links` of a recording or a live run.

use plotters::coord::Shift;
use plotters::prelude::*;
use swarm_model::{Body, DVec3, sensing};

use super::{Cube, Run, chart_3d, to_chart};
use crate::plot::{DrawResult, LEGEND_WIDTH, Mark, draw_legend};

/// The tick drawn: the middle of the run.
pub(crate) fn scene_tick(run: &Run) -> u64 {
    run.last_tick / 2
}

pub(crate) fn draw_scene<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, run: &Run) -> DrawResult
where
    DB::ErrorType: 'static,
{
    let (plot, side) = area.split_horizontally(area.dim_in_pixel().0 - LEGEND_WIDTH);
    let tick = scene_tick(run);
    // Every robot at the tick, by id; a robot not alive then is destroyed.
    let robots: Vec<(u32, Body)> = run
        .tracks
        .iter()
        .filter_map(|(&id, track)| {
            let row = track.iter().find(|r| r.tick == tick)?;
            let mut body = Body::new(DVec3::from_array(row.position_km()), row.range_km);
            if !row.alive {
                body.destroy(swarm_model::DeathCause::Died);
            }
            Some((id, body))
        })
        .collect();
    let bodies: Vec<Body> = robots.iter().map(|(_, b)| *b).collect();
    let cube = Cube::around(
        bodies
            .iter()
            .filter(|b| b.is_alive())
            .map(|b| b.position.to_array()),
        1.0,
    );
    let s = &run.summary;
    let title = format!(
        "The scene at tick {tick}: N = {}, [{}], as /robots and /links",
        s.robots, s.controller
    );
    let mut chart = chart_3d(&plot, &title, &cube)?;
    let mut links = 0;
    for (i, from) in bodies.iter().enumerate() {
        if !from.is_alive() {
            continue;
        }
        for (j, to) in bodies.iter().enumerate() {
            if i != j && to.is_alive() && sensing::sees(from, to).is_some() {
                links += 1;
                chart.draw_series(LineSeries::new(
                    [from.position.to_array(), to.position.to_array()].map(to_chart),
                    RGBColor(60, 180, 90).mix(0.45).stroke_width(1),
                ))?;
            }
        }
    }
    for (id, body) in robots.iter().filter(|(_, b)| b.is_alive()) {
        let p = to_chart(body.position.to_array());
        if run.is_anchor(*id) {
            chart.draw_series([EmptyElement::at(p)
                + Rectangle::new([(-6, -6), (6, 6)], RGBColor(255, 140, 25).filled())])?;
        } else {
            chart.draw_series([Circle::new(p, 6, RGBColor(50, 150, 255).filled())])?;
        }
    }
    let mut legend = vec![
        (
            Mark::Dot(RGBColor(50, 150, 255), 6),
            "a live robot".to_owned(),
        ),
        (
            Mark::Line(RGBColor(60, 180, 90)),
            format!("a detection link i→j\n({links} at this tick)"),
        ),
    ];
    if s.anchor != 0 {
        legend.push((
            Mark::Square(RGBColor(255, 140, 25)),
            format!("anchor (robot {})", s.anchor),
        ));
    }
    draw_legend(&side, 60, &legend)
}
