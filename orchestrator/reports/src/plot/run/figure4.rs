//! Figure 4: every robot's final radar range.

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::{Run, whole};
use crate::plot::{DrawResult, LEGEND_WIDTH, Mark, draw_legend, font, number};

pub(crate) fn draw_final_ranges<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    run: &Run,
) -> DrawResult
where
    DB::ErrorType: 'static,
{
    let (plot, side) = area.split_horizontally(area.dim_in_pixel().0 - LEGEND_WIDTH);
    let ranges = run.summary.final_ranges();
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
