//! `vdsim run`: simulate, write history.csv and summary.json, print a summary.

use super::load_config;
use crate::Failure;
use anyhow::{Context, anyhow};
use std::path::{Path, PathBuf};
use vdsim::{History, Model, RunStats, SimError};
use vdsim_io::{Config, summary_json, write_history, write_json};

pub fn run(config_path: Option<&Path>, out: Option<&Path>) -> Result<(), Failure> {
    let config = load_config(config_path)?;
    let out_dir = out.map_or_else(|| PathBuf::from("vdsim-out").join(&config.name), Path::to_path_buf);
    if out_dir.exists() && !out_dir.is_dir() {
        return Err(Failure::input(anyhow!("output folder {} exists and is not a folder", out_dir.display())));
    }
    let mut history = History::new();
    let result = config.simulator.run(&mut history);
    let (stats, sim_error) = match &result {
        Ok(stats) => (*stats, None),
        Err(SimError::NonFinite { stats, .. }) => (*stats, result.as_ref().err()),
    };
    let message = sim_error.map(ToString::to_string);
    let summary = summary_json(&config.resolved, &history, &stats, message.as_deref());
    write_outputs(&out_dir, &history, &summary).map_err(Failure::run)?;
    match sim_error {
        None => {
            print_summary(&config, &history, &stats, &out_dir);
            Ok(())
        }
        Some(e) => {
            Err(Failure::run(anyhow!("{e}; the history up to there is in {}", out_dir.join("history.csv").display())))
        }
    }
}

/// Writes both files into `dir`, creating it if needed. If anything fails, the
/// files written so far are removed, and the folder too if this call made it.
fn write_outputs(dir: &Path, history: &History, summary: &serde_json::Value) -> anyhow::Result<()> {
    let created = !dir.exists();
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create output folder {}", dir.display()))?;
    let history_path = dir.join("history.csv");
    let summary_path = dir.join("summary.json");
    let result = write_history(history, &history_path)
        .map_err(anyhow::Error::from)
        .and_then(|()| write_json(summary, &summary_path).map_err(anyhow::Error::from));
    if result.is_err() && created {
        let _ = std::fs::remove_file(&history_path);
        let _ = std::fs::remove_dir(dir);
    }
    result
}

fn print_summary(config: &Config, history: &History, stats: &RunStats, out_dir: &Path) {
    let sim = config.simulator.simulation();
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
    let Some(all) = history.stats() else { return };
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
