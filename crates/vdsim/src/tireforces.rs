//! The `tireforces` block.

use crate::params::{Simulation, Vehicle};
use crate::tire::TireParams;
use crate::wheel::{PerWheel, Wheel};

#[doc = include_str!("help/tireforces.md")]
#[inline]
pub fn tireforces(
    simulation: &Simulation,
    vehicle: &Vehicle,
    alpha: &PerWheel<f64>,
    fz: &PerWheel<f64>,
) -> PerWheel<f64> {
    let mut fy = PerWheel::splat(0.0);
    for wheel in Wheel::ALL {
        let tire = TireParams {
            ca: vehicle.ca[wheel],
            mu_peak: vehicle.mu_peak[wheel],
            mu_slide: vehicle.mu_slide[wheel],
        };
        fy[wheel] = simulation
            .tmodel
            .lateral_force(&tire, alpha[wheel], fz[wheel]);
    }
    fy
}
