//! `vdsim analyze`: analyses of a config's vehicle.

use super::{discard_if_created, figure_format, load_config, make_output_folder, parse_overrides, write_figures};
use crate::Failure;
use crate::args::{Analysis, EquilibriaArgs, FigureArgs, HandlingArgs, PlotFormat, SpeedRange};
use serde_json::{Value, json};
use std::path::{Path, PathBuf};
use vdsim::analysis::equilibria::{EquilibriumType, find_equilibria};
use vdsim::analysis::handling::fit_understeer;
use vdsim::analysis::linear::LinearBicycle;
use vdsim::{
    Driver, History, Initial, IntegratorKind, LoadModel, Model, RampSteer, Simulation, Simulator, Speed, SteerInput,
    StepSteer,
};
use vdsim_io::{write_history, write_json};
use vdsim_plot::{Figure, NamedFigure, Panel, Series, Stroke, style::palette};

pub fn analyze(analysis: Analysis) -> Result<(), Failure> {
    match analysis {
        Analysis::Linear { config, speeds, out, plot, figures, set } => {
            linear(config.as_deref(), &speeds, out.as_deref(), plot, &figures, &set.set)
        }
        Analysis::Handling(args) => handling(&args),
        Analysis::Equilibria(args) => equilibria(&args),
    }
}

/// When the ramp starts, s.
const RAMP_START: f64 = 0.5;

fn handling(args: &HandlingArgs) -> Result<(), Failure> {
    let config = load_config(args.config.as_deref(), &parse_overrides(&args.set.set)?)?;
    if !(args.steer_rate_deg.is_finite() && args.steer_rate_deg > 0.0) {
        return Err(Failure::input(anyhow::anyhow!(
            "`--steer-rate-deg` = {}: must be finite and > 0 (deg/s)",
            args.steer_rate_deg
        )));
    }
    let base = &config.simulator;
    let vehicle = base.vehicle();
    let g = base.simulation().g;
    let lin = LinearBicycle::new(vehicle, g);
    let ux = base.simulation().speed.initial();
    let (l, k_lin) = (lin.wheelbase(), lin.understeer_gradient());
    // Ramp to twice the linear model's steer at ay = mu_peak g.
    let mu = vehicle.mu_peak.0.iter().fold(0.0f64, |m, &v| m.max(v));
    let delta_limit = l * mu * g / (ux * ux) + k_lin * mu;
    let rate = args.steer_rate_deg.to_radians();
    let t_ramp = (2.0 * delta_limit.abs() / rate).max(5.0);
    let simulation = Simulation {
        longitudinal: false,
        speed: Speed::Constant(ux),
        t_end: RAMP_START + t_ramp,
        output: vdsim::OutputMode::Grid,
        ..base.simulation().clone()
    };
    let driver = Driver::steering(SteerInput::Ramp(RampSteer { delta0: 0.0, deltaramp: rate, steertime: RAMP_START }));
    let sim = Simulator::new(vehicle.clone(), simulation, driver, Initial::default()).map_err(Failure::input)?;
    let mut history = History::new();
    let run_error = sim.run(&mut history).err();
    let fit = fit_understeer(&history, l, g, RAMP_START + 1.0, 0.4);
    let json = json!({
        "understeer_gradient_rad_per_g": fit.map(|f| f.understeer_gradient),
        "understeer_gradient_deg_per_g": fit.map(|f| f.understeer_gradient.to_degrees()),
        "peak_ay": fit.map(|f| f.peak_ay),
        "fit_points": fit.map(|f| f.points),
        "linear_understeer_gradient_rad_per_g": k_lin,
        "speed": ux,
        "steer_rate": rate,
        "ramp_end_time": RAMP_START + t_ramp,
        "error": run_error.as_ref().map(ToString::to_string),
        "config": serde_json::to_value(&config.resolved).unwrap_or(Value::Null),
        "overrides": config.overrides,
    });
    let out_dir =
        args.out.clone().unwrap_or_else(|| PathBuf::from("vdsim-out").join(format!("{}-handling", config.name)));
    let created = make_output_folder(&out_dir)?;
    let written = write_json(&json, &out_dir.join("handling.json"))
        .map_err(anyhow::Error::from)
        .and_then(|()| write_history(&history, &out_dir.join("history.csv")).map_err(anyhow::Error::from))
        .and_then(|()| {
            let Some(format) = figure_format(args.plot) else { return Ok(None) };
            let fig = handling_figure(&history, ux, l, k_lin, g, args.figures.deg);
            write_figures(&out_dir, &[fig], format, args.figures.size).map(Some)
        });
    if let Err(e) = written {
        discard_if_created(&out_dir, created);
        return Err(Failure::run(e.context("writing the handling analysis")));
    }
    println!(
        "handling diagram at Ux = {ux} m/s ({} tires), steer ramp {} deg/s:",
        base.simulation().tmodel.name(),
        args.steer_rate_deg
    );
    match fit {
        Some(f) => println!(
            "  fitted understeer gradient K = {:.6} rad/g = {:.4} deg/g (linear model {:.6} rad/g); peak ay = {:.3} m/s^2 = {:.3} g",
            f.understeer_gradient,
            f.understeer_gradient.to_degrees(),
            k_lin,
            f.peak_ay,
            f.peak_ay / g
        ),
        None => println!("  no point on the linear part to fit"),
    }
    println!("wrote {}", out_dir.join("handling.json").display());
    match run_error {
        None => Ok(()),
        Some(e) => Err(Failure::run(anyhow::anyhow!("the ramp run stopped early: {e}"))),
    }
}

fn handling_figure(history: &History, ux: f64, l: f64, k: f64, g: f64, degrees: bool) -> NamedFigure {
    let (factor, unit) = vdsim_plot::style::display_unit("rad", degrees);
    let ay = history.column("ay").unwrap_or(&[]).to_vec();
    let delta: Vec<f64> = history.column("delta_lf").unwrap_or(&[]).iter().map(|d| d * factor).collect();
    let linear: Vec<f64> = ay.iter().map(|a| (l * a / (ux * ux) + k * a / g) * factor).collect();
    NamedFigure {
        name: "handling",
        figure: Figure {
            title: format!("Handling diagram at Ux = {ux} m/s"),
            x_label: "ay [m/s^2]".into(),
            panels: vec![Panel {
                y_label: vdsim_plot::style::axis_label("delta", &unit),
                series: vec![
                    Series {
                        label: "steer ramp".into(),
                        x: ay.clone(),
                        y: delta,
                        color: palette(0),
                        stroke: Stroke::Solid,
                    },
                    Series {
                        label: "linear model L/R + K ay/g".into(),
                        x: ay,
                        y: linear,
                        color: palette(1),
                        stroke: Stroke::Dashed,
                    },
                ],
                ..Panel::default()
            }],
        },
    }
}

/// Frequencies of the Bode figure: 0.01 to 10 Hz, logarithmically spaced.
fn frequencies() -> Vec<f64> {
    (0..=200).map(|i| 10f64.powf(-2.0 + 3.0 * i as f64 / 200.0)).collect()
}

fn db(c: vdsim::Complex) -> f64 {
    20.0 * c.abs().log10()
}

fn phase_deg(c: vdsim::Complex) -> f64 {
    c.im.atan2(c.re).to_degrees()
}

fn linear(
    config_path: Option<&Path>,
    speeds: &SpeedRange,
    out: Option<&Path>,
    plot: PlotFormat,
    figures: &FigureArgs,
    set: &[String],
) -> Result<(), Failure> {
    let config = load_config(config_path, &parse_overrides(set)?)?;
    let sim = config.simulator.simulation();
    let lin = LinearBicycle::new(config.simulator.vehicle(), sim.g);
    let ux = sim.speed.initial();
    let k = lin.understeer_gradient();
    let gains = lin.steady_gains(ux);
    let eig = lin.eigenvalues(ux);
    let wn_zeta = lin.natural_frequency_and_damping(ux);
    let freqs = frequencies();
    let response: Vec<_> = freqs.iter().map(|&f| lin.frequency_response(ux, f)).collect();
    let locus: Vec<[vdsim::Complex; 2]> = speeds.0.iter().map(|&u| lin.eigenvalues(u)).collect();
    let gain_curve: Vec<f64> = speeds.0.iter().map(|&u| lin.steady_gains(u).yaw_rate).collect();
    let summary = json!({
        "speed": ux,
        "understeer_gradient_rad_per_g": k,
        "understeer_gradient_deg_per_g": k.to_degrees(),
        "characteristic_speed": lin.characteristic_speed(),
        "critical_speed": lin.critical_speed(),
        "yaw_rate_gain": gains.yaw_rate,
        "lateral_velocity_gain": gains.lateral_velocity,
        "sideslip_gain": gains.sideslip,
        "lateral_acceleration_gain": gains.lateral_acceleration,
        "eigenvalues": eig.iter().map(|e| [e.re, e.im]).collect::<Vec<_>>(),
        "natural_frequency_hz": wn_zeta.map(|(wn, _)| wn / std::f64::consts::TAU),
        "damping_ratio": wn_zeta.map(|(_, z)| z),
        "speeds": speeds.0,
        "root_locus": locus.iter().map(|p| p.iter().map(|e| [e.re, e.im]).collect::<Vec<_>>()).collect::<Vec<_>>(),
        "yaw_rate_gain_vs_speed": gain_curve,
        "frequency_response": {
            "f_hz": freqs,
            "r_magnitude": response.iter().map(|(r, _)| r.abs()).collect::<Vec<_>>(),
            "r_phase_deg": response.iter().map(|(r, _)| phase_deg(*r)).collect::<Vec<_>>(),
            "ay_magnitude": response.iter().map(|(_, a)| a.abs()).collect::<Vec<_>>(),
            "ay_phase_deg": response.iter().map(|(_, a)| phase_deg(*a)).collect::<Vec<_>>(),
        },
        "config": serde_json::to_value(&config.resolved).unwrap_or(Value::Null),
        "overrides": config.overrides,
    });
    let out_dir =
        out.map_or_else(|| PathBuf::from("vdsim-out").join(format!("{}-linear", config.name)), Path::to_path_buf);
    let created = make_output_folder(&out_dir)?;
    let written = write_json(&summary, &out_dir.join("linear.json")).map_err(anyhow::Error::from).and_then(|()| {
        let Some(format) = figure_format(plot) else { return Ok(None) };
        let figs = linear_figures(&lin, ux, &speeds.0, &locus, &gain_curve, &freqs, &response);
        write_figures(&out_dir, &figs, format, figures.size).map(Some)
    });
    if let Err(e) = written {
        discard_if_created(&out_dir, created);
        return Err(Failure::run(e.context("writing the linear analysis")));
    }
    let speed_line = match (lin.characteristic_speed(), lin.critical_speed()) {
        (Some(v), _) => format!("characteristic speed {v:.3} m/s (understeer)"),
        (_, Some(v)) => format!("critical speed {v:.3} m/s (oversteer)"),
        _ => "neutral steer".to_string(),
    };
    println!("linear bicycle at Ux = {ux} m/s:");
    println!("  understeer gradient K = {k:.6} rad/g = {:.4} deg/g; {speed_line}", k.to_degrees());
    println!(
        "  steady-state gains: r/delta = {:.4} 1/s, Uy/delta = {:.4} m/s/rad, beta/delta = {:.4}, ay/delta = {:.4} m/s^2/rad",
        gains.yaw_rate, gains.lateral_velocity, gains.sideslip, gains.lateral_acceleration
    );
    let eig_text: Vec<String> = eig.iter().map(|e| format!("{:.4}{:+.4}i", e.re, e.im)).collect();
    match wn_zeta {
        Some((wn, z)) => println!(
            "  eigenvalues [{}] 1/s; natural frequency {:.4} Hz, damping ratio {:.4}",
            eig_text.join(", "),
            wn / std::f64::consts::TAU,
            z
        ),
        None => println!("  eigenvalues [{}] 1/s: unstable", eig_text.join(", ")),
    }
    println!("wrote {}", out_dir.join("linear.json").display());
    Ok(())
}

fn linear_figures(
    lin: &LinearBicycle,
    ux: f64,
    speeds: &[f64],
    locus: &[[vdsim::Complex; 2]],
    gain_curve: &[f64],
    freqs: &[f64],
    response: &[(vdsim::Complex, vdsim::Complex)],
) -> Vec<NamedFigure> {
    let branch = |i: usize, label: &str| Series {
        label: label.into(),
        x: locus.iter().map(|p| p[i].re).collect(),
        y: locus.iter().map(|p| p[i].im).collect(),
        color: palette(i),
        stroke: Stroke::Points,
    };
    let here = lin.eigenvalues(ux);
    let root_locus = Figure {
        title: format!(
            "Root locus of the linear bicycle, Ux = {:.1} to {:.1} m/s",
            speeds[0],
            speeds[speeds.len() - 1]
        ),
        x_label: "Re(lambda) [1/s]".into(),
        panels: vec![Panel {
            y_label: "Im(lambda) [1/s]".into(),
            series: vec![
                branch(0, "eigenvalue 1"),
                branch(1, "eigenvalue 2"),
                Series {
                    label: format!("at Ux = {ux} m/s"),
                    x: here.iter().map(|e| e.re).collect(),
                    y: here.iter().map(|e| e.im).collect(),
                    color: (0, 0, 0),
                    stroke: Stroke::Points,
                },
            ],
            ..Panel::default()
        }],
    };
    let mut gain_series = vec![Series {
        label: "r/delta".into(),
        x: speeds.to_vec(),
        y: gain_curve.to_vec(),
        color: palette(0),
        stroke: Stroke::Solid,
    }];
    if let Some(v) = lin.characteristic_speed() {
        gain_series.push(Series {
            label: format!("characteristic speed {v:.1} m/s"),
            x: vec![v],
            y: vec![lin.steady_gains(v).yaw_rate],
            color: (0, 0, 0),
            stroke: Stroke::Points,
        });
    }
    let gain = Figure {
        title: "Steady-state yaw-rate gain against speed".into(),
        x_label: "Ux [m/s]".into(),
        panels: vec![Panel { y_label: "r/delta [1/s]".into(), series: gain_series, ..Panel::default() }],
    };
    let logf: Vec<f64> = freqs.iter().map(|f| f.log10()).collect();
    let line = |label: &str, y: Vec<f64>, i: usize| Series {
        label: label.into(),
        x: logf.clone(),
        y,
        color: palette(i),
        stroke: Stroke::Solid,
    };
    let bode = Figure {
        title: format!("Frequency response to steer at Ux = {ux} m/s"),
        x_label: "log10(f / 1 Hz)".into(),
        panels: vec![
            Panel {
                y_label: "magnitude [dB]".into(),
                series: vec![
                    line("r/delta (dB re 1 1/s)", response.iter().map(|(r, _)| db(*r)).collect(), 0),
                    line("ay/delta (dB re 1 m/s^2/rad)", response.iter().map(|(_, a)| db(*a)).collect(), 1),
                ],
                ..Panel::default()
            },
            Panel {
                y_label: "phase [deg]".into(),
                series: vec![
                    line("r/delta", response.iter().map(|(r, _)| phase_deg(*r)).collect(), 0),
                    line("ay/delta", response.iter().map(|(_, a)| phase_deg(*a)).collect(), 1),
                ],
                ..Panel::default()
            },
        ],
    };
    vec![
        NamedFigure { name: "root_locus", figure: root_locus },
        NamedFigure { name: "yaw_rate_gain", figure: gain },
        NamedFigure { name: "bode", figure: bode },
    ]
}

/// The lateral model at a fixed steer and speed, for equilibria and the
/// phase portrait: static loads, Ux an input.
fn fixed_steer_model(
    config: &vdsim_io::Config,
    delta: f64,
    initial: Initial,
    t_end: f64,
) -> Result<Simulator, Failure> {
    let base = &config.simulator;
    let simulation = Simulation {
        longitudinal: false,
        loads: LoadModel::Static,
        speed: Speed::Constant(base.simulation().speed.initial()),
        integrator: IntegratorKind::Rk4,
        dt: 0.002,
        t_end,
        output: vdsim::OutputMode::Grid,
        ..base.simulation().clone()
    };
    let driver = Driver::steering(SteerInput::Step(StepSteer { delta0: delta, deltaf: delta, steertime: 0.0 }));
    Simulator::new(base.vehicle().clone(), simulation, driver, initial).map_err(Failure::input)
}

fn equilibria(args: &EquilibriaArgs) -> Result<(), Failure> {
    let config = load_config(args.config.as_deref(), &parse_overrides(&args.set.set)?)?;
    if !args.delta_deg.is_finite() {
        return Err(Failure::input(anyhow::anyhow!("`--delta-deg` must be finite")));
    }
    let delta = args.delta_deg.to_radians();
    let sim = fixed_steer_model(&config, delta, Initial::default(), 1.0)?;
    let ux = sim.simulation().speed.initial();
    let n = sim.states().len();
    let f = |x: [f64; 2]| -> Option<[f64; 2]> {
        let mut state = vec![0.0; n];
        state[0] = x[0];
        state[1] = x[1];
        let mut d = vec![0.0; n];
        sim.eval(0.0, &state, &mut d).ok()?;
        Some([d[0], d[1]])
    };
    let mu = sim.vehicle().mu_peak.0.iter().fold(0.0f64, |m, &v| m.max(v));
    let uy_max = 0.6 * ux;
    let r_max = (2.0 * mu * sim.simulation().g / ux).max(1.0);
    let found = find_equilibria(&f, (-uy_max, uy_max), (-r_max, r_max), 21, 1e-10);
    let json = json!({
        "speed": ux,
        "delta": delta,
        "small_angle": sim.simulation().small_angle,
        "tmodel": sim.simulation().tmodel.name(),
        "equilibria": found.iter().map(|e| json!({
            "Uy": e.uy,
            "r": e.r,
            "residual": e.residual,
            "eigenvalues": e.eigenvalues.iter().map(|l| [l.re, l.im]).collect::<Vec<_>>(),
            "type": e.kind.name(),
        })).collect::<Vec<_>>(),
        "config": serde_json::to_value(&config.resolved).unwrap_or(Value::Null),
        "overrides": config.overrides,
    });
    let out_dir =
        args.out.clone().unwrap_or_else(|| PathBuf::from("vdsim-out").join(format!("{}-equilibria", config.name)));
    let created = make_output_folder(&out_dir)?;
    let written = write_json(&json, &out_dir.join("equilibria.json")).map_err(anyhow::Error::from).and_then(|()| {
        let Some(format) = figure_format(args.plot) else { return Ok(None) };
        let fig = phase_portrait(&config, delta, &f, &found, (uy_max, r_max), args.figures.deg)?;
        write_figures(&out_dir, &[fig], format, args.figures.size).map(Some)
    });
    if let Err(e) = written {
        discard_if_created(&out_dir, created);
        return Err(Failure::run(e.context("writing the equilibria")));
    }
    println!(
        "equilibria at Ux = {ux} m/s, delta = {} deg ({} tires{}):",
        args.delta_deg,
        sim.simulation().tmodel.name(),
        if sim.simulation().small_angle { ", small angles" } else { "" }
    );
    for e in &found {
        let eig: Vec<String> = e.eigenvalues.iter().map(|l| format!("{:.4}{:+.4}i", l.re, l.im)).collect();
        println!("  Uy = {:+.6} m/s, r = {:+.6} rad/s: {} (eigenvalues {})", e.uy, e.r, e.kind.name(), eig.join(", "));
    }
    if found.is_empty() {
        println!("  none found in |Uy| <= {uy_max:.2} m/s, |r| <= {r_max:.2} rad/s");
    }
    println!("wrote {}", out_dir.join("equilibria.json").display());
    Ok(())
}

fn phase_portrait(
    config: &vdsim_io::Config,
    delta: f64,
    f: &dyn Fn([f64; 2]) -> Option<[f64; 2]>,
    found: &[vdsim::analysis::equilibria::Equilibrium],
    (uy_max, r_max): (f64, f64),
    degrees: bool,
) -> anyhow::Result<NamedFigure> {
    let (rf, r_unit) = vdsim_plot::style::display_unit("rad/s", degrees);
    let mut series = Vec::new();
    // The vector field: unit-length arrows on a grid, gray, out of the legend;
    // a dot marks each arrow's head.
    let cells = 17;
    let (mut tips_x, mut tips_y) = (Vec::new(), Vec::new());
    for i in 0..cells {
        for k in 0..cells {
            let uy = -uy_max + 2.0 * uy_max * i as f64 / (cells - 1) as f64;
            let r = -r_max + 2.0 * r_max * k as f64 / (cells - 1) as f64;
            let Some(d) = f([uy, r]) else { continue };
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
    // Trajectories from a 4 x 4 grid of initial states, 3 s each.
    let fractions = [-0.9, -0.3, 0.3, 0.9];
    let starts: Vec<(f64, f64)> = fractions.iter().flat_map(|&a| fractions.iter().map(move |&b| (a, b))).collect();
    for (i, &(a, b)) in starts.iter().enumerate() {
        let initial = Initial { uy: a * uy_max, r: b * r_max, ..Initial::default() };
        let sim = fixed_steer_model(config, delta, initial, 3.0).map_err(|e| e.error)?;
        let mut h = History::new();
        let _ = sim.run(&mut h); // a trajectory that leaves the envelope is drawn up to there
        let (Some(uy), Some(r)) = (h.column("Uy"), h.column("r")) else { continue };
        // Drawn until the trajectory leaves the window of the portrait.
        let inside = uy.iter().zip(r).take_while(|(u, v)| u.abs() <= uy_max && v.abs() <= r_max).count();
        series.push(Series {
            label: if i == 0 { "trajectories (3 s)".into() } else { String::new() },
            x: uy[..inside].to_vec(),
            y: r[..inside].iter().map(|v| v * rf).collect(),
            color: palette(0),
            stroke: Stroke::Solid,
        });
    }
    let kinds = [
        EquilibriumType::StableNode,
        EquilibriumType::StableFocus,
        EquilibriumType::UnstableNode,
        EquilibriumType::UnstableFocus,
        EquilibriumType::Saddle,
        EquilibriumType::Degenerate,
    ];
    for (i, kind) in kinds.into_iter().enumerate() {
        let of_kind: Vec<_> = found.iter().filter(|e| e.kind == kind).collect();
        if of_kind.is_empty() {
            continue;
        }
        series.push(Series {
            label: kind.name().into(),
            x: of_kind.iter().map(|e| e.uy).collect(),
            y: of_kind.iter().map(|e| e.r * rf).collect(),
            color: palette(i + 1),
            stroke: Stroke::Points,
        });
    }
    Ok(NamedFigure {
        name: "phase_portrait",
        figure: Figure {
            title: format!("Phase portrait at delta = {:.2} deg", delta.to_degrees()),
            x_label: "Uy [m/s]".into(),
            panels: vec![Panel { y_label: vdsim_plot::style::axis_label("r", &r_unit), series, ..Panel::default() }],
        },
    })
}
