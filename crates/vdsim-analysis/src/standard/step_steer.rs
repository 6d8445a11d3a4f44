//! ISO 7401, the step steer (transient response): at 80 km/h, a steer step
//! of the amplitude that gives 4 m/s^2 of steady lateral acceleration (found
//! by the test), steered in 0.15 s (the standard asks 0.08 to 0.2 s).
//!
//! Metrics as ISO 7401:2011 defines them (clause 3 and annex), for yaw rate
//! and lateral acceleration, every response measured from its value before
//! the steer and every time from the reference instant, the 50% point of the
//! steer input: the response time (3.3: to the first time the response
//! reaches 90% of its steady-state value), the peak response time (3.4: to
//! its peak; none without an overshoot), the overshoot ((peak - steady) /
//! steady), and the steady gains per handwheel angle (or road-wheel angle
//! without a steering ratio). The step-response metrics of `summary.json`
//! come from the same function
//! ([`crate::step_response::step_metrics_from`]).
//!
//! The steady state is the value at the end of the run, trusted only if the
//! response has settled: over the last second it stays within 0.5% of the
//! change. A target the vehicle cannot reach (its tires saturate first) is
//! [`TestError::Unreachable`], not a result.

use super::TestError;
use crate::linear::LinearBicycle;
use crate::step_response::{StepMetrics, settled, step_metrics_from};
use vdsim::{DataSteer, Driver, History, Initial, ParamError, Simulation, Simulator, Speed, Table1D, Vehicle};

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
    /// Yaw-rate metrics (times from the 50% steer point); None if the run
    /// failed or the response has not settled (see `warnings`).
    pub r: Option<StepMetrics>,
    /// Lateral-acceleration metrics, likewise.
    pub ay: Option<StepMetrics>,
    /// Why a metric is None.
    pub warnings: Vec<String>,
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

/// The largest road-wheel step the test tries, rad (45 deg): beyond it a
/// target is out of the vehicle's reach.
pub const MAX_STEP: f64 = std::f64::consts::FRAC_PI_4;

/// The step [`find_step`] settled on.
struct FoundStep {
    /// The road-wheel step, rad.
    delta: f64,
    /// Its run's history and error.
    history: History,
    error: Option<String>,
    /// The most steady ay any run gave (m/s^2), and with which step (rad).
    best: (f64, f64),
}

/// The step for the target: the linear bicycle's first, then scaled on the
/// runs' steady lateral acceleration (at most 8 runs, to 0.2% of the
/// target, steps up to [`MAX_STEP`]). The last step, its run's history and
/// error, and the most steady ay any run gave with its step.
fn find_step(vehicle: &Vehicle, base: &Simulation, s: &StepSteerSettings) -> Result<FoundStep, TestError> {
    let gain = LinearBicycle::of(vehicle, base)?.steady_gains(s.speed).lateral_acceleration;
    let mut delta = (s.ay_target / gain).min(MAX_STEP);
    let (mut history, mut error) = run(vehicle, base, s, delta)?;
    let mut best = (f64::NEG_INFINITY, delta);
    for _ in 0..8 {
        let Some(ay) = steady_ay(&history).filter(|a| *a > 0.0 && error.is_none()) else { break };
        if ay > best.0 {
            best = (ay, delta);
        }
        if (ay - s.ay_target).abs() <= 2e-3 * s.ay_target {
            break;
        }
        let next = (delta * s.ay_target / ay).min(MAX_STEP);
        if next == delta {
            break;
        }
        delta = next;
        (history, error) = run(vehicle, base, s, delta)?;
    }
    Ok(FoundStep { delta, history, error, best })
}

/// The step metrics of column `name` (the `what` of the messages) from the
/// steer's 50% point, where it has settled by the run's end (within 0.5% of
/// its change over the last second); warnings where it has not, or has no
/// peak response time.
fn response_metrics(
    history: &History,
    (name, what): (&str, &str),
    s: &StepSteerSettings,
    warnings: &mut Vec<String>,
) -> Option<StepMetrics> {
    let t50 = s.steertime + s.ramp_time / 2.0;
    let (t, y) = (history.column("t")?, history.column(name)?);
    let m = step_metrics_from(t, y, s.steertime, t50)?;
    if let Err(worst) = settled(t, y, m.steady_state - m.initial, 1.0, 5e-3) {
        warnings.push(format!(
            "the {what} has not settled {} s after the steer (it moves by {:.2}% of its change over the last \
             second): no metrics",
            s.hold,
            100.0 * worst
        ));
        return None;
    }
    if m.peak_response_time.is_none() {
        warnings.push(format!("the {what} does not overshoot: it has no peak response time (ISO 7401, 3.4)"));
    }
    Some(m)
}

/// The whole test: the amplitude for `ay_target` by the linear bicycle's
/// gain first, then by scaling on the runs' steady lateral acceleration
/// (at most 8 runs, to 0.2% of the target, steps up to [`MAX_STEP`]); then
/// the metrics of the last run. A target the vehicle cannot reach within
/// 1% is [`TestError::Unreachable`].
pub fn step_steer(vehicle: &Vehicle, base: &Simulation, s: &StepSteerSettings) -> Result<StepSteerResult, TestError> {
    vdsim::params::positive("ay_target", s.ay_target, "finite and > 0 (m/s^2)")?;
    let FoundStep { delta, history, error, best } = find_step(vehicle, base, s)?;
    let ay_steady = steady_ay(&history).unwrap_or(f64::NAN);
    let best = if ay_steady > best.0 && error.is_none() { (ay_steady, delta) } else { best };
    let reached = (ay_steady - s.ay_target).abs() <= 1e-2 * s.ay_target; // false for NaN
    if error.is_none() && !reached {
        return Err(TestError::Unreachable {
            test: "ISO 7401 step steer",
            needed: format!("a steady lateral acceleration of {} m/s^2 at {:.1} km/h", s.ay_target, s.speed * 3.6),
            reached: if best.0.is_finite() {
                format!("{:.3} m/s^2 (with a road-wheel step of {:.2} deg)", best.0, best.1.to_degrees())
            } else {
                "no steady lateral acceleration in its direction".into()
            },
        });
    }
    let mut warnings = Vec::new();
    let mut metrics = |name: &str, what: &str| {
        if error.is_some() {
            return None;
        }
        response_metrics(&history, (name, what), s, &mut warnings)
    };
    let (r, ay) = (metrics("r", "yaw rate"), metrics("ay", "lateral acceleration"));
    Ok(StepSteerResult {
        amplitude: delta,
        amplitude_sw: vehicle.steering_ratio.map(|k| k * delta),
        ay_steady,
        r,
        ay,
        warnings,
        history,
        error,
        settings: s.clone(),
    })
}
