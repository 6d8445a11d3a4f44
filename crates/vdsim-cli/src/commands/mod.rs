//! One module per subcommand, and what they share: loading configs, running,
//! writing a run's folder and figures.

mod analyze;
mod check;
mod compare;
mod convert;
mod explain;
mod fishhook;
mod fit;
mod plot;
mod raceline;
mod run;
mod stability;
mod standard_test;
mod sweep;
mod tire;
mod tire_fit;
mod track;

use crate::Failure;
use crate::args::{Command, PlotFormat};
use anyhow::{Context, anyhow};
use std::path::{Path, PathBuf};
use std::time::Instant;
use vdsim::{History, RunStats, SimError};
use vdsim_io::{Config, Override, run_summary, write_atomic, write_history, write_json};
use vdsim_plot::{Format, NamedFigure, Size};

/// Runs `command`.
pub fn dispatch(command: Command) -> Result<(), Failure> {
    match command {
        Command::Run { config, out, plot, trace, stream, figures, output, set, guard } => {
            let set = output.overrides(&set.set);
            let outputs = run::Outputs { plot, trace, stream };
            run::run(config.as_deref(), out.as_deref(), outputs, &figures, &set, guard.allow_unstable)
        }
        Command::Compare { configs, vary, out, plot, figures, output, set, guard } => {
            let set = output.overrides(&set.set);
            compare::compare(&configs, &vary, out.as_deref(), plot, &figures, &set, guard.allow_unstable)
        }
        Command::Plot { files, y, x, out, figures } => plot::plot(&files, &y, &x, &out, &figures),
        Command::Sweep { config, vary, out, keep_histories, threads, plot, figures, set, guard } => {
            sweep::sweep(&sweep::SweepArgs {
                config: config.as_deref(),
                vary: &vary,
                out: out.as_deref(),
                keep_histories,
                threads,
                plot,
                figures: &figures,
                set: &set.set,
                allow_unstable: guard.allow_unstable,
            })
        }
        Command::Track(args) => track::track(&args),
        Command::Raceline(args) => raceline::raceline(&args),
        Command::Analyze { analysis } => analyze::analyze(analysis),
        Command::Test { test } => standard_test::test(test),
        Command::Check { config, set } => check::check(config.as_deref(), &set.set),
        Command::Fit(args) => fit::fit(&args),
        Command::Explain { topic, markdown } => explain::explain(topic.as_deref(), markdown),
        Command::Convert { script } => convert::convert(&script),
        Command::Completions { shell } => {
            let mut command = <crate::args::Args as clap::CommandFactory>::command();
            clap_complete::generate(shell, &mut command, "vdsim", &mut std::io::stdout());
            Ok(())
        }
        Command::Man => {
            let command = <crate::args::Args as clap::CommandFactory>::command();
            clap_mangen::Man::new(command)
                .render(&mut std::io::stdout())
                .map_err(|e| Failure::run(anyhow!("writing the man page: {e}")))
        }
        Command::Tire { action: Some(crate::args::TireAction::Fit(args)), .. } => tire_fit::tire_fit(&args),
        Command::Tire { file, fz, points, fit_fiala, out, plot, figures, .. } => {
            let file = file.expect("clap requires the file without a subcommand");
            let job = match points {
                Some(points) => tire::Job::Points(points),
                None if fit_fiala => tire::Job::FitFiala,
                None => tire::Job::Curves,
            };
            tire::tire(&file, &fz, job, out.as_deref(), plot, &figures)
        }
    }
}

/// Parses `--set` texts; errors are bad input.
pub fn parse_overrides(set: &[String]) -> Result<Vec<Override>, Failure> {
    set.iter().map(|s| Override::parse(s).map_err(Failure::input)).collect()
}

/// The config at `path` (or the built-in one) with `overrides`; errors are
/// bad input, named by what gave the value: the `--set` whose key the error
/// is about, else the file (or the built-in config).
pub fn load_config(path: Option<&Path>, overrides: &[Override]) -> Result<Config, Failure> {
    load_by(path, overrides, Config::load_with)
}

/// As [`load_config`], for a command that defines the driver itself (a
/// standard test): `[driver]` may be absent.
pub fn load_vehicle_config(path: Option<&Path>, overrides: &[Override]) -> Result<Config, Failure> {
    load_by(path, overrides, Config::load_vehicle)
}

type Loader = fn(Option<&Path>, &[Override]) -> Result<Config, vdsim_io::ConfigError>;

fn load_by(path: Option<&Path>, overrides: &[Override], load: Loader) -> Result<Config, Failure> {
    load(path, overrides).map_err(|e| {
        let origin = path.map_or_else(|| "the built-in config".to_string(), |p| p.display().to_string());
        let what = vdsim_io::config::blame(&e, &origin, overrides);
        Failure::input(anyhow::Error::new(e).context(what))
    })
}

/// Creates the output folder `dir` (bad input if it cannot be made). Returns
/// whether this call created it.
pub fn make_output_folder(dir: &Path) -> Result<bool, Failure> {
    if dir.exists() && !dir.is_dir() {
        return Err(Failure::input(anyhow!("output folder {} exists and is not a folder", dir.display())));
    }
    let created = !dir.exists();
    std::fs::create_dir_all(dir)
        .with_context(|| format!("cannot create output folder {}", dir.display()))
        .map_err(Failure::input)?;
    if created {
        crate::interrupt::created_folder(dir);
    } else {
        // Left by an earlier run killed before it could clean up (SIGKILL).
        vdsim_io::atomic_file::remove_stale_temporaries(dir);
    }
    Ok(created)
}

/// A finished (or failed) run.
pub struct Outcome {
    /// Every recorded point.
    pub history: History,
    /// What the run did.
    pub stats: RunStats,
    /// Why it stopped early, if it did.
    pub error: Option<SimError>,
    /// Linear stability checks along the run (fixed-step methods).
    pub stability: Vec<vdsim_analysis::stability::StabilityCheck>,
}

/// Runs `config` to the end or to its first wayward value, behind the
/// stability guard ([`vdsim_analysis::stability::run_checked`]): a step outside the
/// method's stability region fails the run, at the initial state before it
/// starts, unless `allow_unstable`; then each such check is a warning on
/// stderr instead. `label` prefixes the warnings (for comparisons).
pub fn simulate(config: &Config, label: &str, allow_unstable: bool) -> Outcome {
    let mut live = vdsim_io::LiveHistory::new();
    let run = simulate_into(config, label, allow_unstable, &mut live, vdsim_io::LiveHistory::history);
    Outcome { history: live.into_history(), stats: run.stats, error: run.error, stability: run.checks }
}

/// [`simulate`] into any sink; `states` gives the recorded states the
/// checks along the run look at ([`vdsim_analysis::stability::run_checked_into`]).
pub fn simulate_into<S: vdsim::Sink>(
    config: &Config,
    label: &str,
    allow_unstable: bool,
    sink: &mut S,
    states: impl Fn(&S) -> &History,
) -> vdsim_analysis::stability::CheckedRun {
    let run = vdsim_analysis::stability::run_checked_into(&config.simulator, sink, allow_unstable, states);
    if allow_unstable {
        for w in run.checks.iter().filter_map(stability::warning) {
            if label.is_empty() { eprintln!("{w}") } else { eprintln!("{label}: {w}") }
        }
    }
    run
}

/// Removes `path` if it exists (a file of an earlier run that no longer
/// applies).
pub fn remove_stale(path: &Path) -> anyhow::Result<()> {
    if path.exists() {
        std::fs::remove_file(path).with_context(|| format!("cannot remove {}", path.display()))?;
    }
    Ok(())
}

/// The message of a failed run: the error, where its history is, and for a
/// step outside the stability region how to run anyway.
pub fn failure_message(error: &SimError, outcome: &Outcome, dir: &Path, config: &Config) -> String {
    let mut text = error.to_string();
    if matches!(error, SimError::Unstable { .. }) {
        text.push_str(" (or pass --allow-unstable to run anyway)");
    }
    if !outcome.history.is_empty() {
        text.push_str(&format!(
            "; the history up to there is in {}, its last {FAILURE_POINTS} points in {}",
            history_paths(dir, config),
            dir.join("failure.csv").display()
        ));
    }
    text
}

/// Points of a failed run kept in `failure.csv`.
pub const FAILURE_POINTS: usize = 50;

/// Writes the history (`history.csv`, `history.parquet` or both, by the
/// config's output format) and `summary.json` of a run into `dir` (which
/// exists), and for a run that went wayward `failure.csv`, its last 50
/// points. A run that never started (the stability guard at t = 0) writes
/// only `summary.json`; files of an earlier run in `dir` that no longer
/// apply are removed.
pub fn write_run_files(dir: &Path, config: &Config, outcome: &Outcome) -> anyhow::Result<()> {
    let format = config.output_format;
    if !outcome.history.is_empty() && format.csv() {
        write_history(&outcome.history, &dir.join("history.csv"))?;
    }
    if !outcome.history.is_empty() && format.parquet() {
        vdsim_io::write_history_parquet(&outcome.history, &dir.join("history.parquet"))?;
    }
    let message = outcome.error.as_ref().map(ToString::to_string);
    let summary = run_summary(config, &outcome.history, &outcome.stats, message.as_deref(), &outcome.stability);
    write_run_rest(dir, config, outcome, &summary)
}

/// What a run writes besides its history files, once they are written:
/// `failure.csv` (the last points of a failed run) and `summary.json` into
/// `dir`; history files of a format not asked for, or of a run without
/// rows, and files of an earlier run that no longer apply are removed.
pub fn write_run_rest(
    dir: &Path,
    config: &Config,
    outcome: &Outcome,
    summary: &serde_json::Value,
) -> anyhow::Result<()> {
    let (format, has_rows) = (config.output_format, !outcome.history.is_empty());
    for (name, wanted) in [("history.csv", format.csv()), ("history.parquet", format.parquet())] {
        if !(wanted && has_rows) {
            remove_stale(&dir.join(name))?;
        }
    }
    let failure = dir.join("failure.csv");
    if outcome.error.is_some() && has_rows {
        write_history(&outcome.history.tail(FAILURE_POINTS), &failure)?;
    } else {
        remove_stale(&failure)?;
    }
    write_json(summary, &dir.join("summary.json"))?;
    Ok(())
}

/// The history file(s) of a run of `config` in `dir`: `dir/history.csv`,
/// `dir/history.parquet` or `dir/{history.csv, history.parquet}`.
pub fn history_paths(dir: &Path, config: &Config) -> String {
    match config.output_format {
        vdsim_io::OutputFormat::Both => format!("{}/{{{}}}", dir.display(), history_files(config)),
        _ => dir.join(history_files(config)).display().to_string(),
    }
}

/// The history files a run of `config` writes: `history.csv`,
/// `history.parquet` or both.
pub fn history_files(config: &Config) -> &'static str {
    match config.output_format {
        vdsim_io::OutputFormat::Csv => "history.csv",
        vdsim_io::OutputFormat::Parquet => "history.parquet",
        vdsim_io::OutputFormat::Both => "history.csv, history.parquet",
    }
}

/// The figure format for `--plot`, or None for no figures.
pub fn figure_format(plot: PlotFormat) -> Option<Format> {
    match plot {
        PlotFormat::Png => Some(Format::Png),
        PlotFormat::Svg => Some(Format::Svg),
        PlotFormat::None => None,
    }
}

/// Prints what a command wrote: `wrote DIR/{a.json, b.png, ...}` (paths
/// inside `dir` by their names relative to it).
pub fn print_written(dir: &Path, files: &[PathBuf]) {
    let names: Vec<String> = files.iter().map(|f| f.strip_prefix(dir).unwrap_or(f).display().to_string()).collect();
    match names.as_slice() {
        [] => {}
        [one] => println!("wrote {}", dir.join(one).display()),
        _ => println!("wrote {}/{{{}}}", dir.display(), names.join(", ")),
    }
}

/// Renders and writes `figures` into `dir` (created if needed), each file
/// atomically. Returns the files written and the seconds it took.
pub fn write_figures(
    dir: &Path,
    figures: &[NamedFigure],
    format: Format,
    size: Size,
) -> anyhow::Result<(Vec<PathBuf>, f64)> {
    let start = Instant::now();
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    let mut written = Vec::new();
    for f in figures {
        let bytes = f.figure.render(format, size).with_context(|| format!("figure {}", f.name))?;
        let path = dir.join(format!("{}.{}", f.name, format.extension()));
        write_atomic(&path, |w| w.write_all(&bytes))?;
        written.push(path);
    }
    Ok((written, start.elapsed().as_secs_f64()))
}

/// Replaces the folder `plots` with `figures` (or, for `format` None, removes
/// it): the figures are written into a sibling temporary folder, the old
/// folder removed and the new one renamed into place, so a rerun never mixes
/// old figures with new ones. Returns the files written and the seconds it
/// took.
pub fn replace_plots(
    plots: &Path,
    figures: &[NamedFigure],
    format: Option<Format>,
    size: Size,
) -> anyhow::Result<Option<(Vec<PathBuf>, f64)>> {
    let remove_old = || -> anyhow::Result<()> {
        if plots.is_dir() {
            std::fs::remove_dir_all(plots).with_context(|| format!("cannot remove the old {}", plots.display()))?;
        }
        Ok(())
    };
    let Some(format) = format else {
        remove_old()?;
        return Ok(None);
    };
    let name = plots.file_name().map_or("plots".into(), |n| n.to_string_lossy().into_owned());
    let temporary = plots.with_file_name(format!(".{name}.tmp{}", std::process::id()));
    let _registered = vdsim_io::atomic_file::pending(&temporary);
    let _ = std::fs::remove_dir_all(&temporary);
    let written = write_figures(&temporary, figures, format, size).and_then(|(files, seconds)| {
        remove_old()?;
        std::fs::rename(&temporary, plots).with_context(|| format!("cannot rename into {}", plots.display()))?;
        let files = files.iter().filter_map(|f| f.file_name()).map(|f| plots.join(f)).collect();
        Ok((files, seconds))
    });
    if written.is_err() {
        let _ = std::fs::remove_dir_all(&temporary);
    }
    written.map(Some)
}

/// Fails (bad input) if `dir/plots` exists and is not a folder: the figures
/// could not go there, and that is known before anything runs.
pub fn check_plots_folder(dir: &Path) -> Result<(), Failure> {
    let plots = dir.join("plots");
    if plots.exists() && !plots.is_dir() {
        return Err(Failure::input(anyhow!("{} exists and is not a folder; the figures go there", plots.display())));
    }
    Ok(())
}

/// Removes the files a run writes into `dir` (after an output step failed,
/// so that nothing complete-looking is left).
pub fn remove_run_files(dir: &Path) {
    for name in ["history.csv", "history.parquet", "failure.csv", "summary.json"] {
        let _ = std::fs::remove_file(dir.join(name));
    }
}

/// Before a command writes its results into `dir`, a folder an earlier
/// command left: removes the earlier `files` and `folders` this one writes
/// again, so that if this one is interrupted the folder holds none of them
/// rather than an earlier summary or figures of a run it no longer holds
/// (a history file is taken over by the run's own, see
/// [`vdsim_io::HistoryStream`]).
pub fn retire_earlier(dir: &Path, files: &[&str], folders: &[&str]) -> anyhow::Result<()> {
    for name in files {
        remove_stale(&dir.join(name))?;
    }
    for name in folders {
        let folder = dir.join(name);
        if folder.is_dir() {
            std::fs::remove_dir_all(&folder)
                .with_context(|| format!("cannot remove the earlier {}", folder.display()))?;
        }
    }
    Ok(())
}

/// Removes `dir` and everything in it if `created`, after a failed write.
pub fn discard_if_created(dir: &Path, created: bool) {
    if created {
        let _ = std::fs::remove_dir_all(dir);
    }
}
