use super::OpenLoopSteer;
use crate::params::{ParamError, finite};
use std::f64::consts::TAU;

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
