//! The `slips` block.

use crate::params::{Simulation, Vehicle};
use crate::state::{Slip, State};
use crate::wheel::PerWheel;

#[doc = include_str!("help/slips.md")]
#[inline(always)]
pub fn slips(simulation: &Simulation, vehicle: &Vehicle, state: &State, delta: &PerWheel<f64>) -> Slip {
    simulation.vmodel.slips(simulation, vehicle, state, delta)
}
