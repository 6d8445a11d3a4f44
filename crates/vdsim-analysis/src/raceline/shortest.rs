//! The shortest line: the closed polygon through Q_i = R_i + alpha_i n_i
//! of least length inside the room, by iteratively reweighted least
//! squares. Each program minimises sum_i |Q_i+1 - Q_i|^2 / l_i with l_i the
//! last solution's segment lengths (the first: the spacing), which is the
//! length itself once the weights settle; TUM's optimiser stops at the
//! first program (the sum of squared segment lengths).

use super::qp::Program;
use super::reference::Reference;
use super::{RacelineError, Solved};

/// The shortest line's offsets on `rf`: programs until the length changes
/// by less than `tolerance` (m), at most `max_iterations`.
pub fn solve(rf: &Reference, tolerance: f64, max_iterations: usize) -> Result<Solved, RacelineError> {
    let n = rf.len();
    let mut alpha = vec![0.0; n];
    let mut lengths = vec![rf.h; n];
    let mut total = f64::INFINITY;
    let mut iterations = 0;
    let mut change = f64::INFINITY;
    while iterations < max_iterations && change > tolerance {
        let mut pb = Program::new(n);
        for i in 0..n {
            let j = (i + 1) % n;
            let w = 1.0 / lengths[i].max(1e-3);
            // |d + n_j a_j - n_i a_i|^2 per coordinate, d = R_j - R_i.
            for (r, nn) in [(&rf.x, &rf.nx), (&rf.y, &rf.ny)] {
                let d = r[j] - r[i];
                pb.add_square(&[(j, nn[j]), (i, -nn[i])], w);
                pb.q[j] += 2.0 * w * d * nn[j];
                pb.q[i] -= 2.0 * w * d * nn[i];
            }
            pb.le.push(&[(i, 1.0)], rf.hi[i]);
            pb.le.push(&[(i, -1.0)], -rf.lo[i]);
        }
        let x = pb.solve().map_err(|e| RacelineError::Solver { method: "shortest", status: e.0 })?;
        alpha = (0..n).map(|i| x[i].clamp(rf.lo[i], rf.hi[i])).collect();
        let (xs, ys) = (rf.xs(&alpha), rf.ys(&alpha));
        lengths = (0..n).map(|i| (xs[(i + 1) % n] - xs[i]).hypot(ys[(i + 1) % n] - ys[i])).collect();
        let length: f64 = lengths.iter().sum();
        change = (total - length).abs();
        total = length;
        iterations += 1;
    }
    Ok(Solved { alpha, iterations, gap: change })
}
