//! The canvas every plot and strip is drawn on: an SVG of a given size with a white background,
//! rendered to a string and written through a temporary file and a rename; text in the DejaVu Sans
//! font shipped in `assets/fonts` (no system font needed); one legend style and one palette.
use std::path::Path;

use plotters::coord::{CoordTranslate, Shift};
use plotters::prelude::*;

use crate::experiments::error::ExperimentError;

static FONT: &[u8] = include_bytes!("../../../assets/fonts/DejaVuSans.ttf");

/// The lines' colours, in order (matplotlib's first six).
pub const PALETTE: [RGBColor; 6] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
    RGBColor(255, 127, 14),
    RGBColor(140, 86, 75),
];

/// The drawing area of a canvas.
pub type Area<'a> = DrawingArea<SVGBackend<'a>, Shift>;

/// What plotters said when a drawing step failed (the file is then not written).
#[derive(Debug)]
pub struct DrawError(String);

impl<E: std::error::Error + Send + Sync> From<DrawingAreaErrorKind<E>> for DrawError {
    fn from(e: DrawingAreaErrorKind<E>) -> Self {
        Self(e.to_string())
    }
}

/// Registers the shipped font as `sans-serif` (once).
fn register_font() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, FONT);
    });
}

/// Draws `body` on a white canvas of `size` [px] and writes it to `path`; nothing is written when
/// a step fails (the error names the file).
pub fn render(
    path: &Path,
    size: (u32, u32),
    body: impl FnOnce(&Area) -> Result<(), DrawError>,
) -> Result<(), ExperimentError> {
    register_font();
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
        let drawn = root.fill(&WHITE).map_err(DrawError::from).and_then(|_| body(&root)).and_then(|_| {
            root.present()?;
            Ok(())
        });
        drawn.map_err(|DrawError(message)| ExperimentError::Draw { path: path.to_path_buf(), message })?;
    }
    crate::experiments::error::write_text(path, &svg)
}

/// The legend of the series labelled on `chart`, in the plots' one style.
pub fn legend<'a, 'b: 'a, CT: CoordTranslate>(
    chart: &mut ChartContext<'a, SVGBackend<'b>, CT>,
) -> Result<(), DrawError> {
    chart
        .configure_series_labels()
        .label_font(("sans-serif", 12))
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()?;
    Ok(())
}
