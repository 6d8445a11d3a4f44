//! The `tireforces` block.

use crate::params::{Simulation, Vehicle};
use crate::tire::TireParams;
use crate::vehicle_model::{Slip, TireForces};
use crate::wheel::PerWheel;

#[doc = include_str!("help/tireforces.md")]
#[inline]
pub fn tireforces(simulation: &Simulation, vehicle: &Vehicle, slip: &Slip, fz: &PerWheel<f64>) -> TireForces {
    // Each wheel's tire inputs; an axle whose two wheels see the same inputs
    // (always, in the bicycle model) is evaluated once.
    let inputs = PerWheel::from_fn(|wheel| {
        let tire = TireParams {
            ca: vehicle.ca[wheel],
            cx: vehicle.cx[wheel],
            mu_peak: vehicle.mu_peak[wheel],
            mu_slide: vehicle.mu_slide[wheel],
        };
        (tire, slip.alpha[wheel], slip.kappa[wheel], fz[wheel])
    });
    let f = inputs.map_per_axle(|_, (tire, alpha, kappa, fz)| simulation.tmodel.forces(&tire, alpha, kappa, fz));
    TireForces { fx: f.map(|_, (fx, _)| fx), fy: f.map(|_, (_, fy)| fy) }
}
