//! The closed loop of the linear bicycle, its path states and the lookahead
//! lanekeeping controller on a straight path: its eigenvalues against speed,
//! its stability and damping.
//!
//! With x = [Uy, r, e, dpsi] and small angles,
//!
//! ```text
//! [Uy', r']' = A [Uy, r]' + B delta          (the linear bicycle, A and B of linear.rs)
//! e'    = Uy + Ux dpsi
//! dpsi' = r
//! delta = -k_LK (e + x_LA dpsi)              (on a straight path the feedforward is 0)
//! ```
//!
//! so x' = A_cl x with A_cl = [[a11, a12, -b1 k, -b1 k x_LA], [a21, a22, -b2 k,
//! -b2 k x_LA], [1, 0, 0, Ux], [0, 1, 0, 0]]. The loop is stable when every
//! eigenvalue has a negative real part; its damping is that of the least
//! damped oscillatory pair, zeta = -Re(lambda)/|lambda|.

use crate::linear::LinearBicycle;
use vdsim::integrate::Complex;

/// The closed loop at one speed.
#[derive(Clone, Debug, PartialEq)]
pub struct ClosedLoop {
    /// Forward speed, m/s.
    pub speed: f64,
    /// Eigenvalues of A_cl, 1/s, sorted by real part (most negative first).
    pub eigenvalues: Vec<Complex>,
}

impl ClosedLoop {
    /// The closed loop of `model` at `speed` (m/s) with gain `k_lk` (rad/m)
    /// and lookahead `x_la` (m).
    pub fn new(model: &LinearBicycle, speed: f64, k_lk: f64, x_la: f64) -> Self {
        let (a, b) = model.matrices(speed);
        #[rustfmt::skip]
        let acl = nalgebra::Matrix4::new(
            a[0][0], a[0][1], -b[0] * k_lk, -b[0] * k_lk * x_la,
            a[1][0], a[1][1], -b[1] * k_lk, -b[1] * k_lk * x_la,
            1.0, 0.0, 0.0, speed,
            0.0, 1.0, 0.0, 0.0,
        );
        // NaN where the matrix has no eigenvalues to compute (non-finite entries).
        let eigenvalues = vdsim::stability::eigenvalues(nalgebra::DMatrix::from_column_slice(4, 4, acl.as_slice()))
            .unwrap_or_else(|| vec![Complex::new(f64::NAN, f64::NAN); 4]);
        ClosedLoop { speed, eigenvalues }
    }

    /// The slowest rate of decay, 1/s: -max Re(lambda) (negative if unstable).
    pub fn decay_rate(&self) -> f64 {
        -self.eigenvalues.iter().fold(f64::NEG_INFINITY, |m, l| m.max(l.re))
    }

    /// Whether every eigenvalue has a negative real part.
    pub fn is_stable(&self) -> bool {
        self.decay_rate() > 0.0
    }

    /// The damping ratio of the least damped oscillatory pair (1 if none
    /// oscillates).
    pub fn damping_ratio(&self) -> f64 {
        self.eigenvalues.iter().filter(|l| l.im.abs() > 1e-9 * l.abs()).map(|l| -l.re / l.abs()).fold(1.0, f64::min)
    }
}

/// The closed loop at each of `speeds` (m/s).
pub fn closed_loop_vs_speed(model: &LinearBicycle, speeds: &[f64], k_lk: f64, x_la: f64) -> Vec<ClosedLoop> {
    speeds.iter().map(|&u| ClosedLoop::new(model, u, k_lk, x_la)).collect()
}

/// The smallest lookahead distance (m, searched up to 100 m in 0.1 m steps
/// and refined by bisection) at which the closed loop at `speed` (m/s) with
/// gain `k_lk` (rad/m) has a damping ratio of at least `zeta`; None if no
/// distance up to 100 m gives it.
pub fn lookahead_for_damping(model: &LinearBicycle, speed: f64, k_lk: f64, zeta: f64) -> Option<f64> {
    let ok = |x: f64| {
        let c = ClosedLoop::new(model, speed, k_lk, x);
        c.is_stable() && c.damping_ratio() >= zeta
    };
    let mut hi = (0..=1000).map(|i| i as f64 * 0.1).find(|&x| ok(x))?;
    if hi == 0.0 {
        return Some(0.0);
    }
    let mut lo = hi - 0.1;
    for _ in 0..40 {
        let mid = 0.5 * (lo + hi);
        if ok(mid) { hi = mid } else { lo = mid }
    }
    Some(hi)
}

/// The closed loop over a range of speeds, and the lookahead each speed needs
/// for a damping ratio: what `vdsim analyze lanekeeping` reports.
#[derive(Clone, Debug, PartialEq)]
pub struct LanekeepingStudy {
    /// Gain, rad/m.
    pub k_lk: f64,
    /// Lookahead distance, m.
    pub x_la: f64,
    /// The closed loop at each speed.
    pub loops: Vec<ClosedLoop>,
    /// The damping ratio the lookahead is sized for.
    pub target_damping: f64,
    /// The smallest lookahead distance (m) giving that damping at each speed.
    pub lookahead: Vec<Option<f64>>,
}

impl LanekeepingStudy {
    /// The study of the vehicle `model` at `speeds` (m/s) with gain `k_lk`
    /// (rad/m) and lookahead `x_la` (m); `zeta` the damping ratio the
    /// lookahead is sized for.
    pub fn new(model: &LinearBicycle, speeds: &[f64], k_lk: f64, x_la: f64, zeta: f64) -> Self {
        LanekeepingStudy {
            k_lk,
            x_la,
            loops: closed_loop_vs_speed(model, speeds, k_lk, x_la),
            target_damping: zeta,
            lookahead: speeds.iter().map(|&u| lookahead_for_damping(model, u, k_lk, zeta)).collect(),
        }
    }

    /// The speeds, m/s.
    pub fn speeds(&self) -> Vec<f64> {
        self.loops.iter().map(|c| c.speed).collect()
    }

    /// The lowest and highest speed (m/s) at which the loop is stable, if any.
    pub fn stable_range(&self) -> Option<(f64, f64)> {
        let stable: Vec<f64> = self.loops.iter().filter(|c| c.is_stable()).map(|c| c.speed).collect();
        Some((*stable.first()?, *stable.last()?))
    }
}
