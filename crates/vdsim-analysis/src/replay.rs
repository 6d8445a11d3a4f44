//! How well a run replays a measured drive: the error of each compared
//! channel (yaw rate, lateral acceleration, ...) at the log's samples.
//!
//! At each sample time t_i of the log inside the run, the simulated value is
//! the run's history linearly interpolated at t_i, and the error
//! e_i = simulated - measured (the channel's unit). Only samples where the
//! measured forward speed is at least `min_speed` count: the bicycle model
//! is not defined at rest, and a log that starts at standstill would
//! otherwise be judged where the model says nothing.
//!
//! RMS = sqrt(mean e_i^2), max = max |e_i|, over the samples that count.

use vdsim::History;

/// One measured channel of a log, compared with a history column.
#[derive(Clone, Debug, PartialEq)]
pub struct MeasuredChannel {
    /// The history column it is compared with (`r`, `ay`).
    pub column: String,
    /// Its column in the log file (`r_radps`).
    pub measured_column: String,
    /// The measured values at the log's sample times, in the column's unit.
    pub values: Vec<f64>,
}

/// A measured drive: the sample times, the measured speed (if the log has
/// one) and the channels to compare.
#[derive(Clone, Debug, PartialEq)]
pub struct MeasuredDrive {
    /// Sample times, s, increasing.
    pub t: Vec<f64>,
    /// Measured forward speed Ux at each sample, m/s (None: every sample
    /// counts, whatever the speed).
    pub speed: Option<Vec<f64>>,
    /// The channels to compare.
    pub channels: Vec<MeasuredChannel>,
    /// Samples slower than this (m/s) do not count. Default 5.
    pub min_speed: f64,
}

/// The error of one channel over the samples that count.
#[derive(Clone, Debug, PartialEq)]
pub struct ChannelError {
    /// The history column.
    pub column: String,
    /// The log's column.
    pub measured_column: String,
    /// Root mean square of simulated - measured, the column's unit.
    pub rms: f64,
    /// Largest |simulated - measured|, the column's unit.
    pub max_abs: f64,
    /// When the largest error occurs, s.
    pub t_max: f64,
    /// RMS of the measured values themselves over the same samples (a scale
    /// for the error; the fit's default weight is its inverse).
    pub measured_rms: f64,
    /// Samples that counted.
    pub samples: usize,
}

/// `y(t)` of the series `(ts, ys)` (increasing `ts`) by linear interpolation,
/// with `hint` the index to start searching from (updated); None outside.
fn interpolate(ts: &[f64], ys: &[f64], t: f64, hint: &mut usize) -> Option<f64> {
    let n = ts.len().min(ys.len());
    if n == 0 || t < ts[0] || t > ts[n - 1] {
        return None;
    }
    let mut k = (*hint).min(n - 1);
    while k > 0 && ts[k] > t {
        k -= 1;
    }
    while k + 1 < n && ts[k + 1] <= t {
        k += 1;
    }
    *hint = k;
    if k + 1 == n || ts[k] == t {
        return Some(ys[k]);
    }
    let w = (t - ts[k]) / (ts[k + 1] - ts[k]);
    Some(ys[k] + w * (ys[k + 1] - ys[k]))
}

impl MeasuredDrive {
    /// Which samples count: inside the run's times and, with a measured
    /// speed, at least `min_speed`.
    pub fn counting(&self, history: &History) -> Vec<bool> {
        let times = history.column("t").unwrap_or(&[]);
        let (first, last) = (times.first().copied().unwrap_or(f64::INFINITY), times.last().copied().unwrap_or(0.0));
        self.t
            .iter()
            .enumerate()
            .map(|(i, &t)| {
                let fast = self.speed.as_ref().is_none_or(|v| v.get(i).is_some_and(|u| u.abs() >= self.min_speed));
                t >= first && t <= last && fast
            })
            .collect()
    }

    /// The simulated values of `column` at the samples that count (None at
    /// the others), from `history`.
    pub fn simulated(&self, history: &History, column: &str) -> Option<Vec<Option<f64>>> {
        let (ts, ys) = (history.column("t")?, history.column(column)?);
        let counting = self.counting(history);
        let mut hint = 0;
        Some(
            self.t
                .iter()
                .zip(counting)
                .map(|(&t, c)| if c { interpolate(ts, ys, t, &mut hint) } else { None })
                .collect(),
        )
    }

    /// The error of each channel the history has (channels whose column the
    /// run does not record are left out).
    pub fn errors(&self, history: &History) -> Vec<ChannelError> {
        let mut out = Vec::new();
        for ch in &self.channels {
            let Some(sim) = self.simulated(history, &ch.column) else { continue };
            let (mut sum2, mut meas2, mut max_abs, mut t_max, mut samples) = (0.0, 0.0, 0.0f64, f64::NAN, 0usize);
            for ((s, &m), &t) in sim.iter().zip(&ch.values).zip(&self.t) {
                let Some(s) = s else { continue };
                if !m.is_finite() {
                    continue;
                }
                let e = s - m;
                sum2 += e * e;
                meas2 += m * m;
                if e.abs() > max_abs || t_max.is_nan() {
                    max_abs = max_abs.max(e.abs());
                    t_max = t;
                }
                samples += 1;
            }
            let n = samples.max(1) as f64;
            out.push(ChannelError {
                column: ch.column.clone(),
                measured_column: ch.measured_column.clone(),
                rms: if samples > 0 { (sum2 / n).sqrt() } else { f64::NAN },
                max_abs: if samples > 0 { max_abs } else { f64::NAN },
                t_max,
                measured_rms: if samples > 0 { (meas2 / n).sqrt() } else { f64::NAN },
                samples,
            });
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use vdsim::{Quantity, Sink};

    fn history(t: &[f64], r: &[f64]) -> History {
        let mut h = History::new();
        h.begin(&[Quantity::new("t", "s", "time"), Quantity::new("r", "rad/s", "yaw rate")], t.len());
        for (a, b) in t.iter().zip(r) {
            h.record(&[*a, *b]);
        }
        h
    }

    #[test]
    fn errors_by_hand_on_a_small_log() {
        // The run: r = t on [1, 3]; the log samples at 0.5 (outside the run),
        // 1.5, 2.25, 3 (the last too slow), measured 0, 1, 2.5, 9.
        let h = history(&[1.0, 2.0, 3.0], &[1.0, 2.0, 3.0]);
        let drive = MeasuredDrive {
            t: vec![0.5, 1.5, 2.25, 3.0],
            speed: Some(vec![10.0, 10.0, 10.0, 2.0]),
            channels: vec![MeasuredChannel {
                column: "r".into(),
                measured_column: "r_meas".into(),
                values: vec![0.0, 1.0, 2.5, 9.0],
            }],
            min_speed: 5.0,
        };
        let e = &drive.errors(&h)[0];
        // Errors 1.5 - 1 = 0.5 and 2.25 - 2.5 = -0.25.
        assert_eq!(e.samples, 2);
        assert!((e.rms - ((0.25 + 0.0625) / 2.0f64).sqrt()).abs() < 1e-15);
        assert_eq!((e.max_abs, e.t_max), (0.5, 1.5));
        assert!((e.measured_rms - ((1.0 + 6.25) / 2.0f64).sqrt()).abs() < 1e-15);
        // Without a measured speed the slow sample counts too: error 3 - 9.
        let all = MeasuredDrive { speed: None, ..drive.clone() };
        let e = &all.errors(&h)[0];
        assert_eq!((e.samples, e.max_abs, e.t_max), (3, 6.0, 3.0));
        // A column the run does not record is left out.
        let other = MeasuredDrive {
            channels: vec![MeasuredChannel { column: "ay".into(), ..drive.channels[0].clone() }],
            ..drive
        };
        assert!(other.errors(&h).is_empty());
    }
}
