//! One panel drawn: its mesh and ticks, its series (lines, points, arrows),
//! its notes and its legend.

use super::axes::{Axes, axes, decimate, legend_px};
use super::ticks::{Chart, Ticked, enough_ticks, log_tick, log_ticks, tick};
use super::{Panel, Series, Stroke, draw_err};
use crate::PlotError;
use crate::font::FONT;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

/// The finite points of `points`, without those that land on the pixel of
/// the point before them: they add nothing, and zero-length segments upset
/// thick-line drawing. Points far outside the axes (beyond ten spans) are
/// pulled in to that distance, where they are off the chart all the same,
/// so that their pixel coordinates stay within an integer's range.
pub(super) fn on_distinct_pixels<'a, DB: DrawingBackend + 'a>(
    chart: &Chart<'a, DB>,
    points: Vec<(f64, f64)>,
) -> Vec<(f64, f64)> {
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
pub(super) fn arrowhead<'a, DB: DrawingBackend + 'a>(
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
pub(super) fn draw_series<'a, DB: DrawingBackend + 'a>(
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
pub(super) fn draw_outside_legend<DB: DrawingBackend>(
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
pub(super) fn log_x(panel: &Panel) -> Panel {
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

/// The ticks of `panel`'s axes over the ranges `(xr, yr)` on a plot of
/// `(w, h)` pixels: about one labelled x tick per 120 px and one y tick per
/// 60 px; the panel's named x ticks, or each decade on a log x axis.
pub(super) fn panel_ticks(
    panel: &Panel,
    (xr, yr): ((f64, f64), (f64, f64)),
    (w, h): (u32, u32),
    scale: f64,
) -> (Ticked, Ticked) {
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
    (x_coord, y_coord)
}

/// The panel's grid, ticks and axis labels over the ranges `(xr, yr)`.
fn draw_mesh<DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    panel: &Panel,
    x_label: &str,
    (xr, yr): ((f64, f64), (f64, f64)),
    scale: f64,
) -> Result<(), PlotError>
where
    DB::ErrorType: 'static,
{
    let px = |v: f64| (v * scale).round() as u32;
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
    Ok(())
}

/// The legend in the plot's `corner`, over a white ground.
fn draw_inside_legend<'a, DB: DrawingBackend + 'a>(
    chart: &mut Chart<'a, DB>,
    corner: SeriesLabelPosition,
    scale: f64,
) -> Result<(), PlotError>
where
    DB::ErrorType: 'static,
{
    let px = |v: f64| (v * scale).round() as u32;
    chart
        .configure_series_labels()
        .position(corner)
        .background_style(WHITE.mix(0.85))
        .border_style(RGBColor(160, 160, 160))
        .label_font((FONT, px(16.0)))
        .margin(px(10.0))
        .draw()
        .map_err(draw_err)
}

/// The panel's notes, each at its point (a note at a non-finite point is
/// left out).
fn draw_notes<DB: DrawingBackend>(chart: &mut Chart<'_, DB>, panel: &Panel, scale: f64) -> Result<(), PlotError>
where
    DB::ErrorType: 'static,
{
    let px = |v: f64| (v * scale).round() as u32;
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
    Ok(())
}

pub(super) fn draw_panel<DB: DrawingBackend>(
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
    let (x_coord, y_coord) = panel_ticks(panel, (xr, yr), plot_area.dim_in_pixel(), scale);
    let mut chart = ChartBuilder::on(&plot_area)
        .margin(px(12.0))
        .x_label_area_size(px(48.0))
        .y_label_area_size(px(90.0))
        .build_cartesian_2d(x_coord, y_coord)
        .map_err(draw_err)?;
    draw_mesh(&mut chart, panel, x_label, (xr, yr), scale)?;
    let width = plot_area.dim_in_pixel().0 as usize;
    let inside = labelled && !outside;
    for s in &panel.series {
        draw_series(&mut chart, s, (inside, segments), scale, width)?;
    }
    draw_notes(&mut chart, panel, scale)?;
    if let Some(corner) = corner.filter(|_| inside) {
        draw_inside_legend(&mut chart, corner, scale)?;
    }
    if let Some(legend_area) = legend_area {
        draw_outside_legend(&legend_area, &panel.series, scale)?;
    }
    Ok(())
}
