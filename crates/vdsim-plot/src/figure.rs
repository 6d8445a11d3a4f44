//! [`Figure`]: stacked panels of line and point series sharing one x axis,
//! rendered to PNG or SVG with plotters and the embedded font.

use crate::font::{FONT, ensure_font};
use crate::{Format, PlotError, Size};
use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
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

/// Finite min and max of `values`, or None.
fn range(values: impl Iterator<Item = f64>) -> Option<(f64, f64)> {
    values.filter(|v| v.is_finite()).fold(None, |acc, v| match acc {
        None => Some((v, v)),
        Some((lo, hi)) => Some((lo.min(v), hi.max(v))),
    })
}

/// The largest magnitude an axis shows: data beyond it are drawn clipped, so
/// that the axis's span and its tick computation stay finite.
const AXIS_LIMIT: f64 = 1e300;

/// Pads a data range for display: 5% each side, and a sensible span for
/// constant data (or data spanning less than 1e-12 of their magnitude, or
/// less than 1e-200 at all). The range is clipped to +-[`AXIS_LIMIT`] first.
fn padded((lo, hi): (f64, f64)) -> (f64, f64) {
    let (lo, hi) = (lo.clamp(-AXIS_LIMIT, AXIS_LIMIT), hi.clamp(-AXIS_LIMIT, AXIS_LIMIT));
    let span = hi - lo;
    let tiny = span <= 1e-12 * lo.abs().max(hi.abs()) || span <= 1e-200;
    let span = if tiny { lo.abs().max(1.0) * 0.2 } else { span };
    let (lo, hi) = if tiny { (lo - span / 2.0, hi + span / 2.0) } else { (lo, hi) };
    (lo - 0.05 * span, hi + 0.05 * span)
}

/// Reduces a long series to at most about `2 * buckets` points, keeping each
/// bucket's first, min and max (so peaks survive).
pub(crate) fn decimate(x: &[f64], y: &[f64], buckets: usize) -> Vec<(f64, f64)> {
    let n = x.len().min(y.len());
    if n <= 4 * buckets {
        return x.iter().zip(y).map(|(&a, &b)| (a, b)).collect();
    }
    let per = n.div_ceil(buckets);
    let mut out = Vec::with_capacity(3 * buckets + 1);
    for start in (0..n).step_by(per) {
        let end = (start + per).min(n);
        let (mut imin, mut imax) = (start, start);
        for i in start..end {
            if y[i] < y[imin] {
                imin = i;
            }
            if y[i] > y[imax] {
                imax = i;
            }
        }
        let mut idx = [start, imin, imax];
        idx.sort_unstable();
        for i in idx {
            if out.last() != Some(&(x[i], y[i])) {
                out.push((x[i], y[i]));
            }
        }
    }
    out.push((x[n - 1], y[n - 1]));
    out
}

/// A legend corner that covers no data point of the panel, given the legend's
/// size as fractions `(fw, fh)` of the plot's width and height; None if every
/// corner covers some.
fn free_corner(series: &[Series], xr: (f64, f64), yr: (f64, f64), (fw, fh): (f64, f64)) -> Option<SeriesLabelPosition> {
    let w = fw * (xr.1 - xr.0);
    let h = fh * (yr.1 - yr.0);
    let corners = [
        (SeriesLabelPosition::UpperRight, xr.1 - w, xr.1, yr.1 - h, yr.1),
        (SeriesLabelPosition::UpperLeft, xr.0, xr.0 + w, yr.1 - h, yr.1),
        (SeriesLabelPosition::LowerRight, xr.1 - w, xr.1, yr.0, yr.0 + h),
        (SeriesLabelPosition::LowerLeft, xr.0, xr.0 + w, yr.0, yr.0 + h),
    ];
    corners.into_iter().find_map(|(pos, x0, x1, y0, y1)| {
        let covered =
            series.iter().any(|s| s.x.iter().zip(&s.y).any(|(&x, &y)| x >= x0 && x <= x1 && y >= y0 && y <= y1));
        (!covered).then_some(pos)
    })
}

/// A tick label: as few decimals as the axis span needs, no `-0`, no
/// trailing zeros; exponent form for very large or small values.
pub(crate) fn tick(v: f64, span: f64) -> String {
    let v = if v.abs() < 1e-9 * span.abs() { 0.0 } else { v };
    let mag = v.abs().max(span.abs());
    if mag != 0.0 && !(1e-3..1e6).contains(&mag) {
        return format!("{v:.2e}");
    }
    let decimals = if span > 0.0 { (2.0 - span.log10().floor()).clamp(0.0, 9.0) as usize } else { 2 };
    let text = format!("{v:.decimals$}");
    let text = if text.contains('.') { text.trim_end_matches('0').trim_end_matches('.').to_string() } else { text };
    if text == "-0" { "0".into() } else { text }
}

fn draw_err<E: std::error::Error + Send + Sync>(e: DrawingAreaErrorKind<E>) -> PlotError {
    PlotError::Draw(e.to_string())
}

/// A panel's axis ranges and where its legend goes.
struct Axes {
    xr: (f64, f64),
    yr: (f64, f64),
    /// Whether the panel has a legend (more than one labelled series).
    labelled: bool,
    corner: SeriesLabelPosition,
}

/// The axis ranges of `panel` drawn on an area of `(area_w, area_h)` pixels:
/// the data padded (equal scales if asked), and the legend in a corner free
/// of data, or, if there is none, the y range grown at the top to make room.
fn axes(panel: &Panel, (area_w, area_h): (u32, u32), scale: f64) -> Axes {
    let xr = range(panel.series.iter().flat_map(|s| s.x.iter().copied())).unwrap_or((0.0, 1.0));
    let yr = range(panel.series.iter().flat_map(|s| s.y.iter().copied())).unwrap_or((0.0, 1.0));
    // Series with an empty label stay out of the legend (arrows of a vector
    // field); a legend appears when more than one series has a label.
    let labelled = panel.series.iter().filter(|s| !s.label.is_empty()).count() > 1;
    let (mut xr, mut yr) = (padded(xr), padded(yr));
    if panel.equal_axes {
        let per_px = ((xr.1 - xr.0) / area_w as f64).max((yr.1 - yr.0) / area_h as f64);
        let (cx, cy) = ((xr.0 + xr.1) / 2.0, (yr.0 + yr.1) / 2.0);
        xr = (cx - per_px * area_w as f64 / 2.0, cx + per_px * area_w as f64 / 2.0);
        yr = (cy - per_px * area_h as f64 / 2.0, cy + per_px * area_h as f64 / 2.0);
    }
    if panel.series.is_empty() {
        (xr, yr) = ((0.0, 1.0), (0.0, 1.0));
    }
    let longest = panel.series.iter().map(|s| s.label.chars().count()).max().unwrap_or(0);
    let rows = panel.series.iter().filter(|s| !s.label.is_empty()).count();
    let legend_px = ((longest as f64 * 9.5 + 60.0) * scale, (rows as f64 * 21.0 + 24.0) * scale);
    let plot_px = ((area_w as f64 - 110.0 * scale).max(1.0), (area_h as f64 - 70.0 * scale).max(1.0));
    let fractions = ((legend_px.0 / plot_px.0).min(0.9), (legend_px.1 / plot_px.1).min(0.9));
    let free = if labelled { free_corner(&panel.series, xr, yr, fractions) } else { None };
    if labelled && free.is_none() && !panel.equal_axes {
        yr.1 += fractions.1 / (1.0 - fractions.1) * (yr.1 - yr.0);
    }
    // Whatever the data, an axis is a finite, non-empty interval.
    let sane = |(lo, hi): (f64, f64)| if lo.is_finite() && hi.is_finite() && lo < hi { (lo, hi) } else { (0.0, 1.0) };
    Axes { xr: sane(xr), yr: sane(yr), labelled, corner: free.unwrap_or(SeriesLabelPosition::UpperRight) }
}

type Chart<'a, DB> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// The finite points of `points`, without those that land on the pixel of
/// the point before them: they add nothing, and zero-length segments upset
/// thick-line drawing. Points far outside the axes (beyond ten spans) are
/// pulled in to that distance, where they are off the chart all the same,
/// so that their pixel coordinates stay within an integer's range.
fn on_distinct_pixels<'a, DB: DrawingBackend + 'a>(chart: &Chart<'a, DB>, points: Vec<(f64, f64)>) -> Vec<(f64, f64)> {
    let near = |v: f64, r: std::ops::Range<f64>| {
        let span = r.end - r.start;
        v.clamp(r.start - 10.0 * span, r.end + 10.0 * span)
    };
    let (xr, yr) = (chart.x_range(), chart.y_range());
    let mut last_px = None;
    points
        .into_iter()
        .filter(|p| p.0.is_finite() && p.1.is_finite())
        .map(|(x, y)| (near(x, xr.clone()), near(y, yr.clone())))
        .filter(|p| {
            let at = chart.backend_coord(p);
            let keep = last_px != Some(at);
            last_px = Some(at);
            keep
        })
        .collect()
}

/// Draws one series on `chart` (with its legend entry if `labelled`): lines
/// reduced to a min/max envelope per pixel column of `width`, points that land
/// on the pixel before them dropped.
fn draw_series<'a, DB: DrawingBackend + 'a>(
    chart: &mut Chart<'a, DB>,
    s: &Series,
    (labelled, segments): (bool, bool),
    scale: f64,
    width: usize,
) -> Result<(), PlotError>
where
    DB::ErrorType: 'static,
{
    let px = |v: f64| (v * scale).round() as u32;
    let color = RGBColor(s.color.0, s.color.1, s.color.2);
    let style = color.stroke_width(px(2.0).max(1));
    let points: Vec<(f64, f64)> = match s.stroke {
        Stroke::Points => s.x.iter().zip(&s.y).map(|(&a, &b)| (a, b)).collect(),
        _ => decimate(&s.x, &s.y, width),
    };
    let points = on_distinct_pixels(chart, points);
    let drawn = match s.stroke {
        // A bitmap polyline is filled as one mitred polygon, whose joins spike
        // far out at sharp corners (a step); separate segments have no joins.
        Stroke::Solid if segments => {
            chart.draw_series(points.windows(2).map(|w| PathElement::new(vec![w[0], w[1]], style))).map_err(draw_err)?
        }
        Stroke::Solid => chart.draw_series(LineSeries::new(points, style)).map_err(draw_err)?,
        Stroke::Dashed => {
            chart.draw_series(DashedLineSeries::new(points, px(10.0), px(7.0), style)).map_err(draw_err)?
        }
        Stroke::Points => {
            chart.draw_series(points.into_iter().map(|p| Circle::new(p, px(3.0), color.filled()))).map_err(draw_err)?
        }
    };
    if labelled && !s.label.is_empty() {
        let l = px(24.0) as i32;
        // One element type for every kind: two line segments and a dot, the
        // parts a kind does not use drawn transparent.
        let clear = ShapeStyle::from(&TRANSPARENT);
        let (seg, gap, dot) = match s.stroke {
            Stroke::Solid => (style, 0, clear),
            Stroke::Dashed => (style, l / 3, clear),
            Stroke::Points => (clear, 0, color.filled()),
        };
        let dot_px = px(4.0);
        drawn.label(s.label.clone()).legend(move |(x, y)| {
            EmptyElement::at((x, y))
                + PathElement::new(vec![(0, 0), ((l - gap) / 2, 0)], seg)
                + PathElement::new(vec![((l + gap) / 2, 0), (l, 0)], seg)
                + Circle::new((l / 2, 0), dot_px, dot)
        });
    }
    Ok(())
}

fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    panel: &Panel,
    figure_x_label: &str,
    scale: f64,
    segments: bool,
) -> Result<(), PlotError>
where
    DB::ErrorType: 'static,
{
    let Axes { xr, yr, labelled, corner } = axes(panel, area.dim_in_pixel(), scale);
    let px = |v: f64| (v * scale).round() as u32;
    let x_label = if panel.x_label.is_empty() { figure_x_label } else { &panel.x_label };
    let mut chart = ChartBuilder::on(area)
        .margin(px(12.0))
        .x_label_area_size(px(48.0))
        .y_label_area_size(px(90.0))
        .build_cartesian_2d(xr.0..xr.1, yr.0..yr.1)
        .map_err(draw_err)?;
    chart
        .configure_mesh()
        .x_desc(x_label)
        .y_desc(panel.y_label.as_str())
        .label_style((FONT, px(16.0)))
        .axis_desc_style((FONT, px(19.0)))
        .light_line_style(RGBColor(235, 235, 235))
        .bold_line_style(RGBColor(205, 205, 205))
        .x_labels(10)
        .y_labels(8)
        .x_label_formatter(&|v| tick(*v, xr.1 - xr.0))
        .y_label_formatter(&|v| tick(*v, yr.1 - yr.0))
        .draw()
        .map_err(draw_err)?;
    let width = area.dim_in_pixel().0 as usize;
    for s in &panel.series {
        draw_series(&mut chart, s, (labelled, segments), scale, width)?;
    }
    if labelled {
        chart
            .configure_series_labels()
            .position(corner)
            .background_style(WHITE.mix(0.85))
            .border_style(RGBColor(160, 160, 160))
            .label_font((FONT, px(16.0)))
            .margin(px(10.0))
            .draw()
            .map_err(draw_err)?;
    }
    Ok(())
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
    let body = root.titled(&figure.title, (FONT, (26.0 * scale).round() as u32)).map_err(draw_err)?;
    let n = figure.panels.len().max(1);
    for (area, panel) in body.split_evenly((n, 1)).iter().zip(&figure.panels) {
        draw_panel(area, panel, &figure.x_label, scale, segments)?;
    }
    root.present().map_err(draw_err)?;
    Ok(())
}

impl Figure {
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
                Ok(text.into_bytes())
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
mod tests {
    use super::*;

    #[test]
    fn decimation_keeps_extremes_and_ends() {
        let x: Vec<f64> = (0..100_000).map(|i| i as f64).collect();
        let mut y = vec![0.0; 100_000];
        y[51_234] = 5.0;
        y[77_777] = -3.0;
        let d = decimate(&x, &y, 500);
        assert!(d.len() < 2000);
        assert!(d.contains(&(51_234.0, 5.0)) && d.contains(&(77_777.0, -3.0)));
        assert_eq!(d.first(), Some(&(0.0, 0.0)));
        assert_eq!(d.last(), Some(&(99_999.0, 0.0)));
    }

    #[test]
    fn tick_labels_are_short() {
        assert_eq!(tick(4000.0, 8000.0), "4000");
        assert_eq!(tick(-0.0000000001, 0.3), "0");
        assert_eq!(tick(0.15, 0.3), "0.15");
        assert_eq!(tick(0.05, 0.2), "0.05");
        assert_eq!(tick(2.5, 3.0), "2.5");
        assert_eq!(tick(1.5e7, 2e7), "1.50e7");
    }

    #[test]
    fn ranges_wider_than_f64_or_narrower_than_its_resolution_stay_finite() {
        // Before: +-1e308 gave an infinite span, and the tick computation hung.
        let (lo, hi) = padded((-1e308, 1e308));
        assert!(lo.is_finite() && hi.is_finite() && lo < hi, "{lo} {hi}");
        let (lo, hi) = padded((0.0, 1e-310));
        assert!(hi - lo > 0.1, "{lo} {hi}");
        let (lo, hi) = padded((f64::MAX, f64::MAX));
        assert!(lo.is_finite() && hi.is_finite() && lo < hi, "{lo} {hi}");
    }

    #[test]
    fn constant_data_gets_a_visible_range() {
        let (lo, hi) = padded((4846.5, 4846.5));
        assert!(lo < 4846.5 && hi > 4846.5);
        let (lo, hi) = padded((0.0, 0.0));
        assert!(lo < 0.0 && hi > 0.0);
    }
}

#[cfg(test)]
mod render_tests {
    use super::*;

    fn figure() -> Figure {
        let x: Vec<f64> = (0..500).map(|i| i as f64 * 0.01).collect();
        let y: Vec<f64> = x.iter().map(|t| t.sin()).collect();
        Figure {
            title: "A title".into(),
            x_label: "t [s]".into(),
            panels: vec![Panel {
                y_label: "r [rad/s]".into(),
                series: vec![
                    Series {
                        label: "one".into(),
                        x: x.clone(),
                        y: y.clone(),
                        color: (0, 0, 255),
                        stroke: Stroke::Solid,
                    },
                    Series { label: "two".into(), x, y, color: (255, 0, 0), stroke: Stroke::Dashed },
                ],
                ..Panel::default()
            }],
        }
    }

    #[test]
    fn extreme_data_render_in_finite_time() {
        // Before: data spanning more than f64::MAX hung the tick computation.
        for (lo, hi) in [(-1e308, 1e308), (-f64::MAX, f64::MAX), (0.0, 5e-324), (1e-300, 2e-300)] {
            let mut f = figure();
            f.panels[0].series[0].y = vec![lo, hi, lo, f64::NAN, f64::INFINITY];
            f.panels[0].series[0].x = vec![0.0, 1.0, 2.0, 3.0, 4.0];
            f.panels[0].series[1].x = vec![lo, hi];
            f.panels[0].series[1].y = vec![0.0, 1.0];
            assert!(f.render(Format::Png, Size { width: 320, height: 240 }).is_ok(), "{lo} {hi}");
            assert!(f.render(Format::Svg, Size { width: 320, height: 240 }).is_ok(), "{lo} {hi}");
        }
    }

    #[test]
    fn png_has_the_requested_size() {
        let bytes = figure().render(Format::Png, Size { width: 640, height: 480 }).unwrap();
        assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
        assert_eq!(&bytes[12..16], b"IHDR");
        let w = u32::from_be_bytes(bytes[16..20].try_into().unwrap());
        let h = u32::from_be_bytes(bytes[20..24].try_into().unwrap());
        assert_eq!((w, h), (640, 480));
    }

    #[test]
    fn svg_keeps_title_labels_and_legend_as_text() {
        let svg = String::from_utf8(figure().render(Format::Svg, Size::default()).unwrap()).unwrap();
        assert!(svg.contains("width=\"1200\"") && svg.contains("height=\"800\""));
        // plotters writes each text element's content on a line of its own.
        for text in ["A title", "t [s]", "r [rad/s]", "one", "two"] {
            assert!(svg.lines().any(|l| l.trim() == text), "SVG lacks the text {text}");
        }
    }

    #[test]
    fn the_legend_avoids_the_data() {
        // A sine fills the middle; some corner is free.
        let f = figure();
        let p = &f.panels[0];
        let corner = free_corner(&p.series, (0.0, 5.0), (-1.1, 1.1), (0.2, 0.15));
        assert!(corner.is_some());
        // A line across the whole top leaves only the bottom corners.
        let flat = vec![Series {
            label: "flat".into(),
            x: vec![0.0, 5.0],
            y: vec![1.0, 1.0],
            color: (0, 0, 0),
            stroke: Stroke::Solid,
        }];
        let corner = free_corner(&flat, (0.0, 5.0), (-1.1, 1.1), (0.2, 0.15));
        assert!(matches!(corner, Some(SeriesLabelPosition::LowerRight)));
    }
}
