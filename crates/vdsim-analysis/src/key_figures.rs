//! A run's key figures: the final and peak yaw rate, the peak lateral
//! acceleration, the final lateral velocity, and for a step steer the
//! step-response metrics of r, Uy and ay. What a sweep's rows, a comparison's
//! table and `summary.json` report.

use crate::step_response::{StepMetrics, settled, step_metrics};
use vdsim::{Driver, History, StepSteer};

/// The key figures of a run.
#[derive(Clone, Debug, PartialEq)]
pub struct Metrics {
    /// Final yaw rate, rad/s.
    pub steady_r: Option<f64>,
    /// Yaw rate of largest magnitude, rad/s.
    pub peak_r: Option<f64>,
    /// Lateral acceleration of largest magnitude, m/s^2.
    pub peak_ay: Option<f64>,
    /// Final lateral velocity, m/s.
    pub final_uy: Option<f64>,
    /// Step-response metrics of r, Uy and ay (step steers only).
    pub step: Vec<(&'static str, StepMetrics)>,
    /// The signals of `step` that had not settled by the run's end, with
    /// why: their steady state, and every metric measured from it (rise,
    /// response and settling times, overshoot), are not results (their peak
    /// is).
    pub unsettled: Vec<(&'static str, String)>,
}

/// Settled, for a step's metrics: over the last [`SETTLE_WINDOW`] s of the
/// run (at most the last quarter after the step) the signal stays within
/// [`SETTLE_TOLERANCE`] of its change around its final value.
pub const SETTLE_WINDOW: f64 = 1.0;
/// See [`SETTLE_WINDOW`]: 0.5% of the change.
pub const SETTLE_TOLERANCE: f64 = 5e-3;

/// Why `y` (at times `t`) has not settled after a step at `t_step` with the
/// metrics `m` ([`SETTLE_WINDOW`]); None if it has.
pub fn unsettled(t: &[f64], y: &[f64], t_step: f64, m: &StepMetrics, name: &str) -> Option<String> {
    let end = *t.last()?;
    let window = SETTLE_WINDOW.min(0.25 * (end - t_step));
    settled(t, y, m.steady_state - m.initial, window, SETTLE_TOLERANCE).err().map(|worst| {
        format!(
            "{name} has not settled by the end (t = {} s): it still moves by {:.1}% of its change over the last {} s, \
             so its steady state, rise, response and settling times and overshoot are left out",
            vdsim::display::short(end),
            100.0 * worst,
            vdsim::display::short(window)
        )
    })
}

impl Metrics {
    /// The figures of `history` for the run of `driver`.
    pub fn of(history: &History, driver: &Driver) -> Metrics {
        let stats = history.stats().unwrap_or_default();
        let get = |name: &str| stats.iter().find(|(q, _)| q.name == name).map(|(_, s)| *s);
        let (mut step, mut unsettled_signals) = (Vec::new(), Vec::new());
        if let (Some(s), Some(t)) = (driver.steer_as::<StepSteer>(), history.column("t")) {
            if s.deltaf != s.delta0 {
                for name in ["r", "Uy", "ay"] {
                    let Some(y) = history.column(name) else { continue };
                    if let Some(m) = step_metrics(t, y, s.steertime) {
                        if let Some(why) = unsettled(t, y, s.steertime, &m, name) {
                            unsettled_signals.push((name, why));
                        }
                        step.push((name, m));
                    }
                }
            }
        }
        Metrics {
            steady_r: get("r").map(|s| s.final_value),
            peak_r: get("r").map(|s| s.peak()),
            peak_ay: get("ay").map(|s| s.peak()),
            final_uy: get("Uy").map(|s| s.final_value),
            step,
            unsettled: unsettled_signals,
        }
    }

    /// Whether `name`'s step metrics rest on a settled steady state.
    pub fn settled(&self, name: &str) -> bool {
        !self.unsettled.iter().any(|(n, _)| *n == name)
    }
}
