//! [`Figure`]: stacked panels of line and point series sharing one x axis,
//! rendered to PNG or SVG with plotters and the embedded font.

use crate::font::{FONT, ensure_font};
use crate::{Format, PlotError, Size};
use plotters::coord::Shift;
use plotters::prelude::*;

/// How a series is drawn.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stroke {
    /// A solid line.
    Solid,
    /// A dashed line (so that a line drawn over an identical one stays visible).
    Dashed,
    /// Unconnected points.
    Points,
    /// A solid line with an arrowhead at its last point (a direction).
    Arrow,
}

/// One line of a panel: points (x, y) in the panel's units, a colour and a
/// legend label.
#[derive(Clone, Debug)]
pub struct Series {
    /// Legend text.
    pub label: String,
    /// x values (same unit for the whole figure).
    pub x: Vec<f64>,
    /// y values (the panel's unit).
    pub y: Vec<f64>,
    /// Colour, RGB.
    pub color: (u8, u8, u8),
    /// Line or points.
    pub stroke: Stroke,
}

/// Buckets a series built from a history keeps ([`Series::reduced`]): each
/// keeps its first, smallest and largest point, so peaks survive and a
/// figure of any width (up to this many pixel columns) looks the same.
pub const SERIES_BUCKETS: usize = 4000;

impl Series {
    /// The series of the points (x_i, y_i) of a long record, reduced to at
    /// most about 3 [`SERIES_BUCKETS`] + 1 points (each bucket's first,
    /// smallest and largest point)
    /// as it is built: a figure of a 2e7-step run holds a few thousand
    /// points per line, not a copy of every column.
    pub fn reduced(label: impl Into<String>, x: &[f64], y: &[f64], color: (u8, u8, u8), stroke: Stroke) -> Series {
        let (x, y) = decimate(x, y, SERIES_BUCKETS).into_iter().unzip();
        Series { label: label.into(), x, y, color, stroke }
    }
}

/// One chart: several series against the figure's x axis, with a y label that
/// carries the unit (`r [rad/s]`).
#[derive(Clone, Debug, Default)]
pub struct Panel {
    /// y axis label with unit.
    pub y_label: String,
    /// x axis label with unit; the figure's if empty.
    pub x_label: String,
    /// The series, drawn in order.
    pub series: Vec<Series>,
    /// Equal scales on both axes (a path N against E).
    pub equal_axes: bool,
    /// A logarithmic x axis (the x values must be positive; others are not
    /// drawn), with a tick at each decade labelled as a plain number.
    pub x_log: bool,
    /// The x range shown, instead of the data's (padded) range.
    pub x_range: Option<(f64, f64)>,
    /// The y range shown, instead of the data's (padded) range.
    pub y_range: Option<(f64, f64)>,
    /// Text drawn at points of the panel (speeds along a root locus).
    pub notes: Vec<Note>,
    /// No legend in this panel (another panel of the figure carries it).
    pub hide_legend: bool,
    /// Named x ticks (position, label) instead of numbers: categories.
    pub x_ticks: Vec<(f64, String)>,
}

/// A text at a point of a panel, in the panel's units.
#[derive(Clone, Debug)]
pub struct Note {
    /// Where, x in the figure's unit.
    pub x: f64,
    /// Where, y in the panel's unit.
    pub y: f64,
    /// What.
    pub text: String,
    /// Colour, RGB.
    pub color: (u8, u8, u8),
}

/// A figure: a title and one or more panels stacked top to bottom.
#[derive(Clone, Debug, Default)]
pub struct Figure {
    /// Title at the top.
    pub title: String,
    /// x axis label with unit, for every panel that does not set its own.
    pub x_label: String,
    /// Panels, top to bottom.
    pub panels: Vec<Panel>,
}

mod axes;
mod panel;
mod ticks;

pub(crate) use axes::decimate;
use panel::draw_panel;
pub(crate) use ticks::{linear_ticks, tick};

fn draw_err<E: std::error::Error + Send + Sync>(e: DrawingAreaErrorKind<E>) -> PlotError {
    PlotError::Draw(e.to_string())
}

/// Draws `figure` on `root`.
fn draw<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    figure: &Figure,
    scale: f64,
    segments: bool,
) -> Result<(), PlotError>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE).map_err(draw_err)?;
    // The title's font shrinks (to 60% at least) until the title fits the width.
    let width = root.dim_in_pixel().0 as f64;
    let mut size = 26.0 * scale;
    while size > 15.6 * scale {
        let style = TextStyle::from((FONT, size.round()).into_font());
        let (w, _) = root.estimate_text_size(&figure.title, &style).map_err(draw_err)?;
        if (w as f64) < 0.97 * width {
            break;
        }
        size *= 0.94;
    }
    let body = root.titled(&figure.title, (FONT, size.round() as u32)).map_err(draw_err)?;
    let n = figure.panels.len().max(1);
    for (i, (area, panel)) in body.split_evenly((n, 1)).iter().zip(&figure.panels).enumerate() {
        // Panels that share the figure's x axis name it once, under the last.
        let x_label = if i + 1 == figure.panels.len() { figure.x_label.as_str() } else { "" };
        draw_panel(area, panel, x_label, scale, segments)?;
    }
    root.present().map_err(draw_err)?;
    Ok(())
}

impl Figure {
    /// Keeps one legend: where every panel's legend would list the same
    /// labels (the wheels, the runs), only the first panel draws it.
    pub fn one_legend(&mut self) {
        let labels = |p: &Panel| -> Vec<String> {
            p.series.iter().filter(|s| !s.label.is_empty()).map(|s| s.label.clone()).collect()
        };
        let Some(first) = self.panels.first().map(labels) else { return };
        if self.panels.len() > 1 && self.panels.iter().all(|p| labels(p) == first) {
            for p in self.panels.iter_mut().skip(1) {
                p.hide_legend = true;
            }
        }
    }

    /// Renders the figure to the bytes of a PNG or SVG file of `size` pixels.
    /// Text and line widths scale with the figure (relative to 1200x800).
    pub fn render(&self, format: Format, size: Size) -> Result<Vec<u8>, PlotError> {
        ensure_font()?;
        let scale = (size.width as f64 / 1200.0).min(size.height as f64 / 800.0).max(0.25);
        let dims = (size.width, size.height);
        match format {
            Format::Svg => {
                let mut text = String::new();
                draw(SVGBackend::with_string(&mut text, dims).into_drawing_area(), self, scale, false)?;
                Ok(crate::font::embed_in_svg(text).into_bytes())
            }
            Format::Png => {
                let mut rgb = vec![0u8; size.width as usize * size.height as usize * 3];
                draw(BitMapBackend::with_buffer(&mut rgb, dims).into_drawing_area(), self, scale, true)?;
                encode_png(&rgb, size)
            }
        }
    }
}

fn encode_png(rgb: &[u8], size: Size) -> Result<Vec<u8>, PlotError> {
    let mut out = Vec::new();
    {
        let mut encoder = png::Encoder::new(&mut out, size.width, size.height);
        encoder.set_color(png::ColorType::Rgb);
        encoder.set_depth(png::BitDepth::Eight);
        encoder.set_compression(png::Compression::Fast);
        let mut writer = encoder.write_header().map_err(|e| PlotError::Encode(e.to_string()))?;
        writer.write_image_data(rgb).map_err(|e| PlotError::Encode(e.to_string()))?;
    }
    Ok(out)
}

#[cfg(test)]
mod tests;
