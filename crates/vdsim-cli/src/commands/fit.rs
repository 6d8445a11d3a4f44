//! `vdsim fit`: a config's parameters fitted to measured drives (the
//! problem and the optimiser are `vdsim_sweep::fit`; here the arguments, the
//! table, fit.json and the figures).

use super::{figure_format, load_config, make_output_folder, parse_overrides, print_written, write_figures};
use crate::Failure;
use crate::args::FitArgs;
use anyhow::anyhow;
use serde_json::json;
use std::path::{Path, PathBuf};
use std::time::Instant;
use vdsim_io::{Config, write_json};
use vdsim_plot::fit_figures::{fit_figure, residuals_figure};
use vdsim_sweep::fit::{FitError, FitResult, FitSetup, fit as run_fit, fit_json};

/// Bad input is exit 2; runs that fail are exit 1.
fn fit_failure(e: FitError) -> Failure {
    match e {
        FitError::StartRun { .. } | FitError::Failed(_) => Failure::run(anyhow!(e)),
        other => Failure::input(anyhow!(other)),
    }
}

pub fn fit(args: &FitArgs) -> Result<(), Failure> {
    let fixed = parse_overrides(&args.set.set)?;
    let base = load_config(Some(&args.config), &fixed)?;
    if args.steady {
        return steady(args, &base, &fixed);
    }
    let setup = FitSetup::new(&args.config, fixed, &args.params, args.targets.clone(), &args.logs, &args.holdout)
        .map_err(fit_failure)?;
    let out_dir = args.out.clone().unwrap_or_else(|| PathBuf::from("vdsim-out").join(format!("{}-fit", base.name)));
    let start = Instant::now();
    let result = run_fit(&setup).map_err(fit_failure)?;
    let seconds = start.elapsed().as_secs_f64();
    make_output_folder(&out_dir)?;
    let mut files = vec![out_dir.join("fit.json")];
    write_json(&fit_json(&setup, &result, seconds), &files[0]).map_err(|e| Failure::run(anyhow!(e)))?;
    if let Some(format) = figure_format(args.plot) {
        let figs = figures(&setup, &result)?;
        files.extend(write_figures(&out_dir, &figs, format, args.figures.size).map_err(Failure::run)?.0);
    }
    print_table(&setup, &result, seconds);
    for w in &result.warnings {
        eprintln!("warning: {w}");
    }
    print_written(&out_dir, &files);
    if !result.converged {
        return Err(Failure::run(anyhow!("the fit did not converge: {}", result.termination)));
    }
    Ok(())
}

/// The label of a log: its file name, or the config's log.
fn log_label(log: Option<&Path>) -> String {
    log.and_then(|l| l.file_name()).map_or("the config's log".into(), |n| n.to_string_lossy().into_owned())
}

/// Each log's figure (before, after, measured) and the residuals.
fn figures(setup: &FitSetup, result: &FitResult) -> Result<Vec<vdsim_plot::NamedFigure>, Failure> {
    let logs = setup.every_log();
    // A failed run draws what it computed (up to its failure).
    let load = |log: Option<&Path>, params: &[vdsim_io::Override]| -> Result<(Config, vdsim::History), Failure> {
        let config = vdsim_sweep::fit::load(setup, log, params).map_err(fit_failure)?;
        let mut h = vdsim::History::new();
        let _ = config.simulator.run(&mut h);
        Ok((config, h))
    };
    let mut figs = Vec::new();
    let mut after_runs = Vec::new();
    for (i, (log, holdout)) in logs.iter().enumerate() {
        let (_, before) = load(log.as_deref(), &[])?;
        let (config, after) = load(log.as_deref(), &result.overrides)?;
        let Some(replay) = &config.log else { continue };
        let label = log_label(log.as_deref());
        let title = format!(
            "Fit{}: {label}, measured and simulated before and after",
            if *holdout { " (held out)" } else { "" }
        );
        figs.push(fit_figure(&format!("fit_{}", i + 1), &title, &replay.drive, &before, &after, &setup.targets));
        after_runs.push((label, replay.drive.clone(), after));
    }
    let refs: Vec<(String, &vdsim_analysis::replay::MeasuredDrive, &vdsim::History)> =
        after_runs.iter().map(|(l, d, h)| (l.clone(), d, h)).collect();
    figs.push(residuals_figure(&refs, &setup.targets));
    Ok(figs)
}

fn print_table(setup: &FitSetup, result: &FitResult, seconds: f64) {
    println!(
        "fit of {} parameter(s) to {} log(s), targets {}: {} runs in {seconds:.2} s ({})",
        result.params.len(),
        setup.logs.len().max(1),
        setup.targets.join(", "),
        result.runs,
        result.termination
    );
    println!("  {:<24} {:>14} {:>14} {:>14} {:>22}", "parameter", "start", "value", "std error", "if independent");
    for p in &result.params {
        let (se, independent) = match (p.std_error, p.std_error_independent) {
            (Some(e), i) => (format!("{e:.6e}"), i.map_or(String::new(), |i| format!("{i:.6e}"))),
            (None, _) if p.at_bound => ("at its bound".into(), String::new()),
            (None, _) => ("poorly determined".into(), String::new()),
        };
        println!("  {:<24} {:>14.6} {:>14.6} {:>14} {:>22}", p.name, p.start, p.value, se, independent);
    }
    if let Some(u) = &result.uncertainty {
        println!(
            "  standard errors: HAC sandwich over {} samples (residual lag-1 correlation {:.3}, about {:.1} effective samples, bandwidth {:.0} samples)",
            u.samples, u.lag1_correlation, u.effective_samples, u.bandwidth
        );
    }
    if result.params.len() > 1 {
        println!("  correlation:");
        for (p, row) in result.params.iter().zip(&result.correlation) {
            let cells: Vec<String> = row.iter().map(|c| c.map_or("  -   ".into(), |v| format!("{v:+.3}"))).collect();
            println!("    {:<22} {}", p.name, cells.join("  "));
        }
    }
    println!("  {:<28} {:<6} {:>14} {:>14}", "log", "target", "RMS before", "RMS after");
    for r in &result.rms {
        let log = Path::new(&r.log).file_name().map_or(r.log.clone(), |n| n.to_string_lossy().into_owned());
        let name = if r.holdout { format!("{log} (held out)") } else { log };
        println!("  {:<28} {:<6} {:>14.6} {:>14.6} {}", name, r.target, r.before, r.after, r.unit);
    }
}

/// `vdsim fit --steady`: the steady segments of every log and the
/// regressions on them (`vdsim_analysis::steady_state`).
/// Each log's name and how many steady segments it gave.
type SegmentCounts = Vec<(String, usize)>;

/// The steady segments of every log of `setup` (`logs`, its
/// [`FitSetup::every_log`]), and how many each log gave.
fn steady_segments_of(
    setup: &FitSetup,
    logs: &[(Option<PathBuf>, bool)],
) -> Result<(Vec<vdsim_analysis::steady_state::SteadySegment>, SegmentCounts), Failure> {
    use vdsim_analysis::steady_state::{Steadiness, SteadyInput, steady_segments};
    let mut segments = Vec::new();
    let mut points = Vec::new();
    for (log, _) in logs {
        let config = vdsim_sweep::fit::load(setup, log.as_deref(), &[]).map_err(fit_failure)?;
        let name = log_label(log.as_deref());
        let Some(replay) = &config.log else {
            return Err(Failure::input(anyhow!("{name}: the config has no [log] section: --steady reads the log")));
        };
        let channel =
            |column: &str| replay.drive.channels.iter().find(|c| c.column == column).map(|c| c.values.as_slice());
        let (Some(r), Some(ay)) = (channel("r"), channel("ay")) else {
            return Err(Failure::input(anyhow!(
                "{name}: --steady needs the measured yaw rate and lateral acceleration: log.compare with r and ay"
            )));
        };
        let (Some(ux), Some(delta)) = (replay.drive.speed.as_deref(), replay.steer.as_deref()) else {
            return Err(Failure::input(anyhow!(
                "{name}: --steady needs the log's Ux and delta columns (log.Ux_column, log.delta_column)"
            )));
        };
        let input = SteadyInput { t: &replay.drive.t, ux, r, delta, ay, beta: channel("beta") };
        let rules = Steadiness { min_speed: replay.drive.min_speed, ..Steadiness::default() };
        let found = steady_segments(&input, &rules);
        points.push((name, found.len()));
        segments.extend(found);
    }
    Ok((segments, points))
}

/// The identification's result on the terminal (`lin` the config's linear
/// bicycle's understeer gradient, rad/g).
fn print_steady(fit: &vdsim_analysis::steady_state::SteadyFit, logs: usize, lin: f64) {
    let k = fit.understeer_gradient;
    println!(
        "steady-state identification (ISO 4138 constant-radius method) on {} segment(s) of {} log(s):",
        fit.segments.len(),
        logs
    );
    println!(
        "  understeer gradient K = {:.6} +- {:.6} rad/g (95%) = {:.4} +- {:.4} deg/g; the config's linear bicycle {:.6} rad/g",
        k.value,
        k.ci95,
        k.value.to_degrees(),
        k.ci95.to_degrees(),
        lin
    );
    match &fit.cornering_stiffness {
        Some((f, r)) => println!(
            "  cornering stiffness per wheel: front {:.0} +- {:.0} N/rad, rear {:.0} +- {:.0} N/rad (95%)",
            f.value, f.ci95, r.value, r.ci95
        ),
        None => println!("  (each axle's cornering stiffness needs the measured sideslip: log.compare.beta)"),
    }
}

fn steady(args: &FitArgs, base: &Config, fixed: &[vdsim_io::Override]) -> Result<(), Failure> {
    use vdsim_analysis::steady_state::fit_steady;
    let setup = FitSetup::new(&args.config, fixed.to_vec(), &[], Vec::new(), &args.logs, &[]).map_err(fit_failure)?;
    let logs = setup.every_log();
    let (segments, points) = steady_segments_of(&setup, &logs)?;
    let v = base.simulator.vehicle();
    let g = base.simulator.simulation().g;
    let n = segments.len();
    let Some(fit) = fit_steady(segments, v.m, v.a, v.b, g) else {
        return Err(Failure::run(anyhow!(
            "{n} steady segment(s) found (speed within 0.3 m/s and yaw rate within 3% for at least 1 s, |ay| >= 0.3 m/s^2): the regression needs at least 3 at different ay"
        )));
    };
    let k = fit.understeer_gradient;
    let lin = vdsim_analysis::linear::LinearBicycle::of_simulator(&base.simulator).understeer_gradient();
    let out_dir = args.out.clone().unwrap_or_else(|| PathBuf::from("vdsim-out").join(format!("{}-steady", base.name)));
    make_output_folder(&out_dir)?;
    let est = |e: &vdsim_analysis::steady_state::Estimate| json!({ "value": e.value, "std_error": e.std_error, "ci95": e.ci95 });
    let json = json!({
        "understeer_gradient": est(&k),
        "understeer_gradient_deg_per_g": k.value.to_degrees(),
        "intercept": fit.intercept,
        "config_understeer_gradient": lin,
        "cornering_stiffness": fit.cornering_stiffness.as_ref().map(|(f, r)| json!({ "front": est(f), "rear": est(r) })),
        "segments": fit.segments.iter().map(|s| json!({
            "t": [s.t.0, s.t.1], "samples": s.samples, "Ux": s.ux, "r": s.r, "delta": s.delta, "ay": s.ay, "beta": s.beta,
        })).collect::<Vec<_>>(),
        "logs": points.iter().map(|(n, c)| json!({ "log": n, "segments": c })).collect::<Vec<_>>(),
    });
    let mut files = vec![out_dir.join("steady.json")];
    write_json(&json, &files[0]).map_err(|e| Failure::run(anyhow!(e)))?;
    if let Some(format) = figure_format(args.plot) {
        let fig = steady_figure(&fit, v.a + v.b, g);
        files.extend(write_figures(&out_dir, &[fig], format, args.figures.size).map_err(Failure::run)?.0);
    }
    print_steady(&fit, logs.len(), lin);
    print_written(&out_dir, &files);
    Ok(())
}

/// delta - L r/Ux against ay/g at each steady segment, with the regression line.
fn steady_figure(fit: &vdsim_analysis::steady_state::SteadyFit, l: f64, g: f64) -> vdsim_plot::NamedFigure {
    use vdsim_plot::{Figure, Panel, Series, Stroke};
    let x: Vec<f64> = fit.segments.iter().map(|s| s.ay / g).collect();
    let y: Vec<f64> = fit.segments.iter().map(|s| (s.delta - l * s.r / s.ux).to_degrees()).collect();
    let (lo, hi) = x.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| (a.min(v), b.max(v)));
    let k = fit.understeer_gradient;
    let line = |a: f64| (fit.intercept + k.value * a).to_degrees();
    vdsim_plot::NamedFigure {
        name: "steady".into(),
        figure: Figure {
            title: "Steady-state segments: delta - L r/Ux against ay/g".into(),
            x_label: "ay/g [-]".into(),
            panels: vec![Panel {
                y_label: "delta - L r/Ux [deg]".into(),
                series: vec![
                    Series { label: "steady segments".into(), x, y, color: (0, 0, 0), stroke: Stroke::Points },
                    Series {
                        label: format!("K = {:.4} +- {:.4} deg/g (95%)", k.value.to_degrees(), k.ci95.to_degrees()),
                        x: vec![lo, hi],
                        y: vec![line(lo), line(hi)],
                        color: vdsim_plot::style::palette(1),
                        stroke: Stroke::Solid,
                    },
                ],
                ..Panel::default()
            }],
        },
    }
}
