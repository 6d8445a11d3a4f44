//! `tmodel = "linear"`: the linear tire, `Fy = -Ca alpha`, `Fx = Cx kappa`
//! (none on a wheel off the ground, Fz <= 0).

use super::{SameOnAxle, Tire, TireParams};
use crate::wheel::{Axle, PerWheel, Wheel};

/// The linear tire of every wheel: `Fx = Cx kappa`, `Fy = -Ca alpha` (N).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LinearTire {
    /// Each wheel's parameters (only `ca` and `cx` are used).
    pub params: PerWheel<TireParams>,
    /// Whether each axle's two wheels have the same parameters.
    same: SameOnAxle,
}

impl LinearTire {
    /// The linear tires of wheels with parameters `params`.
    pub fn new(params: PerWheel<TireParams>) -> Self {
        LinearTire { params, same: SameOnAxle::of(&params) }
    }
}

impl Tire for LinearTire {
    fn name(&self) -> &str {
        "linear"
    }

    /// The linear forces, whatever the load, except for a wheel without
    /// one (Fz <= 0: off the ground), which carries none.
    #[inline]
    fn forces(&self, wheel: Wheel, alpha: f64, kappa: f64, fz: f64) -> (f64, f64) {
        if fz <= 0.0 {
            return (0.0, 0.0);
        }
        let p = &self.params[wheel];
        (longitudinal_force(p.cx, kappa), lateral_force(p.ca, alpha))
    }

    fn identical_on_axle(&self, axle: Axle) -> bool {
        self.same.get(axle)
    }

    /// Ca, the key's value (0 off the ground, Fz <= 0, where the tire
    /// carries nothing).
    fn cornering_stiffness(&self, wheel: Wheel, fz: f64) -> f64 {
        if fz > 0.0 { self.params[wheel].ca } else { 0.0 }
    }
}

/// Lateral force of a linear tire, N: `Fy = -Ca alpha`, with `ca` the cornering
/// stiffness (N/rad) and `alpha` the slip angle (rad). No saturation.
#[inline]
pub fn lateral_force(ca: f64, alpha: f64) -> f64 {
    -ca * alpha
}

/// Longitudinal force of a linear tire, N: `Fx = Cx kappa`, with `cx` the
/// longitudinal stiffness (N per unit slip) and `kappa` the slip ratio.
#[inline]
pub fn longitudinal_force(cx: f64, kappa: f64) -> f64 {
    cx * kappa
}
