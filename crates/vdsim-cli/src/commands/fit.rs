//! `vdsim fit`: a config's parameters fitted to measured drives (the
//! problem and the optimiser are `vdsim_sweep::fit`; here the arguments, the
//! table, fit.json and the figures).

use super::{figure_format, load_config, make_output_folder, parse_overrides, print_written, write_figures};
use crate::Failure;
use crate::args::FitArgs;
use anyhow::anyhow;
use serde_json::{Map, Value, json};
use std::path::{Path, PathBuf};
use std::time::Instant;
use vdsim_io::{Config, write_json};
use vdsim_plot::fit_figures::{fit_figure, residuals_figure};
use vdsim_sweep::fit::{FitError, FitParam, FitResult, FitSetup, fit as run_fit, log_override};

/// `path` as an absolute path (the log's override must not depend on the
/// config's folder).
fn absolute(path: &Path) -> Result<PathBuf, Failure> {
    std::path::absolute(path).map_err(|e| Failure::input(anyhow!("{}: {e}", path.display())))
}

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
    let params: Vec<FitParam> =
        args.params.iter().map(|p| FitParam::parse(p, &base).map_err(fit_failure)).collect::<Result<_, _>>()?;
    let logs = args.logs.iter().map(|l| absolute(l)).collect::<Result<Vec<_>, _>>()?;
    let holdout = args.holdout.iter().map(|l| absolute(l)).collect::<Result<Vec<_>, _>>()?;
    let setup = FitSetup {
        config: Some(args.config.clone()),
        fixed: fixed.clone(),
        logs,
        holdout,
        params,
        targets: args.targets.clone(),
    };
    let out_dir = args.out.clone().unwrap_or_else(|| PathBuf::from("vdsim-out").join(format!("{}-fit", base.name)));
    let start = Instant::now();
    let result = run_fit(&setup).map_err(fit_failure)?;
    let seconds = start.elapsed().as_secs_f64();
    make_output_folder(&out_dir)?;
    let mut files = vec![out_dir.join("fit.json")];
    write_json(&fit_json(&setup, &result, seconds), &files[0]).map_err(|e| Failure::run(anyhow!(e)))?;
    if let Some(format) = figure_format(args.plot) {
        let figs = figures(&setup, &result, &fixed)?;
        files.extend(write_figures(&out_dir, &figs, format, args.figures.size).map_err(Failure::run)?.0);
    }
    print_table(&setup, &result, seconds);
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
fn figures(
    setup: &FitSetup,
    result: &FitResult,
    fixed: &[vdsim_io::Override],
) -> Result<Vec<vdsim_plot::NamedFigure>, Failure> {
    let logs: Vec<(Option<PathBuf>, bool)> = if setup.logs.is_empty() {
        vec![(None, false)]
    } else {
        setup.logs.iter().cloned().map(|l| (Some(l), false)).collect()
    };
    let logs: Vec<(Option<PathBuf>, bool)> =
        logs.into_iter().chain(setup.holdout.iter().cloned().map(|l| (Some(l), true))).collect();
    let load = |log: Option<&Path>, params: &[vdsim_io::Override]| -> Result<(Config, vdsim::History), Failure> {
        let mut overrides = fixed.to_vec();
        overrides.extend(log.map(log_override));
        overrides.extend(params.iter().cloned());
        let config = load_config(setup.config.as_deref(), &overrides)?;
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
    let refs: Vec<(String, &vdsim::analysis::replay::MeasuredDrive, &vdsim::History)> =
        after_runs.iter().map(|(l, d, h)| (l.clone(), d, h)).collect();
    figs.push(residuals_figure(&refs, &setup.targets));
    Ok(figs)
}

/// fit.json: `params` (by name: start, value, std_error, determined),
/// `correlation` (in the order of params), `rms` (per log and target:
/// before, after, unit, samples, holdout), `weights`, `runs`, `seconds`,
/// `termination`, `converged`.
fn fit_json(setup: &FitSetup, result: &FitResult, seconds: f64) -> Value {
    let mut params = Map::new();
    for p in &result.params {
        params.insert(
            p.name.clone(),
            json!({ "start": p.start, "value": p.value, "std_error": p.std_error, "determined": p.determined }),
        );
    }
    let rms: Vec<Value> = result
        .rms
        .iter()
        .map(|r| {
            json!({ "log": r.log, "holdout": r.holdout, "target": r.target, "unit": r.unit,
                    "before": r.before, "after": r.after, "samples": r.samples })
        })
        .collect();
    let weights: Map<String, Value> =
        setup.targets.iter().zip(&result.weights).map(|(t, w)| (t.clone(), json!(w))).collect();
    json!({
        "params": params,
        "param_order": result.params.iter().map(|p| p.name.clone()).collect::<Vec<_>>(),
        "correlation": result.correlation,
        "rms": rms,
        "weights": weights,
        "runs": result.runs,
        "evaluations": result.evaluations,
        "seconds": seconds,
        "termination": result.termination,
        "converged": result.converged,
        "config": setup.config.as_ref().map(|c| c.display().to_string()),
    })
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
    println!("  {:<24} {:>14} {:>14} {:>14}", "parameter", "start", "value", "std error");
    for p in &result.params {
        let se = match p.std_error {
            Some(e) => format!("{e:.6e}"),
            None => "poorly determined".into(),
        };
        println!("  {:<24} {:>14.6} {:>14.6} {:>14}", p.name, p.start, p.value, se);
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
