//! A saddle's stable and unstable manifolds: each branch traced from the
//! saddle along its eigenvector (backward in time for the stable ones).

use super::{Trajectory, eigenvalues, jacobian, norm};

/// One branch of a saddle's stable or unstable manifold: the curve that
/// leaves the saddle along an eigenvector (unstable: forward in time) or
/// reaches it along one (stable: traced backward in time). The stable
/// branches are the separatrices, the borders of the regions of
/// attraction.
#[derive(Clone, Debug, PartialEq)]
pub struct Manifold {
    /// Whether the states on it tend to the saddle (stable) or away from it.
    pub stable: bool,
    /// The points, the saddle first: Uy (m/s) and r (rad/s).
    pub points: Trajectory,
}

/// The eigenvector of the real eigenvalue `lambda` of the 2x2 matrix `j`,
/// of unit length.
fn eigenvector(j: [[f64; 2]; 2], lambda: f64) -> Option<[f64; 2]> {
    // (J - lambda I) v = 0: v is orthogonal to the larger row of J - lambda I.
    let rows = [[j[0][0] - lambda, j[0][1]], [j[1][0], j[1][1] - lambda]];
    let row = if norm(rows[0]) >= norm(rows[1]) { rows[0] } else { rows[1] };
    let v = if norm(row) > 0.0 { [-row[1], row[0]] } else { [1.0, 0.0] };
    let n = norm(v);
    (n > 0.0 && n.is_finite()).then(|| [v[0] / n, v[1] / n])
}

/// The path of dx/dt = g(x) from `start` (included) by RK4, each step 1/100
/// of the window `span` in scaled units and at most `h_max` (1/20 of the
/// saddle's fastest time scale: RK4 stays accurate), until it leaves the
/// window, comes to rest, turns non-finite or has taken 20,000 steps or
/// `t_max` seconds: its (Uy, r) points.
fn trace(
    g: &dyn Fn([f64; 2]) -> Option<[f64; 2]>,
    start: [f64; 2],
    span: [f64; 2],
    (h_max, t_max): (f64, f64),
) -> (Vec<f64>, Vec<f64>) {
    let scaled = |v: [f64; 2]| [v[0] / span[0], v[1] / span[1]];
    let mut x = start;
    let (mut us, mut rs) = (vec![x[0]], vec![x[1]]);
    let mut t = 0.0;
    for _ in 0..20_000 {
        let Some(d) = g(x) else { break };
        let speed = norm(scaled(d));
        if speed.is_nan() || speed <= 1e-6 || t >= t_max {
            break;
        }
        let h = (0.01 / speed).min(h_max).min(t_max - t).max(1e-12);
        let step = |x: [f64; 2], k: [f64; 2], c: f64| [x[0] + c * h * k[0], x[1] + c * h * k[1]];
        let k1 = d;
        let Some(k2) = g(step(x, k1, 0.5)) else { break };
        let Some(k3) = g(step(x, k2, 0.5)) else { break };
        let Some(k4) = g(step(x, k3, 1.0)) else { break };
        x = [
            x[0] + h / 6.0 * (k1[0] + 2.0 * k2[0] + 2.0 * k3[0] + k4[0]),
            x[1] + h / 6.0 * (k1[1] + 2.0 * k2[1] + 2.0 * k3[1] + k4[1]),
        ];
        t += h;
        if !(x[0].is_finite() && x[1].is_finite()) {
            break;
        }
        us.push(x[0]);
        rs.push(x[1]);
        if x[0].abs() > span[0] * (1.0 + 1e-9) || x[1].abs() > span[1] * (1.0 + 1e-9) {
            break;
        }
    }
    (us, rs)
}

/// The four branches of the stable and unstable manifolds of the saddle at
/// `x0` of the field `f`: each starts 1e-4 of the window's size (`span`:
/// the window's half-widths) from the saddle along an eigenvector of the
/// Jacobian, and follows the field (the stable ones backward in time) with
/// RK4 steps of at most 1/100 of the window and 1/20 of the saddle's
/// fastest time scale 1/max|lambda|, until it leaves the window, comes to
/// rest (an equilibrium: the scaled speed falls below 1e-6 of the window
/// per second) or has taken 20,000 steps or `t_max` seconds.
pub fn saddle_manifolds(
    f: &dyn Fn([f64; 2]) -> Option<[f64; 2]>,
    x0: [f64; 2],
    span: [f64; 2],
    t_max: f64,
) -> Vec<Manifold> {
    let Some(j) = jacobian(f, x0) else { return Vec::new() };
    let l = eigenvalues(j);
    if l[0].im != 0.0 || l[1].im != 0.0 || l[0].re * l[1].re >= 0.0 {
        return Vec::new(); // not a saddle
    }
    let scaled = |v: [f64; 2]| [v[0] / span[0], v[1] / span[1]];
    let h_max = 0.05 / l[0].re.abs().max(l[1].re.abs());
    let mut out = Vec::new();
    for lambda in [l[0].re, l[1].re] {
        let Some(v) = eigenvector(j, lambda) else { continue };
        // The direction in scaled units, so that the start is equally near in
        // both axes' terms.
        let vs = scaled(v);
        let vs_n = norm(vs);
        let stable = lambda < 0.0;
        let sign_t = if stable { -1.0 } else { 1.0 };
        for side in [1.0, -1.0] {
            let eps = 1e-4 / vs_n;
            let start = [x0[0] + side * eps * v[0], x0[1] + side * eps * v[1]];
            let g = |x: [f64; 2]| f(x).map(|d| [sign_t * d[0], sign_t * d[1]]);
            let (mut us, mut rs) = trace(&g, start, span, (h_max, t_max));
            us.insert(0, x0[0]);
            rs.insert(0, x0[1]);
            out.push(Manifold { stable, points: (us, rs) });
        }
    }
    out
}
