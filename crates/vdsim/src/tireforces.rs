//! The `tireforces` block.

use crate::params::{Simulation, Vehicle};
use crate::tire::TireParams;
use crate::vehicle_model::{Slip, TireForces};
use crate::wheel::{Axle, PerWheel, Wheel};

#[doc = include_str!("help/tireforces.md")]
#[inline]
pub fn tireforces(simulation: &Simulation, vehicle: &Vehicle, slip: &Slip, fz: &PerWheel<f64>) -> TireForces {
    let params = |w: Wheel| TireParams {
        ca: vehicle.ca[w],
        cx: vehicle.cx[w],
        mu_peak: vehicle.mu_peak[w],
        mu_slide: vehicle.mu_slide[w],
    };
    let mut out = TireForces::default();
    for axle in [Axle::Front, Axle::Rear] {
        let [l, r] = axle.wheels();
        let (pl, pr) = (params(l), params(r));
        let left = simulation.tmodel.forces(&pl, slip.alpha[l], slip.kappa[l], fz[l]);
        // The two wheels of an axle often see the same inputs (always, in the
        // bicycle model): evaluate the tire once.
        let same = pl == pr && slip.alpha[l] == slip.alpha[r] && slip.kappa[l] == slip.kappa[r] && fz[l] == fz[r];
        let right = if same { left } else { simulation.tmodel.forces(&pr, slip.alpha[r], slip.kappa[r], fz[r]) };
        (out.fx[l], out.fy[l]) = left;
        (out.fx[r], out.fy[r]) = right;
    }
    out
}
