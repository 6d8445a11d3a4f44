//! [`Figure`]: stacked panels of line and point series sharing one x axis,
//! rendered to PNG or SVG with plotters and the embedded font.

use crate::font::{FONT, ensure_font};
use crate::{Format, PlotError, Size};
use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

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
    /// The corner of the plot the legend takes, or None: the legend goes to
    /// the right of the plot, outside it, because every corner covers data.
    corner: Option<SeriesLabelPosition>,
}

/// Legend size in pixels: the longest label's width estimate and a row per
/// labelled series.
fn legend_px(panel: &Panel, scale: f64) -> (f64, f64) {
    let labels = panel.series.iter().filter(|s| !s.label.is_empty());
    let longest = labels.clone().map(|s| s.label.chars().count()).max().unwrap_or(0);
    let rows = labels.count();
    ((longest as f64 * 9.0 + 60.0) * scale, (rows as f64 * 21.0 + 24.0) * scale)
}

/// The axis ranges of `panel` drawn on an area of `(area_w, area_h)` pixels:
/// the data padded (or the panel's fixed ranges; equal scales if asked), and
/// the legend in a corner free of data, or, if there is none, outside the
/// plot: a legend never changes the data's axis range.
fn axes(panel: &Panel, (area_w, area_h): (u32, u32), scale: f64) -> Axes {
    let xr = range(panel.series.iter().flat_map(|s| s.x.iter().copied())).unwrap_or((0.0, 1.0));
    let yr = range(panel.series.iter().flat_map(|s| s.y.iter().copied())).unwrap_or((0.0, 1.0));
    // Series with an empty label stay out of the legend (arrows of a vector
    // field); a legend appears when more than one series has a label.
    let labelled = !panel.hide_legend && panel.series.iter().filter(|s| !s.label.is_empty()).count() > 1;
    let (mut xr, mut yr) = (padded(xr), padded(yr));
    if panel.x_log {
        // Whole decades' padding is too much; 3% of the span in log units.
        let data = range(panel.series.iter().flat_map(|s| s.x.iter().copied())).unwrap_or((0.0, 1.0));
        let span = (data.1 - data.0).max(1e-3);
        xr = (data.0 - 0.03 * span, data.1 + 0.03 * span);
    }
    xr = panel.x_range.unwrap_or(xr);
    yr = panel.y_range.unwrap_or(yr);
    if panel.equal_axes {
        // The plot's own pixels: the area less the label areas and margins
        // that draw_panel gives them.
        let (w, h) = ((area_w as f64 - 114.0 * scale).max(1.0), (area_h as f64 - 72.0 * scale).max(1.0));
        let per_px = ((xr.1 - xr.0) / w).max((yr.1 - yr.0) / h);
        let (cx, cy) = ((xr.0 + xr.1) / 2.0, (yr.0 + yr.1) / 2.0);
        xr = (cx - per_px * w / 2.0, cx + per_px * w / 2.0);
        yr = (cy - per_px * h / 2.0, cy + per_px * h / 2.0);
    }
    if panel.series.is_empty() {
        (xr, yr) = ((0.0, 1.0), (0.0, 1.0));
    }
    let legend = legend_px(panel, scale);
    let plot_px = ((area_w as f64 - 110.0 * scale).max(1.0), (area_h as f64 - 70.0 * scale).max(1.0));
    let fractions = ((legend.0 / plot_px.0).min(0.9), (legend.1 / plot_px.1).min(0.9));
    let corner = if labelled { free_corner(&panel.series, xr, yr, fractions) } else { None };
    // Whatever the data, an axis is a finite, non-empty interval.
    let sane = |(lo, hi): (f64, f64)| if lo.is_finite() && hi.is_finite() && lo < hi { (lo, hi) } else { (0.0, 1.0) };
    Axes { xr: sane(xr), yr: sane(yr), labelled, corner }
}

/// Tick positions of an axis over `(lo, hi)` with about `target` labelled
/// ticks: multiples of 1, 2, 2.5 or 5 times a power of ten (labelled), and
/// the fifths or quarters between them (grid lines only).
pub(crate) fn linear_ticks((lo, hi): (f64, f64), target: usize) -> (Vec<f64>, Vec<f64>) {
    let span = hi - lo;
    if !(span > 0.0 && span.is_finite()) {
        return (vec![lo], vec![]);
    }
    let raw = span / target.max(1) as f64;
    let mag = 10f64.powf(raw.log10().floor());
    let (m, parts) = [(1.0, 5.0), (2.0, 4.0), (2.5, 5.0), (5.0, 5.0), (10.0, 5.0)]
        .into_iter()
        .find(|&(m, _)| m * mag >= raw * (1.0 - 1e-9))
        .unwrap_or((10.0, 5.0));
    let step = m * mag;
    let at = |step: f64| -> Vec<f64> {
        let (first, last) = ((lo / step).ceil() as i64, (hi / step).floor() as i64);
        (first..=last.max(first - 1)).map(|k| k as f64 * step).collect()
    };
    let major = at(step);
    let minor = at(step / parts);
    (major, minor)
}

/// [`linear_ticks`] with at least three labelled ticks where a finer step
/// gives them (a narrow panel's target may leave one).
fn enough_ticks(r: (f64, f64), target: usize) -> (Vec<f64>, Vec<f64>) {
    let mut target = target.max(2);
    let mut ticks = linear_ticks(r, target);
    for _ in 0..4 {
        if ticks.0.len() >= 3 {
            break;
        }
        target *= 2;
        ticks = linear_ticks(r, target);
    }
    ticks
}

/// Tick positions of a log10 axis over `(lo, hi)` (in log10 units): each
/// decade (and 2 and 5 times it when the axis spans less than two decades)
/// labelled, 2 to 9 times each decade as grid lines.
pub(crate) fn log_ticks((lo, hi): (f64, f64)) -> (Vec<f64>, Vec<f64>) {
    let (first, last) = (lo.floor() as i64, hi.ceil() as i64);
    let few = hi - lo < 2.0;
    let (mut major, mut minor) = (Vec::new(), Vec::new());
    for k in first..=last {
        for j in 1..10 {
            let v = k as f64 + (j as f64).log10();
            if v < lo || v > hi {
                continue;
            }
            if j == 1 || (few && (j == 2 || j == 5)) { major.push(v) } else { minor.push(v) }
        }
    }
    (major, minor)
}

/// The label of a log10-axis tick at `v` (log10 units): the number 10^v
/// (`0.1`, `2`, `1000`, `1e-5`).
pub(crate) fn log_tick(v: f64) -> String {
    let x = 10f64.powf(v);
    let rounded = format!("{x:.3e}").parse::<f64>().unwrap_or(x);
    if (1e-3..1e5).contains(&rounded) { format!("{rounded}") } else { format!("{rounded:e}") }
}

/// A linear f64 axis with the ticks this module chose: labelled ticks and
/// grid lines at `major`, light grid lines at `minor`.
struct Ticked {
    inner: RangedCoordf64,
    major: Vec<f64>,
    minor: Vec<f64>,
}

impl Ticked {
    fn new((lo, hi): (f64, f64), (major, minor): (Vec<f64>, Vec<f64>)) -> Self {
        Ticked { inner: RangedCoordf64::from(lo..hi), major, minor }
    }
}

impl Ranged for Ticked {
    type ValueType = f64;
    type FormatOption = plotters::coord::ranged1d::DefaultFormatting;

    fn range(&self) -> std::ops::Range<f64> {
        self.inner.range()
    }

    fn map(&self, value: &f64, limit: (i32, i32)) -> i32 {
        self.inner.map(value, limit)
    }

    fn key_points<Hint: plotters::coord::ranged1d::KeyPointHint>(&self, hint: Hint) -> Vec<f64> {
        if hint.weight().allow_light_points() { self.minor.clone() } else { self.major.clone() }
    }

    fn axis_pixel_range(&self, limit: (i32, i32)) -> std::ops::Range<i32> {
        self.inner.axis_pixel_range(limit)
    }
}

type Coord = Ticked;
type Chart<'a, DB> = ChartContext<'a, DB, Cartesian2d<Coord, Coord>>;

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

/// The arrowhead at the end of `points` (data units), as a triangle in data
/// units: `len` pixels long, pointing along the last segment of at least a
/// pixel.
fn arrowhead<'a, DB: DrawingBackend + 'a>(
    chart: &Chart<'a, DB>,
    points: &[(f64, f64)],
    len: f64,
) -> Option<Vec<(f64, f64)>> {
    let tip = *points.last()?;
    let tip_px = chart.backend_coord(&tip);
    let from = points.iter().rev().skip(1).find(|p| chart.backend_coord(p) != tip_px)?;
    let from_px = chart.backend_coord(from);
    let (dx, dy) = ((tip_px.0 - from_px.0) as f64, (tip_px.1 - from_px.1) as f64);
    let norm = dx.hypot(dy);
    let (ux, uy) = (dx / norm, dy / norm);
    // Data units per pixel along each axis (y grows downwards in pixels).
    let (xr, yr) = (chart.x_range(), chart.y_range());
    let (w, h) = chart.plotting_area().dim_in_pixel();
    let (sx, sy) = ((xr.end - xr.start) / w.max(1) as f64, -(yr.end - yr.start) / h.max(1) as f64);
    let at = |along: f64, across: f64| {
        let (px, py) = (-ux * along - uy * across, -uy * along + ux * across);
        (tip.0 + px * sx, tip.1 + py * sy)
    };
    Some(vec![tip, at(len, 0.4 * len), at(0.7 * len, 0.0), at(len, -0.4 * len)])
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
    let head = if s.stroke == Stroke::Arrow { arrowhead(chart, &points, 11.0 * scale) } else { None };
    let drawn = match s.stroke {
        // A bitmap polyline is filled as one mitred polygon, whose joins spike
        // far out at sharp corners (a step); separate segments have no joins.
        Stroke::Solid | Stroke::Arrow if segments => {
            chart.draw_series(points.windows(2).map(|w| PathElement::new(vec![w[0], w[1]], style))).map_err(draw_err)?
        }
        Stroke::Solid | Stroke::Arrow => chart.draw_series(LineSeries::new(points, style)).map_err(draw_err)?,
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
            Stroke::Solid | Stroke::Arrow => (style, 0, clear),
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
    if let Some(head) = head {
        chart.draw_series(std::iter::once(Polygon::new(head, color.filled()))).map_err(draw_err)?;
    }
    Ok(())
}

/// Draws the legend of `series` outside the plot, in `area` (right of it):
/// a sample of each labelled series' stroke and its label, top down.
fn draw_outside_legend<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    series: &[Series],
    scale: f64,
) -> Result<(), PlotError>
where
    DB::ErrorType: 'static,
{
    let px = |v: f64| (v * scale).round() as i32;
    let font = (FONT, px(16.0) as u32).into_font().color(&BLACK);
    let (l, row, top) = (px(24.0), px(21.0), px(24.0));
    for (i, s) in series.iter().filter(|s| !s.label.is_empty()).enumerate() {
        let y = top + i as i32 * row;
        let color = RGBColor(s.color.0, s.color.1, s.color.2);
        let style = color.stroke_width(px(2.0).max(1) as u32);
        match s.stroke {
            Stroke::Points => {
                area.draw(&Circle::new((px(8.0) + l / 2, y), px(4.0), color.filled())).map_err(draw_err)?;
            }
            Stroke::Dashed => {
                let g = l / 3;
                area.draw(&PathElement::new(vec![(px(8.0), y), (px(8.0) + (l - g) / 2, y)], style))
                    .map_err(draw_err)?;
                area.draw(&PathElement::new(vec![(px(8.0) + (l + g) / 2, y), (px(8.0) + l, y)], style))
                    .map_err(draw_err)?;
            }
            Stroke::Solid | Stroke::Arrow => {
                area.draw(&PathElement::new(vec![(px(8.0), y), (px(8.0) + l, y)], style)).map_err(draw_err)?;
            }
        }
        let text = Text::new(s.label.clone(), (px(16.0) + l, y), font.clone().pos(Pos::new(HPos::Left, VPos::Center)));
        area.draw(&text).map_err(draw_err)?;
    }
    Ok(())
}

/// `panel` with its x values (series and notes) as log10 of themselves, for
/// a log axis; values that are not positive become NaN (not drawn).
fn log_x(panel: &Panel) -> Panel {
    let lg = |x: f64| if x > 0.0 { x.log10() } else { f64::NAN };
    let mut p = panel.clone();
    for s in &mut p.series {
        s.x.iter_mut().for_each(|x| *x = lg(*x));
    }
    for n in &mut p.notes {
        n.x = lg(n.x);
    }
    p.x_range = panel.x_range.map(|(a, b)| (lg(a), lg(b)));
    p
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
    let logged;
    let panel = if panel.x_log {
        logged = log_x(panel);
        &logged
    } else {
        panel
    };
    let Axes { mut xr, mut yr, labelled, corner } = axes(panel, area.dim_in_pixel(), scale);
    let outside = labelled && corner.is_none();
    let (plot_area, legend_area) = if outside {
        let (w, h) = area.dim_in_pixel();
        let legend_w = (legend_px(panel, scale).0 as u32 + (16.0 * scale) as u32).min(w / 2);
        let (a, b) = area.split_horizontally(w - legend_w);
        // The ranges again for the narrower plot (equal scales depend on it).
        let again = axes(panel, (w - legend_w, h), scale);
        (xr, yr) = (again.xr, again.yr);
        (a, Some(b))
    } else {
        (area.clone(), None)
    };
    let px = |v: f64| (v * scale).round() as u32;
    let x_label = if panel.x_label.is_empty() { figure_x_label } else { &panel.x_label };
    let (w, h) = plot_area.dim_in_pixel();
    // About one labelled x tick per 120 px and one y tick per 60 px.
    let x_target = ((w as f64 - 110.0 * scale) / (120.0 * scale)).clamp(2.0, 10.0) as usize;
    let y_target = ((h as f64 - 70.0 * scale) / (60.0 * scale)).clamp(2.0, 8.0) as usize;
    let (x_major, x_minor) = if !panel.x_ticks.is_empty() {
        (panel.x_ticks.iter().map(|t| t.0).collect(), Vec::new())
    } else if panel.x_log {
        log_ticks(xr)
    } else {
        enough_ticks(xr, x_target)
    };
    let (y_major, y_minor) = enough_ticks(yr, y_target);
    let x_coord = Ticked::new(xr, (x_major, x_minor));
    let y_coord = Ticked::new(yr, (y_major, y_minor));
    let mut chart = ChartBuilder::on(&plot_area)
        .margin(px(12.0))
        .x_label_area_size(px(48.0))
        .y_label_area_size(px(90.0))
        .build_cartesian_2d(x_coord, y_coord)
        .map_err(draw_err)?;
    let x_log = panel.x_log;
    let named = &panel.x_ticks;
    let x_format = move |v: &f64| match named.iter().find(|t| t.0 == *v) {
        Some((_, label)) => label.clone(),
        None if x_log => log_tick(*v),
        None => tick(*v, xr.1 - xr.0),
    };
    chart
        .configure_mesh()
        .x_desc(x_label)
        .y_desc(panel.y_label.as_str())
        .label_style((FONT, px(16.0)))
        .axis_desc_style((FONT, px(19.0)))
        .light_line_style(RGBColor(238, 238, 238))
        .bold_line_style(RGBColor(205, 205, 205))
        .x_label_formatter(&x_format)
        .y_label_formatter(&|v| tick(*v, yr.1 - yr.0))
        .draw()
        .map_err(draw_err)?;
    let width = plot_area.dim_in_pixel().0 as usize;
    let inside = labelled && !outside;
    for s in &panel.series {
        draw_series(&mut chart, s, (inside, segments), scale, width)?;
    }
    for n in &panel.notes {
        let font = (FONT, px(15.0)).into_font().color(&RGBColor(n.color.0, n.color.1, n.color.2));
        let at = (n.x, n.y);
        if !(at.0.is_finite() && at.1.is_finite()) {
            continue;
        }
        let offset = (px(6.0) as i32, -(px(6.0) as i32));
        chart
            .draw_series(std::iter::once(
                EmptyElement::at(at) + Text::new(n.text.clone(), offset, font.pos(Pos::new(HPos::Left, VPos::Bottom))),
            ))
            .map_err(draw_err)?;
    }
    if let Some(corner) = corner.filter(|_| inside) {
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
    if let Some(legend_area) = legend_area {
        draw_outside_legend(&legend_area, &panel.series, scale)?;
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
    fn svg_names_no_font_it_does_not_carry() {
        let svg = String::from_utf8(figure().render(Format::Svg, Size::default()).unwrap()).unwrap();
        let declared: Vec<&str> = svg
            .split("@font-face")
            .skip(1)
            .filter(|rule| rule.contains("src: url(data:font/ttf;base64,"))
            .filter_map(|rule| rule.split("font-family: \"").nth(1)?.split('"').next())
            .collect();
        assert_eq!(declared, [crate::font::FONT]);
        let used: std::collections::BTreeSet<&str> =
            svg.split("font-family=\"").skip(1).filter_map(|s| s.split('"').next()).collect();
        assert!(!used.is_empty(), "the figure has text");
        for family in used {
            assert!(declared.contains(&family), "the SVG names the font {family}, which it does not carry");
        }
        assert!(!svg.contains("sans-serif"));
    }

    #[test]
    fn a_long_legend_never_widens_the_data_axis() {
        // Eight long entries over data that fill every corner: the legend
        // goes outside, and the axes stay the data's padded range (before:
        // the y axis grew to 4x the data to make room inside).
        let x: Vec<f64> = (0..200).map(|i| i as f64 / 10.0).collect();
        let series: Vec<Series> = (0..8)
            .map(|k| Series {
                label: format!("run number {k} with a long label: fiala tire, Fz = 4847 N"),
                x: x.clone(),
                y: x.iter().map(|t| (t + k as f64).sin() * 26_000.0).collect(),
                color: (0, 0, 0),
                stroke: Stroke::Solid,
            })
            .collect();
        let panel = Panel { series, ..Panel::default() };
        let a = axes(&panel, (1200, 400), 1.0);
        assert!(a.labelled && a.corner.is_none(), "the legend goes outside");
        let data = range(panel.series.iter().flat_map(|s| s.y.iter().copied())).unwrap();
        let span = data.1 - data.0;
        assert!(a.yr.0 <= data.0 && a.yr.1 >= data.1, "the data lie inside the axis");
        assert!(a.yr.1 - a.yr.0 <= 1.25 * span, "axis {:?} for data {data:?}", a.yr);
        // And it renders, with the legend's labels present.
        let f = Figure { title: "t".into(), x_label: "x".into(), panels: vec![panel] };
        let svg = String::from_utf8(f.render(Format::Svg, Size::default()).unwrap()).unwrap();
        assert!(svg.contains("run number 7 with a long label"));
    }

    #[test]
    fn ticks_are_round_and_log_axes_tick_each_decade() {
        let (major, minor) = linear_ticks((-0.3, 7.4), 5);
        assert_eq!(major, [0.0, 2.0, 4.0, 6.0]);
        assert!(minor.len() > major.len());
        assert!(enough_ticks((0.0, 1.05), 2).0.len() >= 3);
        let (major, minor) = log_ticks((-2.0, 1.0));
        assert_eq!(major, [-2.0, -1.0, 0.0, 1.0]);
        assert_eq!(minor.len(), 3 * 8);
        assert_eq!([log_tick(-2.0), log_tick(0.0), log_tick(1.0), log_tick(2f64.log10())], ["0.01", "1", "10", "2"]);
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
