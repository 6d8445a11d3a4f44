//! The phase portrait of the lateral model at a fixed steer: the vector
//! field, trajectories, the saddles' manifolds and the equilibria.

use crate::figure::{Figure, Panel, Series, Stroke};
use crate::figure_set::NamedFigure;
use crate::style::{axis_label, display_unit, palette};
use vdsim_analysis::equilibria::{EquilibriumStudy, EquilibriumType};

/// The vector field: arrows of equal length on a 17 x 17 grid, grey, out of
/// the legend. `rf` scales r for display.
fn vector_field(study: &EquilibriumStudy, rf: f64) -> Vec<Series> {
    let (uy_max, r_max) = study.window;
    let cells = 17;
    let mut series = Vec::new();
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
                x: vec![uy - eu / 2.0, uy + eu / 2.0],
                y: vec![(r - er / 2.0) * rf, (r + er / 2.0) * rf],
                color: (175, 175, 175),
                stroke: Stroke::Arrow,
            });
        }
    }
    series
}

/// An arrow along `(x, y)` at the point a `share` of the way along it (by
/// points), for the direction of motion on a curve.
fn direction_arrow(x: &[f64], y: &[f64], share: f64, color: (u8, u8, u8)) -> Option<Series> {
    let n = x.len().min(y.len());
    if n < 3 {
        return None;
    }
    let k = ((n as f64 * share) as usize).clamp(1, n - 1);
    let from = k.saturating_sub(3);
    Some(Series {
        label: String::new(),
        x: x[from..=k].to_vec(),
        y: y[from..=k].to_vec(),
        color,
        stroke: Stroke::Arrow,
    })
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

/// Trajectories of 3 s from a grid of starts over the window (the yaw
/// rate times `rf`, its display unit), each with its start and an arrow.
fn trajectories(study: &EquilibriumStudy, rf: f64) -> Result<Vec<Series>, vdsim::ParamError> {
    let mut series = Vec::new();
    let fractions = [-0.9, -0.3, 0.3, 0.9];
    let starts: Vec<(f64, f64)> = fractions.iter().flat_map(|&a| fractions.iter().map(move |&b| (a, b))).collect();
    let (mut start_x, mut start_y) = (Vec::new(), Vec::new());
    for (i, (uy, r)) in study.trajectories(&starts, 3.0)?.into_iter().enumerate() {
        let r: Vec<f64> = r.iter().map(|v| v * rf).collect();
        if let (Some(&u0), Some(&r0)) = (uy.first(), r.first()) {
            start_x.push(u0);
            start_y.push(r0);
        }
        series.extend(direction_arrow(&uy, &r, 0.3, palette(0)));
        series.push(Series {
            label: if i == 0 { "trajectories (3 s)".into() } else { String::new() },
            x: uy,
            y: r,
            color: palette(0),
            stroke: Stroke::Solid,
        });
    }
    series.push(Series {
        label: "starts".into(),
        x: start_x,
        y: start_y,
        color: (16, 60, 100),
        stroke: Stroke::Points,
    });
    Ok(series)
}

/// The saddles' stable manifolds (the separatrices) and unstable ones, an
/// arrow along each in the direction of motion.
fn manifolds(study: &EquilibriumStudy, rf: f64) -> Vec<Series> {
    let mut series = Vec::new();
    let manifolds = study.manifolds();
    for stable in [true, false] {
        let color = if stable { (0, 0, 0) } else { palette(3) };
        for (i, m) in manifolds.iter().filter(|m| m.stable == stable).enumerate() {
            let (u, r) = (&m.points.0, m.points.1.iter().map(|v| v * rf).collect::<Vec<_>>());
            // Motion on a stable branch is towards the saddle (the branch was
            // traced backward in time from it).
            let (au, ar): (Vec<f64>, Vec<f64>) = if stable {
                (u.iter().rev().copied().collect(), r.iter().rev().copied().collect())
            } else {
                (u.clone(), r.clone())
            };
            series.extend(direction_arrow(&au, &ar, 0.5, color));
            let label = match (i, stable) {
                (0, true) => "separatrices (stable manifolds)".into(),
                (0, false) => "unstable manifolds".into(),
                _ => String::new(),
            };
            series.push(Series {
                label,
                x: u.clone(),
                y: r,
                color,
                stroke: if stable { Stroke::Solid } else { Stroke::Dashed },
            });
        }
    }
    series
}

/// The phase portrait (Uy, r) of the fixed-steer model: the vector field
/// (arrows), trajectories of 3 s from a 4 x 4 grid of initial states (each
/// start marked, an arrow along each), the saddles' stable manifolds (the
/// separatrices between the regions of attraction) and unstable manifolds,
/// and the equilibria by kind.
pub fn phase_portrait(study: &EquilibriumStudy, degrees: bool) -> Result<NamedFigure, vdsim::ParamError> {
    let (rf, r_unit) = display_unit("rad/s", degrees);
    let mut series = vector_field(study, rf);
    series.extend(trajectories(study, rf)?);
    series.extend(manifolds(study, rf));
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
    let (uy_max, r_max) = study.window;
    Ok(NamedFigure {
        name: "phase_portrait".into(),
        figure: Figure {
            title: format!("Phase portrait at delta = {:.2} deg, Ux = {} m/s", study.delta.to_degrees(), study.speed),
            x_label: "Uy [m/s]".into(),
            panels: vec![Panel {
                y_label: axis_label("r", &r_unit),
                series,
                x_range: Some((-1.03 * uy_max, 1.03 * uy_max)),
                y_range: Some((-1.03 * r_max * rf, 1.03 * r_max * rf)),
                ..Panel::default()
            }],
        },
    })
}
