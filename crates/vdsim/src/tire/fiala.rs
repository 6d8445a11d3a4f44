//! `tmodel = "fiala"`: the lateral Fiala brush model in Hindiyeh and Gerdes'
//! form, with peak friction `mu_peak` and sliding friction `mu_slide`.

use super::{SameOnAxle, Tire, TireParams};
use crate::wheel::{Axle, PerWheel, Wheel};

/// The Fiala tire of every wheel: [`lateral_force`] in pure side slip,
/// [`combined`] slip when the wheel has a slip ratio.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FialaTire {
    /// Each wheel's parameters.
    pub params: PerWheel<TireParams>,
    /// Each wheel's brush, its factors computed once ([`Brush::of`]).
    brush: PerWheel<Brush>,
    /// Whether each axle's two wheels have the same parameters.
    same: SameOnAxle,
}

impl FialaTire {
    /// The Fiala tires of wheels with parameters `params`.
    pub fn new(params: PerWheel<TireParams>) -> Self {
        FialaTire { params, brush: params.map(|_, p| Brush::of(&p)), same: SameOnAxle::of(&params) }
    }
}

impl Tire for FialaTire {
    fn name(&self) -> &str {
        "fiala"
    }

    #[inline(always)]
    fn forces(&self, wheel: Wheel, alpha: f64, kappa: f64, fz: f64) -> (f64, f64) {
        self.brush[wheel].combined(alpha, kappa, fz)
    }

    fn identical_on_axle(&self, axle: Axle) -> bool {
        self.same.get(axle)
    }

    /// Ca, the key's value (0 off the ground, Fz <= 0, where the tire
    /// carries nothing).
    fn cornering_stiffness(&self, wheel: Wheel, fz: f64) -> f64 {
        if fz > 0.0 { self.params[wheel].ca } else { 0.0 }
    }

    fn sliding_slip_angle(&self, wheel: Wheel, fz: f64) -> Option<f64> {
        let p = &self.params[wheel];
        Some(sliding_slip_angle(p.ca, p.mu_peak, fz))
    }

    /// mu_peak: the force never exceeds mu_peak Fz (with a slip ratio, Fx
    /// reaches it).
    fn friction_limit(&self, wheel: Wheel) -> Option<f64> {
        Some(self.params[wheel].mu_peak)
    }

    /// [`peak_friction`]: in pure side slip the force peaks below mu_peak
    /// Fz when mu_slide < mu_peak.
    fn lateral_peak(&self, wheel: Wheel) -> Option<f64> {
        let p = &self.params[wheel];
        Some(peak_friction(p.mu_peak, p.mu_slide))
    }
}

/// Lateral force of the Fiala tire, N.
///
/// With z = tan(alpha) and the sliding slip angle alpha_sl = atan(3 mu_peak Fz / Ca):
///
/// ```text
/// |alpha| < alpha_sl:  Fy = -Ca z + Ca^2/(3 mu_peak Fz) (2 - mu_slide/mu_peak) |z| z
///                           - Ca^3/(9 mu_peak^2 Fz^2) (1 - 2 mu_slide/(3 mu_peak)) z^3
/// otherwise (sliding): Fy = -mu_slide Fz sign(alpha)
/// ```
///
/// Units: `ca` N/rad, `alpha` rad, `fz` N, friction coefficients dimensionless.
/// The two branches meet at alpha_sl (Fy = -mu_slide Fz there), and the slope at
/// alpha = 0 is -Ca, so small slips give the linear tire. When mu_slide < mu_peak
/// the force peaks before alpha_sl at a magnitude between mu_slide Fz and
/// mu_peak Fz (below mu_peak Fz), then falls to mu_slide Fz; with
/// mu_slide = mu_peak it rises monotonically to mu_peak Fz.
///
/// |alpha| < alpha_sl is tested as |tan(alpha)| < 3 mu_peak Fz / Ca (the same
/// for |alpha| < pi/2, and cheaper); |alpha| >= pi/2 slides. A wheel with no load
/// (Fz <= 0) gives no force.
#[inline]
pub fn lateral_force(ca: f64, mu_peak: f64, mu_slide: f64, alpha: f64, fz: f64) -> f64 {
    Brush::new(ca, 0.0, mu_peak, mu_slide).lateral(alpha, fz)
}

/// Combined-slip Fiala (brush form), `(Fx, Fy)` in N:
/// sigma_x = kappa/(1 + kappa), sigma_y = tan(alpha)/(1 + kappa),
/// f = sqrt(Cx^2 sigma_x^2 + Ca^2 sigma_y^2);
/// F = f - (2 - mu_slide/mu_peak) f^2/(3 mu_peak Fz) + (1 - 2 mu_slide/(3 mu_peak)) f^3/(9 mu_peak^2 Fz^2)
/// for f <= 3 mu_peak Fz, else mu_slide Fz; Fx = Cx sigma_x F/f,
/// Fy = -Ca sigma_y F/f, both 0 when f = 0.
///
/// At kappa = 0 this is [`lateral_force`] exactly (it is computed by it). A
/// locked wheel (kappa = -1) slides: 1 + kappa = 0 gives F = mu_slide Fz along
/// the slip direction (kappa, tan(alpha)), and so does kappa < -1 (a wheel
/// turning backwards on a car going forwards slides the same way; the
/// force is continuous through lock). |(Fx, Fy)| never exceeds mu_peak Fz.
#[inline]
pub fn combined(p: &TireParams, alpha: f64, kappa: f64, fz: f64) -> (f64, f64) {
    Brush::of(p).combined(alpha, kappa, fz)
}

/// One tire's Fiala brush: its parameters and the factors of the force
/// polynomial that do not depend on the load, computed once:
/// Ca^2 (N^2/rad^2), Ca^3 (N^3/rad^3), 2 - mu_slide/mu_peak and
/// 1 - 2 mu_slide/(3 mu_peak) (dimensionless). An evaluation then divides
/// three times instead of five; every force is the same to the bit as the
/// formulas of [`lateral_force`] and [`combined`] written out (the same
/// operations in the same order).
///
/// The fields are private, so the factors always match the parameters
/// ([`Brush::new`] is the one way to make a brush).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Brush {
    /// Cornering stiffness Ca, N/rad.
    ca: f64,
    /// Longitudinal slip stiffness Cx, N per unit slip ratio.
    cx: f64,
    /// Peak friction coefficient, dimensionless.
    mu_peak: f64,
    /// Sliding friction coefficient, dimensionless.
    mu_slide: f64,
    /// Ca^2, N^2/rad^2.
    ca2: f64,
    /// Ca^3, N^3/rad^3.
    ca3: f64,
    /// 2 - mu_slide/mu_peak.
    k2: f64,
    /// 1 - 2 mu_slide/(3 mu_peak).
    k3: f64,
}

impl Brush {
    /// The brush of a tire with cornering stiffness `ca` (N/rad), slip
    /// stiffness `cx` (N) and friction coefficients `mu_peak`, `mu_slide`.
    pub fn new(ca: f64, cx: f64, mu_peak: f64, mu_slide: f64) -> Self {
        Brush {
            ca,
            cx,
            mu_peak,
            mu_slide,
            ca2: ca * ca,
            ca3: ca * ca * ca,
            k2: 2.0 - mu_slide / mu_peak,
            k3: 1.0 - 2.0 * mu_slide / (3.0 * mu_peak),
        }
    }

    /// The brush of a wheel's parameters.
    pub fn of(p: &TireParams) -> Self {
        Brush::new(p.ca, p.cx, p.mu_peak, p.mu_slide)
    }

    /// [`lateral_force`] of this tire at slip angle `alpha` (rad) and load
    /// `fz` (N), N.
    #[inline]
    pub fn lateral(&self, alpha: f64, fz: f64) -> f64 {
        if fz <= 0.0 {
            return 0.0;
        }
        let Brush { ca, mu_slide, .. } = *self;
        let z = alpha.tan();
        let mu_fz = self.mu_peak * fz;
        let z_sl = 3.0 * mu_fz / ca;
        if alpha.abs() < std::f64::consts::FRAC_PI_2 && z.abs() < z_sl {
            let c2 = self.ca2 / (3.0 * mu_fz) * self.k2;
            let c3 = self.ca3 / (9.0 * mu_fz * mu_fz) * self.k3;
            -ca * z + c2 * z.abs() * z - c3 * z * z * z
        } else {
            -mu_slide * fz * alpha.signum()
        }
    }

    /// [`combined`] of this tire at slip angle `alpha` (rad), slip ratio
    /// `kappa` and load `fz` (N): `(Fx, Fy)` in N.
    #[inline]
    pub fn combined(&self, alpha: f64, kappa: f64, fz: f64) -> (f64, f64) {
        if kappa == 0.0 {
            return (0.0, self.lateral(alpha, fz));
        }
        if fz <= 0.0 {
            return (0.0, 0.0);
        }
        let one_k = 1.0 + kappa;
        // Slip components over (1 + kappa). At lock (1 + kappa -> 0) the
        // tire slides and only the direction matters, that of the slip
        // velocity (Re omega - Vx, Vx tan(alpha)), i.e. of (kappa,
        // tan(alpha)); so too past it (kappa < -1, a wheel turning backwards
        // on a car going forwards, as a stage of an integrator may try),
        // where dividing by 1 + kappa < 0 would flip the force.
        let (sx, sy) =
            if one_k > 1e-9 { (kappa / one_k, alpha.tan() / one_k) } else { (kappa * 1e9, alpha.tan() * 1e9) };
        let (gx, gy) = (self.cx * sx, self.ca * sy);
        let f = gx.hypot(gy);
        if f == 0.0 {
            return (0.0, 0.0);
        }
        let mu_fz = self.mu_peak * fz;
        let force = if f <= 3.0 * mu_fz {
            f - self.k2 * f * f / (3.0 * mu_fz) + self.k3 * f * f * f / (9.0 * mu_fz * mu_fz)
        } else {
            self.mu_slide * fz
        };
        (gx * force / f, -gy * force / f)
    }
}

/// The Fiala tire's peak in pure side slip, as a share of Fz:
/// mu_peak (4 - 3 r) / (3 - 2 r)^2 with r = mu_slide / mu_peak (0 <= r <= 1).
///
/// With u = Ca |tan alpha| / (3 mu_peak Fz) (u = 1 at alpha_sl) the curve is
/// |Fy| / (mu_peak Fz) = 3 u - 3 (2 - r) u^2 + (3 - 2 r) u^3, whose slope
/// 3 (1 - u) (1 - (3 - 2 r) u) vanishes at u = 1 / (3 - 2 r): the peak,
/// at tan|alpha| = 3 mu_peak Fz / (Ca (3 - 2 r)) ([`peak_slip_angle`]).
/// r = 1 gives mu_peak (the curve saturates); the handout's r = 2/3 gives
/// 0.72 mu_peak (0.864 for mu_peak = 1.2); r = 0 gives 4/9 mu_peak.
pub fn peak_friction(mu_peak: f64, mu_slide: f64) -> f64 {
    let r = (mu_slide / mu_peak).clamp(0.0, 1.0);
    mu_peak * (4.0 - 3.0 * r) / ((3.0 - 2.0 * r) * (3.0 - 2.0 * r))
}

/// The slip angle of [`peak_friction`], rad: atan(3 mu_peak Fz / (Ca (3 - 2 r))).
pub fn peak_slip_angle(ca: f64, mu_peak: f64, mu_slide: f64, fz: f64) -> f64 {
    let r = (mu_slide / mu_peak).clamp(0.0, 1.0);
    (3.0 * mu_peak * fz / (ca * (3.0 - 2.0 * r))).atan()
}

/// The sliding slip angle alpha_sl = atan(3 mu_peak Fz / Ca), rad: beyond it the
/// whole contact patch slides.
pub fn sliding_slip_angle(ca: f64, mu_peak: f64, fz: f64) -> f64 {
    (3.0 * mu_peak * fz / ca).atan()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tire::linear;
    use proptest::prelude::*;

    const CA: f64 = 180000.0;
    const FZ: f64 = 4846.0;

    #[test]
    fn equals_linear_at_small_slip() {
        // The quadratic term is Ca^2 z^2/(3 mu Fz)(2 - ms/mp): relative to Ca z it is
        // of order Ca z / (mu Fz) ~ 2.5e-5 at alpha = 1e-6 rad.
        for &alpha in &[1e-9, -1e-9, 1e-7, -1e-7, 1e-6] {
            let fiala = lateral_force(CA, 1.2, 0.8, alpha, FZ);
            let lin = linear::lateral_force(CA, alpha);
            let rel = ((fiala - lin) / lin).abs();
            let bound = 2.0 * CA * alpha.abs() / (1.2 * FZ);
            assert!(rel <= bound, "alpha {alpha}: rel {rel} > {bound}");
        }
        assert_eq!(lateral_force(CA, 1.2, 0.8, 0.0, FZ), 0.0);
    }

    #[test]
    fn continuous_at_sliding_slip_angle() {
        let a_sl = sliding_slip_angle(CA, 1.2, FZ);
        let below = lateral_force(CA, 1.2, 0.8, a_sl * (1.0 - 1e-12), FZ);
        let above = lateral_force(CA, 1.2, 0.8, a_sl * (1.0 + 1e-12), FZ);
        assert!((above - (-0.8 * FZ)).abs() < 1e-9 * FZ);
        assert!((below - above).abs() < 1e-6 * FZ, "{below} vs {above}");
    }

    #[test]
    fn peak_is_below_mu_peak_fz_when_sliding_friction_is_lower() {
        let a_sl = sliding_slip_angle(CA, 1.2, FZ);
        let peak = (0..=10000).map(|i| -lateral_force(CA, 1.2, 0.8, a_sl * i as f64 / 10000.0, FZ)).fold(0.0, f64::max);
        assert!(peak < 1.2 * FZ && peak > 0.8 * FZ, "peak {peak}");
        // Equal frictions: the force saturates at mu Fz exactly.
        let sat = -lateral_force(CA, 1.0, 1.0, a_sl, FZ);
        assert!((sat - FZ).abs() < 1e-9 * FZ);
    }

    #[test]
    fn no_load_no_force() {
        assert_eq!(lateral_force(CA, 1.2, 0.8, 0.1, 0.0), 0.0);
    }

    fn params(ca: f64, mu_peak: f64, mu_slide: f64) -> crate::tire::TireParams {
        crate::tire::TireParams { ca, cx: 40000.0, mu_peak, mu_slide }
    }

    /// The lateral force's formula written out, five divisions.
    fn lateral_written_out(ca: f64, mu_peak: f64, mu_slide: f64, alpha: f64, fz: f64) -> f64 {
        if fz <= 0.0 {
            return 0.0;
        }
        let z = alpha.tan();
        let mu_fz = mu_peak * fz;
        if alpha.abs() < std::f64::consts::FRAC_PI_2 && z.abs() < 3.0 * mu_fz / ca {
            let c2 = ca * ca / (3.0 * mu_fz) * (2.0 - mu_slide / mu_peak);
            let c3 = ca * ca * ca / (9.0 * mu_fz * mu_fz) * (1.0 - 2.0 * mu_slide / (3.0 * mu_peak));
            -ca * z + c2 * z.abs() * z - c3 * z * z * z
        } else {
            -mu_slide * fz * alpha.signum()
        }
    }

    #[test]
    fn the_handout_tires_peak_is_0_864_of_the_load() {
        // mu_peak = 1.2, mu_slide = 0.8: r = 2/3, (4 - 2) / (5/3)^2 = 0.72.
        assert!((peak_friction(1.2, 0.8) - 0.864).abs() < 1e-15);
        assert_eq!(peak_friction(1.2, 1.2), 1.2);
    }

    proptest! {
        #[test]
        fn the_peak_is_the_curves_largest_force(
            ca in 1e4f64..5e5,
            fz in 100.0f64..2e4,
            mu_peak in 0.1f64..2.0,
            ratio in 0.0f64..=1.0,
        ) {
            // A dense scan of the curve itself (not the closed form's own
            // algebra): its largest |Fy| / Fz, and the value at the peak's
            // slip angle.
            let mu_slide = mu_peak * ratio;
            let peak = peak_friction(mu_peak, mu_slide);
            let sl = sliding_slip_angle(ca, mu_peak, fz);
            let scanned = (0..=20_000)
                .map(|i| lateral_force(ca, mu_peak, mu_slide, 1.2 * sl * i as f64 / 20_000.0, fz).abs() / fz)
                .fold(0.0f64, f64::max);
            prop_assert!(scanned <= peak * (1.0 + 1e-12), "scan {} above {}", scanned, peak);
            prop_assert!(scanned >= peak * (1.0 - 1e-6), "scan {} below {}", scanned, peak);
            let at = lateral_force(ca, mu_peak, mu_slide, peak_slip_angle(ca, mu_peak, mu_slide, fz), fz).abs() / fz;
            prop_assert!((at - peak).abs() <= 1e-9 * peak, "{} at the peak's slip angle, {}", at, peak);
        }
    }

    proptest! {
        #[test]
        fn the_brush_gives_the_written_out_formula_to_the_bit(
            alpha in -1.6f64..1.6,
            ca in 1e4f64..5e5,
            fz in -100.0f64..2e4,
            mu_peak in 0.1f64..2.0,
            ratio in 0.0f64..=1.0,
        ) {
            let mu_slide = mu_peak * ratio;
            let brush = Brush::new(ca, 40000.0, mu_peak, mu_slide);
            prop_assert_eq!(brush.lateral(alpha, fz).to_bits(), lateral_written_out(ca, mu_peak, mu_slide, alpha, fz).to_bits());
        }
    }

    proptest! {
        #[test]
        fn combined_equals_lateral_at_zero_slip_ratio_and_stays_in_the_friction_circle(
            alpha in -1.5f64..1.5,
            kappa in -3.0f64..2.0,
            fz in 100.0f64..2e4,
            mu_peak in 0.1f64..2.0,
            ratio in 0.0f64..=1.0,
        ) {
            let p = params(180000.0, mu_peak, mu_peak * ratio);
            let (fx0, fy0) = combined(&p, alpha, 0.0, fz);
            prop_assert_eq!(fx0, 0.0);
            prop_assert_eq!(fy0, lateral_force(p.ca, p.mu_peak, p.mu_slide, alpha, fz));
            let (fx, fy) = combined(&p, alpha, kappa, fz);
            prop_assert!(fx.hypot(fy) <= mu_peak * fz * (1.0 + 1e-9), "|F| {} > {}", fx.hypot(fy), mu_peak * fz);
            // Forces oppose the slip: drive slip pushes forward, slip angle pushes back.
            prop_assert!(fx * kappa >= 0.0 && fy * alpha <= 0.0);
            // Through lock the force is continuous: just past it (a wheel
            // turning backwards) it is the locked wheel's sliding force, its
            // direction (kappa, tan(alpha)) turned by at most |dkappa| rad.
            let locked = combined(&p, alpha, -1.0, fz);
            for past in [1e-6, 1e-3] {
                let (fx, fy) = combined(&p, alpha, -1.0 - past, fz);
                let moved = (fx - locked.0).hypot(fy - locked.1);
                prop_assert!(moved <= mu_peak * fz * past * (1.0 + 1e-6), "{fx}, {fy} against {locked:?}");
            }
        }

        #[test]
        fn odd_and_bounded(
            alpha in -1.5f64..1.5,
            ca in 1e4f64..5e5,
            fz in 100.0f64..2e4,
            mu_peak in 0.1f64..2.0,
            ratio in 0.0f64..=1.0,
        ) {
            let mu_slide = mu_peak * ratio;
            let f = lateral_force(ca, mu_peak, mu_slide, alpha, fz);
            let g = lateral_force(ca, mu_peak, mu_slide, -alpha, fz);
            prop_assert_eq!(f, -g);
            // Opposes the slip, never above peak friction.
            prop_assert!(f * alpha <= 0.0);
            prop_assert!(f.abs() <= mu_peak * fz * (1.0 + 1e-12));
            // Never below sliding friction once sliding.
            if alpha.abs() >= sliding_slip_angle(ca, mu_peak, fz) {
                prop_assert!((f.abs() - mu_slide * fz).abs() <= 1e-9 * fz);
            }
        }

        #[test]
        fn continuous_everywhere(
            alpha in -1.4f64..1.4,
            ca in 1e4f64..5e5,
            fz in 100.0f64..2e4,
            mu_peak in 0.1f64..2.0,
            ratio in 0.0f64..=1.0,
        ) {
            // |dFy/dalpha| <= Ca (1 + tan^2) bounds the jump over a tiny interval.
            let mu_slide = mu_peak * ratio;
            let h = 1e-9;
            let f0 = lateral_force(ca, mu_peak, mu_slide, alpha, fz);
            let f1 = lateral_force(ca, mu_peak, mu_slide, alpha + h, fz);
            let slope_bound = ca * (1.0 + alpha.abs().tan().powi(2)) * 2.0;
            prop_assert!((f1 - f0).abs() <= slope_bound * h + 1e-9 * fz);
        }
    }
}
