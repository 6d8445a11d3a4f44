//! `vdsim run`: simulate, write history.csv (or .parquet), summary.json and plots/, print a
//! summary.

use super::{
    Outcome, check_plots_folder, discard_if_created, figure_format, load_config, make_output_folder, parse_overrides,
    remove_run_files, replace_plots, write_run_rest,
};
use crate::Failure;
use crate::args::{FigureArgs, PlotFormat};
use anyhow::anyhow;
use std::path::{Path, PathBuf};
use vdsim::Model;
use vdsim_io::Config;
use vdsim_plot::{FigureOptions, run_figures};

/// What a run writes besides its summary: figures, a trace, and whether the
/// rows stream to the history files.
pub struct Outputs {
    /// `--plot`.
    pub plot: PlotFormat,
    /// `--trace T0:T1`.
    pub trace: Option<(f64, f64)>,
    /// `--stream`.
    pub stream: bool,
}

/// A history above this size streams to its files (with `--plot none`).
const STREAM_ABOVE_BYTES: f64 = 256.0 * 1024.0 * 1024.0;

/// A rerun into an earlier run's folder (`created` false): everything that
/// run left is registered first, so that an interrupt from here on removes
/// it (and whatever this run has written under those names by then); then
/// the summary, figures and the other format's history go. Interrupted, the
/// folder is empty, or (before this point) the earlier run whole: never a
/// summary or figures of a run it does not hold. The guards last the run.
fn retire_earlier_run(
    config: &Config,
    out_dir: &Path,
    created: bool,
) -> Result<Vec<vdsim_io::atomic_file::PendingGuard>, Failure> {
    let earlier: Vec<_> = ["summary.json", "failure.csv", "plots", "history.csv", "history.parquet"]
        .iter()
        .map(|name| out_dir.join(name))
        .filter(|path| !created && path.exists())
        .map(|path| vdsim_io::atomic_file::pending(&path))
        .collect();
    if !created {
        let other_history = match (config.output_format.csv(), config.output_format.parquet()) {
            (true, false) => vec!["history.parquet"],
            (false, true) => vec!["history.csv"],
            _ => Vec::new(),
        };
        let mut files = vec!["summary.json", "failure.csv"];
        files.extend(other_history);
        super::retire_earlier(out_dir, &files, &["plots"]).map_err(Failure::run)?;
    }
    Ok(earlier)
}

/// The run's figures (and the replay's, with a log).
fn figures_of(config: &Config, history: &vdsim::History, figures: &FigureArgs) -> Vec<vdsim_plot::NamedFigure> {
    let opts = FigureOptions { degrees: figures.degrees(false) };
    let mut figs = run_figures(history, &config.simulator, opts);
    if let Some(log) = &config.log {
        figs.extend(vdsim_plot::run_figures::replay_figure(history, &log.drive, opts));
    }
    figs
}

pub fn run(
    config_path: Option<&Path>,
    out: Option<&Path>,
    outputs: Outputs,
    figures: &FigureArgs,
    set: &[String],
    allow_unstable: bool,
) -> Result<(), Failure> {
    let Outputs { plot, trace, stream } = outputs;
    let config = load_config(config_path, &parse_overrides(set)?)?;
    let out_dir = out.map_or_else(|| PathBuf::from("vdsim-out").join(&config.name), Path::to_path_buf);
    check_plots_folder(&out_dir)?;
    let created = make_output_folder(&out_dir)?;
    let _earlier = retire_earlier_run(&config, &out_dir, created)?;
    let sim = config.simulator.simulation();
    let bytes = (sim.steps() / sim.record_every + 2) as f64 * (config.simulator.columns().len() + 2) as f64 * 8.0;
    if plot == PlotFormat::None && trace.is_none() && (stream || bytes > STREAM_ABOVE_BYTES) {
        return run_streamed(&config, &out_dir, created, allow_unstable);
    }
    let (outcome, summary) = match simulate_writing(&config, &out_dir, allow_unstable) {
        Ok(done) => done,
        Err(e) => {
            remove_run_files(&out_dir);
            discard_if_created(&out_dir, created);
            return Err(Failure::run(e));
        }
    };
    if let Some(window) = trace {
        print_trace(&config, &outcome.history, window);
    }
    let written = write_run_rest(&out_dir, &config, &outcome, &summary).and_then(|()| {
        // No figures of a run that never started; none of an earlier run either.
        let format = figure_format(plot).filter(|_| !outcome.history.is_empty());
        let figs = if format.is_some() { figures_of(&config, &outcome.history, figures) } else { Vec::new() };
        replace_plots(&out_dir.join("plots"), &figs, format, figures.size)
    });
    let plots = match written {
        Ok(p) => p,
        Err(e) => {
            remove_run_files(&out_dir);
            discard_if_created(&out_dir, created);
            return Err(Failure::run(e));
        }
    };
    report(&config, &outcome, &out_dir, plots, &summary)
}

/// Runs `config`, its history written to the files in `out_dir` while the
/// run goes on ([`vdsim_io::HistoryStream::keeping_whole`]) and kept for
/// the summary and the figures: the outcome and its summary, once the
/// history files are in place.
fn simulate_writing(
    config: &Config,
    out_dir: &Path,
    allow_unstable: bool,
) -> anyhow::Result<(super::Outcome, serde_json::Value)> {
    let mut stream = vdsim_io::HistoryStream::keeping_whole(out_dir, config.output_format);
    let run = super::simulate_into(config, "", allow_unstable, &mut stream, |s| s.state_samples());
    // The writer has merged the statistics while the run went; it finishes
    // the files (the last row group, the footer) while the summary is made.
    stream.settle();
    let message = run.error.as_ref().map(ToString::to_string);
    let summary = vdsim_io::run_summary(config, stream.state_samples(), &run.stats, message.as_deref(), &run.checks);
    let history = stream.commit()?;
    let outcome = super::Outcome { history, stats: run.stats, error: run.error, stability: run.checks };
    Ok((outcome, summary))
}

/// The end of a run whose files are written: the printed summary (and the
/// figures written), or the failure's message.
fn report(
    config: &Config,
    outcome: &Outcome,
    out_dir: &Path,
    plots: Option<(Vec<PathBuf>, f64)>,
    summary: &serde_json::Value,
) -> Result<(), Failure> {
    // summary.json's warnings: the config's, a step response that had not
    // settled, an open path driven past its end.
    for w in summary["warnings"].as_array().into_iter().flatten().filter_map(|w| w.as_str()) {
        eprintln!("warning: {w}");
    }
    match &outcome.error {
        None => {
            print_summary(config, outcome, out_dir);
            if summary.get("streamed").is_none() {
                // (A streamed run's replay is not computed; its warning says why.)
                print_replay(config, &outcome.history);
            }
            if let Some((files, seconds)) = plots {
                println!(
                    "plots: {} figures in {:.0} ms -> {}",
                    files.len(),
                    seconds * 1e3,
                    out_dir.join("plots").display()
                );
            }
            Ok(())
        }
        Some(e) => Err(Failure::run(anyhow!(super::failure_message(e, outcome, out_dir, config)))),
    }
}

/// A run whose rows go to the history files block by block
/// ([`vdsim_io::HistoryStream`]): memory for one block, whatever the run's
/// length. The stability checks along the run look at a sample of the
/// states; the summary has the statistics over every row, without the step
/// response and path tracking (which need the whole history).
fn run_streamed(config: &Config, out_dir: &Path, created: bool, allow_unstable: bool) -> Result<(), Failure> {
    let states = config.simulator.states().to_vec();
    let mut stream = vdsim_io::HistoryStream::new(out_dir, config.output_format, super::FAILURE_POINTS, &states);
    let run = super::simulate_into(config, "", allow_unstable, &mut stream, |s| s.state_samples());
    let rows = stream.rows();
    let written = stream.commit().map_err(anyhow::Error::from).and_then(|tail| {
        let failure = out_dir.join("failure.csv");
        if run.error.is_some() && !tail.is_empty() {
            vdsim_io::write_history(&tail, &failure)?;
        } else {
            super::remove_stale(&failure)?;
        }
        for (name, wanted) in
            [("history.csv", config.output_format.csv()), ("history.parquet", config.output_format.parquet())]
        {
            if !wanted || rows == 0 {
                super::remove_stale(&out_dir.join(name))?;
            }
        }
        let message = run.error.as_ref().map(ToString::to_string);
        let summary = vdsim_io::streamed_summary(config, &tail, rows, &run.stats, message.as_deref(), &run.checks);
        vdsim_io::write_json(&summary, &out_dir.join("summary.json"))?;
        replace_plots(&out_dir.join("plots"), &[], None, Default::default())?;
        Ok((Outcome { history: tail, stats: run.stats, error: run.error, stability: run.checks }, summary))
    });
    let (outcome, summary) = match written {
        Ok(o) => o,
        Err(e) => {
            remove_run_files(out_dir);
            discard_if_created(out_dir, created);
            return Err(Failure::run(e));
        }
    };
    report(config, &outcome, out_dir, None, &summary)
}

fn print_summary(config: &Config, outcome: &Outcome, out_dir: &Path) {
    let sim = config.simulator.simulation();
    let stats = &outcome.stats;
    println!(
        "vdsim: {} model, {} tires, {} steer, {}: {}, {} evaluations, {} points to t = {} s, {:.2} ms in the step loop",
        sim.vmodel.name(),
        config.simulator.tire().name(),
        config.simulator.driver().steer.name(),
        sim.integrator.name(),
        if sim.integrator.stability_function().is_some() {
            format!("{} steps of {} s", stats.steps, sim.dt)
        } else {
            match stats.events {
                0 => format!("{} steps ({} rejected)", stats.steps, stats.rejected),
                n => format!("{} steps ({} rejected, {n} events located)", stats.steps, stats.rejected),
            }
        },
        stats.evaluations,
        stats.points,
        outcome.history.column("t").and_then(|t| t.last()).copied().unwrap_or(0.0),
        stats.loop_seconds * 1e3,
    );
    let Some(all) = outcome.history.stats() else { return };
    let mut shown: Vec<&str> = config.simulator.states().iter().map(|q| q.name.as_str()).collect();
    shown.push("ay");
    println!("  {:<14} {:>13} {:>13} {:>9}", "", "final", "peak", "at t [s]");
    for (q, s) in all.iter().filter(|(q, _)| shown.contains(&q.name.as_str())) {
        println!(
            "  {:<14} {:>13.6} {:>13.6} {:>9.3}",
            format!("{} [{}]", q.name, q.unit),
            s.final_value,
            s.peak(),
            s.t_peak()
        );
    }
    print_lap(config, outcome);
    println!("wrote {}/{{{}, summary.json}}", out_dir.display(), super::history_files(config));
}

/// For a run that lapped a closed path: the lap time beside its speed
/// target's (a line's own speeds, or the profile), and the path error.
fn print_lap(config: &Config, outcome: &Outcome) {
    let sim = &config.simulator;
    let Some(path) = sim.simulation().path.as_ref() else { return };
    let Some(pt) = vdsim_analysis::path_tracking::PathTracking::of(&outcome.history, path, sim.vehicle(), true) else {
        return;
    };
    let Some(lap) = pt.lap_time else { return };
    let short = |v: f64, scale: f64| vdsim::display::short((v * scale).round() / scale);
    let target = vdsim_analysis::path_tracking::target_lap_time(path, &sim.simulation().speed)
        .map_or(String::new(), |t| {
            format!(" (the speed target's {} s, ratio {})", short(t, 1000.0), short(lap / t, 10000.0))
        });
    println!("  lap {} s{target}; path error at most {} m", short(lap, 1000.0), short(pt.max_abs_e, 1000.0));
}

/// For a run with a `[log]`: each compared channel's error against the log.
fn print_replay(config: &Config, history: &vdsim::History) {
    let Some(log) = &config.log else { return };
    let errors = log.drive.errors(history);
    println!("replay of {} (samples at >= {} m/s):", log.file.display(), log.drive.min_speed);
    for e in errors {
        let unit = history.columns().iter().find(|q| q.name == e.column).map_or("", |q| q.unit);
        println!(
            "  {:<6} against {}: RMS error {} {unit} (measured RMS {}), max {} at t = {} s, {} samples",
            e.column,
            e.measured_column,
            vdsim::display::readable(e.rms),
            vdsim::display::readable(e.measured_rms),
            vdsim::display::readable(e.max_abs),
            vdsim::display::time(e.t_max),
            e.samples
        );
    }
}

/// Every recorded point with t in `window`: the blocks' inputs and outputs in
/// the loop's order, then the step to the next point. The points are
/// re-evaluated in order from the first, so each sees the memory (load
/// transfer's accelerations) the point before it left.
fn print_trace(config: &Config, history: &vdsim::History, (t0, t1): (f64, f64)) {
    let sim = &config.simulator;
    let names: Vec<&str> = sim.states().iter().map(|q| q.name.as_str()).collect();
    let (Some(t), Some(columns)) =
        (history.column("t"), names.iter().map(|n| history.column(n)).collect::<Option<Vec<_>>>())
    else {
        return;
    };
    let last = t.iter().rposition(|&tk| tk <= t1 + 1e-12).map_or(0, |k| k + 1);
    let rows: Vec<(f64, Vec<f64>)> = (0..last).map(|k| (t[k], columns.iter().map(|c| c[k]).collect())).collect();
    let mut shown = 0;
    for (k, evaluation) in sim.replay(&rows).into_iter().enumerate() {
        if t[k] < t0 - 1e-12 {
            continue;
        }
        println!("t = {} s", vdsim::display::time(t[k]));
        match evaluation {
            Ok(signals) => println!("{}", sim.layout().trace(&signals)),
            Err(fault) => println!("  {fault}"),
        }
        if k + 1 < t.len() {
            let next: Vec<String> = names
                .iter()
                .zip(&columns)
                .map(|(n, c)| format!("{n} = {}", vdsim::display::readable(c[k + 1])))
                .collect();
            println!(
                "  integrate   ({}, h = {} s) -> {} at t = {} s",
                sim.simulation().integrator.name(),
                trim(format!("{:.9}", t[k + 1] - t[k])),
                next.join(", "),
                vdsim::display::time(t[k + 1])
            );
        }
        shown += 1;
    }
    if shown == 0 {
        println!("trace: no recorded point with {t0} <= t <= {t1} s");
    }
}

/// `0.001000000` -> `0.001`.
fn trim(s: String) -> String {
    if s.contains('.') { s.trim_end_matches('0').trim_end_matches('.').to_string() } else { s }
}
