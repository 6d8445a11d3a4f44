//! The `slips` block.

use crate::params::{Simulation, Vehicle};
use crate::vehicle_model::{State, VehicleModel, bike};
use crate::wheel::PerWheel;

#[doc = include_str!("help/slips.md")]
#[inline]
pub fn slips(simulation: &Simulation, vehicle: &Vehicle, state: &State, delta: &PerWheel<f64>) -> PerWheel<f64> {
    match simulation.vmodel {
        VehicleModel::Bike => bike::slip_angles(simulation, vehicle, state, delta),
    }
}
