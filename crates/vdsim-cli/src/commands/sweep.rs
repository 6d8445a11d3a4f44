//! `vdsim sweep`: every combination of the --vary values, in parallel.

use super::{figure_format, load_config, make_output_folder, parse_overrides, replace_plots};
use crate::Failure;
use crate::args::{FigureArgs, PlotFormat};
use anyhow::{Context, anyhow};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::time::Instant;
use vdsim_io::{Override, write_atomic, write_history};
use vdsim_plot::sweep_figures::{SweepMetric, SweepTable, sweep_figures};
use vdsim_sweep::{SweepOptions, check_cases, combinations, count_combinations, csv_text, sweep as run_sweep};

/// A progress bar on a terminal; hidden otherwise.
fn progress_bar(runs: usize) -> ProgressBar {
    let bar = ProgressBar::new(runs as u64);
    if std::io::stderr().is_terminal() {
        bar.set_style(
            ProgressStyle::with_template("{bar:40} {pos}/{len} runs, {elapsed} elapsed, about {eta} to go")
                .unwrap_or_else(|_| ProgressStyle::default_bar()),
        );
    } else {
        bar.set_draw_target(ProgressDrawTarget::hidden());
    }
    bar
}

/// Writes `sweep.csv` and, with `keep_histories`, each run's history under
/// `runs/NNNN/`.
fn write_results(
    out_dir: &Path,
    keys: &[String],
    results: &[vdsim_sweep::RunResult],
    keep_histories: bool,
) -> anyhow::Result<()> {
    let text = csv_text(keys, results);
    write_atomic(&out_dir.join("sweep.csv"), |w| w.write_all(text.as_bytes()))?;
    if keep_histories {
        for (i, r) in results.iter().enumerate() {
            if let Some(h) = &r.history {
                let dir = out_dir.join("runs").join(format!("{:04}", i + 1));
                std::fs::create_dir_all(&dir).with_context(|| format!("cannot create {}", dir.display()))?;
                write_history(h, &dir.join("history.csv"))?;
            }
        }
    }
    Ok(())
}

/// What `vdsim sweep` was asked.
pub struct SweepArgs<'a> {
    pub config: Option<&'a Path>,
    pub vary: &'a [String],
    pub out: Option<&'a Path>,
    pub keep_histories: bool,
    pub threads: Option<usize>,
    pub plot: PlotFormat,
    pub figures: &'a FigureArgs,
    pub set: &'a [String],
    pub allow_unstable: bool,
}

/// The sweep's key figures per run, for its figures.
fn sweep_table(keys: &[String], results: &[vdsim_sweep::RunResult]) -> SweepTable {
    let metric =
        |name: &str, unit: &str, meaning: &str, f: &dyn Fn(&vdsim_analysis::key_figures::Metrics) -> Option<f64>| {
            SweepMetric {
                name: name.into(),
                unit: unit.into(),
                meaning: meaning.into(),
                values: results.iter().map(|r| r.metrics.as_ref().and_then(f)).collect(),
            }
        };
    // A run whose yaw rate had not settled has no point in the step metrics'
    // figures (sweep.csv's `warnings` says why).
    let step = |m: &vdsim_analysis::key_figures::Metrics| {
        m.step.iter().find(|(n, _)| *n == "r" && m.settled(n)).map(|(_, s)| *s)
    };
    SweepTable {
        keys: keys.to_vec(),
        key_units: keys.iter().map(|k| vdsim_io::config::units::unit_of(k).unwrap_or("").to_string()).collect(),
        cases: results.iter().map(|r| r.case.iter().map(|o| o.value_text()).collect()).collect(),
        metrics: vec![
            metric("steady_r", "rad/s", "Final yaw rate", &|m| m.steady_r),
            metric("peak_r", "rad/s", "Peak yaw rate", &|m| m.peak_r),
            metric("peak_ay", "m/s^2", "Peak lateral acceleration", &|m| m.peak_ay),
            metric("final_Uy", "m/s", "Final lateral velocity", &|m| m.final_uy),
            metric("r_rise_time", "s", "Yaw-rate rise time (10 to 90%)", &|m| step(m)?.rise_time),
            metric("r_overshoot_percent", "%", "Yaw-rate overshoot", &|m| step(m).map(|s| s.overshoot_percent)),
            metric("r_settling_time", "s", "Yaw-rate settling time (2%)", &|m| step(m).map(|s| s.settling_time)),
        ],
    }
}

/// Every case's config checked before anything runs: bad input is exit 2,
/// as for `run` and `compare`, with no folder made.
fn every_case_valid(
    config_path: Option<&Path>,
    fixed: &[Override],
    cases: &[Vec<Override>],
    threads: Option<usize>,
) -> Result<(), Failure> {
    let Some(bad) = check_cases(config_path, fixed, cases, threads)
        .context("cannot start the worker threads")
        .map_err(Failure::run)?
    else {
        return Ok(());
    };
    let values: Vec<&str> = bad.case.iter().map(|o| o.text.as_str()).collect();
    Err(Failure::input(anyhow::Error::new(bad.error).context(format!(
        "run {} of the sweep ({})",
        bad.index + 1,
        values.join(", ")
    ))))
}

pub fn sweep(args: &SweepArgs) -> Result<(), Failure> {
    let SweepArgs { config: config_path, vary, out, keep_histories, threads, plot, figures, set, allow_unstable } =
        *args;
    let fixed = parse_overrides(set)?;
    let lists: Vec<Vec<Override>> =
        vary.iter().map(|v| Override::parse_list(v).map_err(Failure::input)).collect::<Result<_, _>>()?;
    // The base config must be valid before anything runs.
    let config = load_config(config_path, &fixed)?;
    if threads == Some(0) {
        return Err(Failure::input(anyhow!("`--threads` must be at least 1")));
    }
    let keys: Vec<String> = lists.iter().filter_map(|l| l.first()).map(|o| o.key.clone()).collect();
    count_combinations(&lists).map_err(|e| Failure::input(anyhow!(e)))?;
    let cases = combinations(&lists);
    every_case_valid(config_path, &fixed, &cases, threads)?;
    let out_dir =
        out.map_or_else(|| PathBuf::from("vdsim-out").join(format!("{}-sweep", config.name)), Path::to_path_buf);
    make_output_folder(&out_dir)?;
    let bar = progress_bar(cases.len());
    let start = Instant::now();
    let options = SweepOptions { keep_histories, threads, allow_unstable };
    let results = run_sweep(config_path, &fixed, &cases, options, &|| bar.inc(1))
        .context("cannot start the worker threads")
        .map_err(Failure::run)?;
    bar.finish_and_clear();
    let seconds = start.elapsed().as_secs_f64();
    // The earlier sweep's figures go before its table is replaced.
    super::retire_earlier(&out_dir, &[], &["plots"]).map_err(Failure::run)?;
    write_results(&out_dir, &keys, &results, keep_histories).map_err(Failure::run)?;
    let figs = sweep_figures(&sweep_table(&keys, &results));
    let plots =
        replace_plots(&out_dir.join("plots"), &figs, figure_format(plot), figures.size).map_err(Failure::run)?;
    let failed = results.iter().filter(|r| r.error.is_some()).count();
    println!(
        "sweep: {} runs ({}) in {:.2} s, {:.1} runs/s; {} failed",
        results.len(),
        keys.join(" x "),
        seconds,
        results.len() as f64 / seconds.max(1e-9),
        failed
    );
    let mut files = vec![out_dir.join("sweep.csv")];
    files.extend(plots.map(|(f, _)| f).unwrap_or_default());
    super::print_written(&out_dir, &files);
    if failed > 0 {
        let first = results.iter().find_map(|r| r.error.as_deref()).unwrap_or("");
        return Err(Failure::run(anyhow!(
            "{failed} of {} runs failed (see sweep.csv); the first: {first}",
            results.len()
        )));
    }
    Ok(())
}
