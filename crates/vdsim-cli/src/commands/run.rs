//! `vdsim run`: simulate, write history.csv, summary.json and plots/, print a
//! summary.

use super::{
    Outcome, discard_if_created, figure_format, load_config, make_output_folder, parse_overrides, simulate,
    write_figures, write_run_files,
};
use crate::Failure;
use crate::args::{FigureArgs, PlotFormat};
use anyhow::anyhow;
use std::path::{Path, PathBuf};
use vdsim::Model;
use vdsim_io::Config;
use vdsim_plot::{FigureOptions, run_figures};

pub fn run(
    config_path: Option<&Path>,
    out: Option<&Path>,
    plot: PlotFormat,
    figures: &FigureArgs,
    set: &[String],
) -> Result<(), Failure> {
    let config = load_config(config_path, &parse_overrides(set)?)?;
    let out_dir = out.map_or_else(|| PathBuf::from("vdsim-out").join(&config.name), Path::to_path_buf);
    let created = make_output_folder(&out_dir)?;
    let outcome = simulate(&config, "");
    let written = write_run_files(&out_dir, &config, &outcome).and_then(|()| {
        let Some(format) = figure_format(plot) else { return Ok(None) };
        let figs = run_figures(&outcome.history, &config.simulator, FigureOptions { degrees: figures.deg });
        write_figures(&out_dir.join("plots"), &figs, format, figures.size).map(Some)
    });
    let plots = match written {
        Ok(p) => p,
        Err(e) => {
            discard_if_created(&out_dir, created);
            return Err(Failure::run(e));
        }
    };
    match &outcome.error {
        None => {
            print_summary(&config, &outcome, &out_dir);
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
        Some(e) => Err(Failure::run(anyhow!(
            "{e}; the history up to there is in {}, its last {} points in {}",
            out_dir.join("history.csv").display(),
            super::FAILURE_POINTS,
            out_dir.join("failure.csv").display()
        ))),
    }
}

fn print_summary(config: &Config, outcome: &Outcome, out_dir: &Path) {
    let sim = config.simulator.simulation();
    let stats = &outcome.stats;
    println!(
        "vdsim: {} model, {} tires, {} steer, {}: {} steps of {} s to t = {} s, {:.2} ms in the step loop",
        sim.vmodel.name(),
        sim.tmodel.name(),
        config.simulator.driver().steer.name(),
        sim.integrator.name(),
        stats.steps,
        sim.dt,
        sim.time(stats.steps),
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
    println!("wrote {}/{{history.csv, summary.json}}", out_dir.display());
}
