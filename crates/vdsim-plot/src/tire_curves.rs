//! The tire figures of a run: `tire_curves` (each axle's Fy(alpha) at the
//! normal loads each wheel saw, with the visited operating points), and for
//! runs with slip ratios `tire_curves_x` (Fx(kappa) likewise) and
//! `friction_circle` (Fx against Fy per wheel, inside each wheel's friction
//! ellipse at its least and largest load). The curves come from the run's
//! tire model, whatever [`Tire`] it is.

use crate::figure::{Figure, Panel, Series, Stroke, decimate};
use crate::figure_set::{FigureOptions, Run};
use crate::style::{axis_label, display_unit, palette, wheel_color};
use vdsim::{Axle, History, Tire, Wheel, loads};

/// Points on a drawn curve.
const CURVE_POINTS: usize = 401;
/// Most operating points drawn per wheel.
const MAX_POINTS: usize = 400;
/// Loads within this share of each other draw one curve.
const SAME_LOAD: f64 = 0.01;

/// Which slip a figure sweeps.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Slip {
    /// Slip angle alpha (rad), kappa = 0: Fy.
    Angle,
    /// Slip ratio kappa, alpha = 0: Fx.
    Ratio,
}

impl Slip {
    fn name(self) -> &'static str {
        match self {
            Slip::Angle => "alpha",
            Slip::Ratio => "kappa",
        }
    }

    fn force(self) -> &'static str {
        match self {
            Slip::Angle => "Fy",
            Slip::Ratio => "Fx",
        }
    }

    /// The force of `tire` at slip `s` of this kind and load `fz`, N.
    fn eval(self, tire: &dyn Tire, w: Wheel, s: f64, fz: f64) -> f64 {
        match self {
            Slip::Angle => tire.forces(w, s, 0.0, fz).1,
            Slip::Ratio => tire.forces(w, 0.0, s, fz).0,
        }
    }
}

/// The least and largest normal load (N) wheel `w` saw in `run`: from its
/// `Fz_` column, or the static load of the run's vehicle.
pub fn visited_loads(run: &Run, w: Wheel) -> (f64, f64) {
    match run.history.column(&format!("Fz_{}", w.name())) {
        Some(fz) if !fz.is_empty() => {
            fz.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &f| (a.min(f), b.max(f)))
        }
        _ => {
            let fz = loads(run.simulator.simulation(), run.simulator.vehicle(), [0.0, 0.0])[w];
            (fz, fz)
        }
    }
}

/// The loads to draw a wheel's curve at: one if the visited loads are within
/// [`SAME_LOAD`] of each other, else the least and the largest.
fn curve_loads((lo, hi): (f64, f64)) -> Vec<f64> {
    if hi - lo <= SAME_LOAD * hi.abs().max(1.0) { vec![(lo + hi) / 2.0] } else { vec![lo.max(0.0), hi] }
}

fn largest_abs(history: &History, name: &str) -> f64 {
    history.column(name).map_or(0.0, |c| c.iter().fold(0.0f64, |m, x| if x.is_finite() { m.max(x.abs()) } else { m }))
}

/// Half-width of the slip range: 1.25 times the largest slip the runs
/// visited on this axle; for slip angles of a saturating tire at least 1.5
/// times its sliding slip angle, for slip ratios at least 0.2.
fn slip_range(runs: &[Run], axle: Axle, slip: Slip) -> f64 {
    let mut a: f64 = match slip {
        Slip::Angle => 1e-3,
        Slip::Ratio => 0.2,
    };
    for run in runs {
        for w in axle.wheels() {
            a = a.max(1.25 * largest_abs(run.history, &format!("{}_{}", slip.name(), w.name())));
            if slip == Slip::Angle {
                let (_, fz) = visited_loads(run, w);
                if let Some(sliding) = run.simulator.tire().sliding_slip_angle(w, fz) {
                    a = a.max(1.5 * sliding);
                }
            }
        }
    }
    match slip {
        Slip::Angle => a.min(std::f64::consts::FRAC_PI_2 * 0.95),
        Slip::Ratio => a.min(1.0),
    }
}

/// Whether the right wheel of `axle` draws the same as the left in `run`:
/// the same tire, the same visited loads and the same slips.
fn sides_alike(run: &Run, axle: Axle, slip: Slip) -> bool {
    let [left, right] = axle.wheels();
    let col = |base: &str, w: Wheel| run.history.column(&format!("{base}_{}", w.name()));
    run.simulator.tire().identical_on_axle(axle)
        && visited_loads(run, left) == visited_loads(run, right)
        && col(slip.name(), left) == col(slip.name(), right)
}

/// A drawn curve, kept to draw each distinct one once.
struct Curve {
    y: Vec<f64>,
    /// The load, N, and the tire's name.
    fz: f64,
    tire: String,
    series: usize,
    /// (run, wheel, load) of each wheel whose curve it is.
    owners: Vec<(usize, Wheel, f64)>,
}

/// The owners of a curve for its legend: the wheels by run (`lf, rf` for
/// one run; `tmodel=fiala lf, rf; tmodel=linear lf` for several).
fn owners_text(runs: &[Run], owners: &[(usize, Wheel, f64)]) -> String {
    let mut parts: Vec<String> = Vec::new();
    let mut run_ids: Vec<usize> = owners.iter().map(|o| o.0).collect();
    run_ids.dedup();
    for i in run_ids {
        let mut wheels: Vec<&str> = Vec::new();
        for o in owners.iter().filter(|o| o.0 == i) {
            if !wheels.contains(&o.1.name()) {
                wheels.push(o.1.name());
            }
        }
        let wheels = wheels.join(", ");
        parts.push(if runs.len() == 1 { wheels } else { format!("{} {wheels}", runs[i].label) });
    }
    parts.join("; ")
}

/// Whether two sampled curves are the same curve (to 1e-9 of their scale).
fn same_curve(a: &[f64], b: &[f64]) -> bool {
    let scale = a.iter().chain(b).fold(1e-300f64, |m, v| m.max(v.abs()));
    a.len() == b.len() && a.iter().zip(b).all(|(x, y)| (x - y).abs() <= 1e-9 * scale)
}

/// The operating points `run` visited on wheel `w` (slip times `factor`),
/// a shade darker than their curve's `color`, so both show; in overlays
/// (one colour per run, `runs` of them) the right wheel's a shade lighter.
fn visited(
    runs: usize,
    run: &Run,
    w: Wheel,
    slip: Slip,
    factor: f64,
    color: (u8, u8, u8),
    who: &str,
) -> Option<Series> {
    let a = run.history.column(&format!("{}_{}", slip.name(), w.name()))?;
    let f = run.history.column(&format!("{}_{}", slip.force(), w.name()))?;
    let a: Vec<f64> = a.iter().map(|v| v * factor).collect();
    let (x, y) = decimate(&a, f, MAX_POINTS / 4).into_iter().unzip();
    let shade = if runs > 1 && matches!(w, Wheel::Rf | Wheel::Rr) { 4 } else { 3 };
    let dark = (color.0 / 5 * shade, color.1 / 5 * shade, color.2 / 5 * shade);
    Some(Series { label: format!("{who}: visited"), x, y, color: dark, stroke: Stroke::Points })
}

/// A curve several wheels or runs share names them all, and its load (the
/// least of one may be the largest of another).
fn name_shared_curves(runs: &[Run], curves: &[Curve], series: &mut [Series]) {
    for c in curves.iter().filter(|c| c.owners.len() > 1) {
        // One wheel's curve at two loads the same: the tire ignores the load.
        let any_load = c.owners.iter().any(|a| c.owners.iter().any(|b| a.0 == b.0 && a.1 == b.1 && a.2 != b.2));
        let load = if any_load { "at every Fz".to_string() } else { format!("Fz = {:.0} N", c.fz) };
        series[c.series].label = format!("{}: {} tire, {load}", owners_text(runs, &c.owners), c.tire);
    }
}

/// One axle's panel of force against slip: each wheel's curve at its
/// visited loads (dashed at the least, solid at the largest) and the
/// visited operating points. One run: each wheel in its colour (the right
/// wheel only where it differs). Several runs: one colour per run, each
/// distinct curve drawn once.
fn axle_panel(runs: &[Run], axle: Axle, slip: Slip, opts: FigureOptions) -> Panel {
    let (factor, unit) = match slip {
        Slip::Angle => display_unit("rad", opts.degrees),
        Slip::Ratio => (1.0, "1".to_string()),
    };
    let half = slip_range(runs, axle, slip);
    let xs: Vec<f64> = (0..CURVE_POINTS).map(|k| -half + 2.0 * half * k as f64 / (CURVE_POINTS - 1) as f64).collect();
    let mut series: Vec<Series> = Vec::new();
    let mut curves: Vec<Curve> = Vec::new();
    let mut points = Vec::new();
    for (i, run) in runs.iter().enumerate() {
        let tire = run.simulator.tire();
        let [left, right] = axle.wheels();
        let wheels: &[Wheel] = if sides_alike(run, axle, slip) { &[left] } else { &[left, right] };
        for &w in wheels {
            let color = if runs.len() == 1 { wheel_color(w) } else { palette(i) };
            let who = owners_text(runs, &[(i, w, 0.0)]);
            let fzs = curve_loads(visited_loads(run, w));
            for (k, &fz) in fzs.iter().enumerate() {
                let y: Vec<f64> = xs.iter().map(|&s| slip.eval(tire, w, s, fz)).collect();
                if let Some(c) = curves.iter_mut().find(|c| same_curve(&c.y, &y)) {
                    c.owners.push((i, w, fz));
                    continue;
                }
                let (dashed, what) = load_label(fzs.len(), k, fz);
                curves.push(Curve {
                    y: y.clone(),
                    fz,
                    tire: tire.name().to_string(),
                    series: series.len(),
                    owners: vec![(i, w, fz)],
                });
                series.push(Series {
                    label: format!("{}: {} tire, {what}", who, tire.name()),
                    x: xs.iter().map(|s| s * factor).collect(),
                    y,
                    color,
                    stroke: if dashed { Stroke::Dashed } else { Stroke::Solid },
                });
            }
            points.extend(visited(runs.len(), run, w, slip, factor, color, &who));
        }
    }
    name_shared_curves(runs, &curves, &mut series);
    series.extend(points);
    let name = match axle {
        Axle::Front => "front",
        Axle::Rear => "rear",
    };
    Panel {
        y_label: axis_label(&format!("{} {name}", slip.force()), "N"),
        x_label: axis_label(&format!("{} {name}", slip.name()), &unit),
        series,
        ..Panel::default()
    }
}

/// The tire-curve figure of one or more runs: a panel per axle of Fy(alpha)
/// at each wheel's visited loads, with the visited operating points.
pub fn tire_curves(runs: &[Run], opts: FigureOptions) -> Figure {
    let panels = [Axle::Front, Axle::Rear].into_iter().map(|a| axle_panel(runs, a, Slip::Angle, opts)).collect();
    Figure {
        title: "Tire curves Fy(alpha) at the loads each wheel saw, with the visited operating points".into(),
        x_label: String::new(),
        panels,
    }
}

/// Whether any run has slip ratios (longitudinal states).
fn has_slip_ratios(runs: &[Run]) -> bool {
    runs.iter().any(|r| r.history.column("kappa_lf").is_some())
}

/// For runs with slip ratios: a panel per axle of Fx(kappa) at each wheel's
/// visited loads, with the visited operating points; None otherwise.
pub fn longitudinal_curves(runs: &[Run], opts: FigureOptions) -> Option<Figure> {
    has_slip_ratios(runs).then(|| Figure {
        title: "Tire curves Fx(kappa) at the loads each wheel saw, with the visited operating points".into(),
        x_label: String::new(),
        panels: [Axle::Front, Axle::Rear].into_iter().map(|a| axle_panel(runs, a, Slip::Ratio, opts)).collect(),
    })
}

/// The largest |force| of `tire` on wheel `w` at load `fz` along one slip,
/// N: the semi-axis of its friction ellipse.
fn peak_force(tire: &dyn Tire, w: Wheel, fz: f64, slip: Slip) -> f64 {
    let top = match slip {
        Slip::Angle => 1.4,
        Slip::Ratio => 1.0,
    };
    (0..=400).map(|k| slip.eval(tire, w, top * k as f64 / 400.0, fz).abs()).fold(0.0, f64::max)
}

/// An ellipse drawn: (semi-axis in Fx, in Fy, load) in N, its series, the
/// wheels it is the limit of and its load's text.
type Drawn = ((f64, f64, f64), usize, Vec<&'static str>, String);

/// The wheels that share one set of visited forces, and those forces (Fy, Fx).
type Visited<'a> = (Vec<&'static str>, (&'a [f64], &'a [f64]));

/// Whether the curve of the `k`-th of `loads` loads (the least, then the
/// largest) is dashed (the least of two), and its load in words.
fn load_label(loads: usize, k: usize, fz: f64) -> (bool, String) {
    match (loads, k) {
        (1, _) => (false, format!("Fz = {fz:.0} N")),
        (_, 0) => (true, format!("least Fz = {fz:.0} N")),
        _ => (false, format!("largest Fz = {fz:.0} N")),
    }
}

/// Wheel `w`'s forces (Fy, Fx) in `run`, a shade darker than its `color`;
/// None where the run has none, or where they are another wheel's (left and
/// right in a straight line), which then shares its points and legend
/// entry (`visited`): drawn over, one would hide the other.
fn visited_forces<'a>(run: &'a Run, w: Wheel, color: (u8, u8, u8), visited: &mut Vec<Visited<'a>>) -> Option<Series> {
    let fx = run.history.column(&format!("Fx_{}", w.name()))?;
    let fy = run.history.column(&format!("Fy_{}", w.name()))?;
    if let Some(same) = visited.iter_mut().find(|(_, f)| f.0 == fy && f.1 == fx) {
        same.0.push(w.name());
        return None;
    }
    visited.push((vec![w.name()], (fy, fx)));
    let (x, y) = decimate(fy, fx, MAX_POINTS / 4).into_iter().unzip();
    let dark = (color.0 / 5 * 3, color.1 / 5 * 3, color.2 / 5 * 3);
    Some(Series { label: format!("{}: visited", w.name()), x, y, color: dark, stroke: Stroke::Points })
}

/// For runs with slip ratios, of the first run: Fx against Fy of each wheel
/// (equal scales), inside each wheel's friction ellipse (semi-axes the
/// tire's largest |Fx| and |Fy| at a load) at its least (dashed) and
/// largest (solid) visited load; None otherwise.
pub fn friction_circle(runs: &[Run]) -> Option<Figure> {
    let run = runs.iter().find(|r| r.history.column("kappa_lf").is_some())?;
    let tire = run.simulator.tire();
    let mut series = Vec::new();
    let mut ellipses: Vec<Series> = Vec::new();
    // Each distinct ellipse once: (semi-axes, load) and the wheels sharing it.
    let mut drawn: Vec<Drawn> = Vec::new();
    // The wheels whose visited forces are drawn, with those that share them.
    let mut visited: Vec<Visited<'_>> = Vec::new();
    for w in Wheel::ALL {
        let color = wheel_color(w);
        let fzs = curve_loads(visited_loads(run, w));
        for (k, &fz) in fzs.iter().enumerate() {
            let (ax, ay) = (peak_force(tire, w, fz, Slip::Ratio), peak_force(tire, w, fz, Slip::Angle));
            if let Some(d) = drawn.iter_mut().find(|d| d.0 == (ax, ay, fz)) {
                d.2.push(w.name());
                continue;
            }
            let (x, y) = (0..=180)
                .map(|i| {
                    let t = std::f64::consts::TAU * i as f64 / 180.0;
                    (ay * t.cos(), ax * t.sin())
                })
                .unzip();
            let (dashed, what) = load_label(fzs.len(), k, fz);
            drawn.push(((ax, ay, fz), ellipses.len(), vec![w.name()], format!("Fz = {fz:.0} N")));
            ellipses.push(Series {
                label: format!("{}: limit at {what}", w.name()),
                x,
                y,
                color,
                stroke: if dashed { Stroke::Dashed } else { Stroke::Solid },
            });
        }
        series.extend(visited_forces(run, w, color, &mut visited));
    }
    for (s, (wheels, _)) in series.iter_mut().zip(&visited) {
        s.label = format!("{}: visited", wheels.join(" = "));
    }
    for (_, i, wheels, load) in drawn.iter().filter(|d| d.2.len() > 1) {
        ellipses[*i].label = format!("{}: limit at {load}", wheels.join(", "));
    }
    ellipses.extend(series);
    let title = if runs.len() > 1 {
        format!("Friction ellipses and the forces each wheel used ({})", run.label)
    } else {
        "Friction ellipses and the forces each wheel used".into()
    };
    Some(Figure {
        title,
        x_label: String::new(),
        panels: vec![Panel {
            y_label: "Fx [N]".into(),
            x_label: "Fy [N]".into(),
            series: ellipses,
            equal_axes: true,
            ..Panel::default()
        }],
    })
}
