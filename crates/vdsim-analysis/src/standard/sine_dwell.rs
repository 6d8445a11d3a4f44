//! FMVSS 126, the electronic-stability test: a slowly increasing steer to
//! find A, then sine-with-dwell manoeuvres of growing amplitude, evaluated
//! as the regulation defines its quantities (49 CFR 571.126):
//!
//! - **S7.6, slowly increasing steer.** 80 km/h, 13.5 deg/s of handwheel, to
//!   about 0.5 g, counter-clockwise and clockwise. A is the handwheel angle
//!   that gives 0.3 g, by linear regression of lateral acceleration on the
//!   handwheel angle (over 0.1 g to 0.375 g, NHTSA's TP-126); the absolute
//!   values of the runs' A are averaged and rounded to 0.1 deg. A model run
//!   repeats exactly, so one run per direction stands for the rule's three.
//! - **S7.9, sine with dwell.** 0.7 Hz, a 500 ms dwell at the second peak;
//!   amplitudes 1.5 A, 2 A, ... (steps of 0.5 A) up to the larger of 6.5 A
//!   and 270 deg, capped at 300 deg; counter-clockwise then clockwise.
//! - **S7.11.6, beginning of steer (BOS):** the first time the handwheel
//!   angle reaches 5 deg in the direction of the first steer (interpolated).
//! - **S7.11.7, completion of steer (COS):** the time the handwheel angle
//!   returns to zero at the end of the manoeuvre (interpolated).
//! - **S7.11.8, the peak yaw rate:** the first local yaw-rate peak produced
//!   by the reversal of the steering wheel, i.e. the first peak of the
//!   second lobe, after the angle changes sign; the yaw rates at COS + 1.000
//!   s and COS + 1.750 s interpolated.
//! - **S7.11.9, lateral displacement:** the lateral acceleration integrated
//!   twice from BOS, velocity and displacement zeroed there, read at BOS +
//!   1.07 s (interpolated).
//! - **S5.2.1, S5.2.2:** r(COS + 1.00 s) / peak <= 35%, r(COS + 1.75 s) /
//!   peak <= 20%, both signed, so a car that keeps turning the second lobe's
//!   way has a large ratio and fails. **S5.2.3:** for amplitudes of 5 A and
//!   more, the displacement at least 1.83 m (1.52 m above 3,500 kg; the
//!   model's mass stands for the GVWR).
//!
//! The regulation's filters (S7.11.1-S7.11.5: Butterworth filters, zeroing,
//! roll and sensor-position corrections) act on measured signals; the
//! model's signals carry no noise, bias or roll, so they are used as they
//! are. The vehicle runs the lateral model at constant speed with the
//! config's vehicle and tire model (the regulation's coast-down is not
//! modelled). Beside the rule's displacement the CG's inertial displacement
//! from its path at BOS is reported.

use super::{TestError, regression, value_at};
use vdsim::{Driver, History, Initial, ParamError, RampSteer, Simulation, Simulator, SineDwell, Speed, Vehicle};

/// The handwheel angle that defines BOS (S7.11.6), rad: 5 deg.
pub const BOS_ANGLE: f64 = 5.0 * std::f64::consts::PI / 180.0;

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
    /// When the sine begins in each run, s. Default 0.5. (BOS, S7.11.6, is
    /// later: when the handwheel reaches 5 deg.)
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

/// The regulation's events and metrics of one run's history (S7.11.6-S7.11.9,
/// S5.2), each None where the history does not define it, with the reason in
/// `warnings`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SineDwellMetrics {
    /// Beginning of steer, s (S7.11.6).
    pub bos: Option<f64>,
    /// Completion of steer, s (S7.11.7).
    pub cos: Option<f64>,
    /// The peak yaw rate of S7.11.8 (the second lobe's first peak), rad/s,
    /// positive in the second lobe's direction.
    pub yaw_rate_peak: Option<f64>,
    /// When it occurs, s.
    pub t_yaw_rate_peak: Option<f64>,
    /// r(COS + 1.00 s) / peak, signed (a fraction; S5.2.1).
    pub yaw_ratio_1s: Option<f64>,
    /// r(COS + 1.75 s) / peak, signed (a fraction; S5.2.2).
    pub yaw_ratio_1_75s: Option<f64>,
    /// Lateral displacement 1.07 s after BOS, m, in the first steer's
    /// direction: the double integral of ay from BOS (S7.11.9, S5.2.3).
    pub lateral_displacement: Option<f64>,
    /// The CG's inertial displacement 1.07 s after BOS from the line it was
    /// on at BOS (position and heading at BOS), m, in the first steer's
    /// direction: beside the rule's, for comparison.
    pub lateral_displacement_inertial: Option<f64>,
    /// Why a metric is None.
    pub warnings: Vec<String>,
}

/// One sine-with-dwell run and its metrics.
#[derive(Clone, Debug)]
pub struct SineDwellRun {
    /// Handwheel amplitude, rad.
    pub amplitude: f64,
    /// +1 counter-clockwise (left) first, -1 clockwise (right) first.
    pub direction: f64,
    /// The regulation's events and metrics.
    pub metrics: SineDwellMetrics,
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
    /// A: the handwheel angle at 0.3 g, rad, averaged over both directions
    /// and rounded to 0.1 deg (S7.6).
    pub a: f64,
    /// A of the counter-clockwise and the clockwise slowly increasing steer
    /// before averaging, rad (absolute values).
    pub a_per_direction: [f64; 2],
    /// The counter-clockwise slowly increasing steer's history.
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

/// The handwheel angle (rad, absolute) at 0.3 g from one slowly increasing
/// steer in `direction` (+1 counter-clockwise), and its history: ay
/// regressed on the handwheel angle over 0.1 g <= |ay| <= 0.375 g (S7.6).
/// None if the run never reaches 0.3 g or gives no rising line.
pub fn find_a(
    vehicle: &Vehicle,
    base: &Simulation,
    settings: &SineDwellSettings,
    direction: f64,
) -> Result<(Option<f64>, History), ParamError> {
    let ratio = steering_ratio(vehicle)?;
    let g = base.g;
    let start = 0.5;
    let rate = settings.ramp_rate / ratio; // road-wheel, rad/s
    // Long enough to pass 0.375 g on a linear tire at twice the kinematic angle.
    let l_over_r = vehicle.l * 0.5 * g / (settings.speed * settings.speed);
    let t_end = start + (6.0 * l_over_r / rate).clamp(2.0, 60.0);
    let driver = Driver::steering(RampSteer { delta0: 0.0, deltaramp: direction * rate, steertime: start });
    let sim = simulator(vehicle, base, settings.speed, t_end, driver)?;
    let mut history = History::new();
    let _ = sim.run(&mut history);
    let (Some(ay), Some(sw)) = (history.column("ay"), history.column("delta_sw")) else {
        return Ok((None, history));
    };
    let points: Vec<(f64, f64)> = ay
        .iter()
        .zip(sw)
        .map(|(a, d)| (direction * d, direction * a))
        .filter(|(_, a)| *a >= 0.1 * g && *a <= 0.375 * g)
        .collect();
    // A line through the data, not past it: the run must reach 0.3 g.
    let reached = ay.iter().fold(f64::NEG_INFINITY, |m, a| m.max(direction * a)) >= 0.3 * g;
    let a = regression(&points).filter(|(_, c1)| *c1 > 0.0 && reached).map(|(c0, c1)| (0.3 * g - c0) / c1);
    Ok((a, history))
}

fn steering_ratio(vehicle: &Vehicle) -> Result<f64, ParamError> {
    vehicle.steering_ratio_for("the sine-with-dwell test")
}

/// The time of the first crossing of `level` by the samples `y` (at times
/// `t`) after index `from`, rising (`y[k-1] < level <= y[k]`) or falling
/// (`y[k-1] > level >= y[k]`), linearly interpolated, and the index k.
fn crossing(t: &[f64], y: &[f64], from: usize, level: f64, rising: bool) -> Option<(f64, usize)> {
    (from.max(1)..t.len().min(y.len())).find_map(|k| {
        let (y0, y1) = (y[k - 1], y[k]);
        let crosses = if rising { y0 < level && y1 >= level } else { y0 > level && y1 <= level };
        crosses.then(|| (t[k - 1] + (level - y0) / (y1 - y0) * (t[k] - t[k - 1]), k))
    })
}

/// The double integral of `a` (samples at times `t`, linear between them)
/// from `t0` to `t1`, with the integral and its integral zero at `t0`: the
/// exact double integral of the piecewise-linear interpolant, segment by
/// segment (y += v h + a0 h^2/2 + (a1 - a0) h^2/6, v += (a0 + a1) h/2).
/// None outside the samples' range or for `t1 < t0`.
pub fn double_integral(t: &[f64], a: &[f64], t0: f64, t1: f64) -> Option<f64> {
    let n = t.len().min(a.len());
    if n < 2 || !(t0 >= t[0] && t1 <= t[n - 1] && t0 <= t1) {
        return None;
    }
    let at = |x: f64| super::interpolate(&t[..n], &a[..n], x);
    let (mut v, mut y) = (0.0, 0.0);
    let (mut tp, mut ap) = (t0, at(t0)?);
    let inner = t[..n].iter().zip(&a[..n]).filter(|(ti, _)| **ti > t0 && **ti < t1).map(|(ti, ai)| (*ti, *ai));
    for (tk, ak) in inner.chain(std::iter::once((t1, at(t1)?))) {
        let h = tk - tp;
        y += v * h + ap * h * h / 2.0 + (ak - ap) * h * h / 6.0;
        v += 0.5 * (ap + ak) * h;
        (tp, ap) = (tk, ak);
    }
    Some(y)
}

/// The lateral displacement from BOS to BOS + 1.07 s in the world frame,
/// across the heading at BOS (S7.11.9's, from E, N, psi), m; None where the
/// history lacks them or ends before.
fn inertial_displacement(history: &History, bos: f64) -> Option<f64> {
    let (n0, e0) = (value_at(history, "N", bos)?, value_at(history, "E", bos)?);
    let psi0 = value_at(history, "psi", bos)?;
    let (n, e) = (value_at(history, "N", bos + 1.07)?, value_at(history, "E", bos + 1.07)?);
    Some((n - n0) * psi0.cos() - (e - e0) * psi0.sin())
}

/// S7.11.7's completion of steer: the handwheel `sw` (signed in the first
/// steer's direction) back to zero after the second lobe, searched from the
/// sample after the reversal `k_rev`. A steer that stops at zero meets it
/// between two samples, the later one already held at 0: interpolated on
/// the secant of the two samples before it, not on the held one (which
/// would put COS up to a sample late).
fn completion_of_steer(t: &[f64], sw: &[f64], k_rev: usize) -> Option<f64> {
    crossing(t, sw, k_rev + 1, 0.0, true).map(|(x, k)| {
        if sw[k] == 0.0 && k >= 2 && sw[k - 2] < sw[k - 1] && sw[k - 1] < 0.0 {
            let slope = (sw[k - 1] - sw[k - 2]) / (t[k - 1] - t[k - 2]);
            (t[k - 1] - sw[k - 1] / slope).min(t[k])
        } else {
            x
        }
    })
}

/// The regulation's events and metrics of one run's `history` (columns t,
/// delta_sw, r, ay, and E, N, psi for the inertial displacement), for a
/// first steer in `direction` (+1 counter-clockwise): S7.11.6 to S7.11.9.
pub fn run_metrics(history: &History, direction: f64) -> SineDwellMetrics {
    let mut m = SineDwellMetrics::default();
    let columns = (history.column("t"), history.column("delta_sw"), history.column("r"), history.column("ay"));
    let (Some(t), Some(sw), Some(r), Some(ay)) = columns else {
        m.warnings.push("the history lacks t, delta_sw, r or ay".into());
        return m;
    };
    let sw: Vec<f64> = sw.iter().map(|v| direction * v).collect();
    // S7.11.6: the handwheel reaches 5 deg in the first steer's direction.
    let Some((bos, k_bos)) = crossing(t, &sw, 0, BOS_ANGLE, true) else {
        m.warnings.push("the handwheel never reaches 5 deg: no beginning of steer (S7.11.6)".into());
        return m;
    };
    m.bos = Some(bos);
    m.lateral_displacement = double_integral(t, ay, bos, bos + 1.07).map(|y| direction * y);
    m.lateral_displacement_inertial = inertial_displacement(history, bos).map(|y| direction * y);
    if m.lateral_displacement.is_none() {
        m.warnings.push("the history ends before BOS + 1.07 s: no lateral displacement".into());
    }
    // The reversal: the handwheel changes sign after the first peak.
    let Some((_, k_rev)) = crossing(t, &sw, k_bos, 0.0, false) else {
        m.warnings.push("the handwheel never changes sign: no second lobe".into());
        return m;
    };
    // S7.11.7: back to zero after the second lobe (and the dwell).
    let cos = completion_of_steer(t, &sw, k_rev);
    m.cos = cos;
    if cos.is_none() {
        m.warnings.push("the handwheel never returns to zero: no completion of steer (S7.11.7)".into());
    }
    // S7.11.8: the first local peak of the yaw rate in the second lobe's
    // direction after the reversal.
    let second: Vec<f64> = r.iter().map(|v| -direction * v).collect();
    let peak = (k_rev.max(1)..second.len().saturating_sub(1))
        .find(|&k| second[k] > 0.0 && second[k] >= second[k - 1] && second[k] > second[k + 1]);
    match peak {
        Some(k) => (m.yaw_rate_peak, m.t_yaw_rate_peak) = (Some(second[k]), Some(t[k])),
        None => m.warnings.push(
            "no yaw-rate peak after the steer reversal (the yaw rate never peaks in the second lobe's direction \
             before the run ends): the yaw ratios are undefined (S7.11.8)"
                .into(),
        ),
    }
    let ratio = |dt: f64| Some(-direction * value_at(history, "r", cos? + dt)? / m.yaw_rate_peak?);
    (m.yaw_ratio_1s, m.yaw_ratio_1_75s) = (ratio(1.0), ratio(1.75));
    if m.yaw_rate_peak.is_some() && cos.is_some() && m.yaw_ratio_1_75s.is_none() {
        m.warnings.push("the history ends before COS + 1.75 s: no yaw ratio".into());
    }
    m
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
    let end = s.steertime + steer.duration() + 2.0;
    let sim = simulator(vehicle, base, s.speed, end, Driver::steering(steer))?;
    let mut history = History::new();
    let error = sim.run(&mut history).err().map(|e| e.to_string());
    let metrics = run_metrics(&history, direction);
    let displacement_applies = amplitude >= 5.0 * a - 1e-9;
    let pass = error.is_none() && criteria_met(&metrics, displacement_applies, vehicle.m);
    Ok(SineDwellRun { amplitude, direction, metrics, displacement_applies, pass, error, history })
}

/// S5.2.3's displacement limit for a vehicle of mass `m` (kg): 1.83 m up to
/// 3,500 kg, 1.52 m above.
pub fn displacement_limit(m: f64) -> f64 {
    if m > 3500.0 { 1.52 } else { 1.83 }
}

/// Whether `metrics` meet S5.2.1 (<= 35%), S5.2.2 (<= 20%) and, where it
/// applies, S5.2.3 (the displacement limit for mass `m`, kg). A metric that
/// is undefined does not meet its criterion.
pub fn criteria_met(metrics: &SineDwellMetrics, displacement_applies: bool, m: f64) -> bool {
    metrics.yaw_ratio_1s.is_some_and(|x| x <= 0.35)
        && metrics.yaw_ratio_1_75s.is_some_and(|x| x <= 0.20)
        && (!displacement_applies || metrics.lateral_displacement.is_some_and(|d| d >= displacement_limit(m)))
}

/// A (rad) from the two directions' values: their mean, rounded to 0.1 deg (S7.6).
pub fn average_a(per_direction: [f64; 2]) -> f64 {
    let mean = 0.5 * (per_direction[0].abs() + per_direction[1].abs());
    ((mean.to_degrees() * 10.0).round() / 10.0).to_radians()
}

/// The whole test of `vehicle` with the models of `base` (`vehicle.steering_ratio`
/// needed). A slowly increasing steer that never reaches 0.3 g is
/// [`TestError::Unreachable`]. A run that fails is a failed row, never an
/// error of the test.
pub fn sine_dwell(
    vehicle: &Vehicle,
    base: &Simulation,
    settings: &SineDwellSettings,
) -> Result<SineDwellResult, TestError> {
    let (left, ramp) = find_a(vehicle, base, settings, 1.0)?;
    let (right, ramp_right) = find_a(vehicle, base, settings, -1.0)?;
    let (Some(left), Some(right)) = (left, right) else {
        let most = |h: &History, direction: f64| {
            h.column("ay").map_or(0.0, |c| c.iter().fold(0.0f64, |m, a| m.max(direction * a)))
        };
        return Err(TestError::Unreachable {
            test: "FMVSS 126 (S7.6, the slowly increasing steer)",
            needed: format!("0.3 g ({:.3} m/s^2) of lateral acceleration to find A", 0.3 * base.g),
            reached: format!(
                "{:.3} m/s^2 to the left, {:.3} m/s^2 to the right",
                most(&ramp, 1.0),
                most(&ramp_right, -1.0)
            ),
        });
    };
    let a = average_a([left, right]);
    let mut runs = Vec::new();
    for amplitude in amplitudes(a) {
        for direction in [1.0, -1.0] {
            runs.push(one_run(vehicle, base, settings, amplitude, direction, a)?);
        }
    }
    let pass = runs.iter().all(|r| r.pass);
    Ok(SineDwellResult { a, a_per_direction: [left, right], ramp, runs, pass, settings: settings.clone() })
}
