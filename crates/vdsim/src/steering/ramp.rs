use super::OpenLoopSteer;
use crate::params::{ParamError, finite};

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

impl OpenLoopSteer for RampSteer {
    const NAME: &'static str = "ramp";

    #[inline]
    fn angle(&self, t: f64) -> f64 {
        if t < self.steertime { self.delta0 } else { self.delta0 + self.deltaramp * (t - self.steertime) }
    }

    fn breakpoints(&self) -> Vec<f64> {
        vec![self.steertime]
    }

    fn mirror(&self) -> Self {
        RampSteer { delta0: -self.delta0, deltaramp: -self.deltaramp, steertime: self.steertime }
    }

    fn check(&self) -> Result<(), ParamError> {
        finite("driver.delta0", self.delta0, "finite (rad)")?;
        finite("driver.deltaramp", self.deltaramp, "finite (rad/s)")?;
        finite("driver.steertime", self.steertime, "finite (s)")
    }
}
