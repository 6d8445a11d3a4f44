//! The closed curve the optimiser works on: the periodic cubic spline
//! through n points Q_0 .. Q_n-1 (the last joined to the first) with a
//! uniform parameter step h, the form TUM's minimum-curvature optimiser
//! uses (its `calc_splines` without distance scaling).
//!
//! Its second derivatives M_i at the knots solve the cyclic tridiagonal
//! system
//!
//! ```text
//! M_i-1 + 4 M_i + M_i+1 = (6 / h^2) (Q_i+1 - 2 Q_i + Q_i-1)
//! ```
//!
//! (each coordinate, indices modulo n), its first derivative at knot i is
//! Q'_i = (Q_i+1 - Q_i) / h - h (2 M_i + M_i+1) / 6, and its curvature there
//! K_i = (x'_i y''_i - y'_i x''_i) / |Q'_i|^3 with y'' = M. All three are
//! linear in the points but K, which is linear in M once Q' is held: the
//! optimiser's linearisation.

/// Solves the cyclic system x_i-1 + 4 x_i + x_i+1 = rhs_i (indices modulo
/// n, n >= 3): the Thomas algorithm with the Sherman-Morrison correction for
/// the two corner entries.
pub fn cyclic_solve(rhs: &[f64]) -> Vec<f64> {
    let n = rhs.len();
    // A = B + u v^T with u = (gamma, 0.., 1), v = (1, 0.., 1 / gamma):
    // B's diagonal 4 less gamma at the first entry, 4 less 1 / gamma at the
    // last.
    let gamma = -4.0;
    let mut diag = vec![4.0; n];
    diag[0] -= gamma;
    diag[n - 1] -= 1.0 / gamma;
    let thomas = |d: &[f64]| {
        let (mut c, mut x) = (vec![0.0; n], vec![0.0; n]);
        c[0] = 1.0 / diag[0];
        x[0] = d[0] / diag[0];
        for i in 1..n {
            let m = diag[i] - c[i - 1];
            c[i] = 1.0 / m;
            x[i] = (d[i] - x[i - 1]) / m;
        }
        for i in (0..n - 1).rev() {
            x[i] -= c[i] * x[i + 1];
        }
        x
    };
    let y = thomas(rhs);
    let mut u = vec![0.0; n];
    u[0] = gamma;
    u[n - 1] = 1.0;
    let z = thomas(&u);
    let factor = (y[0] + y[n - 1] / gamma) / (1.0 + z[0] + z[n - 1] / gamma);
    y.iter().zip(&z).map(|(yi, zi)| yi - factor * zi).collect()
}

/// The periodic spline through `x`, `y` (m) with parameter step `h`.
#[derive(Clone, Debug, PartialEq)]
pub struct Ring {
    /// Parameter step, m.
    pub h: f64,
    /// Knots, m.
    pub x: Vec<f64>,
    /// Knots, m.
    pub y: Vec<f64>,
    /// Second derivatives at the knots, 1/m.
    pub mx: Vec<f64>,
    /// Second derivatives at the knots, 1/m.
    pub my: Vec<f64>,
}

/// The right-hand side (6 / h^2) (q_i+1 - 2 q_i + q_i-1) of the spline's
/// system for one coordinate.
fn curvature_rhs(q: &[f64], h: f64) -> Vec<f64> {
    let n = q.len();
    (0..n).map(|i| 6.0 / (h * h) * (q[(i + 1) % n] - 2.0 * q[i] + q[(i + n - 1) % n])).collect()
}

impl Ring {
    /// The spline through the points (n >= 3) with parameter step `h`.
    pub fn new(x: Vec<f64>, y: Vec<f64>, h: f64) -> Ring {
        let mx = cyclic_solve(&curvature_rhs(&x, h));
        let my = cyclic_solve(&curvature_rhs(&y, h));
        Ring { h, x, y, mx, my }
    }

    /// Knots.
    pub fn len(&self) -> usize {
        self.x.len()
    }

    /// Whether it has no knots (never, once built).
    pub fn is_empty(&self) -> bool {
        self.x.is_empty()
    }

    /// The first derivative (x', y') at knot `i`.
    pub fn tangent(&self, i: usize) -> (f64, f64) {
        let j = (i + 1) % self.len();
        let d = |q: &[f64], m: &[f64]| (q[j] - q[i]) / self.h - self.h * (2.0 * m[i] + m[j]) / 6.0;
        (d(&self.x, &self.mx), d(&self.y, &self.my))
    }

    /// The curvature at knot `i`, 1/m.
    pub fn curvature(&self, i: usize) -> f64 {
        let (dx, dy) = self.tangent(i);
        (dx * self.my[i] - dy * self.mx[i]) / dx.hypot(dy).powi(3)
    }

    /// The point (x, y) on segment `i` (from knot i to i + 1) at parameter
    /// `u` in [0, h].
    pub fn point(&self, i: usize, u: f64) -> (f64, f64) {
        let j = (i + 1) % self.len();
        let h = self.h;
        let r = h - u;
        let eval = |q: &[f64], m: &[f64]| {
            m[i] * r.powi(3) / (6.0 * h)
                + m[j] * u.powi(3) / (6.0 * h)
                + (q[i] / h - m[i] * h / 6.0) * r
                + (q[j] / h - m[j] * h / 6.0) * u
        };
        (eval(&self.x, &self.mx), eval(&self.y, &self.my))
    }

    /// Points along the whole curve, `per_segment` on each segment from its
    /// start (the first point is knot 0; the curve closes back to it).
    pub fn dense(&self, per_segment: usize) -> (Vec<f64>, Vec<f64>) {
        let (mut xs, mut ys) = (vec![], vec![]);
        for i in 0..self.len() {
            for k in 0..per_segment {
                let (x, y) = self.point(i, self.h * k as f64 / per_segment as f64);
                xs.push(x);
                ys.push(y);
            }
        }
        (xs, ys)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::TAU;

    #[test]
    fn the_cyclic_solve_inverts_its_system() {
        let rhs: Vec<f64> = (0..17).map(|i| ((i * 7) % 5) as f64 - 1.3).collect();
        let x = cyclic_solve(&rhs);
        let n = rhs.len();
        for i in 0..n {
            let lhs = x[(i + n - 1) % n] + 4.0 * x[i] + x[(i + 1) % n];
            assert!((lhs - rhs[i]).abs() < 1e-12, "row {i}: {lhs} against {}", rhs[i]);
        }
    }

    #[test]
    fn a_ring_through_a_circle_has_its_curvature() {
        // 60 points on a 50 m circle, h the chord (5.2 m): the spline's
        // curvature at the knots within (h/R)^2 / 10 of 1/R (it is 1/R
        // (1 + (h/R)^2 / 12) to leading order), and its mid-segment points
        // within the cubic spline's error bound (5/384) h^4 max|f''''| of the
        // circle (f'''' = 1 / R^3 in the arc parameter).
        let (r, n) = (50.0, 60);
        let x: Vec<f64> = (0..n).map(|i| r * (TAU * i as f64 / n as f64).cos()).collect();
        let y: Vec<f64> = (0..n).map(|i| r * (TAU * i as f64 / n as f64).sin()).collect();
        let h = 2.0 * r * (TAU / n as f64 / 2.0).sin();
        let ring = Ring::new(x, y, h);
        for i in 0..n {
            let k = ring.curvature(i);
            assert!((k * r - 1.0).abs() < (h / r).powi(2) / 10.0, "knot {i}: {k}");
            let (px, py) = ring.point(i, h / 2.0);
            assert!((px.hypot(py) - r).abs() < 5.0 / 384.0 * h.powi(4) / r.powi(3), "{}", px.hypot(py));
        }
    }
}
