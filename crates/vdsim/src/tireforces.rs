//! The `tireforces` block.

use crate::params::{Simulation, Vehicle};
use crate::tire::TireParams;
use crate::wheel::PerWheel;

#[doc = include_str!("help/tireforces.md")]
#[inline]
pub fn tireforces(
    simulation: &Simulation,
    vehicle: &Vehicle,
    alpha: &PerWheel<f64>,
    fz: &PerWheel<f64>,
) -> PerWheel<f64> {
    // Each wheel's tire inputs; an axle whose two wheels see the same inputs
    // (always, in the bicycle model) is evaluated once.
    let inputs = PerWheel::from_fn(|wheel| {
        let tire =
            TireParams { ca: vehicle.ca[wheel], mu_peak: vehicle.mu_peak[wheel], mu_slide: vehicle.mu_slide[wheel] };
        (tire, alpha[wheel], fz[wheel])
    });
    inputs.map_per_axle(|_, (tire, alpha, fz)| simulation.tmodel.lateral_force(&tire, alpha, fz))
}
