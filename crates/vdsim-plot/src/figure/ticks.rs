//! The axes' ticks: round linear steps, each decade on a log axis, and
//! short labels.

use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;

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
pub(super) fn enough_ticks(r: (f64, f64), target: usize) -> (Vec<f64>, Vec<f64>) {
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
pub(super) struct Ticked {
    inner: RangedCoordf64,
    major: Vec<f64>,
    minor: Vec<f64>,
}

impl Ticked {
    pub(super) fn new((lo, hi): (f64, f64), (major, minor): (Vec<f64>, Vec<f64>)) -> Self {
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

pub(super) type Coord = Ticked;
pub(super) type Chart<'a, DB> = ChartContext<'a, DB, Cartesian2d<Coord, Coord>>;
