//! `summary.json`: the resolved configuration, what the run did, and the
//! min, max and final value of every signal.

use crate::atomic_file::{WriteError, write_atomic};
use serde_json::{Map, Value, json};
use std::path::Path;
use vdsim::{History, RunStats};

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
