//! The `steering` block and the built-in steer modes (`driver.steer_mode`),
//! one file per mode, each a [`SteeringController`](crate::SteeringController).

mod data;
pub mod lanekeeping;
mod ramp;
mod sine;
mod step;

pub use data::DataSteer;
pub use lanekeeping::{Feedforward, Lanekeeping};
pub use ramp::RampSteer;
pub use sine::SineSteer;
pub use step::StepSteer;

use crate::control::{ControlInput, Own};
use crate::params::Driver;
use crate::wheel::PerWheel;

/// The angle `delta_f` (rad) on both front wheels, 0 on the rear: what every
/// built-in steer mode commands.
#[inline]
pub fn front_wheels(delta_f: f64) -> PerWheel<f64> {
    PerWheel([delta_f, delta_f, 0.0, 0.0])
}

#[doc = include_str!("../help/steering.md")]
#[inline]
pub fn steering(driver: &Driver, input: &ControlInput<'_>, own: Own<'_>) -> PerWheel<f64> {
    driver.steer.steer(input, own)
}
