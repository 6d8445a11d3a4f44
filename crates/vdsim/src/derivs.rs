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
    spin: &crate::wheel_lock::SpinModes,
) -> Derivatives {
    let d = simulation.vmodel.derivatives(simulation, vehicle, state, forces, delta, torque);
    if !simulation.longitudinal {
        return d; // no wheel spin
    }
    // The lock rule, in each wheel's mode.
    let domega = PerWheel::from_fn(|w| crate::wheel_lock::spin_rate(spin[w], state.omega[w], d.domega[w]));
    Derivatives { domega, ..d }
}
