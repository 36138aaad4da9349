//! The figures' files: SVG and PNG written (atomically, like every
//! output), and the font PNG text is drawn with loaded.

use std::error::Error;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use ab_glyph::FontVec;
use plotters::prelude::*;

use super::backend::WithLettering;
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
        let area =
            svg_backend(SVGBackend::with_string(&mut text, figure.size())).into_drawing_area();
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
        let area = WithLettering {
            backend,
            lettering: PngText(font),
        }
        .into_drawing_area();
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
    use plotters_backend::{BackendCoord, BackendTextStyle, DrawingErrorKind};

    use crate::plot::backend::{Lettering, WithLettering};

    /// SVG text with sizes estimated from the font size alone (plotters
    /// would ask the font file): the viewer lays SVG text out with its own
    /// fonts anyway, and so the SVG needs no font here and comes out the
    /// same on every machine.
    pub(super) struct SvgText;

    /// The SVG backend with [`SvgText`].
    pub(super) fn svg_backend(backend: SVGBackend<'_>) -> WithLettering<SVGBackend<'_>, SvgText> {
        WithLettering {
            backend,
            lettering: SvgText,
        }
    }

    impl<'b> Lettering<SVGBackend<'b>> for SvgText {
        fn draw_text<S: BackendTextStyle>(
            &self,
            backend: &mut SVGBackend<'b>,
            text: &str,
            style: &S,
            pos: BackendCoord,
        ) -> Result<(), DrawingErrorKind<std::io::Error>> {
            backend.draw_text(text, style, pos)
        }

        fn estimate_text_size<S: BackendTextStyle>(
            &self,
            text: &str,
            style: &S,
        ) -> Result<(u32, u32), DrawingErrorKind<std::io::Error>> {
            // The SVG's font-size is plotters' size / 1.24 (as in plotters-svg);
            // a sans-serif glyph is about 0.55 of it wide on average.
            let em = style.size() / 1.24;
            let width = 0.55 * em * text.chars().count() as f64;
            Ok((width.ceil() as u32, em.ceil() as u32))
        }
    }
}

use svg_text::svg_backend;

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
            let area =
                svg_backend(SVGBackend::with_string(&mut text, (300, 200))).into_drawing_area();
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
