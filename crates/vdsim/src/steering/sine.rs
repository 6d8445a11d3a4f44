//! `steer_mode = "sine"`: a sinusoidal steer about delta0.

use super::OpenLoopSteer;
use crate::params::{ParamError, finite};
use std::f64::consts::TAU;

use crate::key::Fallback::{Required, Value};
use crate::key::Key;
use crate::key::Kind::*;

const WITH: &[(&str, &str)] = &[("steer_mode", "sine")];

/// `steer_mode = "sine"`'s keys.
#[rustfmt::skip]
pub const KEYS: [Key; 4] = [
    Key::new("driver", "delta0", Angle, "rad", Value("0.0"), "finite", "road-wheel steer the sine oscillates about").with(WITH),
    Key::new("driver", "amplitude", Angle, "rad", Required, "finite", "amplitude of the road-wheel steer").with(WITH),
    Key::new("driver", "frequency", Number, "Hz", Required, "finite and > 0, sampled by dt (2 f dt <= 1)", "frequency of the sine").with(WITH),
    Key::new("driver", "steertime", Number, "s", Value("0.0"), "finite", "time the sine starts").with(WITH),
];

/// `steer_mode = "sine"`: delta = `delta0` before `steertime`,
/// `delta0 + amplitude sin(2 pi frequency (t - steertime))` after.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SineSteer {
    /// Offset, rad. Default 0.
    pub delta0: f64,
    /// Amplitude, rad.
    pub amplitude: f64,
    /// Frequency, Hz (>= 0).
    pub frequency: f64,
    /// Start of the sinusoid, s. Default 0.
    pub steertime: f64,
}

impl OpenLoopSteer for SineSteer {
    const NAME: &'static str = "sine";

    #[inline]
    fn angle(&self, t: f64) -> f64 {
        if t < self.steertime {
            self.delta0
        } else {
            self.delta0 + self.amplitude * (TAU * self.frequency * (t - self.steertime)).sin()
        }
    }

    fn breakpoints(&self) -> Vec<f64> {
        vec![self.steertime]
    }

    fn mirror(&self) -> Self {
        SineSteer { delta0: -self.delta0, amplitude: -self.amplitude, ..*self }
    }

    fn frequency(&self) -> Option<(&'static str, f64)> {
        Some(("driver.frequency", self.frequency))
    }

    fn check(&self) -> Result<(), ParamError> {
        finite("driver.delta0", self.delta0, "finite (rad)")?;
        finite("driver.amplitude", self.amplitude, "finite (rad)")?;
        finite("driver.steertime", self.steertime, "finite (s)")?;
        finite("driver.frequency", self.frequency, "finite and >= 0 (Hz)")?;
        if self.frequency < 0.0 {
            return Err(ParamError::OutOfRange {
                key: "driver.frequency".into(),
                value: self.frequency,
                requirement: "finite and >= 0 (Hz)",
            });
        }
        Ok(())
    }
}
