//! The minimum-curvature line (Heilmeier et al., "Minimum curvature
//! trajectory planning and control for an autonomous race car", Vehicle
//! System Dynamics 58(10), 2020, sec. 3): the closed line through the
//! points Q_i = R_i + alpha_i n_i, offsets alpha_i along the centre line's
//! normals at its stations, that minimises the integral of the squared
//! curvature, by a sequence of quadratic programs.
//!
//! Each program holds the line's first derivatives Q'_i at the last
//! solution (the paper's linearisation), so that the curvature
//! K_i = (x'_i y''_i - y'_i x''_i) / |Q'_i|^3 is linear in the second
//! derivatives M_i, themselves tied to the offsets by the spline's equations
//! (see [`super::ring`]). Variables alpha, M_x, M_y (3n); the program is
//!
//! ```text
//! minimise   sum_i  h |Q'_i| K_i^2                    (the integral of K^2 ds)
//! subject to (h^2 / 6) (M_i-1 + 4 M_i + M_i+1) - D2(n alpha)_i = D2(R)_i   (x and y)
//!            lo_i <= alpha_i <= hi_i
//!            lo_i+1/2 <= n_i+1/2 . (Q_i+1/2 - R_i+1/2) <= hi_i+1/2
//! ```
//!
//! with D2 the cyclic second difference and lo, hi the track's room at
//! half `width_opt` from each edge, at each station and halfway to the
//! next, where the spline is at Q_i+1/2 = (Q_i + Q_i+1) / 2 - h^2 (M_i +
//! M_i+1) / 16 (linear in the variables too). The paper re-centres its reference on
//! each solution; here the offsets stay along the centre line's normals
//! (the bounds stay exact) and only the linearisation moves. It is repeated
//! until the curvature of the solution's spline is within the tolerance of
//! the linearised curvature the program minimised.

use super::qp::Program;
use super::reference::Reference;
use super::ring::Ring;
use super::{RacelineError, Solved};

/// One program about the line with offsets `about`; its offsets and the
/// largest gap between its linearised and its true curvature, 1/m.
fn step(rf: &Reference, about: &[f64]) -> Result<(Vec<f64>, f64), RacelineError> {
    let n = rf.len();
    let h = rf.h;
    let at = Ring::new(rf.xs(about), rf.ys(about), h);
    // Variables: alpha_i at i, M_x,i at n + i, M_y,i at 2n + i.
    let (a, mx, my) = (|i: usize| i, |i: usize| n + i, |i: usize| 2 * n + i);
    let mut pb = Program::new(3 * n);
    let (prev, next) = (|i: usize| (i + n - 1) % n, |i: usize| (i + 1) % n);
    let mut linear = Vec::with_capacity(n);
    for i in 0..n {
        let (dx, dy) = at.tangent(i);
        let speed = dx.hypot(dy);
        let (c, d) = (dx / speed.powi(3), dy / speed.powi(3));
        linear.push((c, d));
        pb.add_square(&[(my(i), c), (mx(i), -d)], h * speed);
        let (p, q) = (prev(i), next(i));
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
    let x = pb.solve().map_err(|e| RacelineError::Solver { method: "min-curvature", status: e.0 })?;
    let alpha: Vec<f64> = (0..n).map(|i| x[a(i)].clamp(rf.lo[i], rf.hi[i])).collect();
    let line = Ring::new(rf.xs(&alpha), rf.ys(&alpha), h);
    let gap = (0..n)
        .map(|i| {
            let (c, d) = linear[i];
            (c * x[my(i)] - d * x[mx(i)] - line.curvature(i)).abs()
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
