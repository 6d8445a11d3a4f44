//! `tmodel = "linear"`: the linear tire, `Fy = -Ca alpha`.

/// Lateral force of a linear tire, N: `Fy = -Ca alpha`, with `ca` the cornering
/// stiffness (N/rad) and `alpha` the slip angle (rad). No saturation.
#[inline]
pub fn lateral_force(ca: f64, alpha: f64) -> f64 {
    -ca * alpha
}
