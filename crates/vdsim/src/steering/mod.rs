//! The `steering` block and its steer modes (`driver.steer_mode`): one file per
//! mode.

mod data;
mod ramp;
mod sine;
mod step;

pub use data::DataSteer;
pub use ramp::RampSteer;
pub use sine::SineSteer;
pub use step::StepSteer;

use crate::params::{Driver, ParamError, Simulation};
use crate::vehicle_model::State;
use crate::wheel::PerWheel;

/// `driver.steer_mode` with its parameters: the road-wheel steer angle of the
/// front wheels as a function of time, rad.
#[derive(Clone, Debug, PartialEq)]
pub enum SteerInput {
    /// `"step"`: a step from `delta0` to `deltaf` at `steertime`.
    Step(StepSteer),
    /// `"ramp"`: `delta0`, then rising at `deltaramp` rad/s from `steertime`.
    Ramp(RampSteer),
    /// `"sine"`: a sinusoid of `amplitude` and `frequency` from `steertime`.
    Sine(SineSteer),
    /// `"data"`: tabulated `t_exp`, `delta_exp`, linearly interpolated.
    Data(DataSteer),
}

impl SteerInput {
    /// The steer mode names accepted for `driver.steer_mode`.
    pub const NAMES: [&'static str; 4] = ["step", "ramp", "sine", "data"];

    /// This mode's name, as in `driver.steer_mode`.
    pub fn name(&self) -> &'static str {
        match self {
            SteerInput::Step(_) => "step",
            SteerInput::Ramp(_) => "ramp",
            SteerInput::Sine(_) => "sine",
            SteerInput::Data(_) => "data",
        }
    }

    /// Front road-wheel steer angle at time `t` (s), rad.
    #[inline]
    pub fn angle(&self, t: f64) -> f64 {
        match self {
            SteerInput::Step(s) => s.angle(t),
            SteerInput::Ramp(s) => s.angle(t),
            SteerInput::Sine(s) => s.angle(t),
            SteerInput::Data(s) => s.angle(t),
        }
    }

    /// The same manoeuvre steering the other way: delta(t) -> -delta(t).
    pub fn mirrored(&self) -> Self {
        match self {
            SteerInput::Step(s) => {
                SteerInput::Step(StepSteer { delta0: -s.delta0, deltaf: -s.deltaf, steertime: s.steertime })
            }
            SteerInput::Ramp(s) => {
                SteerInput::Ramp(RampSteer { delta0: -s.delta0, deltaramp: -s.deltaramp, steertime: s.steertime })
            }
            SteerInput::Sine(s) => SteerInput::Sine(SineSteer { delta0: -s.delta0, amplitude: -s.amplitude, ..*s }),
            SteerInput::Data(s) => SteerInput::Data(s.mirrored()),
        }
    }

    /// Times (s) where delta(t) jumps or kinks: the step's or ramp's or sine's
    /// start, every knot of a table.
    pub fn breakpoints(&self) -> Vec<f64> {
        match self {
            SteerInput::Step(s) => vec![s.steertime],
            SteerInput::Ramp(s) => vec![s.steertime],
            SteerInput::Sine(s) => vec![s.steertime],
            SteerInput::Data(s) => s.table.times().to_vec(),
        }
    }

    /// Checks that the mode's parameters are usable (finite; frequency >= 0).
    pub fn validate(&self) -> Result<(), ParamError> {
        match self {
            SteerInput::Step(s) => s.validate(),
            SteerInput::Ramp(s) => s.validate(),
            SteerInput::Sine(s) => s.validate(),
            SteerInput::Data(_) => Ok(()), // checked when the table was built
        }
    }
}

#[doc = include_str!("../help/steering.md")]
#[inline]
pub fn steering(_simulation: &Simulation, driver: &Driver, _state: &State, t: f64) -> PerWheel<f64> {
    let delta_f = driver.steer.angle(t);
    PerWheel([delta_f, delta_f, 0.0, 0.0])
}
