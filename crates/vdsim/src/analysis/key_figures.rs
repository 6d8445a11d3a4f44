//! A run's key figures: the final and peak yaw rate, the peak lateral
//! acceleration, the final lateral velocity, and for a step steer the
//! step-response metrics of r, Uy and ay. What a sweep's rows, a comparison's
//! table and `summary.json` report.

use crate::analysis::step_response::{StepMetrics, step_metrics};
use crate::{Driver, History, StepSteer};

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
}

impl Metrics {
    /// The figures of `history` for the run of `driver`.
    pub fn of(history: &History, driver: &Driver) -> Metrics {
        let stats = history.stats().unwrap_or_default();
        let get = |name: &str| stats.iter().find(|(q, _)| q.name == name).map(|(_, s)| *s);
        let mut step = Vec::new();
        if let (Some(s), Some(t)) = (driver.steer_as::<StepSteer>(), history.column("t")) {
            if s.deltaf != s.delta0 {
                for name in ["r", "Uy", "ay"] {
                    if let Some(m) = history.column(name).and_then(|y| step_metrics(t, y, s.steertime)) {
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
        }
    }
}
