//! ISO 7401, the step steer (transient response): at 80 km/h, a steer step
//! of the amplitude that gives 4 m/s^2 of steady lateral acceleration (found
//! by the test), steered in 0.15 s (the standard asks 0.08 to 0.2 s).
//!
//! Metrics as the standard is commonly published, for yaw rate and lateral
//! acceleration, with times from the 50% point of the steer input: the
//! response time (to 90% of the steady value), the peak response time (to
//! the peak), the overshoot ((peak - steady) / steady), and the steady gains
//! per handwheel angle (or road-wheel angle without a steering ratio). The
//! step-response metrics of `summary.json` come from the same function
//! ([`crate::analysis::step_response::step_metrics`]).

use crate::analysis::linear::LinearBicycle;
use crate::analysis::step_response::{StepMetrics, step_metrics};
use crate::{DataSteer, Driver, History, Initial, ParamError, Simulation, Simulator, Speed, Table1D, Vehicle};

/// Settings of the test (the standard's values by default).
#[derive(Clone, Debug, PartialEq)]
pub struct StepSteerSettings {
    /// Speed, m/s. Default 80 km/h.
    pub speed: f64,
    /// Steady lateral acceleration the amplitude is found for, m/s^2. Default 4.
    pub ay_target: f64,
    /// Time to steer from 0 to the amplitude, s. Default 0.15.
    pub ramp_time: f64,
    /// When the steer begins, s. Default 0.5.
    pub steertime: f64,
    /// How long the run goes on after the steer, s. Default 5.
    pub hold: f64,
}

impl Default for StepSteerSettings {
    fn default() -> Self {
        StepSteerSettings { speed: 80.0 / 3.6, ay_target: 4.0, ramp_time: 0.15, steertime: 0.5, hold: 5.0 }
    }
}

/// The test's result.
#[derive(Clone, Debug)]
pub struct StepSteerResult {
    /// Road-wheel amplitude, rad.
    pub amplitude: f64,
    /// Handwheel amplitude, rad, with a steering ratio.
    pub amplitude_sw: Option<f64>,
    /// The steady lateral acceleration reached, m/s^2.
    pub ay_steady: f64,
    /// Yaw-rate metrics (from the 50% steer point).
    pub r: Option<StepMetrics>,
    /// Lateral-acceleration metrics (from the 50% steer point).
    pub ay: Option<StepMetrics>,
    /// The run's history.
    pub history: History,
    /// Why the run stopped early, if it did.
    pub error: Option<String>,
    /// The settings used.
    pub settings: StepSteerSettings,
}

impl StepSteerResult {
    /// The time of the steer's 50% point, s.
    pub fn t50(&self) -> f64 {
        self.settings.steertime + self.settings.ramp_time / 2.0
    }

    /// Steady gain of `m` per steer angle (per handwheel angle with a ratio).
    pub fn gain(&self, m: &Option<StepMetrics>) -> Option<f64> {
        Some(m.as_ref()?.steady_state / self.amplitude_sw.unwrap_or(self.amplitude))
    }
}

/// One run with road-wheel amplitude `delta` (rad).
fn run(
    vehicle: &Vehicle,
    base: &Simulation,
    s: &StepSteerSettings,
    delta: f64,
) -> Result<(History, Option<String>), ParamError> {
    let t1 = s.steertime + s.ramp_time;
    let table = Table1D::new(vec![0.0, s.steertime, t1, t1 + s.hold], vec![0.0, 0.0, delta, delta])
        .map_err(|source| ParamError::Table { key: "step steer".into(), source })?;
    let simulation = base.experiment(Speed::Constant(s.speed), t1 + s.hold);
    let sim = Simulator::new(vehicle.clone(), simulation, Driver::steering(DataSteer { table }), Initial::default())?;
    let mut h = History::new();
    let error = sim.run(&mut h).err().map(|e| e.to_string());
    Ok((h, error))
}

/// The steady lateral acceleration of a run: the mean over its last 0.5 s.
fn steady_ay(h: &History) -> Option<f64> {
    let (t, ay) = (h.column("t")?, h.column("ay")?);
    let end = *t.last()?;
    let tail: Vec<f64> = t.iter().zip(ay).filter(|(x, _)| **x >= end - 0.5).map(|(_, a)| *a).collect();
    (!tail.is_empty()).then(|| tail.iter().sum::<f64>() / tail.len() as f64)
}

/// The whole test: the amplitude for `ay_target` by the linear bicycle's
/// gain first, then by scaling on the runs' steady lateral acceleration
/// (at most 8 runs, to 0.2% of the target); then the metrics of the last run.
pub fn step_steer(vehicle: &Vehicle, base: &Simulation, s: &StepSteerSettings) -> Result<StepSteerResult, ParamError> {
    crate::params::positive("ay_target", s.ay_target, "finite and > 0 (m/s^2)")?;
    let gain = LinearBicycle::new(vehicle, base.g).steady_gains(s.speed).lateral_acceleration;
    let mut delta = s.ay_target / gain;
    let (mut history, mut error) = run(vehicle, base, s, delta)?;
    for _ in 0..8 {
        let Some(ay) = steady_ay(&history).filter(|a| *a > 0.0 && error.is_none()) else { break };
        if (ay - s.ay_target).abs() <= 2e-3 * s.ay_target {
            break;
        }
        delta *= s.ay_target / ay;
        (history, error) = run(vehicle, base, s, delta)?;
    }
    let t50 = s.steertime + s.ramp_time / 2.0;
    let metrics = |name: &str| step_metrics(history.column("t")?, history.column(name)?, t50);
    Ok(StepSteerResult {
        amplitude: delta,
        amplitude_sw: vehicle.steering_ratio.map(|k| k * delta),
        ay_steady: steady_ay(&history).unwrap_or(f64::NAN),
        r: metrics("r"),
        ay: metrics("ay"),
        history,
        error,
        settings: s.clone(),
    })
}
