use super::front_wheels;
use crate::control::{ControlInput, Own, SteeringController};
use crate::params::{ParamError, finite};
use crate::wheel::PerWheel;
use std::sync::Arc;

/// `steer_mode = "ramp"`: delta = `delta0` before `steertime`,
/// `delta0 + deltaramp (t - steertime)` after.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RampSteer {
    /// Steer angle before the ramp starts, rad. Default 0.
    pub delta0: f64,
    /// Steer rate during the ramp, rad/s.
    pub deltaramp: f64,
    /// Start of the ramp, s. Default 0.
    pub steertime: f64,
}

impl RampSteer {
    /// Steer angle at `t` (s), rad.
    #[inline]
    pub fn angle(&self, t: f64) -> f64 {
        if t < self.steertime { self.delta0 } else { self.delta0 + self.deltaramp * (t - self.steertime) }
    }

    fn validate_params(&self) -> Result<(), ParamError> {
        finite("driver.delta0", self.delta0, "finite (rad)")?;
        finite("driver.deltaramp", self.deltaramp, "finite (rad/s)")?;
        finite("driver.steertime", self.steertime, "finite (s)")
    }
}

impl SteeringController for RampSteer {
    fn name(&self) -> &str {
        "ramp"
    }

    #[inline]
    fn steer(&self, input: &ControlInput<'_>, _own: Own<'_>) -> PerWheel<f64> {
        front_wheels(self.angle(input.t))
    }

    fn breakpoints(&self) -> Vec<f64> {
        vec![self.steertime]
    }

    fn mirrored(&self) -> Option<Arc<dyn SteeringController>> {
        Some(Arc::new(RampSteer { delta0: -self.delta0, deltaramp: -self.deltaramp, steertime: self.steertime }))
    }

    fn validate(&self) -> Result<(), ParamError> {
        self.validate_params()
    }
}
