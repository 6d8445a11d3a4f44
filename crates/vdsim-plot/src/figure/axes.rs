//! A panel's axes: the data's ranges, padded and kept finite, the series
//! reduced to what a pixel column shows, and where the legend goes.

use super::{Panel, Series};
use plotters::prelude::*;

/// Finite min and max of `values`, or None.
pub(super) fn range(values: impl Iterator<Item = f64>) -> Option<(f64, f64)> {
    values.filter(|v| v.is_finite()).fold(None, |acc, v| match acc {
        None => Some((v, v)),
        Some((lo, hi)) => Some((lo.min(v), hi.max(v))),
    })
}

/// The largest magnitude an axis shows: data beyond it are drawn clipped, so
/// that the axis's span and its tick computation stay finite.
pub(super) const AXIS_LIMIT: f64 = 1e300;

/// Pads a data range for display: 5% each side, and a sensible span for
/// constant data (or data spanning less than 1e-12 of their magnitude, or
/// less than 1e-200 at all). The range is clipped to +-[`AXIS_LIMIT`] first.
pub(super) fn padded((lo, hi): (f64, f64)) -> (f64, f64) {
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
pub(super) fn free_corner(
    series: &[Series],
    xr: (f64, f64),
    yr: (f64, f64),
    (fw, fh): (f64, f64),
) -> Option<SeriesLabelPosition> {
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

/// A panel's axis ranges and where its legend goes.
pub(super) struct Axes {
    pub(super) xr: (f64, f64),
    pub(super) yr: (f64, f64),
    /// Whether the panel has a legend (more than one labelled series).
    pub(super) labelled: bool,
    /// The corner of the plot the legend takes, or None: the legend goes to
    /// the right of the plot, outside it, because every corner covers data.
    pub(super) corner: Option<SeriesLabelPosition>,
}

/// Legend size in pixels: the longest label's width estimate and a row per
/// labelled series.
pub(super) fn legend_px(panel: &Panel, scale: f64) -> (f64, f64) {
    let labels = panel.series.iter().filter(|s| !s.label.is_empty());
    let longest = labels.clone().map(|s| s.label.chars().count()).max().unwrap_or(0);
    let rows = labels.count();
    ((longest as f64 * 9.0 + 60.0) * scale, (rows as f64 * 21.0 + 24.0) * scale)
}

/// The axis ranges of `panel` drawn on an area of `(area_w, area_h)` pixels:
/// the data padded (or the panel's fixed ranges; equal scales if asked), and
/// the legend in a corner free of data, or, if there is none, outside the
/// plot: a legend never changes the data's axis range.
pub(super) fn axes(panel: &Panel, (area_w, area_h): (u32, u32), scale: f64) -> Axes {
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
