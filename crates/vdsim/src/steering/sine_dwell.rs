//! `steer_mode = "sine_dwell"`: the FMVSS 126 sine with dwell.

use super::OpenLoopSteer;
use crate::params::{ParamError, finite, positive};
use std::f64::consts::TAU;

use crate::key::Fallback::{Required, Value};
use crate::key::Key;
use crate::key::Kind::*;

const WITH: &[(&str, &str)] = &[("steer_mode", "sine_dwell")];

/// `steer_mode = "sine_dwell"`'s keys.
#[rustfmt::skip]
pub const KEYS: [Key; 4] = [
    Key::new("driver", "amplitude", Angle, "rad", Required, "finite", "amplitude of the road-wheel steer").with(WITH),
    Key::new("driver", "frequency", Number, "Hz", Value("0.7"), "finite and > 0", "frequency of the sine (FMVSS 126: 0.7 Hz)").with(WITH),
    Key::new("driver", "dwell", Number, "s", Value("0.5"), "finite, >= 0", "dwell at the second peak (FMVSS 126: 0.5 s)").with(WITH),
    Key::new("driver", "steertime", Number, "s", Value("0.0"), "finite", "time the manoeuvre starts").with(WITH),
];

/// `steer_mode = "sine_dwell"`: the sine with dwell of FMVSS 126. From
/// `steertime` t0, with T = 1/`frequency` and tau = t - t0:
///
/// ```text
/// tau < 3T/4:                 delta = amplitude sin(2 pi tau / T)
/// 3T/4 <= tau < 3T/4 + dwell: delta = -amplitude       (the dwell at the second peak)
/// then until T + dwell:       delta = amplitude sin(2 pi (tau - dwell) / T)
/// after:                      delta = 0
/// ```
///
/// A positive amplitude steers left first. The steer completes at
/// t0 + T + dwell (1.929 s after t0 at 0.7 Hz with a 0.5 s dwell).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SineDwell {
    /// Road-wheel amplitude, rad (positive: left first).
    pub amplitude: f64,
    /// Frequency, Hz (> 0). Default 0.7.
    pub frequency: f64,
    /// Dwell at the second peak, s (>= 0). Default 0.5.
    pub dwell: f64,
    /// Beginning of steer, s. Default 0.
    pub steertime: f64,
}

impl SineDwell {
    /// FMVSS 126's frequency, Hz.
    pub const FREQUENCY: f64 = 0.7;
    /// FMVSS 126's dwell, s.
    pub const DWELL: f64 = 0.5;

    /// Time from the beginning to the completion of steer, s: T + dwell.
    pub fn duration(&self) -> f64 {
        1.0 / self.frequency + self.dwell
    }
}

impl OpenLoopSteer for SineDwell {
    const NAME: &'static str = "sine_dwell";

    #[inline]
    fn angle(&self, t: f64) -> f64 {
        let tau = t - self.steertime;
        let period = 1.0 / self.frequency;
        if tau < 0.0 {
            0.0
        } else if tau < 0.75 * period {
            self.amplitude * (TAU * tau / period).sin()
        } else if tau < 0.75 * period + self.dwell {
            -self.amplitude
        } else if tau < period + self.dwell {
            self.amplitude * (TAU * (tau - self.dwell) / period).sin()
        } else {
            0.0
        }
    }

    fn breakpoints(&self) -> Vec<f64> {
        let period = 1.0 / self.frequency;
        let t0 = self.steertime;
        vec![t0, t0 + 0.75 * period, t0 + 0.75 * period + self.dwell, t0 + period + self.dwell]
    }

    fn mirror(&self) -> Self {
        SineDwell { amplitude: -self.amplitude, ..*self }
    }

    fn frequency(&self) -> Option<(&'static str, f64)> {
        Some(("driver.frequency", self.frequency))
    }

    fn check(&self) -> Result<(), ParamError> {
        finite("driver.amplitude", self.amplitude, "finite (rad)")?;
        positive("driver.frequency", self.frequency, "finite and > 0 (Hz)")?;
        finite("driver.steertime", self.steertime, "finite (s)")?;
        finite("driver.dwell", self.dwell, "finite and >= 0 (s)")?;
        if self.dwell < 0.0 {
            return Err(ParamError::OutOfRange {
                key: "driver.dwell".into(),
                value: self.dwell,
                requirement: "finite and >= 0 (s)",
            });
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_dwell_holds_the_second_peak_and_the_steer_completes_on_time() {
        let s = SineDwell { amplitude: 0.1, frequency: 0.7, dwell: 0.5, steertime: 1.0 };
        let period = 1.0 / 0.7;
        assert_eq!(s.angle(0.5), 0.0);
        assert!((s.angle(1.0 + period / 4.0) - 0.1).abs() < 1e-12, "first peak");
        assert_eq!(s.angle(1.0 + 0.75 * period + 0.25), -0.1, "in the dwell");
        assert!(s.angle(1.0 + period + 0.5 - 1e-9).abs() < 1e-7, "back to 0 at completion");
        assert_eq!(s.angle(1.0 + s.duration() + 0.1), 0.0);
        assert!((s.duration() - 1.9285714).abs() < 1e-6);
        // Continuous at the dwell's ends.
        let end_dwell = 1.0 + 0.75 * period + 0.5;
        assert!((s.angle(end_dwell) + 0.1).abs() < 1e-12);
    }
}
