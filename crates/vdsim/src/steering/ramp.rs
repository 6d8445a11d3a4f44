//! `steer_mode = "ramp"`: a steer ramp from delta0 at a constant rate.

use super::OpenLoopSteer;
use crate::params::{ParamError, finite};

use crate::key::Fallback::{Required, Value};
use crate::key::Key;
use crate::key::Kind::*;

const WITH: &[(&str, &str)] = &[("steer_mode", "ramp")];

/// `steer_mode = "ramp"`'s keys.
#[rustfmt::skip]
pub const KEYS: [Key; 3] = [
    Key::new("driver", "delta0", Angle, "rad", Value("0.0"), "finite", "road-wheel steer before the ramp").with(WITH),
    Key::new("driver", "deltaramp", Angle, "rad/s", Required, "finite", "steer rate of the ramp").with(WITH),
    Key::new("driver", "steertime", Number, "s", Value("0.0"), "finite", "time the ramp starts").with(WITH),
];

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
