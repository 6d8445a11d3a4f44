//! Figures of a run with a path: the reference line and cones under the
//! driven path, and the tracking figure (e and dpsi along s, the steer angle
//! with the lanekeeping feedforward and feedback parts, the speed against its
//! target).

use crate::figure::{Figure, Panel, Series, Stroke};
use crate::figure_set::{FigureOptions, NamedFigure};
use crate::style::{axis_label, display_unit, palette};
use vdsim::{History, Path};

/// The reference line (dashed, gray) and the cones of `path`.
pub fn reference_series(path: &Path) -> Vec<Series> {
    let (east, north, _, _) = path.samples();
    let mut out = vec![Series {
        label: "reference path".into(),
        x: east.to_vec(),
        y: north.to_vec(),
        color: (120, 120, 120),
        stroke: Stroke::Dashed,
    }];
    let cones = vdsim_analysis::path_tracking::cones(path);
    if !cones.is_empty() {
        out.push(Series {
            label: "cones".into(),
            x: cones.iter().map(|c| c.0).collect(),
            y: cones.iter().map(|c| c.1).collect(),
            color: (240, 120, 20),
            stroke: Stroke::Points,
        });
    }
    out
}

fn line(label: &str, x: &[f64], y: &[f64], i: usize) -> Series {
    Series::reduced(label, x, y, palette(i), Stroke::Solid)
}

/// `y` against the path coordinate `s`, one series per lap: a closed path's
/// s jumps back at the start line, and the line must not be drawn across.
fn along_s(label: &str, s: &[f64], y: &[f64], i: usize) -> Vec<Series> {
    let mut out = Vec::new();
    let mut start = 0;
    let span = s.iter().fold(0.0f64, |m, &v| m.max(v.abs()));
    for k in 1..=s.len() {
        if k == s.len() || s[k] < s[k - 1] - 0.5 * span {
            let mut series = line(label, &s[start..k], &y[start..k], i);
            if !out.is_empty() {
                series.label = String::new();
            }
            out.push(series);
            start = k;
        }
    }
    out
}

/// e and dpsi against s, and delta_lf with delta_FFW and delta_FB against t
/// when the run has them; None without path columns.
pub fn tracking_figure(history: &History, opts: FigureOptions) -> Option<NamedFigure> {
    let (s, e, dpsi) = (history.column("s")?, history.column("e")?, history.column("dpsi")?);
    let (f, unit) = display_unit("rad", opts.degrees);
    let mut panels = vec![
        Panel {
            y_label: axis_label("e", "m"),
            x_label: "s [m]".into(),
            series: along_s("e", s, e, 0),
            ..Panel::default()
        },
        Panel {
            y_label: axis_label("dpsi", &unit),
            x_label: "s [m]".into(),
            series: along_s("dpsi", s, &dpsi.iter().map(|v| v * f).collect::<Vec<_>>(), 1),
            ..Panel::default()
        },
    ];
    let t = history.column("t")?;
    let mut steer = Vec::new();
    for (i, name) in ["delta_lf", "delta_FFW", "delta_FB"].iter().enumerate() {
        if let Some(v) = history.column(name) {
            steer.push(line(name, t, &v.iter().map(|x| x * f).collect::<Vec<f64>>(), i));
        }
    }
    if steer.len() > 1 {
        panels.push(Panel {
            y_label: axis_label("delta", &unit),
            x_label: "t [s]".into(),
            series: steer,
            ..Panel::default()
        });
    }
    if let (Some(ux), Some(target)) = (history.column("Ux"), history.column("Ux_target")) {
        let series = vec![line("Ux", t, ux, 0), line("Ux_target", t, target, 3)];
        panels.push(Panel { y_label: axis_label("Ux", "m/s"), x_label: "t [s]".into(), series, ..Panel::default() });
    }
    Some(NamedFigure {
        name: "tracking".into(),
        figure: Figure {
            title: "Path tracking: lateral and heading errors, steering".into(),
            x_label: String::new(),
            panels,
        },
    })
}
