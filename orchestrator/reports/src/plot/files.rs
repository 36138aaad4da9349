//! The figures' files: SVG and PNG written (atomically, like every
//! output), and the font PNG text is drawn with loaded.

use std::error::Error;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use ab_glyph::FontVec;
use plotters::prelude::*;

use super::png_text::PngText;
use super::{FONT_PATH, Figure, PlotError};

/// Writes every figure as SVG, then (once the font is known to load) as PNG.
pub(super) fn render(figures: &[Figure], out: &Path) -> Result<Vec<PathBuf>, PlotError> {
    std::fs::create_dir_all(out)
        .map_err(|e| PlotError::Results(swarm_results::ResultsError::write(out, e)))?;
    let mut written = Vec::with_capacity(2 * figures.len());
    for figure in figures {
        written.push(write_svg(figure, out)?);
    }
    let font = load_font()?;
    for figure in figures {
        written.push(write_png(figure, font, out)?);
    }
    Ok(written)
}

fn write_svg(figure: &Figure, out: &Path) -> Result<PathBuf, PlotError> {
    let path = out.join(format!("{}.svg", figure.stem()));
    let mut text = String::new();
    {
        let area = SvgText(SVGBackend::with_string(&mut text, figure.size())).into_drawing_area();
        figure
            .draw(&area)
            .and_then(|()| Ok(area.present()?))
            .map_err(|e| draw_error(&path, &*e))?;
    }
    write_atomic(&path, text.as_bytes())?;
    Ok(path)
}

fn write_png(figure: &Figure, font: &FontVec, out: &Path) -> Result<PathBuf, PlotError> {
    let path = out.join(format!("{}.png", figure.stem()));
    let (width, height) = figure.size();
    let mut pixels = vec![0u8; 3 * width as usize * height as usize];
    {
        let backend = BitMapBackend::with_buffer(&mut pixels, (width, height));
        let area = PngText { backend, font }.into_drawing_area();
        figure
            .draw(&area)
            .and_then(|()| Ok(area.present()?))
            .map_err(|e| draw_error(&path, &*e))?;
    }
    // Encoded here rather than by plotters so that the file is written like
    // every other output: to a temporary name, then renamed.
    let mut png = Vec::new();
    let encoded = (|| {
        let mut encoder = png::Encoder::new(&mut png, width, height);
        encoder.set_color(png::ColorType::Rgb);
        encoder.set_depth(png::BitDepth::Eight);
        let mut writer = encoder.write_header()?;
        writer.write_image_data(&pixels)?;
        writer.finish()
    })();
    encoded.map_err(|e| draw_error(&path, &e))?;
    write_atomic(&path, &png)?;
    Ok(path)
}

fn draw_error(path: &Path, e: &dyn Error) -> PlotError {
    PlotError::Draw {
        path: path.to_path_buf(),
        reason: e.to_string(),
    }
}

fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), PlotError> {
    swarm_results::write_atomic(path, bytes)
        .map(|_| ())
        .map_err(PlotError::Results)
}

/// Loads DejaVu Sans, once per process.
pub(super) fn load_font() -> Result<&'static FontVec, PlotError> {
    static LOADED: OnceLock<Result<FontVec, String>> = OnceLock::new();
    LOADED
        .get_or_init(|| read_font_file(Path::new(FONT_PATH)))
        .as_ref()
        .map_err(|reason| PlotError::Font {
            path: FONT_PATH.into(),
            reason: reason.clone(),
        })
}

/// Reads a font file, or says why it cannot.
fn read_font_file(path: &Path) -> Result<FontVec, String> {
    let bytes = std::fs::read(path).map_err(|e| e.to_string())?;
    FontVec::try_from_vec(bytes).map_err(|_| "not a font file ab_glyph can read".to_owned())
}

/// Apart, because its backend traits' methods share names with the
/// style traits the figures use.
mod svg_text {
    use plotters::prelude::{DrawingBackend, SVGBackend};
    use plotters_backend::{
        BackendColor, BackendCoord, BackendStyle, BackendTextStyle, DrawingErrorKind,
    };

    /// The SVG backend with text sizes estimated from the font size alone
    /// (plotters would ask the font file): the viewer lays SVG text out with
    /// its own fonts anyway, and so the SVG needs no font here and comes out
    /// the same on every machine.
    pub(super) struct SvgText<'a>(pub(super) SVGBackend<'a>);

    impl DrawingBackend for SvgText<'_> {
        type ErrorType = std::io::Error;

        fn get_size(&self) -> (u32, u32) {
            self.0.get_size()
        }

        fn ensure_prepared(&mut self) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
            self.0.ensure_prepared()
        }

        fn present(&mut self) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
            self.0.present()
        }

        fn draw_pixel(
            &mut self,
            point: BackendCoord,
            color: BackendColor,
        ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
            self.0.draw_pixel(point, color)
        }

        fn draw_line<S: BackendStyle>(
            &mut self,
            from: BackendCoord,
            to: BackendCoord,
            style: &S,
        ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
            self.0.draw_line(from, to, style)
        }

        fn draw_rect<S: BackendStyle>(
            &mut self,
            upper_left: BackendCoord,
            bottom_right: BackendCoord,
            style: &S,
            fill: bool,
        ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
            self.0.draw_rect(upper_left, bottom_right, style, fill)
        }

        fn draw_path<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
            &mut self,
            path: I,
            style: &S,
        ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
            self.0.draw_path(path, style)
        }

        fn draw_circle<S: BackendStyle>(
            &mut self,
            center: BackendCoord,
            radius: u32,
            style: &S,
            fill: bool,
        ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
            self.0.draw_circle(center, radius, style, fill)
        }

        fn fill_polygon<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
            &mut self,
            vert: I,
            style: &S,
        ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
            self.0.fill_polygon(vert, style)
        }

        fn draw_text<S: BackendTextStyle>(
            &mut self,
            text: &str,
            style: &S,
            pos: BackendCoord,
        ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
            self.0.draw_text(text, style, pos)
        }

        fn estimate_text_size<S: BackendTextStyle>(
            &self,
            text: &str,
            style: &S,
        ) -> Result<(u32, u32), DrawingErrorKind<Self::ErrorType>> {
            // The SVG's font-size is plotters' size / 1.24 (as in plotters-svg);
            // a sans-serif glyph is about 0.55 of it wide on average.
            let em = style.size() / 1.24;
            let width = 0.55 * em * text.chars().count() as f64;
            Ok((width.ceil() as u32, em.ceil() as u32))
        }

        fn blit_bitmap(
            &mut self,
            pos: BackendCoord,
            size: (u32, u32),
            src: &[u8],
        ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
            self.0.blit_bitmap(pos, size, src)
        }
    }
}

use svg_text::SvgText;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plot::testing::TempDir;

    #[test]
    fn a_missing_or_bad_font_is_named() {
        let missing = Path::new("/no/such/folder/DejaVuSans.ttf");
        let reason = read_font_file(missing).unwrap_err();
        assert!(reason.contains("No such file"), "{reason}");
        let err = PlotError::Font {
            path: missing.to_path_buf(),
            reason,
        }
        .to_string();
        assert!(err.contains("/no/such/folder/DejaVuSans.ttf"), "{err}");
        assert!(err.contains("fonts-dejavu-core"), "{err}");

        let dir = TempDir::new("bad-font");
        dir.write("font.ttf", "not a font");
        let reason = read_font_file(&dir.0.join("font.ttf")).unwrap_err();
        assert!(reason.contains("not a font file"), "{reason}");
    }

    /// SVG text sizes never ask a font, so SVG works without one: here a
    /// family no test registers.
    #[test]
    fn svg_needs_no_font() {
        let mut text = String::new();
        {
            let area = SvgText(SVGBackend::with_string(&mut text, (300, 200))).into_drawing_area();
            let style = || TextStyle::from(("no-such-font", 14).into_font());
            let mut chart = ChartBuilder::on(&area)
                .caption("caption", style())
                .x_label_area_size(30)
                .y_label_area_size(30)
                .build_cartesian_2d(0.0..1.0, 0.0..1.0)
                .expect("chart");
            chart
                .configure_mesh()
                .label_style(style())
                .x_desc("x")
                .draw()
                .expect("mesh");
            area.present().expect("present");
        }
        assert!(text.contains("no-such-font"));
        roxmltree::Document::parse(&text).expect("XML");
    }
}
