//! The radio timeline (`radio.csv`, a run with `[radio]` only): above, the
//! radio graph's weak components beside the sensing graph's (from
//! `connectivity.csv`, when there), ticks with radios silenced shaded;
//! below, the messages of every tick (sent, heard, lost, refused, and late
//! when any came late). Each tick robots died is marked on both panels.

use plotters::coord::Shift;
use plotters::prelude::*;
use swarm_results::{ConnectivityRow, RadioRow};

use super::{Run, shaded_ticks, steps, whole};
use crate::plot::{DrawResult, LEGEND_WIDTH, Mark, draw_legend, font, number};

/// Height of each of the two panels (px).
pub(crate) const RADIO_PANEL_HEIGHT: u32 = 320;

/// The radio graph's line (amber, as `/radio/links` in a recording).
const RADIO: RGBColor = RGBColor(220, 130, 0);
const SILENCED: RGBColor = RGBColor(130, 30, 160);
const GREY: RGBColor = RGBColor(110, 110, 110);

pub(crate) fn draw_radio<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    run: &Run,
    radio: &[RadioRow],
) -> DrawResult
where
    DB::ErrorType: 'static,
{
    let (plot, side) = area.split_horizontally(area.dim_in_pixel().0 - LEGEND_WIDTH);
    let panels = plot.split_evenly((2, 1));
    let sides = side.split_evenly((2, 1));
    let first = radio.first().map_or(0, |r| r.tick) as f64;
    let last = radio.last().map_or(1, |r| r.tick).max(first as u64 + 1) as f64;
    let mut deaths: Vec<f64> = run.summary.deaths.iter().map(|d| d.tick as f64).collect();
    deaths.dedup();
    let sensing: &[ConnectivityRow] = run.connectivity.as_deref().unwrap_or(&[]);

    // ---- panel 1: weak components of either graph.
    let most = radio
        .iter()
        .map(|r| r.weak_components)
        .chain(sensing.iter().map(|c| c.weak_components))
        .max()
        .unwrap_or(1)
        .max(1);
    let top = f64::from(most) * 1.15 + 0.5;
    let mut chart = ChartBuilder::on(&panels[0])
        .caption("Weak components of the radio and sensing graphs", font(16))
        .margin(12)
        .x_label_area_size(35)
        .y_label_area_size(60)
        .build_cartesian_2d(first..last, 0.0..top)?;
    chart
        .configure_mesh()
        .x_desc("tick")
        .x_label_formatter(&number)
        .y_desc("weak components")
        .y_label_formatter(&whole)
        .label_style(font(11))
        .axis_desc_style(font(13))
        .light_line_style(BLACK.mix(0.04))
        .draw()?;
    // Ticks with a radio silenced (jammed or blacked out), one band per
    // run of them.
    let bands = shaded_ticks(radio.iter().filter(|r| r.silenced > 0).map(|r| r.tick));
    chart.draw_series(bands.iter().map(|&(from, to)| {
        Rectangle::new(
            [(from, 0.0), (to.min(last), top)],
            SILENCED.mix(0.12).filled(),
        )
    }))?;
    draw_deaths(&mut chart, &deaths, 0.0, top)?;
    chart.draw_series(LineSeries::new(
        steps(radio, |r| r.tick, |r| f64::from(r.weak_components)),
        RADIO.stroke_width(3),
    ))?;
    // Sensing dashed over radio, so that both show where they are equal.
    if !sensing.is_empty() {
        chart.draw_series(DashedLineSeries::new(
            steps(sensing, |c| c.tick, |c| f64::from(c.weak_components)),
            6,
            4,
            BLUE.stroke_width(2),
        ))?;
    }
    let mut legend = vec![(Mark::Line(RADIO), "radio".to_owned())];
    if !sensing.is_empty() {
        legend.push((Mark::Dashed(BLUE), "sensing".to_owned()));
    }
    if !bands.is_empty() {
        legend.push((Mark::Bar(SILENCED), "radios silenced".to_owned()));
    }
    if !deaths.is_empty() {
        legend.push((Mark::Dashed(GREY), "a robot destroyed".to_owned()));
    }
    draw_legend(&sides[0], 50, &legend)?;

    // ---- panel 2: messages per tick.
    type Count = fn(&RadioRow) -> u32;
    let mut series: Vec<(&str, RGBColor, Count)> = vec![
        ("sent", RGBColor(31, 119, 180), |r| r.sent),
        ("heard", RGBColor(44, 160, 44), |r| r.heard),
        ("lost", RGBColor(214, 39, 40), |r| r.lost),
        ("refused", RGBColor(148, 103, 189), |r| r.refused),
    ];
    if radio.iter().any(|r| r.late > 0) {
        series.push(("late", RGBColor(140, 86, 75), |r| r.late));
    }
    let most = radio
        .iter()
        .flat_map(|r| series.iter().map(move |(_, _, count)| count(r)))
        .max()
        .unwrap_or(0)
        .max(1);
    let top = f64::from(most) * 1.08;
    let mut chart = ChartBuilder::on(&panels[1])
        .caption("Messages per tick", font(16))
        .margin(12)
        .x_label_area_size(35)
        .y_label_area_size(60)
        .build_cartesian_2d(first..last, 0.0..top)?;
    chart
        .configure_mesh()
        .x_desc("tick")
        .x_label_formatter(&number)
        .y_desc("messages")
        .y_label_formatter(&whole)
        .label_style(font(11))
        .axis_desc_style(font(13))
        .light_line_style(BLACK.mix(0.04))
        .draw()?;
    draw_deaths(&mut chart, &deaths, 0.0, top)?;
    for (_, colour, count) in &series {
        chart.draw_series(LineSeries::new(
            radio.iter().map(|r| (r.tick as f64, f64::from(count(r)))),
            colour.stroke_width(2),
        ))?;
    }
    let legend: Vec<(Mark, String)> = series
        .iter()
        .map(|(name, colour, _)| (Mark::Line(*colour), (*name).to_owned()))
        .collect();
    draw_legend(&sides[1], 50, &legend)
}

/// A dashed grey line from `lo` to `hi` at each tick robots died.
fn draw_deaths<DB: DrawingBackend>(
    chart: &mut super::Chart2d<'_, DB>,
    deaths: &[f64],
    lo: f64,
    hi: f64,
) -> DrawResult
where
    DB::ErrorType: 'static,
{
    for &x in deaths {
        chart.draw_series(DashedLineSeries::new(
            [(x, lo), (x, hi)],
            4,
            3,
            GREY.stroke_width(1),
        ))?;
    }
    Ok(())
}
