//! The `steering` block and the built-in steer modes (`driver.steer_mode`),
//! one file per mode, each a [`Law`].

pub mod data;
pub mod lag;
pub mod lanekeeping;
pub mod ramp;
pub mod sine;
pub mod sine_dwell;
pub mod step;

pub use data::DataSteer;
pub use lag::SteerLag;
pub use lanekeeping::{Feedforward, Lanekeeping};
pub use ramp::RampSteer;
pub use sine::SineSteer;
pub use sine_dwell::SineDwell;
pub use step::StepSteer;

use crate::control::{ControlInput, Law, Own};
use crate::params::ParamError;
use crate::part::{Need, Part};
use crate::wheel::PerWheel;
use std::sync::Arc;

/// An open-loop steer mode: a front steer angle as a function of time only.
/// Every such mode is a [`Part`] and a [`Law`] (both front wheels get the
/// angle, the rear 0).
pub trait OpenLoopSteer: Clone + Send + Sync + std::fmt::Debug + 'static {
    /// The mode's name, as in `driver.steer_mode`.
    const NAME: &'static str;

    /// Front road-wheel steer angle at time `t` (s), rad.
    fn angle(&self, t: f64) -> f64;

    /// Times (s) where the angle jumps or kinks.
    fn breakpoints(&self) -> Vec<f64>;

    /// The same manoeuvre steering the other way: delta(t) -> -delta(t).
    fn mirror(&self) -> Self;

    /// Checks the parameters. Default: nothing to check.
    fn check(&self) -> Result<(), ParamError> {
        Ok(())
    }

    /// The input's frequency, Hz, and its key, if it is periodic (see
    /// [`Need::SampleRate`]). Default: None.
    fn frequency(&self) -> Option<(&'static str, f64)> {
        None
    }

    /// See [`Part::data_span`]. Default: None.
    fn data_span(&self) -> Option<(&'static str, f64, f64)> {
        None
    }
}

impl<T: OpenLoopSteer> Part for T {
    fn name(&self) -> &str {
        T::NAME
    }

    fn breakpoints(&self) -> Vec<f64> {
        OpenLoopSteer::breakpoints(self)
    }

    fn validate(&self) -> Result<(), ParamError> {
        self.check()
    }

    fn data_span(&self) -> Option<(&'static str, f64, f64)> {
        OpenLoopSteer::data_span(self)
    }

    fn needs(&self) -> Vec<Need> {
        OpenLoopSteer::frequency(self).map(|(key, frequency)| Need::SampleRate { key, frequency }).into_iter().collect()
    }
}

impl<T: OpenLoopSteer> Law for T {
    #[inline]
    fn output(&self, input: &ControlInput<'_>, _own: Own<'_>) -> PerWheel<f64> {
        front_wheels(self.angle(input.t))
    }

    fn mirrored(&self) -> Option<Arc<dyn Law>> {
        Some(Arc::new(self.mirror()))
    }
}

/// The angle `delta_f` (rad) on both front wheels, 0 on the rear: what every
/// built-in steer mode commands.
#[inline]
pub fn front_wheels(delta_f: f64) -> PerWheel<f64> {
    PerWheel([delta_f, delta_f, 0.0, 0.0])
}

#[doc = include_str!("../help/steering.md")]
#[inline]
pub fn steering(law: &dyn Law, input: &ControlInput<'_>, own: Own<'_>) -> PerWheel<f64> {
    law.output(input, own)
}
