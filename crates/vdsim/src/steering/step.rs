//! `steer_mode = "step"`: a step of the road-wheel steer.

use super::OpenLoopSteer;
use crate::params::{ParamError, finite};

use crate::key::Fallback::{Required, Value};
use crate::key::Key;
use crate::key::Kind::*;

const WITH: &[(&str, &str)] = &[("steer_mode", "step")];

/// `steer_mode = "step"`'s keys.
#[rustfmt::skip]
pub const KEYS: [Key; 3] = [
    Key::new("driver", "delta0", Angle, "rad", Value("0.0"), "finite", "road-wheel steer before the step").with(WITH),
    Key::new("driver", "deltaf", Angle, "rad", Required, "finite", "road-wheel steer after the step").with(WITH),
    Key::new("driver", "steertime", Number, "s", Value("0.0"), "finite", "time of the step").with(WITH),
];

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

impl OpenLoopSteer for StepSteer {
    const NAME: &'static str = "step";

    #[inline]
    fn angle(&self, t: f64) -> f64 {
        if t < self.steertime { self.delta0 } else { self.deltaf }
    }

    fn breakpoints(&self) -> Vec<f64> {
        vec![self.steertime]
    }

    fn mirror(&self) -> Self {
        StepSteer { delta0: -self.delta0, deltaf: -self.deltaf, steertime: self.steertime }
    }

    fn check(&self) -> Result<(), ParamError> {
        finite("driver.delta0", self.delta0, "finite (rad)")?;
        finite("driver.deltaf", self.deltaf, "finite (rad)")?;
        finite("driver.steertime", self.steertime, "finite (s)")
    }
}
