//! A figure of chosen columns of one or more histories (`vdsim plot`):
//! columns that share a unit share a panel; several files overlay.

use crate::figure::{Figure, Panel, Series, Stroke};
use crate::figure_set::FigureOptions;
use crate::style::{axis_label, display_unit, palette};
use vdsim::History;

/// Draws `columns` of each `(label, history)` against the column `x`. Every
/// history must have `x` and every requested column (checked by the caller).
/// One file: one colour per column. Several files: one colour per file, and
/// each column of a panel in its own stroke.
pub fn columns_figure(files: &[(String, &History)], columns: &[String], x: &str, opts: FigureOptions) -> Figure {
    let unit_of = |h: &History, name: &str| {
        let unit = h.columns().iter().find(|q| q.name == name).map_or("", |q| q.unit);
        display_unit(unit, opts.degrees)
    };
    let Some((_, first)) = files.first() else { return Figure::default() };
    // Panels: one per display unit, in the order the columns were asked for.
    let mut groups: Vec<(String, Vec<&String>)> = Vec::new();
    for c in columns {
        let unit = unit_of(first, c).1;
        match groups.iter_mut().find(|(u, _)| *u == unit) {
            Some((_, cs)) => cs.push(c),
            None => groups.push((unit, vec![c])),
        }
    }
    let (x_factor, x_unit) = unit_of(first, x);
    let strokes = [Stroke::Solid, Stroke::Dashed, Stroke::Points];
    let panels = groups
        .iter()
        .enumerate()
        .map(|(gi, (unit, cols))| {
            let mut series = Vec::new();
            for (fi, (label, h)) in files.iter().enumerate() {
                for (ci, c) in cols.iter().enumerate() {
                    let (factor, _) = unit_of(h, c);
                    let (Some(xs), Some(ys)) = (h.column(x), h.column(c)) else { continue };
                    let (color, stroke, name) = if files.len() == 1 {
                        (palette(gi * 3 + ci), Stroke::Solid, c.to_string())
                    } else {
                        (palette(fi), strokes[ci % strokes.len()], format!("{label}: {c}"))
                    };
                    let scaled = |v: &[f64], f: f64| -> Vec<f64> { v.iter().map(|x| x * f).collect() };
                    series.push(Series::reduced(name, &scaled(xs, x_factor), &scaled(ys, factor), color, stroke));
                }
            }
            let names: Vec<&str> = cols.iter().map(|c| c.as_str()).collect();
            Panel { y_label: axis_label(&names.join(", "), unit), series, ..Panel::default() }
        })
        .collect();
    Figure { title: format!("{} against {x}", columns.join(", ")), x_label: axis_label(x, &x_unit), panels }
}
