//! The minimum-time line: the offsets that minimise the lap time of the
//! quasi-steady lap simulation ([`crate::lap`]: the car's g-g-v limits,
//! drag, drive and power) over the line, by sequential quadratic programs
//! in a trust region, from the minimum-curvature line.
//!
//! Each program has the offsets, the spline's second derivatives and each
//! station's speed squared b = v^2 as variables (4n) about the last line
//! and the lap the simulation gives on it:
//!
//! ```text
//! minimise   sum_i 2 l_i / (sqrt b_i + sqrt b_i+1)    (the lap time: convex in b, to
//!                                                      second order; l_i(alpha) to first)
//!            + SMOOTHING int K^2 ds                    (keeps the line unwavy where the lap
//!                                                      does not care; 0.01 s m)
//! subject to the spline's equations and the room (as the minimum-curvature program)
//!            the tire's share a_i + c v^2 / m + resistance and a_y = b K (linearised,
//!                at both ends of each segment) inside the g-g limit |x|^e + |y|^e <= 1,
//!                by 12 tangent planes (4 for a diamond)
//!            the share <= a_drive(v), <= P_max / (m v) (linearised in b); >= -b_max
//!            b <= v_max^2
//!            the trust region: |alpha - alpha_k| <= Delta, b and K within 10% (at
//!                Delta = 0.5 m) of what keeps the linearised b K near the grip
//! ```
//!
//! with a_i = (b_i+1 - b_i) / 2 l_i. The new line is kept if its lap time
//! plus the smoothing term (the lap simulated on its stations, with its own
//! speeds) is lower; then Delta doubles (up to 2 m), else it is quartered.
//! It stops when a step gains less than the tolerance (1 ms) or Delta is
//! below 1 mm. The lap time only falls, so the line is at least as quick as
//! the minimum-curvature line it starts from. A perturbation test (smooth
//! bumps of the offsets that gain 0.04 s on the minimum-curvature line gain
//! nothing on it) checks that it is a local minimum.

use super::min_curvature::{constrain, curvature_terms, ring_bending};
use super::qp::Program;
use super::reference::Reference;
use super::ring::Ring;
use super::{RacelineError, Solved};
use crate::lap::{LapCar, lap_profile};

/// The weight of the smoothing term int K^2 ds beside the lap time, s m.
pub const SMOOTHING: f64 = 0.01;

/// What the steps minimise: the lap time on the stations plus the
/// smoothing term, s.
fn merit(car: &LapCar, st: &Stations, ring: &Ring) -> f64 {
    st.lap(car).lap_time + SMOOTHING * ring_bending(ring)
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

    /// The lap on these stations.
    fn lap(&self, car: &LapCar) -> crate::lap::LapProfile {
        let mut s = Vec::with_capacity(self.kappa.len());
        let mut at = 0.0;
        for l in &self.lengths {
            s.push(at);
            at += l;
        }
        lap_profile(car, &s, &self.kappa, at, true, None)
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
    st.lap(car).v.iter().map(|v| v * v).collect()
}

/// What one trust-region program is built about: the line (offsets, ring,
/// stations, its curvature linearised at each station), the lap's b = v^2
/// there and the trust region's size.
struct Model<'a> {
    rf: &'a Reference,
    car: &'a LapCar,
    about: &'a [f64],
    ring: &'a Ring,
    st: &'a Stations,
    b0: &'a [f64],
    delta: f64,
    kappa: Vec<([(usize, f64); 6], f64)>,
}

impl Model<'_> {
    /// The variable b_i.
    fn b(&self, i: usize) -> usize {
        3 * self.rf.len() + i
    }

    /// Segment i's time 2 l / (sqrt b_i + sqrt b_i+1) to second order in b
    /// (convex in b, Lipp and Boyd 2014) and first order in l(alpha).
    fn time_terms(&self, pb: &mut Program, i: usize) {
        let (rf, b0) = (self.rf, self.b0);
        let j = (i + 1) % rf.len();
        let (l, ui, uj) = (self.st.lengths[i], b0[i].sqrt().max(1e-3), b0[j].sqrt().max(1e-3));
        let sum = ui + uj;
        // d/dl = 2 / sum along the chord's direction; d/db_i = -l / (sum^2 u_i).
        let (ux, uy) = ((self.ring.x[j] - self.ring.x[i]) / l, (self.ring.y[j] - self.ring.y[i]) / l);
        pb.q[j] += 2.0 / sum * (ux * rf.nx[j] + uy * rf.ny[j]);
        pb.q[i] -= 2.0 / sum * (ux * rf.nx[i] + uy * rf.ny[i]);
        let (bi, bj) = (self.b(i), self.b(j));
        pb.q[bi] -= l / (sum * sum * ui);
        pb.q[bj] -= l / (sum * sum * uj);
        // d2/db_i^2 = l (1 / (sum^3 u_i^2) + 1 / (2 sum^2 u_i^3)), d2/db_i db_j
        // = l / (sum^3 u_i u_j); q is the gradient at b0, so it gains -H b0.
        let hii = l * (1.0 / (sum.powi(3) * ui * ui) + 1.0 / (2.0 * sum * sum * ui.powi(3)));
        let hjj = l * (1.0 / (sum.powi(3) * uj * uj) + 1.0 / (2.0 * sum * sum * uj.powi(3)));
        let hij = l / (sum.powi(3) * ui * uj);
        pb.p.extend([(bi, bi, hii), (bj, bj, hjj), (bi.min(bj), bi.max(bj), hij)]);
        pb.q[bi] -= hii * b0[i] + hij * b0[j];
        pb.q[bj] -= hjj * b0[j] + hij * b0[i];
    }

    /// Segment i's limits: its acceleration a = (b_i+1 - b_i) / 2 l and the
    /// tire's longitudinal share a + c (b_i + b_i+1) / 2m + resistance inside
    /// the g-g limit's tangent `planes` with a_y = b K (linearised) at both
    /// ends; the drive (its table, and P / (m v) linearised in b), the
    /// braking, and b <= v_max^2.
    fn limit_rows(&self, pb: &mut Program, i: usize, planes: &[(f64, f64, f64)]) {
        let (car, b0) = (self.car, self.b0);
        let j = (i + 1) % self.rf.len();
        let (l, vm) = (self.st.lengths[i], 0.5 * (b0[i].sqrt() + b0[j].sqrt()));
        let (ax_max, ay_max) = car.limits(vm);
        let drag = car.drag / (2.0 * car.mass);
        let share = [(self.b(j), 1.0 / (2.0 * l) + drag), (self.b(i), -1.0 / (2.0 * l) + drag)];
        for k in [i, j] {
            // a_y at this end: b_k K_k ~ b0 K(z) + K0 (b_k - b0_k).
            let (terms, constant) = &self.kappa[k];
            let k0 = self.st.kappa[k];
            for &(nx, ny, off) in planes {
                let mut row: Vec<(usize, f64)> = share.iter().map(|&(c, v)| (c, nx * v / ax_max)).collect();
                row.push((self.b(k), ny * k0 / ay_max));
                row.extend(terms.iter().map(|&(c, g)| (c, ny * b0[k] * g / ay_max)));
                let rhs = off - nx * car.resistance / ax_max - ny * (b0[k] * constant - k0 * b0[k]) / ay_max;
                pb.le.push(&row, rhs);
            }
        }
        let mut drive_row = share.to_vec();
        pb.le.push(&drive_row, car.drive.at(vm) - car.resistance);
        if let Some(p) = car.power {
            // P / (m v) ~ P / (m v0) - P (b - b0) / (2 m v0^3), b the segment's mean.
            let v0 = vm.max(1.0);
            let slope = p / (2.0 * car.mass * v0.powi(3)) / 2.0;
            drive_row.push((self.b(i), slope));
            drive_row.push((self.b(j), slope));
            pb.le.push(&drive_row, p / (car.mass * v0) + slope * (b0[i] + b0[j]) - car.resistance);
        }
        let brake_row: Vec<(usize, f64)> = share.iter().map(|&(c, v)| (c, -v)).collect();
        pb.le.push(&brake_row, car.brake + car.resistance);
        pb.le.push(&[(self.b(i), 1.0)], car.v_max * car.v_max);
    }

    /// Station i's trust region: the offset within delta, and b and K
    /// within what keeps the linearised b K within a few percent of the
    /// grip (its error is the product of their changes).
    fn trust_rows(&self, pb: &mut Program, i: usize) {
        let (b0, delta) = (self.b0, self.delta);
        let frac = 0.1 * (delta / 0.5).min(1.0);
        let room_b = frac * b0[i] + 1.0;
        pb.le.push(&[(self.b(i), 1.0)], b0[i] + room_b);
        pb.le.push(&[(self.b(i), -1.0)], room_b - b0[i]);
        let room_k = frac * self.car.limits(b0[i].sqrt()).1 / b0[i].max(1.0);
        let (terms, constant) = &self.kappa[i];
        pb.le.push(terms, self.st.kappa[i] + room_k - constant);
        let negated: Vec<(usize, f64)> = terms.iter().map(|&(c, g)| (c, -g)).collect();
        pb.le.push(&negated, room_k - self.st.kappa[i] + constant);
        pb.le.push(&[(i, 1.0)], self.about[i] + delta);
        pb.le.push(&[(i, -1.0)], delta - self.about[i]);
    }

    /// The program, solved: the new offsets. Variables z = (alpha, M_x,
    /// M_y, b), 4n.
    fn solve(&self) -> Result<Vec<f64>, RacelineError> {
        let n = self.rf.len();
        let mut pb = Program::new(4 * n);
        let planes = limit_planes(self.car.exponent, 12);
        for i in 0..n {
            self.time_terms(&mut pb, i);
            self.limit_rows(&mut pb, i, &planes);
            self.trust_rows(&mut pb, i);
        }
        // The smoothing term SMOOTHING int K^2 ds (Gauss-Newton, as the
        // minimum-curvature program), and a small proximal term: the
        // minimiser is unique, the line not wavy where the lap does not care.
        for (i, (terms, constant)) in self.kappa.iter().enumerate() {
            let (dx, dy) = self.ring.tangent(i);
            pb.add_affine_square(terms, *constant, SMOOTHING * self.rf.h * dx.hypot(dy));
        }
        let scale = pb.q[..n].iter().fold(0.0f64, |m, g| m.max(g.abs()));
        for i in 0..n {
            pb.add_affine_square(&[(i, 1.0)], -self.about[i], 1e-3 * scale / self.delta.max(1e-6));
            pb.add_affine_square(&[(self.b(i), 1.0)], -self.b0[i], 1e-9);
        }
        constrain(self.rf, &mut pb);
        let x = pb.solve().map_err(|e| RacelineError::Solver { method: "min-time", status: e.0 })?;
        Ok((0..n).map(|i| x[i].clamp(self.rf.lo[i], self.rf.hi[i])).collect())
    }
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
    let mut time = merit(car, &stations, &ring);
    let mut delta = 0.5;
    let mut gain = f64::INFINITY;
    let mut iterations = 0;
    let mut b0 = speeds(car, &stations);
    while iterations < max_iterations && delta > 1e-3 && gain > tolerance {
        iterations += 1;
        let kappa = (0..rf.len()).map(|i| curvature_terms(rf, &ring, &alpha, i)).collect();
        let model = Model { rf, car, about: &alpha, ring: &ring, st: &stations, b0: &b0, delta, kappa };
        let trial = model.solve()?;
        let (trial_stations, trial_ring) = Stations::of(rf, &trial);
        let trial_time = merit(car, &trial_stations, &trial_ring);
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
