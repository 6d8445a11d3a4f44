//! The standard tests' criteria tables: one row of text per run (or per
//! speed, or per course pass), as `vdsim test` prints them and its report
//! shows them; Python gets the same rows. Each value with the digits the
//! standard reports it to; `-` where a metric is undefined (its reason is
//! in the run's warnings, the last columns).

use super::constant_radius::CircleRun;
use super::direction_name;
use super::frequency_response::FrequencyResponseResult;
use super::lane_change::CourseRun;
use super::sine_dwell::SineDwellResult;
use super::step_steer::StepSteerResult;
use crate::step_response::StepMetrics;

/// `v` with `digits` decimals, `-` for none; no `-0.0`.
pub fn opt(v: Option<f64>, digits: usize) -> String {
    v.map_or("-".into(), |x| {
        let text = format!("{x:.digits$}");
        if text.starts_with('-') && text[1..].chars().all(|c| c == '0' || c == '.') {
            text[1..].to_string()
        } else {
            text
        }
    })
}

/// `pass` or `fail`.
pub fn verdict(pass: bool) -> &'static str {
    if pass { "pass" } else { "fail" }
}

/// The columns of [`sine_dwell_rows`] (FMVSS 126, S7.11 and S5.2).
pub const SINE_DWELL_HEADER: [&str; 11] = [
    "amplitude [deg]",
    "direction",
    "BOS [s]",
    "COS [s]",
    "peak r after reversal [rad/s]",
    "r(COS+1.00)/peak [%]",
    "r(COS+1.75)/peak [%]",
    "Y(BOS+1.07), S7.11.9 [m]",
    "Y inertial [m]",
    "note",
    "result",
];

/// FMVSS 126's criteria table: one row per sine-with-dwell run (columns
/// [`SINE_DWELL_HEADER`]); a lateral displacement the criterion does not
/// apply to (an amplitude below 5 A) in brackets.
pub fn sine_dwell_rows(result: &SineDwellResult) -> Vec<Vec<String>> {
    result
        .runs
        .iter()
        .map(|r| {
            let m = &r.metrics;
            let y = |v: Option<f64>| if r.displacement_applies { opt(v, 2) } else { format!("({})", opt(v, 2)) };
            let mut notes: Vec<String> = r.error.iter().cloned().collect();
            notes.extend(m.warnings.iter().cloned());
            vec![
                format!("{:.1}", r.amplitude.to_degrees()),
                if r.direction > 0.0 { "left".into() } else { "right".into() },
                opt(m.bos, 3),
                opt(m.cos, 3),
                opt(m.yaw_rate_peak, 4),
                opt(m.yaw_ratio_1s.map(|x| 100.0 * x), 1),
                opt(m.yaw_ratio_1_75s.map(|x| 100.0 * x), 1),
                y(m.lateral_displacement),
                y(m.lateral_displacement_inertial),
                notes.join("; "),
                verdict(r.pass).into(),
            ]
        })
        .collect()
}

/// ISO 7401's step-steer table: a row for the yaw rate and one for the
/// lateral acceleration, each with its response metrics.
pub fn step_steer_rows(result: &StepSteerResult) -> Vec<Vec<String>> {
    let per = if result.amplitude_sw.is_some() { "per handwheel rad" } else { "per road-wheel rad" };
    let row = |name: &str, unit: &str, m: &Option<StepMetrics>| {
        let m = m.as_ref();
        vec![
            name.to_string(),
            opt(m.map(|m| m.steady_state), 4),
            opt(m.and_then(|m| m.response_time), 3),
            opt(m.and_then(|m| m.peak_response_time), 3),
            opt(m.map(|m| m.overshoot_percent), 2),
            format!("{} {unit} {per}", opt(result.gain(&m.copied()), 4)),
            if result.error.is_some() { "fail".into() } else { "measured".into() },
        ]
    };
    vec![row("yaw rate r [rad/s]", "1/s", &result.r), row("lateral acceleration ay [m/s^2]", "m/s^2", &result.ay)]
}

/// ISO 4138's table: per direction the understeer gradient (deg per
/// m/s^2), the handling gradient `k_handling`, the peak lateral
/// acceleration (m/s^2) and why the run stopped.
pub fn constant_radius_rows(runs: &[CircleRun], k_handling: Option<f64>) -> Vec<Vec<String>> {
    runs.iter()
        .map(|r| {
            vec![
                direction_name(r.direction).into(),
                opt(r.understeer_gradient.map(f64::to_degrees), 4),
                opt(k_handling.map(f64::to_degrees), 4),
                format!("{:.2}", r.peak_ay),
                r.stop.clone().unwrap_or_default(),
                if r.understeer_gradient.is_some() { "measured".into() } else { "fail".into() },
            ]
        })
        .collect()
}

/// ISO 3888's row of one pass through the course: speed (km/h), cones hit,
/// largest path error (m), whether it finished, its error and its verdict.
pub fn course_row(r: &CourseRun) -> Vec<String> {
    vec![
        format!("{:.1}", r.speed * 3.6),
        r.cones_hit.to_string(),
        format!("{:.3}", r.max_abs_e),
        if r.completed { "yes".into() } else { "no".into() },
        r.error.clone().unwrap_or_default(),
        verdict(r.pass()).into(),
    ]
}

/// ISO 7401's frequency-response table: the steady-state gains at 0.1 Hz,
/// the yaw-rate resonance and the phase lags at 1 Hz.
pub fn frequency_rows(result: &FrequencyResponseResult) -> Vec<Vec<String>> {
    let per = if result.amplitude_sw.is_some() { "per handwheel rad" } else { "per road-wheel rad" };
    let row = |name: &str, value: Option<f64>, unit: &str, digits: usize| {
        vec![name.to_string(), opt(value, digits), unit.to_string(), "measured".into()]
    };
    vec![
        row("steady-state gain r/delta (0.1 Hz)", result.steady_gain_r, &format!("1/s {per}"), 4),
        row("steady-state gain ay/delta (0.1 Hz)", result.steady_gain_ay, &format!("m/s^2 {per}"), 4),
        row("yaw-rate resonance frequency", result.resonance_frequency, "Hz", 3),
        row("resonance peak over the steady gain", result.resonance_ratio, "", 3),
        row("phase lag of r at 1 Hz", result.r_lag_1hz, "deg", 1),
        row("phase lag of ay at 1 Hz", result.ay_lag_1hz, "deg", 1),
    ]
}
