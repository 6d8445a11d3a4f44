//! `tmodel = "fiala_coupled"`: the lateral Fiala tire derated by the friction
//! circle for the longitudinal force the wheel's slip demands.

use super::fiala::{lateral_force, sliding_slip_angle};
use super::{SameOnAxle, Tire, TireParams};
use crate::wheel::{Axle, PerWheel, Wheel};

/// The friction-circle-coupled Fiala tire of every wheel ([`forces`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FialaCoupledTire {
    /// Each wheel's parameters.
    pub params: PerWheel<TireParams>,
    /// Whether each axle's two wheels have the same parameters.
    same: SameOnAxle,
}

impl FialaCoupledTire {
    /// The friction-circle-coupled Fiala tires of wheels with parameters `params`.
    pub fn new(params: PerWheel<TireParams>) -> Self {
        FialaCoupledTire { params, same: SameOnAxle::of(&params) }
    }
}

impl Tire for FialaCoupledTire {
    fn name(&self) -> &str {
        "fiala_coupled"
    }

    #[inline]
    fn forces(&self, wheel: Wheel, alpha: f64, kappa: f64, fz: f64) -> (f64, f64) {
        forces(&self.params[wheel], alpha, kappa, fz)
    }

    /// Ca, the key's value (0 off the ground, Fz <= 0, where the tire
    /// carries nothing).
    fn cornering_stiffness(&self, wheel: Wheel, fz: f64) -> f64 {
        if fz > 0.0 { self.params[wheel].ca } else { 0.0 }
    }

    fn identical_on_axle(&self, axle: Axle) -> bool {
        self.same.get(axle)
    }

    fn sliding_slip_angle(&self, wheel: Wheel, fz: f64) -> Option<f64> {
        let p = &self.params[wheel];
        Some(sliding_slip_angle(p.ca, p.mu_peak, fz))
    }

    /// mu_peak: the force never exceeds mu_peak Fz.
    fn friction_limit(&self, wheel: Wheel) -> Option<f64> {
        Some(self.params[wheel].mu_peak)
    }

    /// At kappa = 0 the lateral Fiala's peak ([`super::fiala::peak_friction`]).
    fn lateral_peak(&self, wheel: Wheel) -> Option<f64> {
        let p = &self.params[wheel];
        Some(super::fiala::peak_friction(p.mu_peak, p.mu_slide))
    }
}

/// `(Fx, Fy)` in N. The demanded longitudinal force is the linear one,
/// Cx kappa, limited to +-mu_peak Fz. The friction left for the lateral force
/// shrinks by zeta = sqrt((mu_peak Fz)^2 - Fx^2)/(mu_peak Fz): Fy is the
/// lateral Fiala with mu_peak and mu_slide both scaled by zeta (0 when
/// zeta = 0). At kappa = 0, zeta = 1 and Fy is exactly the lateral Fiala.
#[inline]
pub fn forces(p: &TireParams, alpha: f64, kappa: f64, fz: f64) -> (f64, f64) {
    if fz <= 0.0 {
        return (0.0, 0.0);
    }
    if kappa == 0.0 {
        return (0.0, lateral_force(p.ca, p.mu_peak, p.mu_slide, alpha, fz));
    }
    let mu_fz = p.mu_peak * fz;
    let fx = if mu_fz.is_nan() { f64::NAN } else { (p.cx * kappa).clamp(-mu_fz.abs(), mu_fz.abs()) };
    let zeta = (mu_fz * mu_fz - fx * fx).max(0.0).sqrt() / mu_fz;
    let fy = if zeta > 0.0 { lateral_force(p.ca, p.mu_peak * zeta, p.mu_slide * zeta, alpha, fz) } else { 0.0 };
    (fx, fy)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #[test]
        fn within_the_friction_circle(alpha in -1.5f64..1.5, kappa in -1.0f64..1.0, fz in 100.0f64..2e4) {
            let p = TireParams { ca: 180000.0, cx: 40000.0, mu_peak: 1.2, mu_slide: 0.8 };
            let (fx, fy) = forces(&p, alpha, kappa, fz);
            prop_assert!(fx.hypot(fy) <= 1.2 * fz * (1.0 + 1e-9));
            let (fx0, fy0) = forces(&p, alpha, 0.0, fz);
            prop_assert_eq!((fx0, fy0), (0.0, lateral_force(p.ca, 1.2, 0.8, alpha, fz)));
        }
    }
}
