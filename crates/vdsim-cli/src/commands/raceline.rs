//! `vdsim raceline CFG --track FILE --method ...`: a racing line on a
//! closed track and the lap the config's car drives on it.

use super::{
    figure_format, load_vehicle_config, make_output_folder, parse_overrides, print_written, replace_plots,
    retire_earlier,
};
use crate::Failure;
use crate::args::{LineMethod, RacelineArgs};
use anyhow::anyhow;
use serde_json::json;
use std::path::PathBuf;
use std::time::Instant;
use vdsim::display::short;
use vdsim::path::track::Track;
use vdsim_analysis::raceline::{Method, RacelineError, RacelineSettings, optimise};
use vdsim_io::raceline_files::{raceline_csv, raceline_json};
use vdsim_io::{Config, write_atomic, write_json};

/// The track: `--track`, else the config's `[track]`; and how to name it.
fn the_track(args: &RacelineArgs, config: &Config) -> Result<(Track, String), Failure> {
    match (&args.track, &config.track) {
        (Some(file), _) => {
            let track = vdsim_io::track_csv::read_track(file, true).map_err(Failure::input)?;
            Ok((track, file.display().to_string()))
        }
        (None, Some(track)) => {
            let file = config.resolved.get("track").and_then(|t| t.get("file")).and_then(|f| f.as_str());
            Ok((track.clone(), file.unwrap_or("[track]").to_string()))
        }
        (None, None) => Err(Failure::input(anyhow!(
            "no track: give --track FILE (a CSV of x_m, y_m, w_tr_right_m, w_tr_left_m) or a [track] in the config"
        ))),
    }
}

/// The settings from the arguments and the car's width.
fn settings(args: &RacelineArgs, config: &Config) -> Result<RacelineSettings, Failure> {
    let width_opt = match (args.width_opt, config.simulator.vehicle().width) {
        (Some(w), _) if w.is_finite() && w > 0.0 => w,
        (Some(w), _) => return Err(Failure::input(anyhow!("--width-opt {w}: must be finite and > 0 (m)"))),
        (None, Some(width)) => width + 1.4,
        (None, None) => {
            return Err(Failure::input(anyhow!(
                "the line keeps the car's width and a margin clear of the edges: give vehicle.width (m; \
                 --width-opt is then vehicle.width + 1.4 m) or --width-opt"
            )));
        }
    };
    if !(args.spacing.is_finite() && args.spacing >= 0.5 && args.spacing <= 50.0) {
        return Err(Failure::input(anyhow!("--spacing {}: must be between 0.5 and 50 (m)", args.spacing)));
    }
    Ok(RacelineSettings { width_opt, spacing: args.spacing, ..RacelineSettings::for_width(0.0) })
}

/// `config` driving `line` at its lap's speeds, for a lap and a bit.
fn driving(config: &Config, line: &vdsim_analysis::raceline::Raceline) -> Result<Config, Failure> {
    let steer = config.resolved.get("driver").and_then(|d| d.get("steer_mode")).and_then(|m| m.as_str());
    if steer != Some("lanekeeping") {
        return Err(Failure::input(anyhow!(
            "--drive follows the line with the config's driver: give driver.steer_mode = \"lanekeeping\" \
             (and, with simulation.longitudinal = true, torque_mode = \"speed_control\"); it is {}",
            steer.map_or("absent".into(), |m| format!("\"{m}\""))
        )));
    }
    let sim = &config.simulator;
    let mut simulation = sim.simulation().clone();
    simulation.path = Some(std::sync::Arc::new(line.path.clone()));
    let speeds = vdsim::Table1D::new(line.samples[0].clone(), line.lap.v.clone()).map_err(Failure::run)?;
    simulation.speed = vdsim::Speed::AlongPath(speeds);
    simulation.t_end = simulation.t_start + 1.1 * line.lap.lap_time + 2.0;
    let simulator = vdsim::Simulator::new(sim.vehicle().clone(), simulation, sim.driver().clone(), *sim.initial())
        .map_err(Failure::input)?;
    Ok(Config { simulator, ..config.clone() })
}

/// Drives the line (see [`driving`]) into `dir`: the lap time and the path
/// error, as JSON for raceline.json, and the files written.
fn drive(
    config: &Config,
    line: &vdsim_analysis::raceline::Raceline,
    dir: &std::path::Path,
    allow_unstable: bool,
) -> Result<(serde_json::Value, Vec<PathBuf>), Failure> {
    let driven = driving(config, line)?;
    let outcome = super::simulate(&driven, "", allow_unstable);
    make_output_folder(dir)?;
    super::write_run_files(dir, &driven, &outcome).map_err(Failure::run)?;
    if let Some(error) = &outcome.error {
        return Err(Failure::run(anyhow!(
            "driving the line: {}",
            super::failure_message(error, &outcome, dir, &driven)
        )));
    }
    let path = driven.simulator.simulation().path.as_ref().expect("the line");
    let tracking =
        vdsim_analysis::path_tracking::PathTracking::of(&outcome.history, path, driven.simulator.vehicle(), true)
            .ok_or_else(|| Failure::run(anyhow!("the drive recorded no path coordinates")))?;
    let lap = tracking.lap_time;
    let json = json!({
        "lap_time_s": lap,
        "lap_time_estimate_s": line.lap.lap_time,
        "lap_time_ratio": lap.map(|t| t / line.lap.lap_time),
        "max_abs_e_m": tracking.max_abs_e,
        "rms_e_m": tracking.rms_e,
        "warning": lap.is_none().then_some("the car did not complete the lap in 1.1 times the estimate plus 2 s"),
    });
    Ok((json, vec![dir.join(super::history_files(&driven)), dir.join("summary.json")]))
}

/// Finds the line, writes its files and figures, prints what it came to.
pub fn raceline(args: &RacelineArgs) -> Result<(), Failure> {
    let overrides = parse_overrides(&args.set.set)?;
    let config = load_vehicle_config(args.config.as_deref(), &overrides)?;
    let (track, track_name) = the_track(args, &config)?;
    let settings = settings(args, &config)?;
    let method = match args.method {
        LineMethod::Shortest => Method::Shortest,
        LineMethod::MinCurvature => Method::MinCurvature,
        LineMethod::MinTime => Method::MinTime,
    };
    let car = config.lap_car();
    let start = Instant::now();
    let line = optimise(&track, &car, method, &settings).map_err(|e| match e {
        RacelineError::Narrow { .. } | RacelineError::Open => Failure::input(e),
        other => Failure::run(other),
    })?;
    let seconds = start.elapsed().as_secs_f64();
    let out = args.out.clone().unwrap_or_else(|| PathBuf::from("vdsim-out").join(format!("{}-raceline", config.name)));
    make_output_folder(&out)?;
    retire_earlier(&out, &["raceline.csv", "raceline.json"], &[]).map_err(Failure::run)?;
    let track_json = json!({ "file": track_name, "length_m": track.length(), "points": track.points().0.len() });
    let mut report = raceline_json(&line, &car, &settings, &track_json, seconds);
    let driven = if args.drive {
        let (json, written) = drive(&config, &line, &out.join("drive"), args.guard.allow_unstable)?;
        report["drive"] = json;
        Some(written)
    } else {
        retire_earlier(&out, &[], &["drive"]).map_err(Failure::run)?;
        None
    };
    let mut files = write_line(args, &out, &line, &report, &track, &car, &config.name)?;
    print_summary(&line, &report, &track_name, seconds);
    files.extend(driven.unwrap_or_default());
    print_written(&out, &files);
    Ok(())
}

/// Writes raceline.csv, raceline.json and the figures into `out`; the
/// files written.
fn write_line(
    args: &RacelineArgs,
    out: &std::path::Path,
    line: &vdsim_analysis::raceline::Raceline,
    report: &serde_json::Value,
    track: &Track,
    car: &vdsim_analysis::lap::LapCar,
    name: &str,
) -> Result<Vec<PathBuf>, Failure> {
    let csv = raceline_csv(line);
    let mut files = vec![out.join("raceline.csv"), out.join("raceline.json")];
    write_atomic(&files[0], |w| w.write_all(csv.as_bytes())).map_err(Failure::run)?;
    write_json(report, &files[1]).map_err(Failure::run)?;
    let [s, east, north, _, kappa] = &line.samples;
    let (v, ax, ay) = (&line.lap.v, &line.lap.ax, &line.lap.ay);
    let data = vdsim_plot::track_figures::LineData { s, east, north, kappa, v, ax, ay };
    let title = format!("{} line, {name}", line.method.name());
    let figures = vdsim_plot::track_figures::raceline_figures(track, &data, car, &title);
    let written = replace_plots(&out.join("plots"), &figures, figure_format(args.plot), args.figures.size)
        .map_err(Failure::run)?;
    files.extend(written.map(|(f, _)| f).unwrap_or_default());
    Ok(files)
}

/// Prints the line's lap and solve, and the drive's if there was one.
fn print_summary(line: &vdsim_analysis::raceline::Raceline, report: &serde_json::Value, track: &str, seconds: f64) {
    let round = |v: f64, scale: f64| short((v * scale).round() / scale);
    println!(
        "{} line on {track}: lap {} s over {} m (v {} to {} m/s); {} programs in {} s, the line at least {} m from the edges",
        line.method.name(),
        round(line.lap.lap_time, 1000.0),
        round(line.path.length(), 10.0),
        round(report["v_min_mps"].as_f64().unwrap_or(0.0), 10.0),
        round(report["v_max_mps"].as_f64().unwrap_or(0.0), 10.0),
        line.iterations,
        round(seconds, 1000.0),
        round(line.clearance, 100.0),
    );
    if let Some(d) = report.get("drive") {
        let number = |k: &str, scale: f64| d[k].as_f64().map_or("null".into(), |v| round(v, scale));
        println!(
            "driven: lap {} s against the estimate's {} s (ratio {}), path error at most {} m (rms {} m)",
            number("lap_time_s", 1000.0),
            number("lap_time_estimate_s", 1000.0),
            number("lap_time_ratio", 10000.0),
            number("max_abs_e_m", 1000.0),
            number("rms_e_m", 1000.0),
        );
    }
}
