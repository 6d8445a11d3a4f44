//! Warnings and summary entries from the linear stability checks.

use serde_json::{Value, json};
use vdsim::display::short;
use vdsim::stability::StabilityCheck;
use vdsim::{History, IntegratorKind, Simulator};

/// The warning for a step outside the stability region, if it is (runs with
/// `--allow-unstable`).
pub fn warning(check: &StabilityCheck) -> Option<String> {
    if check.is_within_margin() {
        return None;
    }
    let eig: Vec<String> = check.linearization.eigenvalues.iter().map(|c| vdsim::display::complex(*c)).collect();
    let max = check.max_stable_dt.unwrap_or(f64::NAN);
    Some(format!(
        "warning: simulation.dt = {} s is outside {}'s stability region at t = {} s: the linearised model's eigenvalues are [{}] 1/s, and the largest stable dt is {:.4e} s (set by {}). Use dt <= {:.4e} s, or integrator = \"dopri5\" (--allow-unstable: run anyway).",
        short(check.dt),
        check.method.name(),
        short(check.linearization.t),
        eig.join(", "),
        max,
        check.limiting.map_or("-".into(), vdsim::display::complex),
        max
    ))
}

/// `summary.json`'s `stability`: one entry per check.
pub fn to_json(checks: &[StabilityCheck]) -> Value {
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
pub fn integrator_json(method: IntegratorKind, stats: &vdsim::RunStats, output: &str) -> Value {
    json!({
        "method": method.name(),
        "order": method.order(),
        "output": output,
        "accepted_steps": stats.steps,
        "rejected_steps": stats.rejected,
        "evaluations": stats.evaluations,
    })
}

/// `summary.json`'s `step_response`: for a step steer, the metrics of r, Uy
/// and ay (as in a sweep's rows); None (the key absent) for any other steering.
pub fn step_response_json(sim: &Simulator, history: &History) -> Option<Value> {
    let metrics = vdsim_sweep::Metrics::of(history, sim.driver());
    if metrics.step.is_empty() {
        return None;
    }
    let mut out = serde_json::Map::new();
    for (name, m) in metrics.step {
        out.insert(
            name.to_string(),
            json!({
                "initial": m.initial,
                "steady_state": m.steady_state,
                "rise_time": m.rise_time,
                "response_time": m.response_time,
                "peak": m.peak,
                "t_peak": m.t_peak,
                "overshoot_percent": m.overshoot_percent,
                "settling_time": m.settling_time,
            }),
        );
    }
    Some(Value::Object(out))
}
