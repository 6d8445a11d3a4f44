//! The `tireforces` block.

use crate::state::{Slip, TireForces};
use crate::tire::Tire;
use crate::wheel::{Axle, PerWheel};

#[doc = include_str!("help/tireforces.md")]
#[inline]
pub fn tireforces(tire: &dyn Tire, slip: &Slip, fz: &PerWheel<f64>) -> TireForces {
    let mut out = TireForces::default();
    for axle in [Axle::Front, Axle::Rear] {
        let [l, r] = axle.wheels();
        let left = tire.forces(l, slip.alpha[l], slip.kappa[l], fz[l]);
        // The two wheels of an axle often see the same inputs (always, in the
        // bicycle model): evaluate one tire for both when they are the same tire.
        let same = slip.alpha[l] == slip.alpha[r]
            && slip.kappa[l] == slip.kappa[r]
            && fz[l] == fz[r]
            && tire.identical_on_axle(axle);
        let right = if same { left } else { tire.forces(r, slip.alpha[r], slip.kappa[r], fz[r]) };
        (out.fx[l], out.fy[l]) = left;
        (out.fx[r], out.fy[r]) = right;
    }
    out
}
