//! The figures of the analyses (`vdsim analyze`): the handling diagram, the
//! linear bicycle's root locus, yaw-rate gain and Bode plot, and the phase
//! portrait of the fixed-steer model with its equilibria. Each is drawn from
//! the plain data of [`vdsim_analysis`].

use crate::figure::{Figure, Note, Panel, Series, Stroke};
use crate::figure_set::NamedFigure;
use crate::style::{axis_label, display_unit, palette};
use vdsim::Complex;
use vdsim_analysis::handling::HandlingStudy;
use vdsim_analysis::linear::LinearStudy;

mod phase;
pub use phase::phase_portrait;

/// The fitted line delta = L ay/Ux^2 + K_fit ay/g + c over the fit range,
/// the range's edges and the ramp's point of largest |ay|, on the ramp's
/// `(ay, delta)` (delta times `factor`, its display unit); the notes.
fn fit_marks(
    study: &HandlingStudy,
    fit: &vdsim_analysis::handling::HandlingFit,
    (ay, delta): (&[f64], &[f64]),
    (factor, degrees): (f64, bool),
    series: &mut Vec<Series>,
) -> Vec<Note> {
    let (ux, l, g) = (study.speed, study.wheelbase, study.g);
    let mut notes = Vec::new();
    // The fitted line delta = L ay/Ux^2 + K_fit ay/g + c over the fit range.
    let (lo, hi) = fit.ay_range;
    let on_fit = |a: f64| (l * a / (ux * ux) + fit.understeer_gradient * a / g + fit.intercept) * factor;
    let (k_shown, k_unit) =
        if degrees { (fit.understeer_gradient.to_degrees(), "deg/g") } else { (fit.understeer_gradient, "rad/g") };
    series.push(Series {
        label: format!("fitted on {lo:.2} to {hi:.2} m/s^2: K = {k_shown:.4} {k_unit}"),
        x: vec![lo, hi],
        y: vec![on_fit(lo), on_fit(hi)],
        color: palette(2),
        stroke: Stroke::Solid,
    });
    let (y_lo, y_hi) = delta.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &d| (a.min(d), b.max(d)));
    for (i, edge) in [lo, hi].into_iter().enumerate() {
        series.push(Series {
            label: if i == 0 { "fit range".into() } else { String::new() },
            x: vec![edge, edge],
            y: vec![y_lo, y_hi],
            color: (150, 150, 150),
            stroke: Stroke::Dashed,
        });
    }
    // The peak: the ramp's point of largest |ay|.
    if let Some(i) = (0..ay.len()).max_by(|&i, &j| ay[i].abs().total_cmp(&ay[j].abs())) {
        series.push(Series {
            label: format!("peak ay = {:.2} m/s^2 ({:.2} g)", fit.peak_ay, fit.peak_ay / g),
            x: vec![ay[i]],
            y: vec![delta[i]],
            color: (0, 0, 0),
            stroke: Stroke::Points,
        });
        notes.push(Note { x: ay[i], y: delta[i], text: "peak".into(), color: (0, 0, 0) });
    }
    notes
}

/// Steer angle against lateral acceleration in the ramp, with the linear
/// model's line delta = L ay/Ux^2 + K ay/g, the line fitted on the linear
/// part (over the range it was fitted on, between grey marks) and the peak
/// lateral acceleration.
pub fn handling_figure(study: &HandlingStudy, degrees: bool) -> NamedFigure {
    let (factor, unit) = display_unit("rad", degrees);
    let (ux, l, k, g) = (study.speed, study.wheelbase, study.linear_understeer_gradient, study.g);
    let ay = study.history.column("ay").unwrap_or(&[]).to_vec();
    let delta: Vec<f64> = study.history.column("delta_lf").unwrap_or(&[]).iter().map(|d| d * factor).collect();
    let linear: Vec<f64> = ay.iter().map(|a| (l * a / (ux * ux) + k * a / g) * factor).collect();
    let line = |label: &str, y: Vec<f64>, i: usize, stroke| Series {
        label: label.into(),
        x: ay.clone(),
        y,
        color: palette(i),
        stroke,
    };
    let mut series = vec![
        line("steer ramp", delta.clone(), 0, Stroke::Solid),
        line("linear model L/R + K ay/g", linear, 1, Stroke::Dashed),
    ];
    let notes = match &study.fit {
        Some(fit) => fit_marks(study, fit, (&ay, &delta), (factor, degrees), &mut series),
        None => Vec::new(),
    };
    NamedFigure {
        name: "handling".into(),
        figure: Figure {
            title: format!("Handling diagram at Ux = {ux} m/s"),
            x_label: "ay [m/s^2]".into(),
            panels: vec![Panel { y_label: axis_label("delta", &unit), series, notes, ..Panel::default() }],
        },
    }
}

/// Speeds to label along a root locus: round values spread over `speeds`.
fn labelled_speeds(speeds: &[f64], count: usize) -> Vec<f64> {
    let (Some(&lo), Some(&hi)) = (speeds.first(), speeds.last()) else { return Vec::new() };
    let (major, _) = crate::figure::linear_ticks((lo, hi), count);
    major.into_iter().filter(|&v| v > 0.0).collect()
}

/// The index of the speed in `speeds` nearest `v`.
fn nearest(speeds: &[f64], v: f64) -> usize {
    (0..speeds.len()).min_by(|&i, &j| (speeds[i] - v).abs().total_cmp(&(speeds[j] - v).abs())).unwrap_or(0)
}

/// The range shown of a root locus: the poles of the speeds from a fifth of
/// the top speed up (the low-speed poles run off towards -infinity as 1/Ux),
/// the imaginary axis always. Returns the x and y ranges and the lowest
/// speed whose poles lie inside.
fn locus_window(study: &LinearStudy) -> ((f64, f64), (f64, f64), f64) {
    let top = study.speeds.iter().fold(0.0f64, |m, &v| m.max(v));
    let floor = 0.2 * top;
    let shown: Vec<Complex> = study
        .speeds
        .iter()
        .zip(&study.root_locus)
        .filter(|(v, _)| **v >= floor)
        .flat_map(|(_, p)| p.iter().copied())
        .chain(study.eigenvalues)
        .collect();
    let re = shown.iter().fold((0.0f64, 0.0f64), |(a, b), p| (a.min(p.re), b.max(p.re)));
    let im = shown.iter().fold(0.0f64, |m, p| m.max(p.im.abs())).max(0.1 * (re.1 - re.0));
    let pad = 0.06 * (re.1 - re.0).max(1e-9);
    ((re.0 - pad, re.1 + pad), (-1.15 * im, 1.15 * im), floor)
}

/// The locus's two branches, each through the breakaway point where the two
/// real eigenvalues meet (between two of the speeds, in general).
fn locus_branches(study: &LinearStudy) -> Vec<Series> {
    let split = study.breakaway.map(|(u, l)| (study.speeds.partition_point(|&v| v < u), l));
    (0..2)
        .map(|i| {
            let mut points: Vec<Complex> = study.root_locus.iter().map(|p| p[i]).collect();
            if let Some((k, l)) = split {
                points.insert(k, l);
            }
            Series {
                label: format!("eigenvalue {}", i + 1),
                x: points.iter().map(|p| p.re).collect(),
                y: points.iter().map(|p| p.im).collect(),
                color: palette(i),
                stroke: Stroke::Solid,
            }
        })
        .collect()
}

/// Speeds along the branches inside the window `(xr, yr)` (a point and a
/// label each, the upper pole only of a complex pair), and arrows in the
/// direction of rising speed.
fn mark_speeds(
    study: &LinearStudy,
    (xr, yr): ((f64, f64), (f64, f64)),
    series: &mut Vec<Series>,
    notes: &mut Vec<Note>,
) {
    let locus = &study.root_locus;
    let (mut marked_x, mut marked_y) = (Vec::new(), Vec::new());
    // Speeds along the branches, and arrows in the direction of rising speed.
    for v in labelled_speeds(&study.speeds, 5) {
        let k = nearest(&study.speeds, v);
        for (i, p) in locus[k].iter().enumerate() {
            let inside = p.re >= xr.0 && p.re <= xr.1 && p.im >= yr.0 && p.im <= yr.1;
            // A complex pair: label the upper pole only.
            if inside {
                marked_x.push(p.re);
                marked_y.push(p.im);
            }
            if inside && !(p.im < 0.0 && locus[k][1 - i].im > 0.0) && !(i == 1 && locus[k][0] == *p) {
                notes.push(Note {
                    x: p.re,
                    y: p.im,
                    text: format!("{} m/s", crate::figure::tick(v, v)),
                    color: palette(i),
                });
            }
        }
        if k + 1 < locus.len() {
            for (i, (a, b)) in locus[k].iter().zip(&locus[k + 1]).enumerate() {
                series.push(Series {
                    label: String::new(),
                    x: vec![a.re, b.re],
                    y: vec![a.im, b.im],
                    color: palette(i),
                    stroke: Stroke::Arrow,
                });
            }
        }
    }
    series.push(Series {
        label: "speeds labelled".into(),
        x: marked_x,
        y: marked_y,
        color: (90, 90, 90),
        stroke: Stroke::Points,
    });
}

fn root_locus(study: &LinearStudy) -> Figure {
    let locus = &study.root_locus;
    let (xr, yr, floor) = locus_window(study);
    let mut series = locus_branches(study);
    let mut notes = Vec::new();
    if let Some((u, l)) = study.breakaway {
        // Below the real axis, clear of the speed labels above it.
        notes.push(Note {
            x: l.re,
            y: l.im - 0.05 * (yr.1 - yr.0),
            text: format!("breakaway {u:.1} m/s"),
            color: (90, 90, 90),
        });
    }
    mark_speeds(study, (xr, yr), &mut series, &mut notes);
    let here = study.eigenvalues;
    series.push(Series {
        label: format!("at Ux = {} m/s", study.speed),
        x: here.iter().map(|e| e.re).collect(),
        y: here.iter().map(|e| e.im).collect(),
        color: (0, 0, 0),
        stroke: Stroke::Points,
    });
    let (first, last) = (study.speeds[0], study.speeds[study.speeds.len() - 1]);
    let lowest = locus.iter().flatten().fold(0.0f64, |m, p| m.min(p.re));
    if lowest < xr.0 {
        notes.push(Note {
            x: xr.0,
            y: yr.0 + 0.02 * (yr.1 - yr.0),
            text: format!("<- below {floor:.1} m/s the poles run off to Re = {lowest:.0} 1/s (not shown)"),
            color: (90, 90, 90),
        });
    }
    Figure {
        title: format!("Root locus of the linear bicycle, Ux = {first:.1} to {last:.1} m/s"),
        x_label: "Re(lambda) [1/s]".into(),
        panels: vec![Panel {
            y_label: "Im(lambda) [1/s]".into(),
            series,
            notes,
            x_range: Some(xr),
            y_range: Some(yr),
            ..Panel::default()
        }],
    }
}

fn yaw_rate_gain(study: &LinearStudy) -> Figure {
    // To 1.5 times the characteristic speed if the study's speeds stop short
    // of it, so the marker lies on the curve.
    let (first, last) = (study.speeds[0], study.speeds[study.speeds.len() - 1]);
    let v_char = study.model.characteristic_speed();
    let top = v_char.map_or(last, |v| last.max(1.5 * v));
    let speeds: Vec<f64> = if top > last {
        (0..=400).map(|i| first + (top - first) * i as f64 / 400.0).collect()
    } else {
        study.speeds.clone()
    };
    let gains: Vec<f64> = speeds.iter().map(|&u| study.model.steady_gains(u).yaw_rate).collect();
    let mut series =
        vec![Series { label: "r/delta".into(), x: speeds, y: gains, color: palette(0), stroke: Stroke::Solid }];
    if let Some(v) = v_char {
        series.push(Series {
            label: format!("characteristic speed {v:.1} m/s (the largest gain)"),
            x: vec![v],
            y: vec![study.model.steady_gains(v).yaw_rate],
            color: (0, 0, 0),
            stroke: Stroke::Points,
        });
    }
    let extended =
        if top > last { format!(" (drawn to 1.5 x the characteristic speed, {top:.1} m/s)") } else { String::new() };
    Figure {
        title: format!("Steady-state yaw-rate gain against speed{extended}"),
        x_label: "Ux [m/s]".into(),
        panels: vec![Panel { y_label: "r/delta [1/s]".into(), series, ..Panel::default() }],
    }
}

/// A gain in decibels, 20 log10 |g|.
fn decibels(g: f64) -> f64 {
    20.0 * g.log10()
}

fn bode(study: &LinearStudy) -> Figure {
    let line = |label: &str, f: &dyn Fn(&(Complex, Complex)) -> f64, i: usize| Series {
        label: label.into(),
        x: study.frequencies.clone(),
        y: study.response.iter().map(f).collect(),
        color: palette(i),
        stroke: Stroke::Solid,
    };
    let panel =
        |y_label: &str, series: Vec<Series>| Panel { y_label: y_label.into(), series, x_log: true, ..Panel::default() };
    Figure {
        title: format!("Frequency response to steer at Ux = {} m/s", study.speed),
        x_label: "f [Hz]".into(),
        panels: vec![
            // Magnitudes in decibels, 20 log10 |G|, as engineers read a Bode plot.
            panel("|r/delta| [dB re 1 1/s]", vec![line("r/delta", &|(r, _)| decibels(r.abs()), 0)]),
            panel("|ay/delta| [dB re 1 m/s^2/rad]", vec![line("ay/delta", &|(_, a)| decibels(a.abs()), 1)]),
            panel(
                "phase [deg]",
                vec![line("r/delta", &|(r, _)| r.phase_deg(), 0), line("ay/delta", &|(_, a)| a.phase_deg(), 1)],
            ),
        ],
    }
}

/// The root locus, the yaw-rate gain against speed and the Bode plot.
pub fn linear_figures(study: &LinearStudy) -> Vec<NamedFigure> {
    vec![
        NamedFigure { name: "root_locus".into(), figure: root_locus(study) },
        NamedFigure { name: "yaw_rate_gain".into(), figure: yaw_rate_gain(study) },
        NamedFigure { name: "bode".into(), figure: bode(study) },
    ]
}

/// The closed loop's eigenvalues at every speed studied.
fn lanekeeping_root_locus(study: &vdsim_analysis::lanekeeping::LanekeepingStudy, speeds: &[f64]) -> Figure {
    let locus: Vec<Complex> = study.loops.iter().flat_map(|c| c.eigenvalues.clone()).collect();
    Figure {
        title: format!("Closed-loop eigenvalues, Ux = {:.1} to {:.1} m/s", speeds[0], speeds[speeds.len() - 1]),
        x_label: "Re(lambda) [1/s]".into(),
        panels: vec![Panel {
            y_label: "Im(lambda) [1/s]".into(),
            series: vec![Series {
                label: "eigenvalues".into(),
                x: locus.iter().map(|l| l.re).collect(),
                y: locus.iter().map(|l| l.im).collect(),
                color: palette(0),
                stroke: Stroke::Points,
            }],
            ..Panel::default()
        }],
    }
}

/// The lookahead distance that gives the target damping at each speed, over
/// the same speeds as the other panels, beside the config's x_LA; where no
/// distance up to 100 m gives it, a note says so.
fn lookahead_panel(
    study: &vdsim_analysis::lanekeeping::LanekeepingStudy,
    speeds: &[f64],
    xs: Vec<f64>,
    ys: Vec<f64>,
) -> Panel {
    let (first, last) = (speeds[0], speeds[speeds.len() - 1]);
    let mut notes = Vec::new();
    let unreachable: Vec<f64> =
        speeds.iter().zip(&study.lookahead).filter(|(_, l)| l.is_none()).map(|(&u, _)| u).collect();
    if let (Some(&from), Some(&to)) = (unreachable.first(), unreachable.last()) {
        // Upper left, above the curve (which rises with speed) and clear of
        // the legend.
        let (low, high) = ys.iter().fold((study.x_la, study.x_la), |(a, b), &v| (a.min(v), b.max(v)));
        notes.push(Note {
            x: first + 0.01 * (last - first),
            y: low + 0.75 * (high - low),
            text: format!(
                "{} to {} m/s: no x_LA up to 100 m gives damping {}",
                crate::figure::tick(from, from),
                crate::figure::tick(to, to),
                study.target_damping
            ),
            color: (90, 90, 90),
        });
    }
    Panel {
        y_label: format!("x_LA for damping {} [m]", study.target_damping),
        series: vec![
            Series {
                label: format!("lookahead for damping {}", study.target_damping),
                x: xs,
                y: ys,
                color: palette(2),
                stroke: Stroke::Solid,
            },
            Series {
                label: format!("the config's x_LA = {} m", study.x_la),
                x: vec![first, last],
                y: vec![study.x_la, study.x_la],
                color: (90, 90, 90),
                stroke: Stroke::Dashed,
            },
        ],
        notes,
        x_range: Some((first, last)),
        ..Panel::default()
    }
}

/// The lanekeeping closed loop against speed: decay rate, damping ratio and
/// the lookahead distance for the target damping; and its root locus.
pub fn lanekeeping_figures(study: &vdsim_analysis::lanekeeping::LanekeepingStudy) -> Vec<NamedFigure> {
    let speeds = study.speeds();
    let line = |label: &str, y: Vec<f64>, i: usize| Series {
        label: label.into(),
        x: speeds.clone(),
        y,
        color: palette(i),
        stroke: Stroke::Solid,
    };
    // One speed axis for the three panels.
    let span = (speeds[0], speeds[speeds.len() - 1]);
    let (xs, ys): (Vec<f64>, Vec<f64>) =
        speeds.iter().zip(&study.lookahead).filter_map(|(&u, l)| l.map(|l| (u, l))).unzip();
    let panels = vec![
        Panel {
            y_label: "decay rate [1/s]".into(),
            series: vec![line(
                "slowest decay, -max Re(lambda)",
                study.loops.iter().map(|c| c.decay_rate()).collect(),
                0,
            )],
            x_range: Some(span),
            ..Panel::default()
        },
        Panel {
            y_label: "damping ratio".into(),
            series: vec![line("least damped pair", study.loops.iter().map(|c| c.damping_ratio()).collect(), 1)],
            x_range: Some(span),
            ..Panel::default()
        },
        lookahead_panel(study, &speeds, xs, ys),
    ];
    let root_locus = lanekeeping_root_locus(study, &speeds);
    vec![
        NamedFigure {
            name: "lanekeeping".into(),
            figure: Figure {
                title: format!(
                    "Lanekeeping closed loop, k_LK = {} rad/m, x_LA = {} m (below: the x_LA for damping {})",
                    study.k_lk, study.x_la, study.target_damping
                ),
                x_label: "Ux [m/s]".into(),
                panels,
            },
        },
        NamedFigure { name: "lanekeeping_root_locus".into(), figure: root_locus },
    ]
}

#[cfg(test)]
mod tests;
