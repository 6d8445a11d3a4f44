//! ISO 7401's frequency response (lateral transient response, the
//! continuous sinusoidal and random inputs' result): the gain and phase of
//! the yaw rate and the lateral acceleration per steer angle against the
//! input's frequency, at 80 km/h.
//!
//! The input is one swept sine, as the Vehicle Dynamics Blockset's
//! swept-sine manoeuvre drives it: a handwheel (or, without a steering
//! ratio, road-wheel) sine whose frequency rises exponentially from
//! [`FrequencyResponseSettings::f_start`] to `f_end` over `sweep` s, so that
//! every decade gets the same time, then no steer for `tail` s while the
//! response dies away. Its amplitude gives `ay_amplitude` (ISO 7401: 4
//! m/s^2) of steady lateral acceleration on the linear bicycle's gain.
//!
//! The transfer function at each frequency is the ratio of the output's and
//! the input's Fourier transforms over the whole record,
//!
//! ```text
//! H(f) = Y(f) / X(f),   X(f) = sum_k x(t_k) e^{-i 2 pi f t_k} dt
//! ```
//!
//! which for a linear system that starts and ends at rest is exactly its
//! transfer function (the record holds the whole response); for a nonlinear
//! one it is the response at this amplitude. A record whose response has
//! not died away by the end gets a warning. Metrics:
//! - the steady-state gains: |H| at the lowest frequency evaluated (0.1 Hz),
//!   where r and ay are within [`STEADY_PHASE`] of the steer's phase there
//!   (a slow car's response still lags at 0.1 Hz: then null, with a warning);
//! - the yaw-rate resonance frequency: where |r / delta| peaks, at least 1%
//!   above its low-frequency value (null, with a warning, where it does not:
//!   a well-damped car has no resonance);
//! - the phase lags of r and ay at 1 Hz, deg (positive: the response lags).

use super::TestError;
use crate::linear::LinearBicycle;
use std::f64::consts::TAU;
use vdsim::{Driver, History, Initial, ParamError, Simulation, Simulator, Speed, Vehicle};

/// Settings of the test (ISO 7401's speed and amplitude by default).
#[derive(Clone, Debug, PartialEq)]
pub struct FrequencyResponseSettings {
    /// Speed, m/s. Default 80 km/h.
    pub speed: f64,
    /// Steady lateral acceleration the amplitude is sized for, m/s^2.
    /// Default 4.
    pub ay_amplitude: f64,
    /// The sweep's first frequency, Hz. Default 0.05.
    pub f_start: f64,
    /// Its last, Hz. Default 4.
    pub f_end: f64,
    /// Its length, s. Default 40.
    pub sweep: f64,
    /// When the sweep begins, s. Default 0.5.
    pub steertime: f64,
    /// How long the run goes on after the sweep, with no steer, s. Default 6.
    pub tail: f64,
    /// The frequencies evaluated, Hz. Default 0.1 to 3.5, 48 per run in
    /// equal ratios, with 1 Hz among them.
    pub frequencies: Vec<f64>,
}

impl Default for FrequencyResponseSettings {
    fn default() -> Self {
        // 0.1 * 10^(k/32): 1 Hz is k = 32, 3.5 Hz about k = 49.
        let frequencies = (0..=49).map(|k| 0.1 * 10f64.powf(k as f64 / 32.0)).collect();
        FrequencyResponseSettings {
            speed: 80.0 / 3.6,
            ay_amplitude: 4.0,
            f_start: 0.05,
            f_end: 4.0,
            sweep: 40.0,
            steertime: 0.5,
            tail: 6.0,
            frequencies,
        }
    }
}

/// The swept sine: `amplitude` sin(phi(t)) for steertime <= t < steertime +
/// sweep, with phi(tau) = 2 pi f0 T / ln(f1 / f0) ((f1 / f0)^(tau / T) - 1),
/// so the frequency phi' / 2 pi rises from f0 to f1 exponentially; 0 outside.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SweptSine {
    /// Road-wheel amplitude, rad.
    pub amplitude: f64,
    /// First frequency, Hz (> 0).
    pub f_start: f64,
    /// Last frequency, Hz (> f_start).
    pub f_end: f64,
    /// Length of the sweep, s.
    pub sweep: f64,
    /// When it begins, s.
    pub steertime: f64,
}

impl vdsim::steering::OpenLoopSteer for SweptSine {
    const NAME: &'static str = "swept_sine";

    fn angle(&self, t: f64) -> f64 {
        let tau = t - self.steertime;
        if !(0.0..self.sweep).contains(&tau) {
            return 0.0;
        }
        let ratio = self.f_end / self.f_start;
        let phase = TAU * self.f_start * self.sweep / ratio.ln() * (ratio.powf(tau / self.sweep) - 1.0);
        self.amplitude * phase.sin()
    }

    fn breakpoints(&self) -> Vec<f64> {
        vec![self.steertime, self.steertime + self.sweep]
    }

    fn mirror(&self) -> Self {
        SweptSine { amplitude: -self.amplitude, ..*self }
    }

    fn frequency(&self) -> Option<(&'static str, f64)> {
        Some(("the swept sine's last frequency", self.f_end))
    }

    fn check(&self) -> Result<(), ParamError> {
        vdsim::params::finite("amplitude", self.amplitude, "finite (rad)")?;
        vdsim::params::positive("f_start", self.f_start, "finite and > 0 (Hz)")?;
        vdsim::params::positive("sweep", self.sweep, "finite and > 0 (s)")?;
        if !(self.f_end > self.f_start && self.f_end.is_finite()) {
            return Err(ParamError::OutOfRange {
                key: "f_end".into(),
                value: self.f_end,
                requirement: "finite and above f_start (Hz)",
            });
        }
        Ok(())
    }
}

/// The response at one frequency.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FrequencyPoint {
    /// Frequency, Hz.
    pub f: f64,
    /// |r / delta|, 1/s per rad of steer (handwheel with a steering ratio).
    pub r_gain: f64,
    /// Phase of r against the steer, deg (unwrapped along frequency; negative lags).
    pub r_phase: f64,
    /// |ay / delta|, m/s^2 per rad of steer.
    pub ay_gain: f64,
    /// Phase of ay against the steer, deg.
    pub ay_phase: f64,
}

/// The test's result.
#[derive(Clone, Debug)]
pub struct FrequencyResponseResult {
    /// Road-wheel amplitude, rad.
    pub amplitude: f64,
    /// Handwheel amplitude, rad, with a steering ratio.
    pub amplitude_sw: Option<f64>,
    /// The response at every evaluated frequency.
    pub points: Vec<FrequencyPoint>,
    /// r / delta at the lowest frequency, 1/s (None where it still lags,
    /// see [`STEADY_PHASE`]).
    pub steady_gain_r: Option<f64>,
    /// ay / delta at the lowest frequency, m/s^2 per rad.
    pub steady_gain_ay: Option<f64>,
    /// The frequency where |r / delta| peaks, Hz; None without a peak above
    /// its low-frequency value.
    pub resonance_frequency: Option<f64>,
    /// The peak's gain over the gain at the lowest frequency.
    pub resonance_ratio: Option<f64>,
    /// Phase lag of r at 1 Hz, deg.
    pub r_lag_1hz: Option<f64>,
    /// Phase lag of ay at 1 Hz, deg.
    pub ay_lag_1hz: Option<f64>,
    /// Why a metric is None or less to be trusted.
    pub warnings: Vec<String>,
    /// Why the run stopped early, if it did.
    pub error: Option<String>,
    /// The run's history.
    pub history: History,
    /// The settings used.
    pub settings: FrequencyResponseSettings,
}

/// The most phase (deg) of r or ay at the lowest frequency for its gain to
/// stand for the steady-state gain.
pub const STEADY_PHASE: f64 = 5.0;

/// The Fourier transform of the samples `y` (at times `t`, uniform steps)
/// at frequency `f` (Hz): sum_k y_k e^{-i 2 pi f t_k} dt, as (re, im).
pub fn fourier(t: &[f64], y: &[f64], f: f64) -> (f64, f64) {
    let dt = if t.len() > 1 { t[1] - t[0] } else { 0.0 };
    let (mut re, mut im) = (0.0, 0.0);
    for (&tk, &yk) in t.iter().zip(y) {
        let (s, c) = (TAU * f * tk).sin_cos();
        re += yk * c;
        im -= yk * s;
    }
    (re * dt, im * dt)
}

/// Y / X as (gain, phase in rad in (-pi, pi]).
fn ratio(y: (f64, f64), x: (f64, f64)) -> (f64, f64) {
    let den = x.0 * x.0 + x.1 * x.1;
    let (re, im) = ((y.0 * x.0 + y.1 * x.1) / den, (y.1 * x.0 - y.0 * x.1) / den);
    (re.hypot(im), im.atan2(re))
}

/// Phases (rad) made continuous along the list, in degrees, starting in
/// (-180, 180].
fn unwrap_deg(phases: &[f64]) -> Vec<f64> {
    let mut out: Vec<f64> = Vec::with_capacity(phases.len());
    for &p in phases {
        let next = match out.last() {
            None => p,
            Some(&last) => {
                let last = last.to_radians();
                last + vdsim::path::wrap_angle(p - last)
            }
        };
        out.push(next.to_degrees());
    }
    out
}

/// The transfer functions of `history` (columns t, r, ay and the steer
/// `input`) at `frequencies` (Hz).
pub fn transfer(history: &History, input: &str, frequencies: &[f64]) -> Option<Vec<FrequencyPoint>> {
    let (t, x, r, ay) = (history.column("t")?, history.column(input)?, history.column("r")?, history.column("ay")?);
    let each: Vec<((f64, f64), (f64, f64))> = frequencies
        .iter()
        .map(|&f| {
            let xf = fourier(t, x, f);
            (ratio(fourier(t, r, f), xf), ratio(fourier(t, ay, f), xf))
        })
        .collect();
    let r_phase = unwrap_deg(&each.iter().map(|e| e.0.1).collect::<Vec<_>>());
    let ay_phase = unwrap_deg(&each.iter().map(|e| e.1.1).collect::<Vec<_>>());
    Some(
        frequencies
            .iter()
            .enumerate()
            .map(|(k, &f)| FrequencyPoint {
                f,
                r_gain: each[k].0.0,
                r_phase: r_phase[k],
                ay_gain: each[k].1.0,
                ay_phase: ay_phase[k],
            })
            .collect(),
    )
}

/// The warning that the record does not hold the whole response, where r
/// is not at rest again at its end (`tail` s after the sweep).
fn not_died_away(history: &History, points: &[FrequencyPoint], tail: f64) -> Option<String> {
    let r = history.column("r").filter(|_| !points.is_empty())?;
    let peak = r.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let end = r.last().copied().unwrap_or(0.0).abs();
    (end > 1e-3 * peak).then(|| {
        format!(
            "the yaw rate has not died away {} s after the sweep ({:.2}% of its peak): the transfer function is \
             less exact",
            tail,
            100.0 * end / peak
        )
    })
}

/// The steady gains of r and ay: the lowest frequency's, where the response
/// there is in phase with the steer (within [`STEADY_PHASE`]); else none,
/// with a warning.
fn steady_gains(points: &[FrequencyPoint], warnings: &mut Vec<String>) -> (Option<f64>, Option<f64>) {
    let first = points.first();
    let (mut steady_gain_r, mut steady_gain_ay) = (first.map(|p| p.r_gain), first.map(|p| p.ay_gain));
    // The lowest frequency stands for 0 Hz only where the response there is
    // in phase with the steer.
    if let Some(p) = first {
        let lag = p.r_phase.abs().max(p.ay_phase.abs());
        if lag > STEADY_PHASE {
            warnings.push(format!(
                "at {:.2} Hz the response still lags the steer by {lag:.1} deg (more than {STEADY_PHASE} deg): its \
                 gain is not the steady-state gain, which is left out (the step-steer test measures it)",
                p.f
            ));
            (steady_gain_r, steady_gain_ay) = (None, None);
        }
    }
    (steady_gain_r, steady_gain_ay)
}

/// The yaw-rate resonance: the frequency of |r / delta|'s peak and its
/// ratio to the low-frequency gain, where it peaks 1% above it inside the
/// frequencies evaluated; else none, with a warning.
fn resonance(points: &[FrequencyPoint], warnings: &mut Vec<String>) -> (Option<f64>, Option<f64>) {
    let low_gain = points.first().map(|p| p.r_gain);
    let peak = points.iter().max_by(|a, b| a.r_gain.total_cmp(&b.r_gain));
    let (mut resonance_frequency, mut resonance_ratio) = (None, None);
    match (peak, low_gain) {
        (Some(p), Some(g0)) if p.r_gain > 1.01 * g0 && Some(p) != points.last() => {
            resonance_frequency = Some(p.f);
            resonance_ratio = Some(p.r_gain / g0);
        }
        (Some(_), Some(_)) => warnings.push(
            "|r / delta| does not peak 1% above its low-frequency value: no yaw-rate resonance in the \
             frequencies evaluated"
                .into(),
        ),
        _ => {}
    }
    (resonance_frequency, resonance_ratio)
}

/// The whole test of `vehicle` with the models of `base`.
pub fn frequency_response(
    vehicle: &Vehicle,
    base: &Simulation,
    s: &FrequencyResponseSettings,
) -> Result<FrequencyResponseResult, TestError> {
    vdsim::params::positive("ay_amplitude", s.ay_amplitude, "finite and > 0 (m/s^2)")?;
    if s.frequencies.is_empty() || s.frequencies.iter().any(|f| !(*f > 0.0 && f.is_finite())) {
        return Err(ParamError::OutOfRange {
            key: "frequencies".into(),
            value: s.frequencies.len() as f64,
            requirement: "at least one, each finite and > 0 (Hz)",
        }
        .into());
    }
    let gain = LinearBicycle::of(vehicle, base)?.steady_gains(s.speed).lateral_acceleration;
    let amplitude = s.ay_amplitude / gain;
    let steer = SweptSine { amplitude, f_start: s.f_start, f_end: s.f_end, sweep: s.sweep, steertime: s.steertime };
    let t_end = s.steertime + s.sweep + s.tail;
    let sim = Simulator::new(
        vehicle.clone(),
        base.experiment(Speed::Constant(s.speed), t_end),
        Driver::steering(steer),
        Initial::default(),
    )?;
    let mut history = History::new();
    let error = sim.run(&mut history).err().map(|e| e.to_string());
    let mut warnings = Vec::new();
    let input = if vehicle.steering_ratio.is_some() { "delta_sw" } else { "delta_lf" };
    let points = if error.is_none() { transfer(&history, input, &s.frequencies) } else { None };
    let points = points.unwrap_or_default();
    warnings.extend(not_died_away(&history, &points, s.tail));
    let (steady_gain_r, steady_gain_ay) = steady_gains(&points, &mut warnings);
    let (resonance_frequency, resonance_ratio) = resonance(&points, &mut warnings);
    let at_1hz = points.iter().find(|p| (p.f - 1.0).abs() < 1e-9);
    if at_1hz.is_none() && !points.is_empty() {
        warnings.push("1 Hz is not among the frequencies evaluated: no phase lags at 1 Hz".into());
    }
    Ok(FrequencyResponseResult {
        amplitude,
        amplitude_sw: vehicle.steering_ratio.map(|k| k * amplitude),
        r_lag_1hz: at_1hz.map(|p| -p.r_phase),
        ay_lag_1hz: at_1hz.map(|p| -p.ay_phase),
        points,
        steady_gain_r,
        steady_gain_ay,
        resonance_frequency,
        resonance_ratio,
        warnings,
        error,
        history,
        settings: s.clone(),
    })
}
