//! Figure 3: the live robots' final positions (a planar run's in x-y),
//! labelled by id, with the rendezvous ball of diameter δ.

use plotters::coord::{CoordTranslate, Shift};
use plotters::prelude::*;

use super::{Cube, Run, chart_2d, chart_3d, to_chart, to_plane};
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
    // Only for a rendezvous: another task's robots never aim for it.
    let ball = Some(run.summary.rendezvous_km)
        .filter(|d| *d > 0.0 && !live.is_empty() && run.summary.task_summary().is_none());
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
    // A planar run's ball is its circle in the plane.
    let unlabelled = if run.planar() {
        let mut chart = chart_2d(&plot, &title, &cube)?;
        draw_robots(&plot, &mut chart, run, &live, ball, centre, &[0], to_plane)?
    } else {
        let mut chart = chart_3d(&plot, &title, &cube)?;
        draw_robots(
            &plot,
            &mut chart,
            run,
            &live,
            ball,
            centre,
            &[0, 1, 2],
            to_chart,
        )?
    };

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
    if !unlabelled.is_empty() {
        legend.push((
            Mark::Dot(RGBColor(160, 160, 160), 6),
            format!("no room to label:\n{}", list_lines(&unlabelled, 26)),
        ));
    }
    draw_legend(&side, 60, &legend)
}

/// The live robots' final positions on `chart` (3D, or a planar run's
/// x-y: a point of the run placed on it by `to`), the ball of diameter
/// δ around `centre` as its circles in `planes`, and their labels where
/// they fit; returns the robots left unlabelled.
#[allow(clippy::too_many_arguments)]
fn draw_robots<DB, CT, P>(
    plot: &DrawingArea<DB, Shift>,
    chart: &mut ChartContext<'_, DB, CT>,
    run: &Run,
    live: &[(u32, [f64; 3])],
    ball: Option<f64>,
    centre: [f64; 3],
    planes: &[usize],
    to: impl Fn([f64; 3]) -> P,
) -> Result<Vec<String>, Box<dyn std::error::Error>>
where
    DB: DrawingBackend,
    DB::ErrorType: 'static,
    CT: CoordTranslate<From = P>,
    P: Clone + 'static,
{
    if let Some(delta) = ball {
        let r = delta / 2.0;
        let to = &to;
        let circle = |plane: usize| {
            (0..=72).map(move |k| {
                let (sin, cos) = (f64::from(k) * 5.0).to_radians().sin_cos();
                let mut p = centre;
                p[plane] += r * cos;
                p[(plane + 1) % 3] += r * sin;
                to(p)
            })
        };
        for &plane in planes {
            chart.draw_series(LineSeries::new(circle(plane), BLACK.mix(0.35)))?;
        }
    }
    // Labels go where they cover no marker and no other label; the lines
    // to labels set apart first, then the markers over them, then the
    // labels over everything.
    let label_style = font(12);
    let points: Vec<(i32, i32)> = live
        .iter()
        .map(|(_, p)| chart.plotting_area().map_coordinate(&to(*p)))
        .collect();
    let texts: Vec<String> = live.iter().map(|(robot, _)| robot.to_string()).collect();
    let sizes = texts
        .iter()
        .map(|t| plot.estimate_text_size(t, &label_style))
        .collect::<Result<Vec<_>, _>>()?;
    let (xs, ys) = chart.plotting_area().get_pixel_range();
    let placed = place_labels(&points, &sizes, (xs.start, ys.start, xs.end, ys.end));
    for ((_, p), place) in live.iter().zip(&placed) {
        if let Some(end) = place.and_then(|place| place.leader) {
            chart.draw_series([
                EmptyElement::at(to(*p)) + PathElement::new([(0, 0), end], BLACK.mix(0.45))
            ])?;
        }
    }
    for &(robot, p) in live {
        let colour = run.colour(robot);
        let at = to(p);
        // A white rim tells apart markers that touch.
        let rim = WHITE.stroke_width(1);
        let corners = [(-MARKER, -MARKER), (MARKER, MARKER)];
        if run.is_anchor(robot) {
            chart.draw_series([EmptyElement::at(at)
                + Rectangle::new(corners, colour.filled())
                + Rectangle::new(corners, rim)])?;
        } else {
            chart.draw_series([EmptyElement::at(at)
                + Circle::new((0, 0), MARKER, colour.filled())
                + Circle::new((0, 0), MARKER, rim)])?;
        }
    }
    let mut unlabelled = Vec::new();
    for (((robot, p), text), place) in live.iter().zip(&texts).zip(&placed) {
        match place {
            Some(place) => {
                chart.draw_series([EmptyElement::at(to(*p))
                    + Text::new(text.clone(), place.offset, label_style.clone())])?;
            }
            None => unlabelled.push(robot.to_string()),
        }
    }

    Ok(unlabelled)
}

/// Half the side of a robot's marker (px).
const MARKER: i32 = 5;

/// Where a label goes: its box's top left relative to its robot's marker,
/// and the end of a line from the marker to the box when it stands apart.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Placed {
    pub(super) offset: (i32, i32),
    pub(super) leader: Option<(i32, i32)>,
}

/// A box (left, top, right, bottom), in pixels.
type PixelBox = (i32, i32, i32, i32);

fn overlap(a: PixelBox, b: PixelBox) -> bool {
    a.0 < b.2 && b.0 < a.2 && a.1 < b.3 && b.1 < a.3
}

/// Room kept between two labels (px), so that "9" and "3" side by side
/// do not read as "93".
const LABEL_GAP: i32 = 4;

/// `b` grown by [`LABEL_GAP`] on every side.
fn padded(b: PixelBox) -> PixelBox {
    (
        b.0 - LABEL_GAP,
        b.1 - LABEL_GAP,
        b.2 + LABEL_GAP,
        b.3 + LABEL_GAP,
    )
}

/// A label's box of `size` with its top left at `point + offset`.
pub(super) fn label_box(point: (i32, i32), size: (u32, u32), offset: (i32, i32)) -> PixelBox {
    let (x, y) = (point.0 + offset.0, point.1 + offset.1);
    (x, y, x + size.0 as i32, y + size.1 as i32)
}

/// The box a marker covers, a pixel of room around it.
pub(super) fn marker_box(point: (i32, i32)) -> PixelBox {
    let r = MARKER + 1;
    (point.0 - r, point.1 - r, point.0 + r + 1, point.1 + r + 1)
}

/// Places a label of `sizes[i]` by each marker at `points[i]` (pixels),
/// inside `bounds`, so that no label covers another or any marker: beside
/// its marker when there is room there, else further out on rings around it
/// with a line back to it; `None` where no ring has room (the figure then
/// lists the robot instead). Greedy, in the given order: the same input
/// gives the same figure.
pub(super) fn place_labels(
    points: &[(i32, i32)],
    sizes: &[(u32, u32)],
    bounds: PixelBox,
) -> Vec<Option<Placed>> {
    const RINGS: [i32; 10] = [3, 14, 26, 40, 56, 74, 94, 116, 140, 166];
    let markers: Vec<PixelBox> = points.iter().map(|&p| marker_box(p)).collect();
    let mut taken: Vec<PixelBox> = Vec::new();
    let mut placed = Vec::with_capacity(points.len());
    for (&point, &(w, h)) in points.iter().zip(sizes) {
        let (w, h) = (w as i32, h as i32);
        let mut found = None;
        'rings: for (ring, &r) in RINGS.iter().enumerate() {
            // More directions on the wider rings, which have room for more.
            let directions = if ring == 0 { 8 } else { 8 + 4 * ring };
            for k in 0..directions {
                // From the upper right, clockwise on the screen.
                let angle = -std::f64::consts::FRAC_PI_4
                    + std::f64::consts::TAU * k as f64 / directions as f64;
                let (dx, dy) = (angle.cos(), angle.sin());
                let gap = f64::from(MARKER + 1 + r);
                let centre = (
                    dx * (gap + f64::from(w) / 2.0),
                    dy * (gap + f64::from(h) / 2.0),
                );
                let offset = (
                    (centre.0 - f64::from(w) / 2.0).round() as i32,
                    (centre.1 - f64::from(h) / 2.0).round() as i32,
                );
                let b = label_box(point, (w as u32, h as u32), offset);
                let inside =
                    b.0 >= bounds.0 && b.1 >= bounds.1 && b.2 <= bounds.2 && b.3 <= bounds.3;
                if inside
                    && !markers.iter().any(|&m| overlap(b, m))
                    && !taken.iter().any(|&t| overlap(padded(b), t))
                {
                    // The line ends at the box's edge nearest the marker.
                    let leader = (ring > 0).then(|| {
                        (
                            0.clamp(offset.0, offset.0 + w),
                            0.clamp(offset.1, offset.1 + h),
                        )
                    });
                    taken.push(b);
                    found = Some(Placed { offset, leader });
                    break 'rings;
                }
            }
        }
        placed.push(found);
    }
    placed
}

/// `items` joined with ", " onto lines of at most `width` characters.
fn list_lines(items: &[String], width: usize) -> String {
    let mut lines: Vec<String> = vec![String::new()];
    for item in items {
        let line = lines.last_mut().expect("one line at least");
        if line.is_empty() {
            line.push_str(item);
        } else if line.len() + 2 + item.len() <= width {
            line.push_str(", ");
            line.push_str(item);
        } else {
            line.push(',');
            lines.push(item.clone());
        }
    }
    lines.join("\n")
}

#[cfg(test)]
mod tests {
    use super::{label_box, list_lines, marker_box, overlap, padded, place_labels};

    /// A clump like N = 60 at its rendezvous: every marker within a few
    /// pixels of the others, and a pair exactly on top of each other.
    fn clump(n: usize) -> Vec<(i32, i32)> {
        let mut points: Vec<(i32, i32)> = (0..n)
            .map(|i| {
                let a = i as f64 * 2.4;
                let r = 3.0 * (i as f64).sqrt();
                (350 + (r * a.cos()) as i32, 300 + (r * a.sin()) as i32)
            })
            .collect();
        points.push(points[0]);
        points
    }

    #[test]
    fn labels_keep_apart_cover_no_marker_and_every_robot_is_labelled_up_to_n_60() {
        let bounds = (0, 0, 700, 600);
        for points in [clump(12), clump(60), clump(200), vec![(5, 5), (690, 590)]] {
            let sizes: Vec<(u32, u32)> = (1..=points.len())
                .map(|id| (7 * id.to_string().len() as u32, 10))
                .collect();
            let placed = place_labels(&points, &sizes, bounds);
            assert_eq!(placed.len(), points.len());
            let boxes: Vec<_> = placed
                .iter()
                .zip(&points)
                .zip(&sizes)
                .filter_map(|((p, &point), &size)| Some(label_box(point, size, p.as_ref()?.offset)))
                .collect();
            for (i, a) in boxes.iter().enumerate() {
                assert!(
                    a.0 >= 0 && a.1 >= 0 && a.2 <= 700 && a.3 <= 600,
                    "{a:?} outside"
                );
                for b in &boxes[i + 1..] {
                    assert!(!overlap(padded(*a), *b), "labels {a:?} and {b:?} touch");
                }
                for &point in &points {
                    assert!(
                        !overlap(*a, marker_box(point)),
                        "label {a:?} covers {point:?}"
                    );
                }
            }
            // Up to N = 60 there is room for every label, even in a clump.
            if points.len() <= 61 {
                assert_eq!(boxes.len(), points.len(), "{placed:?}");
            }
            // A label set apart has a line back to its marker, ending on its box.
            for (p, &size) in placed.iter().zip(&sizes) {
                if let Some(end) = p.and_then(|p| p.leader) {
                    let b = label_box((0, 0), size, p.unwrap().offset);
                    assert!(end.0 >= b.0 && end.0 <= b.2 && end.1 >= b.1 && end.1 <= b.3);
                }
            }
        }
    }

    #[test]
    fn robots_without_room_are_all_listed_on_short_lines() {
        let ids: Vec<String> = (1..=150).map(|id| id.to_string()).collect();
        let text = list_lines(&ids, 26);
        assert!(text.lines().count() > 1);
        for line in text.lines() {
            assert!(line.len() <= 27, "{line:?}");
        }
        let listed: Vec<&str> = text
            .split([',', '\n', ' '])
            .filter(|s| !s.is_empty())
            .collect();
        assert_eq!(listed, ids.iter().map(String::as_str).collect::<Vec<_>>());
    }
}
