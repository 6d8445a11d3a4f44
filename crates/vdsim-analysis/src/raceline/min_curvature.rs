//! The minimum-curvature line (after Heilmeier et al., "Minimum curvature
//! trajectory planning and control for an autonomous race car", Vehicle
//! System Dynamics 58(10), 2020, sec. 3): the closed line through the
//! points Q_i = R_i + alpha_i n_i, offsets alpha_i along the centre line's
//! normals at its stations, that minimises the integral of the squared
//! curvature, int K^2 ds, by a sequence of quadratic programs.
//!
//! The spline's second derivatives M_i are variables, tied to the offsets
//! by its equations (see [`super::ring`]); its first derivatives
//! Q'_i = (Q_i+1 - Q_i) / h - h (2 M_i + M_i+1) / 6 are linear in them too.
//! Each program linearises the curvature K_i = (x'_i M_y,i - y'_i M_x,i) /
//! |Q'_i|^3 about the last solution in all of them (Gauss-Newton). Variables
//! alpha, M_x, M_y (3n); the program is
//!
//! ```text
//! minimise   sum_i  h |Q'_i| (K_i,0 + g_i . (z - z_0))^2      (int K^2 ds)
//! subject to (h^2 / 6) (M_i-1 + 4 M_i + M_i+1) - D2(n alpha)_i = D2(R)_i   (x and y)
//!            lo_i <= alpha_i <= hi_i
//!            lo_i+1/2 <= n_i+1/2 . (Q_i+1/2 - R_i+1/2) <= hi_i+1/2
//! ```
//!
//! with D2 the cyclic second difference and lo, hi the track's room at
//! half `width_opt` from each edge, at each station and halfway to the
//! next, where the spline is at Q_i+1/2 = (Q_i + Q_i+1) / 2 - h^2 (M_i +
//! M_i+1) / 16 (linear in the variables too). A step that does not lower
//! the integral is halved. The programs repeat until the curvature of the
//! solution's spline is within the tolerance of its linearisation.
//!
//! The paper (and TUM's optimiser) holds Q' at the reference instead, so
//! that K is linear in M alone. That linearisation grows the curvature of
//! a line moved outwards (its M grows with the radius, its Q' is held) and
//! so leans every corner's line inwards: on a ring 60 m in radius and 6 m
//! wide each side TUM's optimiser (`mincurv` and `mincurv_iqp`) puts the
//! line on the inner limit, 55.7 m, where the least curvature is the outer,
//! 64.3 m. Its lines are shorter and, for lap time, often quicker; this one
//! is the minimum of the integral its name says.

use super::qp::Program;
use super::reference::Reference;
use super::ring::Ring;
use super::{RacelineError, Solved};

/// The curvature at knot i of the line with offsets z = (alpha, M_x,
/// M_y) linearised about `at` (the line of the last solution):
/// K ~ K0 + g . (z - z0), as (terms g, constant K0 - g . z0). K = (x' M_y -
/// y' M_x) / |Q'|^3 with Q'_i = (Q_i+1 - Q_i) / h - h (2 M_i + M_i+1) / 6
/// and Q = R + n alpha, all linear in z: dK/dx' = M_y / s^3 - 3 K x' / s^2,
/// dK/dy' = -M_x / s^3 - 3 K y' / s^2, dK/dM_x = -y' / s^3, dK/dM_y = x' / s^3.
pub(super) fn curvature_terms(rf: &Reference, at: &Ring, about: &[f64], i: usize) -> ([(usize, f64); 6], f64) {
    let n = rf.len();
    let (h, q) = (rf.h, (i + 1) % n);
    let (dx, dy) = at.tangent(i);
    let s = dx.hypot(dy);
    let k0 = at.curvature(i);
    let (g_dx, g_dy) =
        (at.my[i] / s.powi(3) - 3.0 * k0 * dx / (s * s), -at.mx[i] / s.powi(3) - 3.0 * k0 * dy / (s * s));
    let (g_mx, g_my) = (-dy / s.powi(3), dx / s.powi(3));
    let terms = [
        (i, -(g_dx * rf.nx[i] + g_dy * rf.ny[i]) / h),
        (q, (g_dx * rf.nx[q] + g_dy * rf.ny[q]) / h),
        (n + i, g_mx - g_dx * h / 3.0),
        (n + q, -g_dx * h / 6.0),
        (2 * n + i, g_my - g_dy * h / 3.0),
        (2 * n + q, -g_dy * h / 6.0),
    ];
    let z0 = |j: usize| match j / n {
        0 => about[j],
        1 => at.mx[j - n],
        _ => at.my[j - 2 * n],
    };
    let constant = k0 - terms.iter().map(|&(j, g)| g * z0(j)).sum::<f64>();
    (terms, constant)
}

/// The integral of K^2 ds over the line with offsets `alpha`: sum_i h |Q'_i| K_i^2.
fn bending(rf: &Reference, alpha: &[f64]) -> f64 {
    ring_bending(&Ring::new(rf.xs(alpha), rf.ys(alpha), rf.h))
}

/// The integral of K^2 ds over the line `ring`: sum_i h |Q'_i| K_i^2.
pub(super) fn ring_bending(ring: &Ring) -> f64 {
    (0..ring.len())
        .map(|i| {
            let (dx, dy) = ring.tangent(i);
            ring.h * dx.hypot(dy) * ring.curvature(i).powi(2)
        })
        .sum()
}

/// The line's constraints in the variables z = (alpha, M_x, M_y): the
/// spline's equations, and the room at each station and halfway to the
/// next.
pub(super) fn constrain(rf: &Reference, pb: &mut Program) {
    let n = rf.len();
    let h = rf.h;
    let (a, mx, my) = (|i: usize| i, |i: usize| n + i, |i: usize| 2 * n + i);
    for i in 0..n {
        let (p, q) = ((i + n - 1) % n, (i + 1) % n);
        let k = h * h / 6.0;
        for (first, normal, centre) in [(n, &rf.nx, &rf.x), (2 * n, &rf.ny, &rf.y)] {
            let rhs = centre[q] - 2.0 * centre[i] + centre[p];
            pb.eq.push(
                &[
                    (first + p, k),
                    (first + i, 4.0 * k),
                    (first + q, k),
                    (a(q), -normal[q]),
                    (a(i), 2.0 * normal[i]),
                    (a(p), -normal[p]),
                ],
                rhs,
            );
        }
        pb.le.push(&[(a(i), 1.0)], rf.hi[i]);
        pb.le.push(&[(a(i), -1.0)], -rf.lo[i]);
        // Halfway to the next station the spline is at (Q_i + Q_i+1) / 2 -
        // h^2 (M_i + M_i+1) / 16: its offset along the normal there, too,
        // within the room.
        let m = &rf.mid[i];
        let along = |nx: f64, ny: f64| m.nx * nx + m.ny * ny;
        let centre = along((rf.x[i] + rf.x[q]) / 2.0 - m.x, (rf.y[i] + rf.y[q]) / 2.0 - m.y);
        let c = -h * h / 16.0;
        let terms = [
            (a(i), along(rf.nx[i], rf.ny[i]) / 2.0),
            (a(q), along(rf.nx[q], rf.ny[q]) / 2.0),
            (mx(i), c * m.nx),
            (mx(q), c * m.nx),
            (my(i), c * m.ny),
            (my(q), c * m.ny),
        ];
        pb.le.push(&terms, m.hi - centre);
        let negated: Vec<(usize, f64)> = terms.iter().map(|&(j, v)| (j, -v)).collect();
        pb.le.push(&negated, centre - m.lo);
    }
}

/// One program about the line with offsets `about`; its offsets and the
/// largest gap between its linearised and its true curvature, 1/m.
fn step(rf: &Reference, about: &[f64]) -> Result<(Vec<f64>, f64), RacelineError> {
    let n = rf.len();
    let h = rf.h;
    let at = Ring::new(rf.xs(about), rf.ys(about), h);
    let mut pb = Program::new(3 * n);
    let mut linear = Vec::with_capacity(n);
    for i in 0..n {
        let (terms, constant) = curvature_terms(rf, &at, about, i);
        let w = h * {
            let (dx, dy) = at.tangent(i);
            dx.hypot(dy)
        };
        pb.add_affine_square(&terms, constant, w);
        linear.push((terms, constant));
    }
    constrain(rf, &mut pb);
    let x = pb.solve().map_err(|e| RacelineError::Solver { method: "min-curvature", status: e.0 })?;
    let mut alpha: Vec<f64> = (0..n).map(|i| x[i].clamp(rf.lo[i], rf.hi[i])).collect();
    // Gauss-Newton's step, halved while it does not lower the true
    // integral (a convex mix of two feasible lines is feasible).
    let before = bending(rf, about);
    for _ in 0..8 {
        if bending(rf, &alpha) <= before * (1.0 + 1e-12) {
            break;
        }
        alpha = alpha.iter().zip(about).map(|(new, old)| 0.5 * (new + old)).collect();
    }
    let line = Ring::new(rf.xs(&alpha), rf.ys(&alpha), h);
    let z = |j: usize| match j / n {
        0 => alpha[j],
        1 => line.mx[j - n],
        _ => line.my[j - 2 * n],
    };
    let gap = (0..n)
        .map(|i| {
            let (terms, constant) = &linear[i];
            (constant + terms.iter().map(|&(j, g)| g * z(j)).sum::<f64>() - line.curvature(i)).abs()
        })
        .fold(0.0, f64::max);
    Ok((alpha, gap))
}

/// The minimum-curvature offsets on `rf`: programs until the curvature gap
/// is below `tolerance` (1/m), at most `max_iterations`.
pub fn solve(rf: &Reference, tolerance: f64, max_iterations: usize) -> Result<Solved, RacelineError> {
    let mut alpha = vec![0.0; rf.len()];
    let mut gap = f64::INFINITY;
    let mut iterations = 0;
    while iterations < max_iterations && gap > tolerance {
        (alpha, gap) = step(rf, &alpha)?;
        iterations += 1;
    }
    Ok(Solved { alpha, iterations, gap })
}
