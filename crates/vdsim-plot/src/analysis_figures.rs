//! The figures of the analyses (`vdsim analyze`): the handling diagram, the
//! linear bicycle's root locus, yaw-rate gain and Bode plot, and the phase
//! portrait of the fixed-steer model with its equilibria. Each is drawn from
//! the plain data of [`vdsim::analysis`].

use crate::figure::{Figure, Panel, Series, Stroke};
use crate::run_figures::NamedFigure;
use crate::style::{axis_label, display_unit, palette};
use vdsim::Complex;
use vdsim::analysis::equilibria::{EquilibriumStudy, EquilibriumType};
use vdsim::analysis::handling::HandlingStudy;
use vdsim::analysis::linear::LinearStudy;

/// Steer angle against lateral acceleration in the ramp, with the linear
/// model's line delta = L ay/Ux^2 + K ay/g.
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
    NamedFigure {
        name: "handling",
        figure: Figure {
            title: format!("Handling diagram at Ux = {ux} m/s"),
            x_label: "ay [m/s^2]".into(),
            panels: vec![Panel {
                y_label: axis_label("delta", &unit),
                series: vec![
                    line("steer ramp", delta, 0, Stroke::Solid),
                    line("linear model L/R + K ay/g", linear, 1, Stroke::Dashed),
                ],
                ..Panel::default()
            }],
        },
    }
}

fn db(c: Complex) -> f64 {
    20.0 * c.abs().log10()
}

fn root_locus(study: &LinearStudy) -> Figure {
    let locus = &study.root_locus;
    let branch = |i: usize, label: &str| Series {
        label: label.into(),
        x: locus.iter().map(|p| p[i].re).collect(),
        y: locus.iter().map(|p| p[i].im).collect(),
        color: palette(i),
        stroke: Stroke::Points,
    };
    let here = study.eigenvalues;
    let (first, last) = (study.speeds[0], study.speeds[study.speeds.len() - 1]);
    Figure {
        title: format!("Root locus of the linear bicycle, Ux = {first:.1} to {last:.1} m/s"),
        x_label: "Re(lambda) [1/s]".into(),
        panels: vec![Panel {
            y_label: "Im(lambda) [1/s]".into(),
            series: vec![
                branch(0, "eigenvalue 1"),
                branch(1, "eigenvalue 2"),
                Series {
                    label: format!("at Ux = {} m/s", study.speed),
                    x: here.iter().map(|e| e.re).collect(),
                    y: here.iter().map(|e| e.im).collect(),
                    color: (0, 0, 0),
                    stroke: Stroke::Points,
                },
            ],
            ..Panel::default()
        }],
    }
}

fn yaw_rate_gain(study: &LinearStudy) -> Figure {
    let mut series = vec![Series {
        label: "r/delta".into(),
        x: study.speeds.clone(),
        y: study.yaw_rate_gain.clone(),
        color: palette(0),
        stroke: Stroke::Solid,
    }];
    if let Some(v) = study.model.characteristic_speed() {
        series.push(Series {
            label: format!("characteristic speed {v:.1} m/s"),
            x: vec![v],
            y: vec![study.model.steady_gains(v).yaw_rate],
            color: (0, 0, 0),
            stroke: Stroke::Points,
        });
    }
    Figure {
        title: "Steady-state yaw-rate gain against speed".into(),
        x_label: "Ux [m/s]".into(),
        panels: vec![Panel { y_label: "r/delta [1/s]".into(), series, ..Panel::default() }],
    }
}

fn bode(study: &LinearStudy) -> Figure {
    let logf: Vec<f64> = study.frequencies.iter().map(|f| f.log10()).collect();
    let line = |label: &str, f: &dyn Fn(&(Complex, Complex)) -> f64, i: usize| Series {
        label: label.into(),
        x: logf.clone(),
        y: study.response.iter().map(f).collect(),
        color: palette(i),
        stroke: Stroke::Solid,
    };
    let magnitude = vec![
        line("r/delta (dB re 1 1/s)", &|(r, _)| db(*r), 0),
        line("ay/delta (dB re 1 m/s^2/rad)", &|(_, a)| db(*a), 1),
    ];
    let phase = vec![line("r/delta", &|(r, _)| r.phase_deg(), 0), line("ay/delta", &|(_, a)| a.phase_deg(), 1)];
    Figure {
        title: format!("Frequency response to steer at Ux = {} m/s", study.speed),
        x_label: "log10(f / 1 Hz)".into(),
        panels: vec![
            Panel { y_label: "magnitude [dB]".into(), series: magnitude, ..Panel::default() },
            Panel { y_label: "phase [deg]".into(), series: phase, ..Panel::default() },
        ],
    }
}

/// The root locus, the yaw-rate gain against speed and the Bode plot.
pub fn linear_figures(study: &LinearStudy) -> Vec<NamedFigure> {
    vec![
        NamedFigure { name: "root_locus", figure: root_locus(study) },
        NamedFigure { name: "yaw_rate_gain", figure: yaw_rate_gain(study) },
        NamedFigure { name: "bode", figure: bode(study) },
    ]
}

/// The vector field: unit-length arrows on a 17 x 17 grid, gray, out of the
/// legend, with a dot at each arrow's head. `rf` scales r for display.
fn vector_field(study: &EquilibriumStudy, rf: f64) -> Vec<Series> {
    let (uy_max, r_max) = study.window;
    let cells = 17;
    let mut series = Vec::new();
    let (mut tips_x, mut tips_y) = (Vec::new(), Vec::new());
    for i in 0..cells {
        for k in 0..cells {
            let uy = -uy_max + 2.0 * uy_max * i as f64 / (cells - 1) as f64;
            let r = -r_max + 2.0 * r_max * k as f64 / (cells - 1) as f64;
            let Some(d) = study.field([uy, r]) else { continue };
            // Direction in axis units (scaled by the ranges), drawn 0.6 cell long.
            let (du, dr) = (d[0] / uy_max, d[1] / r_max);
            let len = du.hypot(dr);
            if len == 0.0 || !len.is_finite() {
                continue;
            }
            let cell = 0.6 * 2.0 / (cells - 1) as f64;
            let (eu, er) = (du / len * cell * uy_max, dr / len * cell * r_max);
            series.push(Series {
                label: String::new(),
                x: vec![uy, uy + eu],
                y: vec![r * rf, (r + er) * rf],
                color: (170, 170, 170),
                stroke: Stroke::Solid,
            });
            tips_x.push(uy + eu);
            tips_y.push((r + er) * rf);
        }
    }
    series.push(Series { label: String::new(), x: tips_x, y: tips_y, color: (120, 120, 120), stroke: Stroke::Points });
    series
}

/// One series per kind of equilibrium found.
fn equilibrium_points(study: &EquilibriumStudy, rf: f64) -> Vec<Series> {
    let kinds = [
        EquilibriumType::StableNode,
        EquilibriumType::StableFocus,
        EquilibriumType::UnstableNode,
        EquilibriumType::UnstableFocus,
        EquilibriumType::Saddle,
        EquilibriumType::Degenerate,
    ];
    let mut series = Vec::new();
    for (i, kind) in kinds.into_iter().enumerate() {
        let of_kind: Vec<_> = study.equilibria.iter().filter(|e| e.kind == kind).collect();
        if !of_kind.is_empty() {
            series.push(Series {
                label: kind.name().into(),
                x: of_kind.iter().map(|e| e.uy).collect(),
                y: of_kind.iter().map(|e| e.r * rf).collect(),
                color: palette(i + 1),
                stroke: Stroke::Points,
            });
        }
    }
    series
}

/// The phase portrait (Uy, r) of the fixed-steer model: the vector field,
/// trajectories of 3 s from a 4 x 4 grid of initial states, and the
/// equilibria by kind.
pub fn phase_portrait(study: &EquilibriumStudy, degrees: bool) -> Result<NamedFigure, vdsim::ParamError> {
    let (rf, r_unit) = display_unit("rad/s", degrees);
    let mut series = vector_field(study, rf);
    let fractions = [-0.9, -0.3, 0.3, 0.9];
    let starts: Vec<(f64, f64)> = fractions.iter().flat_map(|&a| fractions.iter().map(move |&b| (a, b))).collect();
    for (i, (uy, r)) in study.trajectories(&starts, 3.0)?.into_iter().enumerate() {
        series.push(Series {
            label: if i == 0 { "trajectories (3 s)".into() } else { String::new() },
            x: uy,
            y: r.iter().map(|v| v * rf).collect(),
            color: palette(0),
            stroke: Stroke::Solid,
        });
    }
    for (i, c) in study.continua.iter().enumerate() {
        series.push(Series {
            label: if i == 0 { "lines of equilibria".into() } else { String::new() },
            x: vec![c.from[0], c.to[0]],
            y: vec![c.from[1] * rf, c.to[1] * rf],
            color: palette(7),
            stroke: Stroke::Solid,
        });
    }
    series.extend(equilibrium_points(study, rf));
    Ok(NamedFigure {
        name: "phase_portrait",
        figure: Figure {
            title: format!("Phase portrait at delta = {:.2} deg", study.delta.to_degrees()),
            x_label: "Uy [m/s]".into(),
            panels: vec![Panel { y_label: axis_label("r", &r_unit), series, ..Panel::default() }],
        },
    })
}

/// The closed loop's eigenvalues at every speed studied.
fn lanekeeping_root_locus(study: &vdsim::analysis::lanekeeping::LanekeepingStudy, speeds: &[f64]) -> Figure {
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

/// The lanekeeping closed loop against speed: decay rate, damping ratio and
/// the lookahead distance for the target damping; and its root locus.
pub fn lanekeeping_figures(study: &vdsim::analysis::lanekeeping::LanekeepingStudy) -> Vec<NamedFigure> {
    let speeds = study.speeds();
    let line = |label: &str, y: Vec<f64>, i: usize| Series {
        label: label.into(),
        x: speeds.clone(),
        y,
        color: palette(i),
        stroke: Stroke::Solid,
    };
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
            ..Panel::default()
        },
        Panel {
            y_label: "damping ratio".into(),
            series: vec![line("least damped pair", study.loops.iter().map(|c| c.damping_ratio()).collect(), 1)],
            ..Panel::default()
        },
        Panel {
            y_label: "x_LA [m]".into(),
            series: vec![Series {
                label: format!("lookahead for damping {}", study.target_damping),
                x: xs,
                y: ys,
                color: palette(2),
                stroke: Stroke::Solid,
            }],
            ..Panel::default()
        },
    ];
    let root_locus = lanekeeping_root_locus(study, &speeds);
    vec![
        NamedFigure {
            name: "lanekeeping",
            figure: Figure {
                title: format!("Lanekeeping closed loop, k_LK = {} rad/m, x_LA = {} m", study.k_lk, study.x_la),
                x_label: "Ux [m/s]".into(),
                panels,
            },
        },
        NamedFigure { name: "lanekeeping_root_locus", figure: root_locus },
    ]
}
