//! The `torques` block.

use crate::params::{Driver, Simulation};
use crate::vehicle_model::State;
use crate::wheel::PerWheel;

#[doc = include_str!("help/torques.md")]
#[inline]
pub fn torques(_simulation: &Simulation, _driver: &Driver, _state: &State, _t: f64) -> PerWheel<f64> {
    PerWheel::splat(0.0)
}
