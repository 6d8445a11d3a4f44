use super::front_wheels;
use crate::control::{ControlInput, Own, SteeringController};
use crate::params::{ParamError, finite};
use crate::wheel::PerWheel;
use std::sync::Arc;

/// `steer_mode = "step"`: delta = `delta0` for t < `steertime`, `deltaf` from then on.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepSteer {
    /// Steer angle before the step, rad. Default 0.
    pub delta0: f64,
    /// Steer angle from `steertime` on, rad.
    pub deltaf: f64,
    /// Time of the step, s. Default 0.
    pub steertime: f64,
}

impl StepSteer {
    /// Steer angle at `t` (s), rad.
    #[inline]
    pub fn angle(&self, t: f64) -> f64 {
        if t < self.steertime { self.delta0 } else { self.deltaf }
    }

    fn validate_params(&self) -> Result<(), ParamError> {
        finite("driver.delta0", self.delta0, "finite (rad)")?;
        finite("driver.deltaf", self.deltaf, "finite (rad)")?;
        finite("driver.steertime", self.steertime, "finite (s)")
    }
}

impl SteeringController for StepSteer {
    fn name(&self) -> &str {
        "step"
    }

    #[inline]
    fn steer(&self, input: &ControlInput<'_>, _own: Own<'_>) -> PerWheel<f64> {
        front_wheels(self.angle(input.t))
    }

    fn breakpoints(&self) -> Vec<f64> {
        vec![self.steertime]
    }

    fn mirrored(&self) -> Option<Arc<dyn SteeringController>> {
        Some(Arc::new(StepSteer { delta0: -self.delta0, deltaf: -self.deltaf, steertime: self.steertime }))
    }

    fn validate(&self) -> Result<(), ParamError> {
        self.validate_params()
    }
}
