use super::front_wheels;
use crate::control::{ControlInput, Own, SteeringController};
use crate::params::{ParamError, finite};
use crate::wheel::PerWheel;
use std::f64::consts::TAU;
use std::sync::Arc;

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

impl SineSteer {
    /// Steer angle at `t` (s), rad.
    #[inline]
    pub fn angle(&self, t: f64) -> f64 {
        if t < self.steertime {
            self.delta0
        } else {
            self.delta0 + self.amplitude * (TAU * self.frequency * (t - self.steertime)).sin()
        }
    }

    fn validate_params(&self) -> Result<(), ParamError> {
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

impl SteeringController for SineSteer {
    fn name(&self) -> &str {
        "sine"
    }

    #[inline]
    fn steer(&self, input: &ControlInput<'_>, _own: Own<'_>) -> PerWheel<f64> {
        front_wheels(self.angle(input.t))
    }

    fn breakpoints(&self) -> Vec<f64> {
        vec![self.steertime]
    }

    fn mirrored(&self) -> Option<Arc<dyn SteeringController>> {
        Some(Arc::new(SineSteer { delta0: -self.delta0, amplitude: -self.amplitude, ..*self }))
    }

    fn validate(&self) -> Result<(), ParamError> {
        self.validate_params()
    }
}
