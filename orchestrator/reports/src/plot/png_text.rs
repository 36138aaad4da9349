//! PNG text drawn here with ab_glyph rather than by plotters.
//!
//! plotters 0.3's own ab_glyph text (`style/font/ab_glyph.rs`) places each
//! glyph's rasterised outline at the pen position and ignores where the
//! outline starts (`px_bounds().min.x`, the left side bearing), and it
//! truncates every pen position to a whole pixel. A glyph with a wide
//! bearing ("r", "(", "m") is drawn too far left, one with a negative
//! bearing ("T", "J") too far right, so that with kerning "Tr" overlaps and
//! "J =" is spaced oddly. It also puts the baseline half the size below the
//! top of the text's box, so that text stands above where it is anchored.
//!
//! Here every glyph is placed at its (fractional) pen position, kerning
//! included, rasterised where ab_glyph lays it out, and the font's ascent
//! to descent is centred in the box plotters lays text out with: as wide as
//! the glyphs' advances, as high as the em plotters assumes (its size /
//! 1.24, the SVG's font-size). Glyph size stays plotters' (the size as
//! ab_glyph's pixel height).

use ab_glyph::{Font, FontVec, Glyph, PxScale, ScaleFont, point};
use plotters::prelude::{BitMapBackend, DrawingBackend};
use plotters::style::text_anchor::{HPos, VPos};
use plotters_backend::{
    BackendColor, BackendCoord, BackendTextStyle, DrawingErrorKind, FontTransform,
};

use super::backend::Lettering;

/// A line of text laid out: its glyphs, positioned relative to the top left
/// of its box, and the box's size.
pub(super) struct Layout {
    glyphs: Vec<Glyph>,
    width: f32,
    height: f32,
}

impl Layout {
    /// Lays `text` out at plotters' font `size`.
    pub(super) fn new(font: &FontVec, size: f64, text: &str) -> Self {
        let scale = PxScale::from(size as f32);
        let scaled = font.as_scaled(scale);
        let height = (size / 1.24) as f32;
        let baseline = height / 2.0 + (scaled.ascent() + scaled.descent()) / 2.0;
        let mut glyphs = Vec::with_capacity(text.len());
        let mut pen = 0.0;
        let mut previous = None;
        for c in text.chars() {
            let id = scaled.glyph_id(c);
            if let Some(previous) = previous {
                pen += scaled.kern(previous, id);
            }
            glyphs.push(id.with_scale_and_position(scale, point(pen, baseline)));
            pen += scaled.h_advance(id);
            previous = Some(id);
        }
        Self {
            glyphs,
            width: pen,
            height,
        }
    }

    /// The box's size in whole pixels, as plotters asks for it.
    pub(super) fn size(&self) -> (u32, u32) {
        (self.width.ceil() as u32, self.height.ceil() as u32)
    }

    /// Coverage (0 to 1) of every pixel the text inks, the box's top left
    /// shifted by `offset`: `(x, y, coverage)` in rows from the top, each
    /// pixel once (where glyphs overlap, their coverages add up to 1 at
    /// most).
    pub(super) fn coverage(&self, font: &FontVec, offset: (f32, f32)) -> Vec<(i32, i32, f32)> {
        let outlines: Vec<_> = self
            .glyphs
            .iter()
            .filter_map(|glyph| {
                let mut glyph = glyph.clone();
                glyph.position.x += offset.0;
                glyph.position.y += offset.1;
                font.outline_glyph(glyph)
            })
            .collect();
        let Some(first) = outlines.first() else {
            return Vec::new();
        };
        let mut min = first.px_bounds().min;
        let mut max = first.px_bounds().max;
        for outline in &outlines {
            let bounds = outline.px_bounds();
            min.x = min.x.min(bounds.min.x);
            min.y = min.y.min(bounds.min.y);
            max.x = max.x.max(bounds.max.x);
            max.y = max.y.max(bounds.max.y);
        }
        let (left, top) = (min.x as i32, min.y as i32);
        let width = (max.x - min.x) as usize;
        let height = (max.y - min.y) as usize;
        let mut cover = vec![0f32; width * height];
        for outline in &outlines {
            let bounds = outline.px_bounds();
            let (dx, dy) = (bounds.min.x as i32 - left, bounds.min.y as i32 - top);
            outline.draw(|x, y, c| {
                let (x, y) = (x as i32 + dx, y as i32 + dy);
                if (0..width as i32).contains(&x) && (0..height as i32).contains(&y) {
                    let pixel = &mut cover[y as usize * width + x as usize];
                    *pixel = (*pixel + c).min(1.0);
                }
            });
        }
        cover
            .iter()
            .enumerate()
            .filter(|(_, c)| **c > 0.0)
            .map(|(i, c)| (left + (i % width) as i32, top + (i / width) as i32, *c))
            .collect()
    }
}

/// PNG text drawn from `font` (whatever family a style names) as
/// [`Layout`] lays it out.
pub(super) struct PngText<'a>(pub(super) &'a FontVec);

/// Where the pixel `(x, y)` of text laid out horizontally goes when the
/// text is turned about the top left corner of that pixel grid.
fn turn(transform: &FontTransform, (x, y): (i32, i32)) -> (i32, i32) {
    match transform {
        FontTransform::None => (x, y),
        FontTransform::Rotate90 => (-y - 1, x),
        FontTransform::Rotate180 => (-x - 1, -y - 1),
        FontTransform::Rotate270 => (y, -x - 1),
    }
}

impl<'b> Lettering<BitMapBackend<'b>> for PngText<'_> {
    /// Draws `text` with its box anchored at `pos` as the style says, then
    /// turned about `pos` as the style says (as plotters would).
    fn draw_text<S: BackendTextStyle>(
        &self,
        backend: &mut BitMapBackend<'b>,
        text: &str,
        style: &S,
        pos: BackendCoord,
    ) -> Result<(), DrawingErrorKind<<BitMapBackend<'b> as DrawingBackend>::ErrorType>> {
        let color = style.color();
        if color.alpha == 0.0 {
            return Ok(());
        }
        let layout = Layout::new(self.0, style.size(), text);
        let anchor = style.anchor();
        let dx = match anchor.h_pos {
            HPos::Left => 0.0,
            HPos::Center => -layout.width / 2.0,
            HPos::Right => -layout.width,
        };
        let dy = match anchor.v_pos {
            VPos::Top => 0.0,
            VPos::Center => -layout.height / 2.0,
            VPos::Bottom => -layout.height,
        };
        let transform = style.transform();
        for (x, y, coverage) in layout.coverage(self.0, (dx, dy)) {
            let (x, y) = turn(&transform, (x, y));
            let color = BackendColor {
                alpha: color.alpha * f64::from(coverage),
                rgb: color.rgb,
            };
            backend.draw_pixel((pos.0 + x, pos.1 + y), color)?;
        }
        Ok(())
    }

    fn estimate_text_size<S: BackendTextStyle>(
        &self,
        text: &str,
        style: &S,
    ) -> Result<(u32, u32), DrawingErrorKind<<BitMapBackend<'b> as DrawingBackend>::ErrorType>>
    {
        Ok(Layout::new(self.0, style.size(), text).size())
    }
}

#[cfg(test)]
mod tests {
    use ab_glyph::{Font, FontVec, ScaleFont};
    use plotters::prelude::*;
    use plotters::style::text_anchor::{HPos, Pos, VPos};

    use super::PngText;
    use crate::plot::backend::WithLettering;
    use crate::plot::files::load_font;

    const SIZE: (u32, u32) = (700, 200);
    const AT: (i32, i32) = (100, 100);

    fn font() -> &'static FontVec {
        load_font().expect("DejaVu Sans (fonts-dejavu-core)")
    }

    /// `text` drawn at [`AT`] on white: the pixels, 3 bytes each.
    fn draw(text: &str, size: f64, pos: Pos, transform: FontTransform) -> Vec<u8> {
        let mut pixels = vec![0u8; 3 * (SIZE.0 * SIZE.1) as usize];
        {
            let backend = BitMapBackend::with_buffer(&mut pixels, SIZE);
            let area = WithLettering {
                backend,
                lettering: PngText(font()),
            }
            .into_drawing_area();
            area.fill(&WHITE).expect("fill");
            let style = TextStyle::from(("sans-serif", size).into_font())
                .color(&BLACK)
                .pos(pos)
                .transform(transform);
            area.draw(&Text::new(text.to_owned(), AT, style))
                .expect("text");
            area.present().expect("present");
        }
        pixels
    }

    /// The inked pixels, as (x, y, darkness), row by row.
    fn ink(pixels: &[u8]) -> Vec<(i32, i32, u8)> {
        pixels
            .chunks(3)
            .enumerate()
            .filter(|(_, p)| p[0] < 255)
            .map(|(i, p)| {
                let i = i as i32;
                (i % SIZE.0 as i32, i / SIZE.0 as i32, 255 - p[0])
            })
            .collect()
    }

    /// Columns `[left, right)` and rows `[top, bottom)` holding ink.
    fn ink_box(pixels: &[u8]) -> ((i32, i32), (i32, i32)) {
        let ink = ink(pixels);
        let xs = || ink.iter().map(|p| p.0);
        let ys = || ink.iter().map(|p| p.1);
        (
            (xs().min().unwrap(), xs().max().unwrap() + 1),
            (ys().min().unwrap(), ys().max().unwrap() + 1),
        )
    }

    /// Where ab_glyph's own metrics put the ink of `text` at `size`,
    /// horizontally from the pen's start: the leftmost and the rightmost
    /// ink of all its glyphs.
    fn expected_columns(text: &str, size: f32) -> (f32, f32) {
        let font = font().as_scaled(size);
        let (mut pen, mut previous) = (0.0, None);
        let (mut left, mut right) = (f32::MAX, f32::MIN);
        for c in text.chars() {
            let id = font.glyph_id(c);
            if let Some(previous) = previous {
                pen += font.kern(previous, id);
            }
            if let Some(outline) = font.font().outline(id) {
                let scale = font.h_scale_factor();
                left = left.min(pen + outline.bounds.min.x * scale);
                right = right.max(pen + outline.bounds.max.x * scale);
            }
            pen += font.h_advance(id);
            previous = Some(id);
        }
        (left, right)
    }

    /// Every glyph's ink lies where ab_glyph's advances, kerning and side
    /// bearings put it, to within a pixel: the ink of each leading part of
    /// the text ends where that part's glyphs do. (plotters' own drawing
    /// ignored side bearings and truncated pen positions, and its "T" and
    /// "r" of "m(Tr)" overlapped.)
    #[test]
    fn each_glyph_is_inked_where_ab_glyph_lays_it_out() {
        let size = 40.0;
        let top_left = Pos::new(HPos::Left, VPos::Top);
        for text in ["m(Tr)", "J = 200", "AVATAR To. r)", "table1: m(Tr) ± 95 %"] {
            let mut ends = text
                .char_indices()
                .map(|(i, _)| i)
                .skip(1)
                .collect::<Vec<_>>();
            ends.push(text.len());
            for end in ends {
                let part = &text[..end];
                if part.ends_with(' ') {
                    continue;
                }
                let ((left, right), _) = ink_box(&draw(part, size, top_left, FontTransform::None));
                let (want_left, want_right) = expected_columns(part, size as f32);
                let (want_left, want_right) = (AT.0 as f32 + want_left, AT.0 as f32 + want_right);
                assert!(
                    (left as f32 - want_left).abs() <= 1.0
                        && (right as f32 - want_right).abs() <= 1.0,
                    "{part:?}: ink in columns {left}..{right}, \
                     ab_glyph lays it out in {want_left:.1}..{want_right:.1}"
                );
            }
        }
    }

    /// The text's box is as wide as the glyphs' advances and as high as
    /// plotters' em, and the font's ascent to descent is centred in it: text
    /// anchored at its centre has its baseline (the foot of "H") that far
    /// below the anchor, and its cap height above that.
    #[test]
    fn text_is_centred_on_its_anchor() {
        let size = 40.0;
        let font = font().as_scaled(size as f32);
        let center = Pos::new(HPos::Center, VPos::Center);
        let ((left, right), (top, bottom)) = ink_box(&draw("H", size, center, FontTransform::None));
        let baseline = AT.1 as f32 + (font.ascent() + font.descent()) / 2.0;
        let cap = font.font().outline(font.glyph_id('H')).unwrap().bounds;
        let cap_top = baseline - cap.min.y * font.v_scale_factor();
        assert!(
            (bottom as f32 - baseline).abs() <= 1.0,
            "H ends at {bottom}, not {baseline:.1}"
        );
        assert!(
            (top as f32 - cap_top).abs() <= 1.0,
            "H starts at {top}, not {cap_top:.1}"
        );
        let middle = (left + right) as f32 / 2.0;
        assert!(
            (middle - AT.0 as f32).abs() <= 1.0,
            "H centred at {middle}, not {}",
            AT.0
        );

        let backend = BitMapBackend::with_buffer(&mut [], (0, 0));
        let png = WithLettering {
            backend,
            lettering: PngText(font.font()),
        };
        let style = TextStyle::from(("sans-serif", size).into_font());
        let width: f32 = "HH".chars().map(|c| font.h_advance(font.glyph_id(c))).sum();
        assert_eq!(
            png.estimate_text_size("HH", &style).unwrap(),
            (width.ceil() as u32, (size / 1.24).ceil() as u32)
        );
    }

    /// Turned text is the same pixels as level text, turned about the
    /// anchor.
    #[test]
    fn turned_text_is_level_text_turned() {
        let anchor = Pos::new(HPos::Center, VPos::Top);
        let level = ink(&draw("m(Tr) (s)", 14.0, anchor, FontTransform::None));
        for (transform, turn) in [
            (
                FontTransform::Rotate90,
                (|x, y| (-y - 1, x)) as fn(i32, i32) -> (i32, i32),
            ),
            (FontTransform::Rotate180, |x, y| (-x - 1, -y - 1)),
            (FontTransform::Rotate270, |x, y| (y, -x - 1)),
        ] {
            let mut want: Vec<_> = level
                .iter()
                .map(|&(x, y, c)| {
                    let (x, y) = turn(x - AT.0, y - AT.1);
                    (AT.0 + x, AT.1 + y, c)
                })
                .collect();
            want.sort_by_key(|&(x, y, _)| (y, x));
            assert_eq!(ink(&draw("m(Tr) (s)", 14.0, anchor, transform)), want);
        }
    }
}
