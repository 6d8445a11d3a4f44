//! `tmodel = "linear"`: the linear tire, `Fy = -Ca alpha`, `Fx = Cx kappa`.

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
