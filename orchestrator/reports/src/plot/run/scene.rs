//! The scene: the live robots and the detection links of the true graph at
//! one tick (the run's middle one), as Foxglove's 3D panel draws `/robots`
//! and `/links` of a recording or a live run.

use plotters::coord::Shift;
use plotters::prelude::*;
use swarm_model::area::{Jam, Sphere, mark_jammed};
use swarm_model::{Body, DVec3, sensing};
use swarm_results::JamEvent;

use super::{Cube, Run, chart_3d, to_chart};
use crate::plot::{DrawResult, LEGEND_WIDTH, Mark, draw_legend};

/// The tick drawn: the middle of the run's first jam if it has one,
/// else the middle of the run.
pub(crate) fn scene_tick(run: &Run) -> u64 {
    match run.summary.jams.first() {
        Some(jam) => ((jam.tick + jam.until_tick) / 2).min(run.last_tick),
        None => run.last_tick / 2,
    }
}

/// Three great circles of a sphere, to draw its outline in 3D.
fn outline(sphere: &Sphere) -> [Vec<[f64; 3]>; 3] {
    let circle = |axes: (usize, usize)| {
        (0..=48)
            .map(|k| {
                let a = std::f64::consts::TAU * f64::from(k) / 48.0;
                let mut p = sphere.center.to_array();
                p[axes.0] += sphere.radius_km * a.cos();
                p[axes.1] += sphere.radius_km * a.sin();
                p
            })
            .collect()
    };
    [circle((0, 1)), circle((0, 2)), circle((1, 2))]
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
    let jams: Vec<Jam> = run.summary.jams.iter().map(JamEvent::jam).collect();
    let mut bodies: Vec<Body> = robots.iter().map(|(_, b)| *b).collect();
    mark_jammed(&mut bodies, jams.iter().copied(), tick);
    let active: Vec<&Jam> = jams.iter().filter(|j| j.is_active(tick)).collect();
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
    let purple = RGBColor(130, 30, 160);
    for jam in &active {
        for circle in outline(&jam.sphere) {
            chart.draw_series(LineSeries::new(
                circle.into_iter().map(to_chart),
                purple.mix(0.5).stroke_width(1),
            ))?;
        }
    }
    let grey = RGBColor(120, 120, 120);
    for ((id, _), body) in robots.iter().zip(&bodies).filter(|(_, b)| b.is_alive()) {
        let p = to_chart(body.position.to_array());
        if run.is_anchor(*id) {
            chart.draw_series([EmptyElement::at(p)
                + Rectangle::new([(-6, -6), (6, 6)], RGBColor(255, 140, 25).filled())])?;
        } else if body.jammed {
            chart.draw_series([Circle::new(p, 6, grey.filled())])?;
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
    if !active.is_empty() {
        let jammed = bodies.iter().filter(|b| b.jammed).count();
        legend.push((Mark::Dot(grey, 6), format!("jammed ({jammed})")));
        legend.push((Mark::Line(purple), "a jam's sphere".to_owned()));
    }
    draw_legend(&side, 60, &legend)
}
