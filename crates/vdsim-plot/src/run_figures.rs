//! The standard figures of a run, and the same set overlaid for several runs.
//!
//! `states` (each state against t), `steering` (delta per wheel), `slips`
//! (alpha per wheel), `tireforces` (Fy and Fz per wheel), `accel` (ay and
//! beta), `tire_curves` (each axle's tire curve with the visited operating
//! points), `path` (N against E, equal axes); for longitudinal runs also Ux
//! among the states, ax among the accelerations, and `wheels` (T, omega, kappa
//! and Fx per wheel). Columns a history lacks are left out.

use crate::figure::{Figure, Panel, Series, Stroke};
use crate::style::{axis_label, display_unit, palette, wheel_color};
use crate::tire_curves::{friction_circle, longitudinal_curves, tire_curves};
use vdsim::{History, Simulator, Wheel};

pub use crate::figure_set::{FigureOptions, NamedFigure, Run};

/// What one panel of a standard figure shows.
enum Content {
    /// One scalar column.
    Column(&'static str),
    /// A per-wheel signal, `base_lf` ... `base_rr`.
    PerWheel(&'static str),
}

/// Column values of `history` scaled for display, and the display unit.
fn column(history: &History, name: &str, opts: FigureOptions) -> Option<(Vec<f64>, String)> {
    let q = history.columns().iter().find(|q| q.name == name)?;
    let (factor, unit) = display_unit(q.unit, opts.degrees);
    let values = history.column(name)?.iter().map(|v| v * factor).collect();
    Some((values, unit))
}

fn time(history: &History) -> &[f64] {
    history.column("t").unwrap_or_default()
}

/// A panel of one run: a column, or the four wheels of a per-wheel signal in
/// their fixed colours (right wheels dashed, so identical left and right
/// lines both show).
fn single_panel(history: &History, content: &Content, opts: FigureOptions) -> Option<Panel> {
    let t = time(history);
    match content {
        Content::Column(name) => {
            let (y, unit) = column(history, name, opts)?;
            Some(Panel {
                y_label: axis_label(name, &unit),
                series: vec![Series::reduced(*name, t, &y, palette(0), Stroke::Solid)],
                ..Panel::default()
            })
        }
        Content::PerWheel(base) => {
            let mut unit = String::new();
            let mut series = Vec::new();
            for w in Wheel::ALL {
                let Some((y, u)) = column(history, &format!("{base}_{}", w.name()), opts) else { continue };
                unit = u;
                let stroke = if matches!(w, Wheel::Rf | Wheel::Rr) { Stroke::Dashed } else { Stroke::Solid };
                series.push(Series::reduced(w.name(), t, &y, wheel_color(w), stroke));
            }
            (!series.is_empty()).then(|| Panel { y_label: axis_label(base, &unit), series, ..Panel::default() })
        }
    }
}

/// Whether any run's right wheel of `base` differs from its left partner.
fn sides_differ(runs: &[Run], base: &str, axle_left: Wheel) -> bool {
    runs.iter().any(|r| {
        let l = r.history.column(&format!("{base}_{}", axle_left.name()));
        let rr = r.history.column(&format!("{base}_{}", axle_left.mirror().name()));
        l.is_some() && rr.is_some() && l != rr
    })
}

/// Panels of several runs for one content: one line per run. A per-wheel
/// signal gets a panel per wheel shown (lf and lr, and rf, rr where they differ
/// from the left wheel in some run).
fn overlay_panels(runs: &[Run], content: &Content, opts: FigureOptions) -> Vec<Panel> {
    let names: Vec<(String, String)> = match content {
        Content::Column(name) => vec![(name.to_string(), name.to_string())],
        Content::PerWheel(base) => {
            let mut wheels = vec![Wheel::Lf];
            if sides_differ(runs, base, Wheel::Lf) {
                wheels.push(Wheel::Rf);
            }
            wheels.push(Wheel::Lr);
            if sides_differ(runs, base, Wheel::Lr) {
                wheels.push(Wheel::Rr);
            }
            wheels.into_iter().map(|w| (format!("{base}_{}", w.name()), format!("{base}_{}", w.name()))).collect()
        }
    };
    names
        .into_iter()
        .filter_map(|(col, label)| {
            let mut unit = String::new();
            let series: Vec<Series> = runs
                .iter()
                .enumerate()
                .filter_map(|(i, r)| {
                    let (y, u) = column(r.history, &col, opts)?;
                    unit = u;
                    Some(Series::reduced(r.label, time(r.history), &y, palette(i), Stroke::Solid))
                })
                .collect();
            (!series.is_empty()).then(|| Panel { y_label: axis_label(&label, &unit), series, ..Panel::default() })
        })
        .collect()
}

/// The standard figure set: (file stem, title, panels).
fn specs(runs: &[Run]) -> Vec<(&'static str, &'static str, Vec<Content>)> {
    let longitudinal = runs.iter().any(|r| r.history.column("kappa_lf").is_some());
    let mut states = vec![Content::Column("Uy"), Content::Column("r")];
    if longitudinal {
        states.push(Content::Column("Ux"));
    }
    let mut list = vec![
        ("states", "States: lateral velocity Uy and yaw rate r", states),
        ("steering", "Steering: road-wheel steer angle per wheel", vec![Content::PerWheel("delta")]),
        ("slips", "Slip angles per wheel", vec![Content::PerWheel("alpha")]),
        (
            "tireforces",
            "Tire forces: lateral force Fy and normal load Fz per wheel",
            vec![Content::PerWheel("Fy"), Content::PerWheel("Fz")],
        ),
        ("accel", "Lateral acceleration ay and sideslip beta", vec![Content::Column("ay"), Content::Column("beta")]),
    ];
    if longitudinal {
        list[0].1 = "States: lateral velocity Uy, yaw rate r and forward velocity Ux";
        list.push((
            "wheels",
            "Wheels: torque T, spin omega, slip ratio kappa and longitudinal force Fx",
            vec![
                Content::PerWheel("T"),
                Content::PerWheel("omega"),
                Content::PerWheel("kappa"),
                Content::PerWheel("Fx"),
            ],
        ));
        list[4].2.insert(0, Content::Column("ax"));
        list[4].1 = "Accelerations ax, ay and sideslip beta";
    }
    list
}

/// The path N(E) of each run, equal scales on both axes, with a mark at the
/// start.
fn path_figure(runs: &[Run]) -> Option<NamedFigure> {
    let mut series = Vec::new();
    if let Some(path) = runs.first().and_then(|r| r.simulator.simulation().path.as_ref()) {
        series.extend(crate::path_figures::reference_series(path));
    }
    for (i, r) in runs.iter().enumerate() {
        let (Some(e), Some(n)) = (r.history.column("E"), r.history.column("N")) else { continue };
        let color = if runs.len() == 1 { palette(0) } else { palette(i) };
        let label = if r.label.is_empty() { "path".to_string() } else { r.label.to_string() };
        series.push(Series::reduced(label, e, n, color, Stroke::Solid));
    }
    // The first run's start (none if it recorded no point).
    let first =
        series.iter().filter(|s| s.label != "reference path" && s.label != "cones").find(|s| !s.x.is_empty())?;
    let start = Series {
        label: "start".into(),
        x: vec![first.x[0]],
        y: vec![first.y[0]],
        color: (0, 0, 0),
        stroke: Stroke::Points,
    };
    series.push(start);
    // Each run's end, where its recorded path stops.
    let ends: Vec<(f64, f64)> =
        runs.iter().filter_map(|r| Some((*r.history.column("E")?.last()?, *r.history.column("N")?.last()?))).collect();
    if !ends.is_empty() {
        let (x, y) = ends.into_iter().unzip();
        series.push(Series { label: "end".into(), x, y, color: (120, 120, 120), stroke: Stroke::Points });
    }
    Some(NamedFigure {
        name: "path".into(),
        figure: Figure {
            title: "Path of the CG in the world frame".into(),
            x_label: String::new(),
            panels: vec![Panel {
                y_label: "N [m]".into(),
                x_label: "E [m]".into(),
                series,
                equal_axes: true,
                ..Panel::default()
            }],
        },
    })
}

/// The standard figures of one run.
pub fn run_figures(history: &History, simulator: &Simulator, opts: FigureOptions) -> Vec<NamedFigure> {
    let run = Run { label: "", history, simulator };
    let mut out: Vec<NamedFigure> = specs(&[run])
        .into_iter()
        .filter_map(|(name, title, contents)| {
            let panels: Vec<Panel> = contents.iter().filter_map(|c| single_panel(history, c, opts)).collect();
            (!panels.is_empty()).then(|| NamedFigure {
                name: name.into(),
                figure: Figure { title: title.to_string(), x_label: "t [s]".into(), panels },
            })
        })
        .collect();
    out.push(NamedFigure { name: "tire_curves".into(), figure: tire_curves(&[run], opts) });
    out.extend(longitudinal_curves(&[run], opts).map(|figure| NamedFigure { name: "tire_curves_x".into(), figure }));
    out.extend(friction_circle(&[run]).map(|figure| NamedFigure { name: "friction_circle".into(), figure }));
    out.extend(path_figure(&[run]));
    out.extend(crate::path_figures::tracking_figure(history, opts));
    for f in &mut out {
        f.figure.one_legend();
    }
    out
}

/// For a run that replays a measured drive: each compared channel against
/// t, simulated (a line) and measured (the log's samples, dashed), with the
/// RMS error over the samples compared in the legend; None without
/// channels the history has.
pub fn replay_figure(
    history: &History,
    drive: &vdsim_analysis::replay::MeasuredDrive,
    opts: FigureOptions,
) -> Option<NamedFigure> {
    let errors = drive.errors(history);
    let t = time(history);
    let panels: Vec<Panel> = drive
        .channels
        .iter()
        .filter_map(|ch| {
            let (y, unit) = column(history, &ch.column, opts)?;
            let q = history.columns().iter().find(|q| q.name == ch.column)?;
            let (factor, _) = display_unit(q.unit, opts.degrees);
            let measured: Vec<f64> = ch.values.iter().map(|v| v * factor).collect();
            let rms = errors.iter().find(|e| e.column == ch.column).map_or(f64::NAN, |e| e.rms * factor);
            Some(Panel {
                y_label: axis_label(&ch.column, &unit),
                series: vec![
                    Series::reduced(
                        format!("measured ({})", ch.measured_column),
                        &drive.t,
                        &measured,
                        (0, 0, 0),
                        Stroke::Dashed,
                    ),
                    Series::reduced(format!("simulated (RMS error {rms:.4} {unit})"), t, &y, palette(1), Stroke::Solid),
                ],
                ..Panel::default()
            })
        })
        .collect();
    (!panels.is_empty()).then(|| NamedFigure {
        name: "replay".into(),
        figure: Figure {
            title: format!("Replay of the measured drive (samples below {} m/s not compared)", drive.min_speed),
            x_label: "t [s]".into(),
            panels,
        },
    })
}

/// The standard figures with several runs overlaid, one line per run, each
/// labelled by its run's label.
pub fn overlay_figures(runs: &[Run], opts: FigureOptions) -> Vec<NamedFigure> {
    let mut out: Vec<NamedFigure> = specs(runs)
        .into_iter()
        .filter_map(|(name, title, contents)| {
            let panels: Vec<Panel> = contents.iter().flat_map(|c| overlay_panels(runs, c, opts)).collect();
            (!panels.is_empty()).then(|| NamedFigure {
                name: name.into(),
                figure: Figure { title: title.to_string(), x_label: "t [s]".into(), panels },
            })
        })
        .collect();
    out.push(NamedFigure { name: "tire_curves".into(), figure: tire_curves(runs, opts) });
    out.extend(longitudinal_curves(runs, opts).map(|figure| NamedFigure { name: "tire_curves_x".into(), figure }));
    out.extend(path_figure(runs));
    for f in &mut out {
        f.figure.one_legend();
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use vdsim::{Driver, Initial, LoadModel, Simulation, SineSteer, TireModel, Vehicle, VehicleModel};

    #[test]
    fn the_figures_of_a_long_run_hold_a_few_thousand_points_per_line() {
        // Before: every series copied its columns, and a 2e7-step four-wheel
        // run with figures peaked at 18.3 GiB against 6.7 without.
        let simulation = Simulation {
            vmodel: VehicleModel::FourWheel,
            tmodel: TireModel::Fiala,
            loads: LoadModel::Transfer,
            dt: 1e-4,
            t_end: 30.0,
            ..Simulation::default()
        };
        let driver = Driver::steering(SineSteer { delta0: 0.0, amplitude: 0.03, frequency: 0.5, steertime: 0.0 });
        let sim = Simulator::new(Vehicle::handout_full(), simulation, driver, Initial::default()).unwrap();
        let mut history = History::new();
        sim.run(&mut history).unwrap();
        assert_eq!(history.len(), 300_001);
        let figures = run_figures(&history, &sim, FigureOptions::default());
        assert!(figures.len() >= 6);
        let bound = 3 * crate::figure::SERIES_BUCKETS + 1;
        for f in &figures {
            for s in f.figure.panels.iter().flat_map(|p| &p.series) {
                assert!(s.x.len() <= bound && s.y.len() == s.x.len(), "{}: {} points", f.name, s.x.len());
            }
        }
        // The envelope keeps the peaks: the largest |r| is in the figure.
        let r_max = history.column("r").unwrap().iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let drawn = figures
            .iter()
            .flat_map(|f| &f.figure.panels)
            .flat_map(|p| &p.series)
            .filter(|s| s.label == "r")
            .flat_map(|s| s.y.iter())
            .fold(0.0f64, |m, v| m.max(v.abs()));
        assert_eq!(drawn, r_max);
    }
}
