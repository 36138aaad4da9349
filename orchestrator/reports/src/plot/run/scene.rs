//! The scene: the live robots and the detection links of the true graph at
//! one tick (the run's middle one), as Foxglove's 3D panel draws `/robots`
//! and `/links` of a recording or a live run.

use plotters::coord::{CoordTranslate, Shift};
use plotters::prelude::*;
use swarm_model::area::{Jam, Sphere, mark_jammed};
use swarm_model::{Body, DVec3, sensing};
use swarm_results::JamEvent;

use super::{Cube, Run, chart_2d, chart_3d, to_chart, to_plane};
use crate::plot::{DrawResult, LEGEND_WIDTH, Mark, draw_legend};

/// A jammed robot's colour, and a jam's.
const GREY: RGBColor = RGBColor(120, 120, 120);
const PURPLE: RGBColor = RGBColor(130, 30, 160);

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
        "The scene at tick {tick}: N = {}, {}, as /robots and /links",
        s.robots,
        s.controllers_in_words()
    );
    let links = if run.planar() {
        // Where each jam cuts the robots' plane.
        let plane_z = common_z(&bodies);
        let outlines = |jam: &Jam| section(&jam.sphere, plane_z).into_iter().collect();
        let mut chart = chart_2d(&plot, &title, &cube)?;
        draw_robots(
            &mut chart, run, &robots, &bodies, &active, outlines, to_plane,
        )?
    } else {
        let outlines = |jam: &Jam| outline(&jam.sphere).to_vec();
        let mut chart = chart_3d(&plot, &title, &cube)?;
        draw_robots(
            &mut chart, run, &robots, &bodies, &active, outlines, to_chart,
        )?
    };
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
        legend.push((Mark::Dot(GREY, 6), format!("jammed ({jammed})")));
        legend.push((Mark::Line(PURPLE), "a jam's sphere".to_owned()));
    }
    draw_legend(&side, 60, &legend)
}

/// The live robots of the scene and their links on `chart` (3D, or a
/// planar run's x-y: a point of the run placed on it by `place`), each
/// active jam as the circles `outlines` gives; returns the links drawn.
fn draw_robots<DB, CT, P>(
    chart: &mut ChartContext<'_, DB, CT>,
    run: &Run,
    robots: &[(u32, Body)],
    bodies: &[Body],
    active: &[&Jam],
    outlines: impl Fn(&Jam) -> Vec<Vec<[f64; 3]>>,
    place: impl Fn([f64; 3]) -> P,
) -> Result<usize, Box<dyn std::error::Error>>
where
    DB: DrawingBackend,
    DB::ErrorType: 'static,
    CT: CoordTranslate<From = P>,
    P: Clone + 'static,
{
    let mut links = 0;
    for (i, from) in bodies.iter().enumerate() {
        if !from.is_alive() {
            continue;
        }
        for (j, to) in bodies.iter().enumerate() {
            if i != j && to.is_alive() && sensing::sees(from, to).is_some() {
                links += 1;
                chart.draw_series(LineSeries::new(
                    [from.position.to_array(), to.position.to_array()].map(&place),
                    RGBColor(60, 180, 90).mix(0.45).stroke_width(1),
                ))?;
            }
        }
    }
    for jam in active {
        for circle in outlines(jam) {
            chart.draw_series(LineSeries::new(
                circle.into_iter().map(&place),
                PURPLE.mix(0.5).stroke_width(1),
            ))?;
        }
    }
    for ((id, _), body) in robots.iter().zip(bodies).filter(|(_, b)| b.is_alive()) {
        let p = place(body.position.to_array());
        if run.is_anchor(*id) {
            chart.draw_series([EmptyElement::at(p)
                + Rectangle::new([(-6, -6), (6, 6)], RGBColor(255, 140, 25).filled())])?;
        } else if body.jammed {
            chart.draw_series([Circle::new(p, 6, GREY.filled())])?;
        } else {
            chart.draw_series([Circle::new(p, 6, RGBColor(50, 150, 255).filled())])?;
        }
    }
    Ok(links)
}

/// The z every live robot of `bodies` is at, if they share one (a planar
/// run's robots keep theirs: usually all 0).
fn common_z(bodies: &[Body]) -> Option<f64> {
    let mut live = bodies.iter().filter(|b| b.is_alive()).map(|b| b.position.z);
    let z = live.next()?;
    live.all(|other| other == z).then_some(z)
}

/// A sphere seen from above: the circle where it cuts the plane at
/// `plane_z` (none when it misses it), or its outline when the robots lie
/// at several heights.
fn section(sphere: &Sphere, plane_z: Option<f64>) -> Option<Vec<[f64; 3]>> {
    let mut centre = sphere.center.to_array();
    let radius = match plane_z {
        Some(z) => {
            let dz = z - centre[2];
            let squared = sphere.radius_km * sphere.radius_km - dz * dz;
            if squared < 0.0 {
                return None;
            }
            centre[2] = z;
            squared.sqrt()
        }
        None => sphere.radius_km,
    };
    let flat = Sphere {
        center: DVec3::from_array(centre),
        radius_km: radius,
    };
    let [in_plane, _, _] = outline(&flat);
    Some(in_plane)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_jam_seen_from_above_is_where_it_cuts_the_robots_plane() {
        let sphere = Sphere {
            center: DVec3::new(10.0, 10.0, 3.0),
            radius_km: 5.0,
        };
        let radius = |circle: &[[f64; 3]]| {
            let d = |p: &[f64; 3]| ((p[0] - 10.0).powi(2) + (p[1] - 10.0).powi(2)).sqrt();
            let (lo, hi) = circle
                .iter()
                .map(d)
                .fold((f64::INFINITY, 0.0f64), |(lo, hi), r| {
                    (lo.min(r), hi.max(r))
                });
            assert!(hi - lo < 1e-9, "not a circle about the centre");
            hi
        };
        // 3-4-5: cut 3 km below its centre, a circle of 4 km, in the plane.
        let cut = section(&sphere, Some(0.0)).unwrap();
        assert!((radius(&cut) - 4.0).abs() < 1e-9);
        assert!(cut.iter().all(|p| p[2] == 0.0));
        assert!(section(&sphere, Some(-2.5)).is_none(), "misses the plane");
        // Robots at several heights: its outline.
        assert!((radius(&section(&sphere, None).unwrap()) - 5.0).abs() < 1e-9);
    }

    #[test]
    fn the_robots_plane_is_the_z_every_live_robot_shares() {
        let at = |z: f64| Body::new(DVec3::new(1.0, 2.0, z), 5.0);
        assert_eq!(common_z(&[at(0.0), at(0.0)]), Some(0.0));
        assert_eq!(common_z(&[at(0.0), at(7.5)]), None);
        let mut gone = at(7.5);
        gone.destroy(swarm_model::DeathCause::Died);
        assert_eq!(common_z(&[at(2.0), gone]), Some(2.0));
        assert_eq!(common_z(&[]), None);
    }
}
