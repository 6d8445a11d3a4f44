//! The `tireforces` block.

use crate::state::{Slip, TireForces};
use crate::tire::Tire;
use crate::wheel::PerWheel;

#[doc = include_str!("help/tireforces.md")]
#[inline]
pub fn tireforces(tire: &dyn Tire, slip: &Slip, fz: &PerWheel<f64>) -> TireForces {
    tire.all_forces(slip, fz)
}
