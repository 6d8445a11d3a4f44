//! `summary.json`: the resolved configuration, what the run did, and the
//! min, max and final value of every signal.

use crate::Config;
use crate::atomic_file::{WriteError, write_atomic};
use serde_json::{Map, Value, json};
use std::path::Path;
use vdsim::{History, IntegratorKind, RunStats, Simulator};
use vdsim_analysis::stability::StabilityCheck;

/// The whole `summary.json` of a run of `config`: [`summary_json`] with the
/// integrator's counts, the stability checks, the step-response metrics (a
/// step steer) and the path tracking (a run with a path). What `vdsim run`
/// writes and the Python `Run.summary` holds.
pub fn run_summary(
    config: &Config,
    history: &History,
    stats: &RunStats,
    error: Option<&str>,
    checks: &[StabilityCheck],
) -> Value {
    summary_of(config, history, stats, error, checks, None)
}

/// [`run_summary`] of a run whose rows were streamed to its files
/// ([`HistoryStream`](crate::HistoryStream)): `tail` holds the last rows and
/// the statistics over every row. Without the whole history the step
/// response and the path tracking are not computed; `streamed` says so,
/// with the number of rows.
pub fn streamed_summary(
    config: &Config,
    tail: &History,
    rows: usize,
    stats: &RunStats,
    error: Option<&str>,
    checks: &[StabilityCheck],
) -> Value {
    summary_of(config, tail, stats, error, checks, Some(rows))
}

fn summary_of(
    config: &Config,
    history: &History,
    stats: &RunStats,
    error: Option<&str>,
    checks: &[StabilityCheck],
    streamed_rows: Option<usize>,
) -> Value {
    let sim = config.simulator.simulation();
    let output = match sim.output {
        vdsim::OutputMode::Grid => "grid",
        vdsim::OutputMode::Steps => "steps",
    };
    let mut warnings: Vec<String> = config.simulator.warnings().to_vec();
    let mut extras =
        vec![("integrator", integrator_json(sim.integrator, stats, output)), ("stability", stability_json(checks))];
    match streamed_rows {
        None => {
            if let Some((step, unsettled)) = step_response_json(&config.simulator, history) {
                extras.push(("step_response", step));
                warnings.extend(unsettled);
            }
            if let Some((tracking, warning)) = path_tracking_json(&config.simulator, history, error.is_none()) {
                extras.push(("path_tracking", tracking));
                warnings.extend(warning);
            }
            if let Some(log) = &config.log {
                extras.push(("replay", replay_json(log, history)));
            }
        }
        Some(rows) => {
            extras.push((
                "streamed",
                json!({ "rows": rows, "note": "rows streamed to the history file; no step_response, path_tracking or replay" }),
            ));
            if config.log.is_some() {
                // Only the last rows are in memory: errors over them would
                // pass for the log's.
                extras.push(("replay", Value::Null));
                warnings.push(streamed_replay_warning(rows));
            }
        }
    }
    extras.push(("warnings", json!(warnings)));
    if !config.tire_files.is_empty() {
        let files: Vec<Value> = config
            .tire_files
            .iter()
            .map(|f| json!({ "key": f.key, "file": f.path.display().to_string(), "defaulted": f.defaulted }))
            .collect();
        extras.push(("tire_files", Value::Array(files)));
    }
    summary_json(&config.resolved, &config.overrides, history, stats, error, extras)
}

/// Why a streamed run (too long to keep in memory) has no replay errors.
pub fn streamed_replay_warning(rows: usize) -> String {
    format!(
        "replay not computed: the run's {rows} rows were streamed to the history file and only its last ones are in memory, so errors against the log would cover a few samples of its end; compare on fewer rows (a larger simulation.dt, or simulation.record_every)"
    )
}

/// `summary.json`'s `replay`, for a run with a `[log]`: the log file, the
/// least speed compared, and for each compared channel (by history column)
/// the log's column, the unit, the RMS and largest error (simulated -
/// measured), when the largest occurs, the measured RMS and the samples
/// compared.
pub fn replay_json(log: &crate::config::LogReplay, history: &History) -> Value {
    let mut channels = Map::new();
    for e in log.drive.errors(history) {
        let unit = history.columns().iter().find(|q| q.name == e.column).map_or("", |q| q.unit);
        channels.insert(
            e.column.clone(),
            json!({
                "measured_column": e.measured_column,
                "unit": unit,
                "rms": e.rms,
                "max": e.max_abs,
                "t_max": e.t_max,
                "measured_rms": e.measured_rms,
                "samples": e.samples,
            }),
        );
    }
    json!({
        "file": log.file.display().to_string(),
        "min_speed": log.drive.min_speed,
        "samples": log.drive.t.len(),
        "channels": channels,
    })
}

/// `summary.json`'s `path_tracking`, for a run with a path.
fn path_tracking_json(sim: &Simulator, history: &History, completed: bool) -> Option<(Value, Option<String>)> {
    let path = sim.simulation().path.as_ref()?;
    let pt = vdsim_analysis::path_tracking::PathTracking::of(history, path, sim.vehicle(), completed)?;
    let end = history.column("t").and_then(|t| t.last().copied());
    let warning = pt.end_reached_at.zip(end).map(|(at, end)| {
        format!(
            "the car reached the end of the open path ({} m) at t = {} s and the run went on to {} s with no path: \
             path_tracking is measured up to the end (set simulation.t_end, or a longer or closed path)",
            vdsim::display::short(path.length()),
            vdsim::display::short(at),
            vdsim::display::short(end)
        )
    });
    let value = json!({
        "max_abs_e": pt.max_abs_e,
        "rms_e": pt.rms_e,
        "max_abs_dpsi": pt.max_abs_dpsi,
        "completed": pt.completed,
        "lap_time": pt.lap_time,
        "lap_time_target": vdsim_analysis::path_tracking::target_lap_time(path, &sim.simulation().speed),
        "cones_hit": pt.cones_hit,
        "path_length": path.length(),
        "closed": path.is_closed(),
        "end_reached_at": pt.end_reached_at,
    });
    Some((value, warning))
}

/// The summary of a run as JSON:
/// `{ "vdsim_version", "status" ("ok" or "failed"), "error" (if failed),
///    "overrides" (the `--set` given), "config" (resolved), "steps", "points", "evaluations",
///    "integration_seconds", "signals": { name: { "unit", "min", "t_min",
///    "max", "t_max", "final" } } }`.
pub fn summary_json(
    config: &toml::Table,
    overrides: &[String],
    history: &History,
    stats: &RunStats,
    error: Option<&str>,
    extras: Vec<(&str, Value)>,
) -> Value {
    let mut signals = Map::new();
    for (q, s) in history.stats().unwrap_or_default() {
        signals.insert(
            q.name.clone(),
            json!({
                "unit": q.unit,
                "min": s.min,
                "t_min": s.t_min,
                "max": s.max,
                "t_max": s.t_max,
                "final": s.final_value,
            }),
        );
    }
    let mut out = Map::new();
    out.insert("vdsim_version".into(), json!(env!("CARGO_PKG_VERSION")));
    out.insert("status".into(), json!(if error.is_some() { "failed" } else { "ok" }));
    if let Some(e) = error {
        out.insert("error".into(), json!(e));
    }
    out.insert("overrides".into(), json!(overrides));
    out.insert("config".into(), serde_json::to_value(config).unwrap_or(Value::Null));
    out.insert("steps".into(), json!(stats.steps));
    out.insert("points".into(), json!(stats.points));
    out.insert("evaluations".into(), json!(stats.evaluations));
    out.insert("rejected_steps".into(), json!(stats.rejected));
    out.insert("integration_seconds".into(), json!(stats.loop_seconds));
    for (key, value) in extras {
        out.insert(key.to_string(), value);
    }
    out.insert("signals".into(), Value::Object(signals));
    Value::Object(out)
}

/// Writes `value` as pretty JSON to the file `path`, atomically.
pub fn write_json(value: &Value, path: &Path) -> Result<(), WriteError> {
    write_atomic(path, |w| {
        serde_json::to_writer_pretty(&mut *w, value)?;
        w.write_all(b"\n")
    })
}

/// `summary.json`'s `stability`: one entry per check.
fn stability_json(checks: &[StabilityCheck]) -> Value {
    Value::Array(
        checks
            .iter()
            .map(|c| {
                json!({
                    "t": c.linearization.t,
                    "state": c.linearization.x,
                    "eigenvalues": c.linearization.eigenvalues.iter().map(|e| [e.re, e.im]).collect::<Vec<_>>(),
                    "dt": c.dt,
                    "max_stable_dt": c.max_stable_dt,
                    "stable": c.is_stable(),
                    "within_margin": c.is_within_margin(),
                    "growing_modes": c.growing_modes().iter().map(|e| [e.re, e.im]).collect::<Vec<_>>(),
                })
            })
            .collect(),
    )
}

/// `summary.json`'s `integrator`.
fn integrator_json(method: IntegratorKind, stats: &vdsim::RunStats, output: &str) -> Value {
    json!({
        "method": method.name(),
        "order": method.order(),
        "output": output,
        "accepted_steps": stats.steps,
        "rejected_steps": stats.rejected,
        "evaluations": stats.evaluations,
        "events": stats.events,
    })
}

/// `summary.json`'s `step_response`: for a step steer, the metrics of r, Uy
/// and ay (as in a sweep's rows), those that need a steady state null for a
/// signal that has not settled; and the warnings saying which. None (the
/// key absent) for any other steering.
fn step_response_json(sim: &Simulator, history: &History) -> Option<(Value, Vec<String>)> {
    let metrics = vdsim_analysis::key_figures::Metrics::of(history, sim.driver());
    if metrics.step.is_empty() {
        return None;
    }
    let mut out = serde_json::Map::new();
    for (name, m) in &metrics.step {
        let ok = metrics.settled(name);
        let steady = |v: Option<f64>| if ok { v } else { None };
        out.insert(
            name.to_string(),
            json!({
                "initial": m.initial,
                "steady_state": steady(Some(m.steady_state)),
                "rise_time": steady(m.rise_time),
                "response_time": steady(m.response_time),
                "peak": m.peak,
                "t_peak": m.t_peak,
                "overshoot_percent": steady(Some(m.overshoot_percent)),
                "settling_time": steady(Some(m.settling_time)),
                "settled": ok,
            }),
        );
    }
    Some((Value::Object(out), metrics.unsettled.into_iter().map(|(_, why)| why).collect()))
}
