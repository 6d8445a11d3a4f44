//! The minimum-time line: the offsets that minimise the lap time of the
//! quasi-steady lap simulation ([`crate::lap`]: the car's g-g-v limits,
//! drag, drive and power) over the line, by sequential linear programming
//! in a trust region, from the minimum-curvature line.
//!
//! The lap time T is a function of the line's curvature K_i and segment
//! lengths l_i at its stations: the lap simulation on them. Each step takes
//! its gradient (dT/dK_i, dT/dl_i) by one-sided differences of that
//! simulation (each perturbed sample's steady speed recomputed, the passes
//! rerun), chains it through the line's curvature linearised in all its
//! variables (as the minimum-curvature program does) and the chords
//! l_i = |Q_i+1 - Q_i| linearised, and solves
//!
//! ```text
//! minimise   sum_i dT/dK_i K_i(z) + dT/dl_i l_i(z) + (rho / 2) |alpha - alpha_k|^2
//! subject to the spline's equations and the room (as the minimum-curvature program)
//!            |alpha_i - alpha_k,i| <= Delta
//! ```
//!
//! A step that lowers T is taken and the trust region Delta doubled (up to
//! 2 m); one that does not is refused and Delta quartered. It stops when
//! Delta falls below 1 mm or a step gains less than `tolerance` s. The lap
//! time only falls, so the line is at least as quick as the
//! minimum-curvature line it starts from. The line's samples are those of
//! its spline every `output_spacing` m; the times here are the stations',
//! within a few parts in a thousand of the samples' lap (the optimality
//! test perturbs the final line).

use super::min_curvature::{constrain, curvature_terms};
use super::qp::Program;
use super::reference::Reference;
use super::ring::Ring;
use super::{RacelineError, Solved};
use crate::lap::{LapCar, lap_profile};

/// The weight of the smoothing term int K^2 ds beside the lap time, s m.
pub const SMOOTHING: f64 = 0.01;

/// What the steps minimise: the lap time on the stations plus the
/// smoothing term, s.
fn merit(car: &LapCar, rf: &Reference, st: &Stations, ring: &Ring) -> f64 {
    let bending: f64 = (0..rf.len())
        .map(|i| {
            let (dx, dy) = ring.tangent(i);
            rf.h * dx.hypot(dy) * st.kappa[i].powi(2)
        })
        .sum();
    st.lap_time(car) + SMOOTHING * bending
}

/// The line's stations as the lap simulation sees them: arc lengths,
/// curvatures and segment lengths.
struct Stations {
    kappa: Vec<f64>,
    lengths: Vec<f64>,
}

impl Stations {
    fn of(rf: &Reference, alpha: &[f64]) -> (Stations, Ring) {
        let ring = Ring::new(rf.xs(alpha), rf.ys(alpha), rf.h);
        let n = rf.len();
        let kappa = (0..n).map(|i| ring.curvature(i)).collect();
        let lengths = (0..n)
            .map(|i| {
                let j = (i + 1) % n;
                (ring.x[j] - ring.x[i]).hypot(ring.y[j] - ring.y[i])
            })
            .collect();
        (Stations { kappa, lengths }, ring)
    }

    /// The lap time on these stations, s.
    fn lap_time(&self, car: &LapCar) -> f64 {
        let mut s = Vec::with_capacity(self.kappa.len());
        let mut at = 0.0;
        for l in &self.lengths {
            s.push(at);
            at += l;
        }
        lap_profile(car, &s, &self.kappa, at, true, None).lap_time
    }
}

/// Directions of the tangent half-planes that bound the g-g limit
/// |x|^e + |y|^e <= 1 (x = ax / ax_max, y = ay / ay_max) from outside: the
/// normal (|x0|^(e-1), |y0|^(e-1)) (with signs) at points of the curve
/// every 360 / `count` deg, and its offset n . p.
fn limit_planes(e: f64, count: usize) -> Vec<(f64, f64, f64)> {
    (0..count)
        .map(|k| {
            let th = std::f64::consts::TAU * k as f64 / count as f64;
            let (c, s) = (th.cos(), th.sin());
            let (x0, y0) = (c.signum() * c.abs().powf(2.0 / e), s.signum() * s.abs().powf(2.0 / e));
            let (nx, ny) = (x0.signum() * x0.abs().powf(e - 1.0), y0.signum() * y0.abs().powf(e - 1.0));
            (nx, ny, nx * x0 + ny * y0)
        })
        .fold(Vec::new(), |mut planes: Vec<(f64, f64, f64)>, p| {
            // A diamond's planes repeat: keep each once.
            if !planes.iter().any(|q| (q.0 - p.0).abs() + (q.1 - p.1).abs() + (q.2 - p.2).abs() < 1e-9) {
                planes.push(p);
            }
            planes
        })
}

/// The lap on the stations: each one's speed squared b (m^2/s^2).
fn speeds(car: &LapCar, st: &Stations) -> Vec<f64> {
    let mut s = Vec::with_capacity(st.kappa.len());
    let mut at = 0.0;
    for l in &st.lengths {
        s.push(at);
        at += l;
    }
    lap_profile(car, &s, &st.kappa, at, true, None).v.iter().map(|v| v * v).collect()
}

/// One trust-region program about `about` (the line, its ring and
/// stations, the lap's b there): the new offsets. Variables z = (alpha,
/// M_x, M_y, b), 4n; the lap time T = sum 2 l_i / (sqrt b_i + sqrt b_i+1)
/// linearised in l and b, the accelerations a_i = (b_i+1 - b_i) / 2 l_i and
/// a_y,i = b_i K_i linearised, inside the g-g limit (tangent planes) at both
/// ends of each segment, the drive and the braking limits, b <= v_max^2.
fn step(
    rf: &Reference,
    car: &LapCar,
    about: &[f64],
    ring: &Ring,
    st: &Stations,
    b0: &[f64],
    delta: f64,
) -> Result<Vec<f64>, RacelineError> {
    let n = rf.len();
    let bv = |i: usize| 3 * n + i;
    let mut pb = Program::new(4 * n);
    let planes = limit_planes(car.exponent, 12);
    let kappa_terms: Vec<([(usize, f64); 6], f64)> = (0..n).map(|i| curvature_terms(rf, ring, about, i)).collect();
    for i in 0..n {
        let j = (i + 1) % n;
        let (l, vi, vj) = (st.lengths[i], b0[i].sqrt(), b0[j].sqrt());
        let sum = (vi + vj).max(1e-6);
        // T's terms: 2 l / (vi + vj); d/dl = 2 / sum, d/db_i = -l / (sum^2 vi).
        let (dx, dy) = (ring.x[j] - ring.x[i], ring.y[j] - ring.y[i]);
        let (ux, uy) = (dx / l, dy / l);
        let dt_dl = 2.0 / sum;
        pb.q[j] += dt_dl * (ux * rf.nx[j] + uy * rf.ny[j]);
        pb.q[i] -= dt_dl * (ux * rf.nx[i] + uy * rf.ny[i]);
        let (ui, uj) = (vi.max(1e-3), vj.max(1e-3));
        pb.q[bv(i)] -= l / (sum * sum * ui);
        pb.q[bv(j)] -= l / (sum * sum * uj);
        // Its Hessian in b (the term is convex in b, Lipp and Boyd 2014):
        // d2/db_i^2 = l (1 / (sum^3 u_i^2) + 1 / (2 sum^2 u_i^3)), d2/db_i db_j
        // = l / (sum^3 u_i u_j). q is the gradient at b0, so q gains -H b0.
        let hii = l * (1.0 / (sum.powi(3) * ui * ui) + 1.0 / (2.0 * sum * sum * ui.powi(3)));
        let hjj = l * (1.0 / (sum.powi(3) * uj * uj) + 1.0 / (2.0 * sum * sum * uj.powi(3)));
        let hij = l / (sum.powi(3) * ui * uj);
        pb.p.extend([(bv(i), bv(i), hii), (bv(j), bv(j), hjj), (bv(i).min(bv(j)), bv(i).max(bv(j)), hij)]);
        pb.q[bv(i)] -= hii * b0[i] + hij * b0[j];
        pb.q[bv(j)] -= hjj * b0[j] + hij * b0[i];
        // The segment's acceleration and the tire's longitudinal share
        // a + c (b_i + b_j) / 2m + resistance, as terms in b.
        let vm = 0.5 * (vi + vj);
        let (ax_max, ay_max) = car.limits(vm);
        let drag = car.drag / (2.0 * car.mass);
        let share = [(bv(j), 1.0 / (2.0 * l) + drag), (bv(i), -1.0 / (2.0 * l) + drag)];
        for (k, end) in [(i, 0), (j, 1)] {
            let _ = end;
            // a_y at this end: b_k K_k ~ b0 K(z) + K0 (b_k - b0_k).
            let (terms, constant) = &kappa_terms[k];
            let k0 = st.kappa[k];
            for &(nx, ny, off) in &planes {
                let mut row: Vec<(usize, f64)> = share.iter().map(|&(c, v)| (c, nx * v / ax_max)).collect();
                row.push((bv(k), ny * k0 / ay_max));
                row.extend(terms.iter().map(|&(c, g)| (c, ny * b0[k] * g / ay_max)));
                let rhs = off - nx * car.resistance / ax_max - ny * (b0[k] * constant - k0 * b0[k]) / ay_max;
                pb.le.push(&row, rhs);
            }
        }
        // Drive: the share <= a_drive(v) and <= P / (m v) ~ P / (m v0) - P (b - b0) / (2 m v0^3).
        let mut drive_row = share.to_vec();
        let limit = car.drive.at(vm) - car.resistance;
        pb.le.push(&drive_row, limit);
        if let Some(p) = car.power {
            let v0 = vm.max(1.0);
            let slope = p / (2.0 * car.mass * v0.powi(3)) / 2.0;
            drive_row.push((bv(i), slope));
            drive_row.push((bv(j), slope));
            pb.le.push(&drive_row, p / (car.mass * v0) + slope * (b0[i] + b0[j]) - car.resistance);
        }
        // Braking: -share <= b_max.
        let brake_row: Vec<(usize, f64)> = share.iter().map(|&(c, v)| (c, -v)).collect();
        pb.le.push(&brake_row, car.brake + car.resistance);
        // Speed: b <= v_max^2, and the trust region in alpha and b.
        pb.le.push(&[(bv(i), 1.0)], car.v_max * car.v_max);
        // The trust region: the offsets within delta, and b and K within
        // what keeps the linearised b K within a few percent of the grip
        // (its error is the product of their changes).
        let frac = 0.1 * (delta / 0.5).min(1.0);
        let room_b = frac * b0[i] + 1.0;
        pb.le.push(&[(bv(i), 1.0)], b0[i] + room_b);
        pb.le.push(&[(bv(i), -1.0)], room_b - b0[i]);
        let room_k = frac * car.limits(vi).1 / b0[i].max(1.0);
        let (terms, constant) = &kappa_terms[i];
        pb.le.push(terms, st.kappa[i] + room_k - constant);
        let negated: Vec<(usize, f64)> = terms.iter().map(|&(c, g)| (c, -g)).collect();
        pb.le.push(&negated, room_k - st.kappa[i] + constant);
        pb.le.push(&[(i, 1.0)], about[i] + delta);
        pb.le.push(&[(i, -1.0)], delta - about[i]);
    }
    // The smoothing term SMOOTHING int K^2 ds (Gauss-Newton, as the
    // minimum-curvature program), and a small proximal term: the minimiser
    // is unique, the line not wavy where the lap does not care.
    for (i, (terms, constant)) in kappa_terms.iter().enumerate() {
        let (dx, dy) = ring.tangent(i);
        pb.add_affine_square(terms, *constant, SMOOTHING * rf.h * dx.hypot(dy));
    }
    let scale = pb.q[..n].iter().fold(0.0f64, |m, g| m.max(g.abs()));
    for i in 0..n {
        pb.add_affine_square(&[(i, 1.0)], -about[i], 1e-3 * scale / delta.max(1e-6));
        pb.add_affine_square(&[(bv(i), 1.0)], -b0[i], 1e-9);
    }
    constrain(rf, &mut pb);
    let x = pb.solve().map_err(|e| RacelineError::Solver { method: "min-time", status: e.0 })?;
    Ok((0..n).map(|i| x[i].clamp(rf.lo[i], rf.hi[i])).collect())
}

/// The minimum-time offsets on `rf` for `car`, from `start`'s; stops when a
/// step gains less than `tolerance` (s), at most `max_iterations` programs.
/// The `gap` of the result is the last step's gain, s.
pub fn solve(
    rf: &Reference,
    car: &LapCar,
    start: Solved,
    tolerance: f64,
    max_iterations: usize,
) -> Result<Solved, RacelineError> {
    let mut alpha = start.alpha;
    let (mut stations, mut ring) = Stations::of(rf, &alpha);
    let mut time = merit(car, rf, &stations, &ring);
    let mut delta = 0.5;
    let mut gain = f64::INFINITY;
    let mut iterations = 0;
    let mut b0 = speeds(car, &stations);
    while iterations < max_iterations && delta > 1e-3 && gain > tolerance {
        iterations += 1;
        let trial = step(rf, car, &alpha, &ring, &stations, &b0, delta)?;
        let (trial_stations, trial_ring) = Stations::of(rf, &trial);
        let trial_time = merit(car, rf, &trial_stations, &trial_ring);
        if trial_time < time {
            gain = time - trial_time;
            (alpha, stations, ring, time) = (trial, trial_stations, trial_ring, trial_time);
            b0 = speeds(car, &stations);
            delta = (2.0 * delta).min(2.0);
        } else {
            delta /= 4.0;
        }
    }
    Ok(Solved { alpha, iterations: start.iterations + iterations, gap: if gain.is_finite() { gain } else { 0.0 } })
}
