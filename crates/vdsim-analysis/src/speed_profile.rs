//! The friction-limited speed profile of a path (`speed = "profile"`).
//!
//! With mu = mu_profile mu_peak (mu_profile default 0.9, the share of the peak
//! friction the profile may use) and samples every 0.5 m along the path:
//!
//! 1. the steady-state speed the curvature allows, Ux_ss = sqrt(mu g / |K|),
//!    capped at `v_max`;
//! 2. a forward pass, Ux_i+1 = min(Ux_ss,i+1, sqrt(Ux_i^2 + 2 a ds)), with the
//!    acceleration a = min(ax_max, sqrt((mu g)^2 - (Ux_i^2 K_i)^2)) left by the
//!    friction circle;
//! 3. a backward pass, Ux_i = min(Ux_i, sqrt(Ux_i+1^2 + 2 b ds)), the braking
//!    b = min(-ax_min, sqrt((mu g)^2 - (Ux_i+1^2 K_i+1)^2)).
//!
//! So the combined acceleration sqrt(ax^2 + ay^2) never exceeds mu g, and the
//! car brakes into corners while it turns in (trail braking). A closed path
//! makes each pass twice around, so the profile joins up at the start; an
//! open path starts at its steady-state speed at s = 0.

use vdsim::Table1D;
use vdsim::path::Path;

/// The limits of a speed profile.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ProfileLimits {
    /// `mu_profile`: share of mu_peak the profile uses, 0..1. Default 0.9.
    pub mu_profile: f64,
    /// `v_max`: top speed, m/s. Default 50.
    pub v_max: f64,
    /// `ax_max`: largest forward acceleration, m/s^2. Default 3.
    pub ax_max: f64,
    /// `ax_min`: largest braking, m/s^2 (negative). Default -8.
    pub ax_min: f64,
}

impl Default for ProfileLimits {
    fn default() -> Self {
        ProfileLimits { mu_profile: 0.9, v_max: 50.0, ax_max: 3.0, ax_min: -8.0 }
    }
}

/// Sample spacing of the profile, m.
pub const PROFILE_SPACING: f64 = 0.5;

/// The profile Ux(s) (m/s against m) of `path` for friction `mu_peak` and
/// gravity `g` (m/s^2) within `limits`.
pub fn speed_profile(path: &Path, mu_peak: f64, g: f64, limits: &ProfileLimits) -> Table1D {
    let n = ((path.length() / PROFILE_SPACING).ceil() as usize).max(2) + 1;
    let ds = path.length() / (n - 1) as f64;
    let s: Vec<f64> = (0..n).map(|i| i as f64 * ds).collect();
    let kappa: Vec<f64> = s.iter().map(|&x| path.at(x).kappa.abs()).collect();
    let mu_g = limits.mu_profile * mu_peak * g;
    let v_ss: Vec<f64> =
        kappa.iter().map(|&k| if k > 0.0 { (mu_g / k).sqrt().min(limits.v_max) } else { limits.v_max }).collect();
    let left = |v: f64, k: f64| (mu_g * mu_g - (v * v * k).powi(2)).max(0.0).sqrt();
    let mut v = v_ss.clone();
    let laps = if path.is_closed() { 2 } else { 1 };
    // Forward: accelerate as the friction circle and ax_max allow.
    for step in 0..laps * (n - 1) {
        let (i, j) = (step % (n - 1), step % (n - 1) + 1);
        let a = limits.ax_max.min(left(v[i], kappa[i]));
        v[j] = v[j].min((v[i] * v[i] + 2.0 * a * ds).sqrt());
        if path.is_closed() && j == n - 1 {
            v[0] = v[0].min(v[j]);
        }
    }
    // Backward: brake early enough for what follows.
    for step in 0..laps * (n - 1) {
        let j = n - 1 - step % (n - 1);
        let i = j - 1;
        let b = (-limits.ax_min).min(left(v[j], kappa[j]));
        v[i] = v[i].min((v[j] * v[j] + 2.0 * b * ds).sqrt());
        if path.is_closed() && i == 0 {
            v[n - 1] = v[n - 1].min(v[0]);
        }
    }
    Table1D::new(s, v).expect("increasing s, finite speeds")
}
