//! Figure 3: the live robots' final positions, labelled by id, with the
//! rendezvous ball of diameter δ.

use plotters::coord::Shift;
use plotters::prelude::*;

use super::{Cube, Run, chart_3d, to_chart};
use crate::plot::{DrawResult, LEGEND_WIDTH, Mark, draw_legend, font};

pub(crate) fn draw_final_positions<DB: DrawingBackend>(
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
    let ball = Some(run.summary.rendezvous_km).filter(|d| *d > 0.0 && !live.is_empty());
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
