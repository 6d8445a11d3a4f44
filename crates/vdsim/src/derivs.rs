//! The `derivs` block.

use crate::params::{Simulation, Vehicle};
use crate::vehicle_model::{Derivatives, State, VehicleModel, bike};
use crate::wheel::PerWheel;

#[doc = include_str!("help/derivs.md")]
#[inline]
pub fn derivs(
    simulation: &Simulation,
    vehicle: &Vehicle,
    state: &State,
    fy: &PerWheel<f64>,
    delta: &PerWheel<f64>,
) -> Derivatives {
    match simulation.vmodel {
        VehicleModel::Bike => bike::derivatives(simulation, vehicle, state, fy, delta),
    }
}
