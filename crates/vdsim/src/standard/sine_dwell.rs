//! FMVSS 126, the electronic-stability test: a slowly increasing steer to
//! find A, then sine-with-dwell manoeuvres of growing amplitude.
//!
//! Numbers as the regulation is commonly published (49 CFR 571.126, S7):
//! - Slowly increasing steer at 80 km/h, 13.5 deg/s of handwheel: A is the
//!   handwheel angle at 0.3 g of lateral acceleration, from a linear
//!   regression of ay on the handwheel angle (here over 0.1 g <= ay <= 0.375 g).
//! - Sine with dwell at 80 km/h, 0.7 Hz, a 500 ms dwell at the second peak;
//!   amplitudes 1.5 A, 2 A, ... (steps of 0.5 A) up to the larger of 6.5 A and
//!   270 deg, capped at 300 deg; both directions.
//! - Criteria per run, with BOS the beginning and COS the completion of
//!   steer: the yaw rate 1.00 s after COS at most 35% of the first yaw-rate
//!   peak, 1.75 s after COS at most 20%; for amplitudes of 5 A and more, the
//!   CG's lateral displacement 1.07 s after BOS at least 1.83 m (1.52 m for a
//!   vehicle above 3,500 kg).
//!
//! The vehicle runs the lateral model at constant speed with the config's
//! vehicle and tire model (the regulation's coast-down is not modelled).

use super::{regression, value_at};
use crate::{Driver, History, Initial, ParamError, RampSteer, Simulation, Simulator, SineDwell, Speed, Vehicle};

/// Settings of the test (the regulation's values by default).
#[derive(Clone, Debug, PartialEq)]
pub struct SineDwellSettings {
    /// Speed, m/s. Default 80 km/h.
    pub speed: f64,
    /// Handwheel rate of the slowly increasing steer, rad/s. Default 13.5 deg/s.
    pub ramp_rate: f64,
    /// Frequency, Hz. Default 0.7.
    pub frequency: f64,
    /// Dwell, s. Default 0.5.
    pub dwell: f64,
    /// Beginning of steer in each run, s. Default 0.5.
    pub steertime: f64,
}

impl Default for SineDwellSettings {
    fn default() -> Self {
        SineDwellSettings {
            speed: 80.0 / 3.6,
            ramp_rate: 13.5f64.to_radians(),
            frequency: SineDwell::FREQUENCY,
            dwell: SineDwell::DWELL,
            steertime: 0.5,
        }
    }
}

/// One sine-with-dwell run and its metrics.
#[derive(Clone, Debug)]
pub struct SineDwellRun {
    /// Handwheel amplitude, rad.
    pub amplitude: f64,
    /// +1 left first, -1 right first.
    pub direction: f64,
    /// The first yaw-rate peak, rad/s, in the steer's direction.
    pub first_peak_r: Option<f64>,
    /// Yaw rate 1.00 s after COS over the first peak (a fraction).
    pub yaw_ratio_1s: Option<f64>,
    /// Yaw rate 1.75 s after COS over the first peak (a fraction).
    pub yaw_ratio_1_75s: Option<f64>,
    /// Lateral displacement of the CG 1.07 s after BOS, m, in the steer's
    /// direction.
    pub lateral_displacement: Option<f64>,
    /// Whether the displacement criterion applies (amplitude >= 5 A).
    pub displacement_applies: bool,
    /// All criteria met (and the run finished).
    pub pass: bool,
    /// Why the run stopped early, if it did.
    pub error: Option<String>,
    /// The run's history.
    pub history: History,
}

/// The whole test.
#[derive(Clone, Debug)]
pub struct SineDwellResult {
    /// A: the handwheel angle at 0.3 g, rad.
    pub a: f64,
    /// The slowly increasing steer's history.
    pub ramp: History,
    /// Every run, by amplitude, left then right.
    pub runs: Vec<SineDwellRun>,
    /// Every run passed.
    pub pass: bool,
    /// The settings used.
    pub settings: SineDwellSettings,
}

/// The lateral model of `vehicle` at the constant `speed` (m/s) for `t_end`
/// s, steered by `driver`: what every run of the test is.
fn simulator(
    vehicle: &Vehicle,
    base: &Simulation,
    speed: f64,
    t_end: f64,
    driver: Driver,
) -> Result<Simulator, ParamError> {
    Simulator::new(vehicle.clone(), base.experiment(Speed::Constant(speed), t_end), driver, Initial::default())
}

/// The handwheel angle (rad) at 0.3 g from the slowly increasing steer, and
/// its history: ay regressed on the handwheel angle over 0.1 g <= ay <= 0.375 g.
pub fn find_a(
    vehicle: &Vehicle,
    base: &Simulation,
    settings: &SineDwellSettings,
) -> Result<(Option<f64>, History), ParamError> {
    let ratio = steering_ratio(vehicle)?;
    let g = base.g;
    let start = 0.5;
    let rate = settings.ramp_rate / ratio; // road-wheel, rad/s
    // Long enough to pass 0.375 g on a linear tire at twice the kinematic angle.
    let l_over_r = vehicle.l * 0.5 * g / (settings.speed * settings.speed);
    let t_end = start + (6.0 * l_over_r / rate).clamp(2.0, 60.0);
    let driver = Driver::steering(RampSteer { delta0: 0.0, deltaramp: rate, steertime: start });
    let sim = simulator(vehicle, base, settings.speed, t_end, driver)?;
    let mut history = History::new();
    let _ = sim.run(&mut history);
    let (Some(ay), Some(delta)) = (history.column("ay"), history.column("delta_lf")) else {
        return Ok((None, history));
    };
    let points: Vec<(f64, f64)> = ay
        .iter()
        .zip(delta)
        .filter(|(a, _)| a.abs() >= 0.1 * g && a.abs() <= 0.375 * g)
        .map(|(a, d)| (d * ratio, *a))
        .collect();
    let a = regression(&points).filter(|(_, c1)| *c1 > 0.0).map(|(c0, c1)| (0.3 * g - c0) / c1);
    Ok((a, history))
}

fn steering_ratio(vehicle: &Vehicle) -> Result<f64, ParamError> {
    vehicle.steering_ratio_for("the sine-with-dwell test")
}

/// The metrics of one run's `history`: first yaw-rate peak, yaw ratios at
/// COS + 1.00 s and + 1.75 s, lateral displacement at BOS + 1.07 s, for a
/// steer in `direction` (+1 left) beginning at `bos` and completing at `cos`
/// (s).
pub fn run_metrics(
    history: &History,
    direction: f64,
    bos: f64,
    cos: f64,
) -> (Option<f64>, Option<f64>, Option<f64>, Option<f64>) {
    let (Some(t), Some(r)) = (history.column("t"), history.column("r")) else { return (None, None, None, None) };
    let signed: Vec<f64> = r.iter().map(|v| v * direction).collect();
    let first = (1..signed.len().saturating_sub(1))
        .filter(|&k| t[k] >= bos)
        .find(|&k| signed[k] > 0.0 && signed[k] >= signed[k - 1] && signed[k] > signed[k + 1])
        .map(|k| signed[k]);
    let ratio = |dt: f64| Some(value_at(history, "r", cos + dt)? * direction / first?);
    let displacement = (|| {
        let (n0, e0) = (value_at(history, "N", bos)?, value_at(history, "E", bos)?);
        let psi0 = value_at(history, "psi", bos)?;
        let (n, e) = (value_at(history, "N", bos + 1.07)?, value_at(history, "E", bos + 1.07)?);
        Some(direction * ((n - n0) * psi0.cos() - (e - e0) * psi0.sin()))
    })();
    (first, ratio(1.0), ratio(1.75), displacement)
}

/// The handwheel amplitudes of the series for A (rad): 1.5 A, 2 A, ... up to
/// the larger of 6.5 A and 270 deg, capped at 300 deg.
pub fn amplitudes(a: f64) -> Vec<f64> {
    let top = (6.5 * a).max(270f64.to_radians()).min(300f64.to_radians());
    let mut out = Vec::new();
    let mut k = 1.5;
    while k * a < top - 1e-9 && out.len() < 200 {
        out.push(k * a);
        k += 0.5;
    }
    out.push(top);
    out
}

/// One run of amplitude `amplitude` (handwheel, rad) in `direction`.
fn one_run(
    vehicle: &Vehicle,
    base: &Simulation,
    s: &SineDwellSettings,
    amplitude: f64,
    direction: f64,
    a: f64,
) -> Result<SineDwellRun, ParamError> {
    let ratio = steering_ratio(vehicle)?;
    let steer = SineDwell {
        amplitude: direction * amplitude / ratio,
        frequency: s.frequency,
        dwell: s.dwell,
        steertime: s.steertime,
    };
    let cos = s.steertime + steer.duration();
    let sim = simulator(vehicle, base, s.speed, cos + 2.0, Driver::steering(steer))?;
    let mut history = History::new();
    let error = sim.run(&mut history).err().map(|e| e.to_string());
    let (first_peak_r, yaw_ratio_1s, yaw_ratio_1_75s, lateral_displacement) =
        run_metrics(&history, direction, s.steertime, cos);
    let displacement_applies = amplitude >= 5.0 * a - 1e-9;
    let limit = if vehicle.m > 3500.0 { 1.52 } else { 1.83 };
    let pass = error.is_none()
        && yaw_ratio_1s.is_some_and(|x| x <= 0.35)
        && yaw_ratio_1_75s.is_some_and(|x| x <= 0.20)
        && (!displacement_applies || lateral_displacement.is_some_and(|d| d >= limit));
    Ok(SineDwellRun {
        amplitude,
        direction,
        first_peak_r,
        yaw_ratio_1s,
        yaw_ratio_1_75s,
        lateral_displacement,
        displacement_applies,
        pass,
        error,
        history,
    })
}

/// The whole test of `vehicle` with the models of `base` (`vehicle.steering_ratio`
/// needed). A run that fails is a failed row, never an error of the test.
pub fn sine_dwell(
    vehicle: &Vehicle,
    base: &Simulation,
    settings: &SineDwellSettings,
) -> Result<Option<SineDwellResult>, ParamError> {
    let (a, ramp) = find_a(vehicle, base, settings)?;
    let Some(a) = a else { return Ok(None) };
    let mut runs = Vec::new();
    for amplitude in amplitudes(a) {
        for direction in [1.0, -1.0] {
            runs.push(one_run(vehicle, base, settings, amplitude, direction, a)?);
        }
    }
    let pass = runs.iter().all(|r| r.pass);
    Ok(Some(SineDwellResult { a, ramp, runs, pass, settings: settings.clone() }))
}
