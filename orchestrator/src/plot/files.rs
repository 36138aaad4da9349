//! The files behind the figures: CSV and other input read, SVG and PNG
//! written, and the font PNG text is drawn with registered.

use std::collections::BTreeMap;
use std::error::Error;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use plotters::prelude::*;

use super::{FONT, FONT_PATH, Figure, PlotError};

// ------------------------------------------------------------------ CSV

/// A CSV record: the line it starts on (from 1) and its fields.
pub(super) type Record = (usize, Vec<String>);

/// A CSV file with a header, its columns looked up by name.
pub(super) struct CsvTable<'p> {
    path: &'p Path,
    pub(super) header: Vec<String>,
    pub(super) column: BTreeMap<String, usize>,
    /// Every row but the header.
    pub(super) records: Vec<Record>,
}

/// One row of a [`CsvTable`], to read its fields by column name.
pub(super) struct CsvRow<'t> {
    table: &'t CsvTable<'t>,
    line: usize,
    pub(super) fields: &'t [String],
}

impl<'p> CsvTable<'p> {
    /// Parses `text`, requiring the `required` columns and as many fields
    /// in every row as in the header.
    pub(super) fn parse(path: &'p Path, text: &str, required: &[&str]) -> Result<Self, PlotError> {
        let bad = |row, reason| PlotError::BadRow {
            path: path.to_path_buf(),
            row,
            reason,
        };
        let mut records = csv_records(text).map_err(|(line, reason)| bad(line, reason))?;
        if records.is_empty() {
            return Err(PlotError::BadFile {
                path: path.to_path_buf(),
                reason: "empty, not even a header".to_owned(),
            });
        }
        let (header_line, header) = records.remove(0);
        let column: BTreeMap<String, usize> = header
            .iter()
            .enumerate()
            .map(|(i, name)| (name.clone(), i))
            .collect();
        if let Some(missing) = required.iter().find(|c| !column.contains_key(**c)) {
            return Err(bad(
                header_line,
                format!("the header has no column `{missing}`"),
            ));
        }
        if let Some((line, fields)) = records.iter().find(|(_, f)| f.len() != header.len()) {
            return Err(bad(
                *line,
                format!(
                    "{} fields where the header has {} (truncated?)",
                    fields.len(),
                    header.len()
                ),
            ));
        }
        Ok(Self {
            path,
            header,
            column,
            records,
        })
    }

    pub(super) fn rows(&self) -> impl Iterator<Item = CsvRow<'_>> {
        self.records.iter().map(|(line, fields)| CsvRow {
            table: self,
            line: *line,
            fields,
        })
    }
}

impl CsvRow<'_> {
    pub(super) fn error(&self, reason: impl Into<String>) -> PlotError {
        PlotError::BadRow {
            path: self.table.path.to_path_buf(),
            row: self.line,
            reason: reason.into(),
        }
    }

    fn field(&self, name: &str) -> Option<&str> {
        self.table
            .column
            .get(name)
            .map(|&i| self.fields[i].as_str())
    }

    pub(super) fn number<T: std::str::FromStr>(&self, name: &str) -> Result<T, PlotError> {
        let text = self.field(name).unwrap_or("");
        text.trim()
            .parse()
            .map_err(|_| self.error(format!("{name} is {text:?}, not a valid number")))
    }

    /// A finite number: a position or range that is not is no recording.
    pub(super) fn real(&self, name: &str) -> Result<f64, PlotError> {
        let value: f64 = self.number(name)?;
        if value.is_finite() {
            Ok(value)
        } else {
            Err(self.error(format!("{name} is {value}, not a finite number")))
        }
    }

    /// An empty field (or a missing optional column) is None.
    pub(super) fn optional(&self, name: &str) -> Result<Option<f64>, PlotError> {
        match self.field(name).map(str::trim) {
            None | Some("") => Ok(None),
            Some(_) => self.number(name).map(Some),
        }
    }

    pub(super) fn flag(&self, name: &str) -> Result<bool, PlotError> {
        match self.field(name).map(str::trim) {
            Some("1") => Ok(true),
            Some("0") => Ok(false),
            other => Err(self.error(format!("{name} is {other:?}, not 0 or 1"))),
        }
    }
}

/// RFC 4180 records, each with the line it starts on (from 1): fields are
/// split on commas; a quoted field may hold commas, doubled quotes and line
/// breaks. Blank lines are skipped; CRLF is accepted.
fn csv_records(text: &str) -> Result<Vec<Record>, (usize, String)> {
    let mut records = Vec::new();
    let mut fields = Vec::new();
    let mut field = String::new();
    let (mut line, mut record_line) = (1, 1);
    let mut in_quotes = false;
    let mut quoted = false;
    let mut chars = text.chars().peekable();
    while let Some(c) = chars.next() {
        if in_quotes {
            match c {
                '"' if chars.peek() == Some(&'"') => {
                    chars.next();
                    field.push('"');
                }
                '"' => in_quotes = false,
                _ => {
                    if c == '\n' {
                        line += 1;
                    }
                    field.push(c);
                }
            }
            continue;
        }
        match c {
            '"' if field.is_empty() && !quoted => (in_quotes, quoted) = (true, true),
            '"' => return Err((line, "a quote inside an unquoted field".to_owned())),
            ',' => {
                fields.push(std::mem::take(&mut field));
                quoted = false;
            }
            '\r' if chars.peek() == Some(&'\n') => {}
            '\n' => {
                fields.push(std::mem::take(&mut field));
                let blank = fields.len() == 1 && fields[0].is_empty() && !quoted;
                if !blank {
                    records.push((record_line, std::mem::take(&mut fields)));
                }
                fields.clear();
                quoted = false;
                line += 1;
                record_line = line;
            }
            _ if quoted => return Err((line, "text after a closing quote".to_owned())),
            _ => field.push(c),
        }
    }
    if in_quotes {
        return Err((record_line, "a quoted field is not closed".to_owned()));
    }
    if !field.is_empty() || !fields.is_empty() || quoted {
        fields.push(field);
        records.push((record_line, fields));
    }
    Ok(records)
}

pub(super) fn read_if_exists(path: &Path) -> Result<Option<String>, PlotError> {
    match std::fs::read_to_string(path) {
        Ok(text) => Ok(Some(text)),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(None),
        Err(source) => Err(PlotError::Read {
            path: path.to_path_buf(),
            source,
        }),
    }
}

/// Writes every figure as SVG, then (once the font is known to load) as PNG.
pub(super) fn render(figures: &[Figure], out: &Path) -> Result<Vec<PathBuf>, PlotError> {
    std::fs::create_dir_all(out).map_err(|source| PlotError::Write {
        path: out.to_path_buf(),
        source,
    })?;
    let mut written = Vec::with_capacity(2 * figures.len());
    for figure in figures {
        written.push(write_svg(figure, out)?);
    }
    load_font()?;
    for figure in figures {
        written.push(write_png(figure, out)?);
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

fn write_png(figure: &Figure, out: &Path) -> Result<PathBuf, PlotError> {
    let path = out.join(format!("{}.png", figure.stem()));
    let (width, height) = figure.size();
    let mut pixels = vec![0u8; 3 * width as usize * height as usize];
    {
        let area = BitMapBackend::with_buffer(&mut pixels, (width, height)).into_drawing_area();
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
    let name = path
        .file_name()
        .map_or_else(Default::default, |n| n.to_string_lossy());
    let tmp = path.with_file_name(format!(".{name}.tmp"));
    std::fs::write(&tmp, bytes)
        .and_then(|()| std::fs::rename(&tmp, path))
        .map_err(|source| PlotError::Write {
            path: path.to_path_buf(),
            source,
        })
}

/// Registers DejaVu Sans as [`FONT`], once per process.
fn load_font() -> Result<(), PlotError> {
    static LOADED: OnceLock<Result<(), String>> = OnceLock::new();
    LOADED
        .get_or_init(|| register_font_file(Path::new(FONT_PATH)))
        .clone()
        .map_err(|reason| PlotError::Font {
            path: FONT_PATH.into(),
            reason,
        })
}

/// Reads and registers a font file as [`FONT`], or says why it cannot.
/// plotters keeps fonts as `'static` bytes, hence the leak.
fn register_font_file(path: &Path) -> Result<(), String> {
    let bytes = std::fs::read(path).map_err(|e| e.to_string())?;
    plotters::style::register_font(FONT, FontStyle::Normal, Box::leak(bytes.into_boxed_slice()))
        .map_err(|_| "not a font file plotters can read".to_owned())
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
    fn csv_fields_follow_rfc_4180() {
        let text = "a,b\r\n\"x, y\",\"say \"\"hi\"\"\"\n\n\"two\nlines\",\n3,";
        let records = csv_records(text).expect("valid");
        assert_eq!(
            records,
            [
                (1, vec!["a".to_owned(), "b".to_owned()]),
                (2, vec!["x, y".to_owned(), "say \"hi\"".to_owned()]),
                (4, vec!["two\nlines".to_owned(), String::new()]),
                (6, vec!["3".to_owned(), String::new()]),
            ]
        );
        assert_eq!(csv_records("a,\"b\n").unwrap_err().0, 1);
        assert_eq!(csv_records("a\nb\"c\n").unwrap_err().0, 2);
        assert_eq!(csv_records("\"a\"b\n").unwrap_err().0, 1);
    }

    #[test]
    fn a_missing_or_bad_font_is_named() {
        let missing = Path::new("/no/such/folder/DejaVuSans.ttf");
        let reason = register_font_file(missing).unwrap_err();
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
        let reason = register_font_file(&dir.0.join("font.ttf")).unwrap_err();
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
