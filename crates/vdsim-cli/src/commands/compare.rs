//! `vdsim compare`: several configs, or one config with `--vary`, run side by
//! side; each run's files in its own subfolder, overlay figures, a table.

use super::{
    Outcome, discard_if_created, figure_format, load_config, make_output_folder, parse_overrides, replace_plots,
    simulate, write_run_files,
};
use crate::Failure;
use crate::args::{FigureArgs, PlotFormat};
use anyhow::{Context, anyhow};
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use vdsim_io::{Config, Override, write_atomic};
use vdsim_plot::{FigureOptions, Run, overlay_figures};
use vdsim_sweep::{Metrics, combinations};

/// One run of the comparison.
struct Member {
    label: String,
    folder: String,
    config: Config,
}

/// Short distinct names of the config files: their stems, or parent/stem where
/// stems repeat.
fn file_labels(paths: &[PathBuf]) -> Vec<String> {
    let stem = |p: &Path| p.file_stem().map_or_else(|| p.display().to_string(), |s| s.to_string_lossy().into_owned());
    let stems: Vec<String> = paths.iter().map(|p| stem(p)).collect();
    paths
        .iter()
        .zip(&stems)
        .map(|(p, s)| {
            if stems.iter().filter(|t| *t == s).count() > 1 {
                let parent =
                    p.parent().and_then(|d| d.file_name()).map_or(String::new(), |d| d.to_string_lossy().into_owned());
                format!("{parent}/{s}")
            } else {
                s.clone()
            }
        })
        .collect()
}

/// A folder name from a label: letters, digits and `._=-` kept, the rest `_`.
fn folder_name(label: &str) -> String {
    label.chars().map(|c| if c.is_ascii_alphanumeric() || "._=-".contains(c) { c } else { '_' }).collect()
}

/// Every run of the comparison, checked before any runs: each config (or
/// the built-in one) with each combination of the `--vary` values, labelled
/// by what sets it apart.
fn members(configs: &[PathBuf], vary: &[String], set: &[String]) -> Result<Vec<Member>, Failure> {
    let base = parse_overrides(set)?;
    let lists: Vec<Vec<Override>> =
        vary.iter().map(|v| Override::parse_list(v).map_err(Failure::input)).collect::<Result<_, _>>()?;
    let leaves: Vec<&str> = lists.iter().filter_map(|l| l.first()).map(Override::leaf).collect();
    let ambiguous = |leaf: &str| leaves.iter().filter(|l| **l == leaf).count() > 1;
    vdsim_sweep::count_combinations(&lists).map_err(|e| Failure::input(anyhow!(e)))?;
    let combos = combinations(&lists);
    let paths: Vec<Option<&Path>> =
        if configs.is_empty() { vec![None] } else { configs.iter().map(|p| Some(p.as_path())).collect() };
    let names = if configs.is_empty() { vec!["default".to_string()] } else { file_labels(configs) };
    let mut members: Vec<Member> = Vec::new();
    for (path, name) in paths.iter().zip(&names) {
        for combo in &combos {
            let mut overrides = base.clone();
            overrides.extend(combo.iter().cloned());
            let config = load_config(*path, &overrides)?;
            let mut parts = Vec::new();
            if paths.len() > 1 {
                parts.push(name.clone());
            }
            for o in combo {
                let key = if ambiguous(o.leaf()) { o.key.as_str() } else { o.leaf() };
                parts.push(format!("{key}={}", o.value_text()));
            }
            let label = parts.join(", ");
            let mut folder = folder_name(&label);
            if members.iter().any(|m| m.folder == folder) {
                folder = format!("{}-{folder}", members.len() + 1);
            }
            members.push(Member { label, folder, config });
        }
    }
    if members.len() < 2 {
        return Err(Failure::input(anyhow!(
            "compare needs at least two runs: give two or more config files, or --vary KEY=V1,V2,..."
        )));
    }
    Ok(members)
}

pub fn compare(
    configs: &[PathBuf],
    vary: &[String],
    out: Option<&Path>,
    plot: PlotFormat,
    figures: &FigureArgs,
    set: &[String],
    allow_unstable: bool,
) -> Result<(), Failure> {
    let members = members(configs, vary, set)?;
    let out_dir = out.map_or_else(|| PathBuf::from("vdsim-out/compare"), Path::to_path_buf);
    super::check_plots_folder(&out_dir)?;
    let created = make_output_folder(&out_dir)?;
    let outcomes: Vec<Outcome> = members.iter().map(|m| simulate(&m.config, &m.label, allow_unstable)).collect();
    let result = write_all(&out_dir, &members, &outcomes, plot, figures);
    let plots = match result {
        Ok(p) => p,
        Err(e) => {
            discard_if_created(&out_dir, created);
            return Err(Failure::run(e));
        }
    };
    print_table(&members, &outcomes);
    println!(
        "wrote {}/{{{}}}",
        out_dir.display(),
        members.iter().map(|m| m.folder.as_str()).collect::<Vec<_>>().join(", ")
    );
    if let Some((files, seconds)) = plots {
        println!(
            "plots: {} overlay figures in {:.0} ms -> {}",
            files.len(),
            seconds * 1e3,
            out_dir.join("plots").display()
        );
    }
    let failed: Vec<String> = members
        .iter()
        .zip(&outcomes)
        .filter_map(|(m, o)| o.error.as_ref().map(|e| format!("{}: {e}", m.label)))
        .collect();
    if failed.is_empty() {
        Ok(())
    } else {
        Err(Failure::run(anyhow!("{} run(s) failed: {}", failed.len(), failed.join("; "))))
    }
}

type Plots = Option<(Vec<PathBuf>, f64)>;

fn write_all(
    out_dir: &Path,
    members: &[Member],
    outcomes: &[Outcome],
    plot: PlotFormat,
    figures: &FigureArgs,
) -> anyhow::Result<Plots> {
    for (m, o) in members.iter().zip(outcomes) {
        let dir = out_dir.join(&m.folder);
        std::fs::create_dir_all(&dir).with_context(|| format!("cannot create {}", dir.display()))?;
        write_run_files(&dir, &m.config, o)?;
    }
    // The earlier comparison's figures go before its table is replaced.
    super::retire_earlier(out_dir, &[], &["plots"])?;
    write_table(&out_dir.join("compare.csv"), members, outcomes)?;
    let Some(format) = figure_format(plot) else {
        return replace_plots(&out_dir.join("plots"), &[], None, figures.size);
    };
    // Overlay only the columns every run has, and say which were left out.
    let (shared, left_out) = shared_columns(outcomes.iter().map(|o| &o.history));
    if !left_out.is_empty() {
        eprintln!("note: columns not in every run, left out of the overlays: {}", left_out.join(", "));
    }
    let shared: Vec<&str> = shared.iter().map(String::as_str).collect();
    let histories: Vec<_> = outcomes.iter().map(|o| o.history.select(&shared)).collect();
    let runs: Vec<Run> = members
        .iter()
        .zip(&histories)
        .map(|(m, h)| Run { label: &m.label, history: h, simulator: &m.config.simulator })
        .collect();
    let figs = overlay_figures(&runs, FigureOptions { degrees: figures.degrees(false) });
    replace_plots(&out_dir.join("plots"), &figs, Some(format), figures.size)
}

/// The columns every history has (in the first history's order), and the
/// others, sorted.
fn shared_columns<'a>(histories: impl IntoIterator<Item = &'a vdsim::History>) -> (Vec<String>, Vec<String>) {
    let sets: Vec<Vec<String>> =
        histories.into_iter().map(|h| h.columns().iter().map(|q| q.name.clone()).collect()).collect();
    let Some(first) = sets.first() else { return (Vec::new(), Vec::new()) };
    let shared: Vec<String> = first.iter().filter(|c| sets.iter().all(|s| s.contains(c))).cloned().collect();
    let all: BTreeSet<&String> = sets.iter().flatten().collect();
    let left_out = all.into_iter().filter(|c| !shared.contains(c)).cloned().collect();
    (shared, left_out)
}

/// The key figures of a run (the sweep's): steady r (its final value), peak
/// r, peak ay, final Uy; None where the run lacks the column.
fn key_figures(m: &Member, o: &Outcome) -> [Option<f64>; 4] {
    let k = Metrics::of(&o.history, m.config.simulator.driver());
    [k.steady_r, k.peak_r, k.peak_ay, k.final_uy]
}

const HEADINGS: [&str; 4] = ["steady r [rad/s]", "peak r [rad/s]", "peak ay [m/s^2]", "final Uy [m/s]"];

fn print_table(members: &[Member], outcomes: &[Outcome]) {
    let width = members.iter().map(|m| m.label.len()).max().unwrap_or(3).max(3);
    print!("{:<width$}", "run");
    for h in HEADINGS {
        print!("  {h:>16}");
    }
    println!();
    for (m, o) in members.iter().zip(outcomes) {
        print!("{:<width$}", m.label);
        for v in key_figures(m, o) {
            match v {
                Some(v) => print!("  {v:>16.6}"),
                None => print!("  {:>16}", "-"),
            }
        }
        if o.error.is_some() {
            print!("  (failed)");
        }
        println!();
    }
}

fn write_table(path: &Path, members: &[Member], outcomes: &[Outcome]) -> anyhow::Result<()> {
    write_atomic(path, |w| {
        writeln!(w, "run,status,steady_r,peak_r,peak_ay,final_Uy")?;
        for (m, o) in members.iter().zip(outcomes) {
            let cells: Vec<String> =
                key_figures(m, o).iter().map(|v| v.map_or(String::new(), |x| x.to_string())).collect();
            let status = if o.error.is_some() { "failed" } else { "ok" };
            writeln!(w, "\"{}\",{status},{}", m.label.replace('"', "\"\""), cells.join(","))?;
        }
        Ok(())
    })?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use vdsim::{History, Quantity, Sink};

    fn history(names: &[&str]) -> History {
        let mut h = History::new();
        let qs: Vec<Quantity> = std::iter::once(Quantity::new("t", "s", "time"))
            .chain(names.iter().map(|n| Quantity::new(n, "1", n)))
            .collect();
        h.begin(&qs, 1);
        h
    }

    #[test]
    fn overlays_keep_the_shared_columns_and_name_the_rest() {
        let (a, b) = (history(&["Uy", "r", "Ux"]), history(&["Uy", "r", "omega_lf"]));
        let (shared, left_out) = shared_columns([&a, &b]);
        assert_eq!(shared, ["t", "Uy", "r"]);
        assert_eq!(left_out, ["Ux", "omega_lf"]);
    }

    #[test]
    fn folder_names_are_safe() {
        assert_eq!(folder_name("hw1, tmodel=fiala"), "hw1__tmodel=fiala");
        assert_eq!(folder_name("a/b"), "a_b");
    }
}
