//! A task's metrics over the ticks (`task.csv`, only for a task other than
//! the rendezvous): one panel per metric, stacked, the tick the task's
//! success first held and each tick robots died marked on every panel.

use plotters::coord::Shift;
use plotters::prelude::*;
use swarm_results::TaskTable;

use super::Run;
use crate::plot::{DrawResult, LEGEND_WIDTH, Mark, draw_legend, font, number};

/// Height of one metric's panel (px).
pub(crate) const PANEL_HEIGHT: u32 = 250;

pub(crate) fn draw_task<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    run: &Run,
    table: &TaskTable,
) -> DrawResult
where
    DB::ErrorType: 'static,
{
    let (plot, side) = area.split_horizontally(area.dim_in_pixel().0 - LEGEND_WIDTH);
    let panels = plot.split_evenly((table.names.len().max(1), 1));
    let first = table.rows.first().map_or(0, |r| r.0) as f64;
    let last = table.rows.last().map_or(1, |r| r.0).max(1) as f64;
    let task = run.summary.task_summary();
    let success = task.and_then(|t| t.outcome().time_to_success_s);
    let dt = run.summary.horizon_s / (run.summary.ticks.max(1) as f64);
    let success_tick = success.map(|s| s / dt.max(f64::MIN_POSITIVE));
    let deaths: Vec<f64> = run.summary.deaths.iter().map(|d| d.tick as f64).collect();
    let green = RGBColor(30, 140, 60);
    let grey = RGBColor(110, 110, 110);
    for (index, (name, panel)) in table.names.iter().zip(&panels).enumerate() {
        let values: Vec<(f64, f64)> = table
            .rows
            .iter()
            .map(|(tick, v)| (*tick as f64, v[index]))
            .collect();
        let (lo, hi) = values
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), (_, v)| {
                (lo.min(*v), hi.max(*v))
            });
        let (lo, hi) = if lo.is_finite() { (lo, hi) } else { (0.0, 1.0) };
        let pad = if hi > lo {
            (hi - lo) * 0.08
        } else {
            lo.abs().max(1.0) * 0.1
        };
        let (lo, hi) = (lo - pad, hi + pad);
        let caption = match index {
            0 => format!("The task's metrics over the run ({})", run.outcome()),
            _ => String::new(),
        };
        let mut chart = ChartBuilder::on(panel)
            .caption(caption, font(16))
            .margin(12)
            .x_label_area_size(35)
            .y_label_area_size(70)
            .build_cartesian_2d(first..last, lo..hi)?;
        chart
            .configure_mesh()
            .x_desc("tick")
            .x_label_formatter(&number)
            .y_desc(name.as_str())
            .y_label_formatter(&number)
            .label_style(font(11))
            .axis_desc_style(font(13))
            .light_line_style(BLACK.mix(0.04))
            .draw()?;
        for &x in &deaths {
            chart.draw_series(DashedLineSeries::new(
                [(x, lo), (x, hi)],
                4,
                3,
                grey.stroke_width(1),
            ))?;
        }
        if let Some(x) = success_tick {
            chart.draw_series(DashedLineSeries::new(
                [(x, lo), (x, hi)],
                6,
                4,
                green.stroke_width(2),
            ))?;
        }
        chart.draw_series(LineSeries::new(values, BLUE.stroke_width(2)))?;
    }
    let mut legend = vec![(Mark::Line(BLUE), "the metric at each tick".to_owned())];
    if success_tick.is_some() {
        legend.push((Mark::Dashed(green), "success first held".to_owned()));
    }
    if !deaths.is_empty() {
        legend.push((Mark::Dashed(grey), "a robot destroyed".to_owned()));
    }
    draw_legend(&side, 60, &legend)
}
