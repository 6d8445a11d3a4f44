//! `tire_curves`: each axle's tire curve Fy(alpha) from the run's tire model
//! (whatever [`Tire`](vdsim::Tire) it is), over a range that shows where the
//! tire saturates, with the operating points (alpha, Fy) the run visited.

use crate::figure::{Figure, Panel, Series, Stroke, decimate};
use crate::run_figures::{FigureOptions, Run};
use crate::style::{axis_label, display_unit, palette, wheel_color};
use vdsim::{Axle, Wheel, loads};

/// Points on the drawn curve.
const CURVE_POINTS: usize = 401;
/// Most operating points drawn per wheel.
const MAX_POINTS: usize = 400;

/// Half-width of the slip-angle range, rad: 1.25 times the largest slip the
/// runs visited on this axle, and for a saturating tire at least 1.5 times its
/// sliding slip angle.
fn alpha_range(runs: &[Run], axle: Axle) -> f64 {
    let mut a: f64 = 1e-3;
    for run in runs {
        let fz = loads(run.simulator.simulation(), run.simulator.vehicle(), [0.0, 0.0]);
        for w in axle.wheels() {
            if let Some(alpha) = run.history.column(&format!("alpha_{}", w.name())) {
                a = a.max(1.25 * alpha.iter().fold(0.0f64, |m, x| m.max(x.abs())));
            }
            if let Some(sliding) = run.simulator.tire().sliding_slip_angle(w, fz[w]) {
                a = a.max(1.5 * sliding);
            }
        }
    }
    a.min(std::f64::consts::FRAC_PI_2 * 0.95)
}

/// The tire-curve figure of one or more runs: a panel per axle. One run: each
/// wheel of the axle in its colour (the right wheel only if its curve or points
/// differ). Several runs: one colour per run.
pub fn tire_curves(runs: &[Run], opts: FigureOptions) -> Figure {
    let (factor, unit) = display_unit("rad", opts.degrees);
    let mut panels = Vec::new();
    for axle in [Axle::Front, Axle::Rear] {
        let half = alpha_range(runs, axle);
        let mut series = Vec::new();
        for (i, run) in runs.iter().enumerate() {
            let fz = loads(run.simulator.simulation(), run.simulator.vehicle(), [0.0, 0.0]);
            let tire = run.simulator.tire();
            let [left, right] = axle.wheels();
            let same = tire.identical_on_axle(axle)
                && fz[left] == fz[right]
                && run.history.column(&format!("alpha_{}", left.name()))
                    == run.history.column(&format!("alpha_{}", right.name()));
            let wheels: &[Wheel] = if same { &[left] } else { &[left, right] };
            for &w in wheels {
                let color = if runs.len() == 1 { wheel_color(w) } else { palette(i) };
                let who = if runs.len() == 1 { w.name().to_string() } else { format!("{} {}", run.label, w.name()) };
                let (x, y): (Vec<f64>, Vec<f64>) = (0..CURVE_POINTS)
                    .map(|k| {
                        let alpha = -half + 2.0 * half * k as f64 / (CURVE_POINTS - 1) as f64;
                        (alpha * factor, tire.forces(w, alpha, 0.0, fz[w]).1)
                    })
                    .unzip();
                series.push(Series {
                    label: format!("{who}: {} tire, Fz = {:.0} N", tire.name(), fz[w]),
                    x,
                    y,
                    color,
                    stroke: Stroke::Solid,
                });
                let (Some(a), Some(f)) = (
                    run.history.column(&format!("alpha_{}", w.name())),
                    run.history.column(&format!("Fy_{}", w.name())),
                ) else {
                    continue;
                };
                let a: Vec<f64> = a.iter().map(|v| v * factor).collect();
                let pts = decimate(&a, f, MAX_POINTS / 4);
                let (x, y) = pts.into_iter().unzip();
                // Visited points a shade darker than their curve, so both show.
                let dark = (color.0 / 5 * 3, color.1 / 5 * 3, color.2 / 5 * 3);
                series.push(Series { label: format!("{who}: visited"), x, y, color: dark, stroke: Stroke::Points });
            }
        }
        let name = match axle {
            Axle::Front => "front",
            Axle::Rear => "rear",
        };
        panels.push(Panel {
            y_label: axis_label(&format!("Fy {name}"), "N"),
            x_label: axis_label(&format!("alpha {name}"), &unit),
            series,
            equal_axes: false,
        });
    }
    Figure { title: "Tire curves Fy(alpha) with the visited operating points".into(), x_label: String::new(), panels }
}
