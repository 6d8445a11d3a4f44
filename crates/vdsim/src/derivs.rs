//! The `derivs` block.

use crate::params::{Simulation, Vehicle};
use crate::state::{Derivatives, State, TireForces};
use crate::wheel::PerWheel;

#[doc = include_str!("help/derivs.md")]
#[inline(always)]
pub fn derivs(
    simulation: &Simulation,
    vehicle: &Vehicle,
    state: &State,
    forces: &TireForces,
    delta: &PerWheel<f64>,
    torque: &PerWheel<f64>,
) -> Derivatives {
    simulation.vmodel.derivatives(simulation, vehicle, state, forces, delta, torque)
}
