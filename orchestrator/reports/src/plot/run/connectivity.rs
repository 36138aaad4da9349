//! The connectivity timeline: weak and strong components of the true graph
//! over the ticks, deaths marked, jammed ticks shaded.

use std::collections::BTreeMap;

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use swarm_results::ConnectivityRow;

use super::{Run, whole};
use crate::plot::{DrawResult, LEGEND_WIDTH, Mark, draw_legend, font, number};

pub(crate) fn draw_connectivity<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    run: &Run,
    timeline: &[ConnectivityRow],
) -> DrawResult
where
    DB::ErrorType: 'static,
{
    let (plot, side) = area.split_horizontally(area.dim_in_pixel().0 - LEGEND_WIDTH);
    let first = timeline.first().map_or(0, |c| c.tick) as f64;
    let last = timeline.last().map_or(1, |c| c.tick).max(1) as f64;
    let most = timeline
        .iter()
        .map(|c| c.weak_components.max(c.strong_components))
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
    let step = |value: fn(&ConnectivityRow) -> u32| {
        super::steps(timeline, |c| c.tick, |c| f64::from(value(c)))
    };
    // Jammed ticks shaded behind the lines, one band per run of them.
    let purple = RGBColor(130, 30, 160);
    let bands = super::shaded_ticks(timeline.iter().filter(|c| c.jammed > 0).map(|c| c.tick));
    chart.draw_series(bands.iter().map(|&(from, to)| {
        Rectangle::new(
            [(from, 0.0), (to.min(last), top)],
            purple.mix(0.12).filled(),
        )
    }))?;
    // Strong dashed over weak, so that both show where they are equal.
    let strong = RGBColor(230, 90, 20);
    chart.draw_series(LineSeries::new(
        step(|c| c.weak_components),
        BLUE.stroke_width(3),
    ))?;
    chart.draw_series(DashedLineSeries::new(
        step(|c| c.strong_components),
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
    if !bands.is_empty() {
        legend.push((Mark::Bar(purple), "robots jammed".to_owned()));
    }
    draw_legend(&side, 60, &legend)
}
