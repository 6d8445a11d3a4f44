//! Equilibria of a two-state system x' = f(x), x = [Uy, r]: Newton's method
//! with a finite-difference Jacobian from a grid of starting points,
//! deduplicated, each classified by the eigenvalues of its Jacobian.

mod manifolds;

pub use manifolds::{Manifold, saddle_manifolds};

use vdsim::integrate::{Complex, IntegratorKind};
use vdsim::model::Model;
use vdsim::{Driver, History, Initial, LoadModel, ParamError, Simulation, Simulator, Speed, StepSteer, Vehicle};

/// The kind of an equilibrium, from the eigenvalues of its Jacobian.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum EquilibriumType {
    /// Two negative real eigenvalues.
    StableNode,
    /// A complex pair with negative real part.
    StableFocus,
    /// Two positive real eigenvalues.
    UnstableNode,
    /// A complex pair with positive real part.
    UnstableFocus,
    /// Real eigenvalues of opposite signs.
    Saddle,
    /// Eigenvalues on the imaginary axis (or a zero eigenvalue): linearisation
    /// does not decide.
    Degenerate,
}

impl EquilibriumType {
    /// The name used in `equilibria.json` (`stable focus`, ...).
    pub fn name(self) -> &'static str {
        match self {
            EquilibriumType::StableNode => "stable node",
            EquilibriumType::StableFocus => "stable focus",
            EquilibriumType::UnstableNode => "unstable node",
            EquilibriumType::UnstableFocus => "unstable focus",
            EquilibriumType::Saddle => "saddle",
            EquilibriumType::Degenerate => "degenerate",
        }
    }

    /// The type of an equilibrium whose Jacobian has eigenvalues `l`.
    pub fn classify(l: [Complex; 2]) -> Self {
        let scale = l[0].abs().max(l[1].abs()).max(1e-300);
        let tiny = |x: f64| x.abs() <= 1e-9 * scale;
        if l[0].im.abs() > 1e-12 * scale {
            return if tiny(l[0].re) {
                EquilibriumType::Degenerate
            } else if l[0].re < 0.0 {
                EquilibriumType::StableFocus
            } else {
                EquilibriumType::UnstableFocus
            };
        }
        let (a, b) = (l[0].re, l[1].re);
        if tiny(a) || tiny(b) {
            EquilibriumType::Degenerate
        } else if a < 0.0 && b < 0.0 {
            EquilibriumType::StableNode
        } else if a > 0.0 && b > 0.0 {
            EquilibriumType::UnstableNode
        } else {
            EquilibriumType::Saddle
        }
    }
}

/// One equilibrium.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Equilibrium {
    /// Lateral velocity there, m/s.
    pub uy: f64,
    /// Yaw rate there, rad/s.
    pub r: f64,
    /// |f| there (in the states' derivative units), after Newton.
    pub residual: f64,
    /// Eigenvalues of the Jacobian there, 1/s.
    pub eigenvalues: [Complex; 2],
    /// Its kind.
    pub kind: EquilibriumType,
}

impl EquilibriumType {
    /// What a reader needs to know about this kind, beyond its name: for a
    /// degenerate equilibrium, why its linearisation does not decide.
    pub fn explanation(self) -> Option<&'static str> {
        match self {
            EquilibriumType::Degenerate => Some(
                "a zero or purely imaginary eigenvalue: the linearisation does not decide its stability (an isolated point; lines of equilibria are reported as continua)",
            ),
            _ => None,
        }
    }
}

/// A line of equilibria: every point between `from` and `to` is one (for
/// example where both axles slide, their forces constant: r = mu_slide g /
/// Ux and any Uy in the range where both slip angles are beyond sliding).
/// One eigenvalue is zero along it (the line's direction); the other,
/// `transverse`, says whether nearby states are drawn onto the line.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Continuum {
    /// One end, [Uy (m/s), r (rad/s)].
    pub from: [f64; 2],
    /// The other end, [Uy (m/s), r (rad/s)].
    pub to: [f64; 2],
    /// The eigenvalue across the line, 1/s (at its middle): the Jacobian's
    /// trace, its other eigenvalue being zero.
    pub transverse: f64,
    /// What the transverse eigenvalue means for the states beside the line.
    pub kind: LineKind,
    /// Whether an end is the search window's edge (the line goes on beyond).
    pub reaches_window_edge: bool,
}

/// How a line of equilibria treats the states beside it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LineKind {
    /// Transverse eigenvalue < 0: nearby states are drawn onto the line.
    Attracting,
    /// Transverse eigenvalue > 0: nearby states leave it.
    Repelling,
    /// Both eigenvalues zero (beyond 1e-9 of the Jacobian's size): states
    /// beside the line drift along it, neither drawn to it nor away (as where
    /// both axles slide: a constant force, dUy/dt = -Ux (r - r*)).
    Neutral,
}

impl LineKind {
    /// The name used in `equilibria.json`.
    pub fn name(self) -> &'static str {
        match self {
            LineKind::Attracting => "attracting",
            LineKind::Repelling => "repelling",
            LineKind::Neutral => "neutral",
        }
    }
}

impl Continuum {
    /// Whether `x` lies on the segment within `tol` in the coordinates
    /// scaled by `span` (the window's size).
    fn contains(&self, x: [f64; 2], span: [f64; 2], tol: f64) -> bool {
        let scaled = |p: [f64; 2]| [p[0] / span[0], p[1] / span[1]];
        let (a, b, p) = (scaled(self.from), scaled(self.to), scaled(x));
        let d = [b[0] - a[0], b[1] - a[1]];
        let len2 = d[0] * d[0] + d[1] * d[1];
        let t = if len2 > 0.0 { (((p[0] - a[0]) * d[0] + (p[1] - a[1]) * d[1]) / len2).clamp(0.0, 1.0) } else { 0.0 };
        norm([p[0] - a[0] - t * d[0], p[1] - a[1] - t * d[1]]) < tol
    }
}

/// The 2x2 Jacobian of `f` at x by central differences.
pub fn jacobian(f: &dyn Fn([f64; 2]) -> Option<[f64; 2]>, x: [f64; 2]) -> Option<[[f64; 2]; 2]> {
    let mut j = [[0.0; 2]; 2];
    for c in 0..2 {
        let h = 1e-6 * x[c].abs().max(1e-3);
        let (mut xp, mut xm) = (x, x);
        xp[c] += h;
        xm[c] -= h;
        let (fp, fm) = (f(xp)?, f(xm)?);
        for row in 0..2 {
            j[row][c] = (fp[row] - fm[row]) / (2.0 * h);
        }
    }
    Some(j)
}

/// Eigenvalues of a 2x2 matrix.
pub fn eigenvalues(j: [[f64; 2]; 2]) -> [Complex; 2] {
    let sigma = (j[0][0] + j[1][1]) / 2.0;
    let det = j[0][0] * j[1][1] - j[0][1] * j[1][0];
    let disc = sigma * sigma - det;
    if disc >= 0.0 {
        let q = disc.sqrt();
        [Complex::new(sigma - q, 0.0), Complex::new(sigma + q, 0.0)]
    } else {
        let w = (-disc).sqrt();
        [Complex::new(sigma, -w), Complex::new(sigma, w)]
    }
}

fn norm(v: [f64; 2]) -> f64 {
    v[0].hypot(v[1])
}

/// Newton's method from `x0` with a halving line search: the root, if |f|
/// falls below `tol` within 60 iterations. Where the Jacobian is singular
/// (rank one) the step is the least-squares one, so that Newton also lands
/// on lines of equilibria.
pub fn newton(f: &dyn Fn([f64; 2]) -> Option<[f64; 2]>, x0: [f64; 2], tol: f64) -> Option<[f64; 2]> {
    let mut x = x0;
    let mut fx = f(x)?;
    for _ in 0..60 {
        if norm(fx) < tol {
            return Some(x);
        }
        let j = jacobian(f, x)?;
        let det = j[0][0] * j[1][1] - j[0][1] * j[1][0];
        let size2 = j.iter().flatten().map(|v| v * v).sum::<f64>();
        if !det.is_finite() || size2 == 0.0 {
            return None;
        }
        let dx = if det.abs() > 1e-12 * size2 {
            [(j[1][1] * fx[0] - j[0][1] * fx[1]) / det, (-j[1][0] * fx[0] + j[0][0] * fx[1]) / det]
        } else {
            // Singular (rank one, as on a line of equilibria): the least-squares
            // step J+ f, with J+ = J^T / |J|_F^2 for a rank-one matrix.
            [(j[0][0] * fx[0] + j[1][0] * fx[1]) / size2, (j[0][1] * fx[0] + j[1][1] * fx[1]) / size2]
        };
        let mut step = 1.0;
        loop {
            let trial = [x[0] - step * dx[0], x[1] - step * dx[1]];
            if let Some(ft) = f(trial) {
                if norm(ft) < norm(fx) || step < 1e-4 {
                    x = trial;
                    fx = ft;
                    break;
                }
            }
            step /= 2.0;
            if step < 1e-4 {
                return None;
            }
        }
    }
    (norm(fx) < tol).then_some(x)
}

/// Every equilibrium Newton finds from an `n` x `n` grid of starting points
/// over `uy_range` x `r_range` that lies in that window, deduplicated (closer
/// than 1e-6 of the ranges), sorted by r, each with residual below `tol`.
pub fn find_equilibria(
    f: &dyn Fn([f64; 2]) -> Option<[f64; 2]>,
    uy_range: (f64, f64),
    r_range: (f64, f64),
    n: usize,
    tol: f64,
) -> Vec<Equilibrium> {
    let mut found: Vec<Equilibrium> = Vec::new();
    let span = [uy_range.1 - uy_range.0, r_range.1 - r_range.0];
    for i in 0..n {
        for k in 0..n {
            let s = |lo: f64, hi: f64, i: usize| lo + (hi - lo) * i as f64 / (n.max(2) - 1) as f64;
            let x0 = [s(uy_range.0, uy_range.1, i), s(r_range.0, r_range.1, k)];
            let Some(x) = newton(f, x0, tol) else { continue };
            // Newton may leave the window; what it finds there is not asked for.
            if (uy_range.0..=uy_range.1).contains(&x[0]) && (r_range.0..=r_range.1).contains(&x[1]) {
                push_new(f, &mut found, x, span);
            }
        }
    }
    found.sort_by(|a, b| a.r.total_cmp(&b.r));
    found
}

/// Adds the equilibrium at `x` to `found` unless one is already there
/// (closer than 1e-6 of `span`). Returns whether it was added.
fn push_new(
    f: &dyn Fn([f64; 2]) -> Option<[f64; 2]>,
    found: &mut Vec<Equilibrium>,
    x: [f64; 2],
    span: [f64; 2],
) -> bool {
    let duplicate =
        found.iter().any(|e| ((e.uy - x[0]) / span[0]).abs() < 1e-6 && ((e.r - x[1]) / span[1]).abs() < 1e-6);
    if duplicate {
        return false;
    }
    let (Some(fx), Some(j)) = (f(x), jacobian(f, x)) else { return false };
    let eig = eigenvalues(j);
    found.push(Equilibrium {
        uy: x[0],
        r: x[1],
        residual: norm(fx),
        eigenvalues: eig,
        kind: EquilibriumType::classify(eig),
    });
    true
}

/// Adds to `found` the mirror image (-Uy, -r) of each equilibrium, where it
/// is one (|f| below `tol` there): for a system symmetric under the mirror
/// (f(-x) = -f(x), a fixed steer of zero), every equilibrium has its image.
pub fn complete_mirror_images(
    f: &dyn Fn([f64; 2]) -> Option<[f64; 2]>,
    found: &mut Vec<Equilibrium>,
    span: [f64; 2],
    tol: f64,
) {
    let images: Vec<[f64; 2]> = found.iter().map(|e| [-e.uy, -e.r]).collect();
    for x in images {
        if f(x).is_some_and(|fx| norm(fx) < tol) {
            push_new(f, found, x, span);
        }
    }
    found.sort_by(|a, b| a.r.total_cmp(&b.r).then(a.uy.total_cmp(&b.uy)));
}

/// Steps taken along a line of equilibria, each way, and the step as a
/// fraction of the window.
const LINE_STEPS: usize = 2000;
const LINE_STEP: f64 = 1e-3;

/// The lines of equilibria through the degenerate points of `found` (a zero
/// eigenvalue: the field vanishes along its eigenvector), traced each way
/// while |f| stays below `tol` and inside the window `uy_range` x `r_range`,
/// their ends refined by bisection; every point of `found` on a line is
/// taken off the list. Returns the points left and the lines.
pub fn group_continua(
    f: &dyn Fn([f64; 2]) -> Option<[f64; 2]>,
    found: Vec<Equilibrium>,
    uy_range: (f64, f64),
    r_range: (f64, f64),
    tol: f64,
) -> (Vec<Equilibrium>, Vec<Continuum>) {
    let span = [uy_range.1 - uy_range.0, r_range.1 - r_range.0];
    let inside = |x: [f64; 2]| (uy_range.0..=uy_range.1).contains(&x[0]) && (r_range.0..=r_range.1).contains(&x[1]);
    let on_line = |x: [f64; 2]| inside(x) && f(x).is_some_and(|fx| norm(fx) < tol);
    let mut lines: Vec<Continuum> = Vec::new();
    for e in &found {
        let x0 = [e.uy, e.r];
        if lines.iter().any(|c| c.contains(x0, span, 1e-4)) {
            continue;
        }
        let Some(j) = jacobian(f, x0) else { continue };
        let Some(dir) = null_direction(j, span) else { continue };
        let mut ends = [x0; 2];
        let mut edge = false;
        for (end, sign) in ends.iter_mut().zip([1.0, -1.0]) {
            let at = |k: f64| {
                [x0[0] + sign * k * LINE_STEP * dir[0] * span[0], x0[1] + sign * k * LINE_STEP * dir[1] * span[1]]
            };
            let mut k = 0.0;
            while k < LINE_STEPS as f64 && on_line(at(k + 1.0)) {
                k += 1.0;
            }
            // Bisect between the last point on the line and the first off it.
            let (mut lo, mut hi) = (k, k + 1.0);
            for _ in 0..40 {
                let mid = 0.5 * (lo + hi);
                if on_line(at(mid)) { lo = mid } else { hi = mid }
            }
            *end = at(lo);
            edge |= !inside(at(hi));
        }
        if norm([(ends[0][0] - ends[1][0]) / span[0], (ends[0][1] - ends[1][1]) / span[1]]) < 1e-4 {
            continue; // an isolated degenerate point, not a line
        }
        let middle = [(ends[0][0] + ends[1][0]) / 2.0, (ends[0][1] + ends[1][1]) / 2.0];
        let jm = jacobian(f, middle).unwrap_or(j);
        let transverse = jm[0][0] + jm[1][1];
        let size = jm.iter().flatten().fold(0.0f64, |m, v| m.max(v.abs()));
        let kind = if transverse.abs() <= 1e-9 * size {
            LineKind::Neutral
        } else if transverse < 0.0 {
            LineKind::Attracting
        } else {
            LineKind::Repelling
        };
        let (from, to) = if ends[0][0] <= ends[1][0] { (ends[0], ends[1]) } else { (ends[1], ends[0]) };
        lines.push(Continuum { from, to, transverse, kind, reaches_window_edge: edge });
    }
    let points = found.into_iter().filter(|e| !lines.iter().any(|c| c.contains([e.uy, e.r], span, 1e-4))).collect();
    lines.sort_by(|a, b| a.from[1].total_cmp(&b.from[1]));
    (points, lines)
}

/// The direction (in window-scaled coordinates, unit length) along which
/// the 2x2 Jacobian `j` vanishes, if it has a zero eigenvalue (|det| below
/// 1e-9 of its squared size) and is not zero altogether.
fn null_direction(j: [[f64; 2]; 2], span: [f64; 2]) -> Option<[f64; 2]> {
    // In scaled coordinates u = x / span: J_u = diag(1/span) J diag(span).
    let js = [[j[0][0], j[0][1] * span[1] / span[0]], [j[1][0] * span[0] / span[1], j[1][1]]];
    let size = js.iter().flatten().fold(0.0f64, |m, v| m.max(v.abs()));
    let det = js[0][0] * js[1][1] - js[0][1] * js[1][0];
    if size == 0.0 || det.abs() > 1e-9 * size * size {
        return None;
    }
    // A row of J_u is orthogonal to the null vector.
    let row = if norm(js[0]) >= norm(js[1]) { js[0] } else { js[1] };
    let n = norm(row);
    Some([-row[1] / n, row[0] / n])
}

/// The lateral model at a fixed steer `delta` (rad) and the constant speed
/// of `simulation` at t = 0: static loads, Ux an input, RK4 at 2 ms, from
/// `initial` to `t_end` (s). What equilibria and the phase portrait study.
pub fn fixed_steer_model(
    vehicle: &Vehicle,
    simulation: &Simulation,
    delta: f64,
    initial: Initial,
    t_end: f64,
) -> Result<Simulator, ParamError> {
    let fixed = Simulation {
        loads: LoadModel::Static,
        integrator: IntegratorKind::Rk4,
        dt: 0.002,
        // Equilibria of the lagged tires are those of the kinematic ones.
        relaxation: false,
        ..simulation.experiment(Speed::Constant(simulation.speed.initial()), t_end)
    };
    let driver = Driver::steering(StepSteer { delta0: delta, deltaf: delta, steertime: 0.0 });
    Simulator::new(vehicle.clone(), fixed, driver, initial)
}

/// A trajectory in the (Uy, r) plane: Uy (m/s) and r (rad/s) at each point.
pub type Trajectory = (Vec<f64>, Vec<f64>);

/// The equilibria of the lateral model at a fixed steer, and what is needed
/// to draw its phase portrait.
#[derive(Clone, Debug)]
pub struct EquilibriumStudy {
    /// The fixed-steer model ([`fixed_steer_model`]).
    pub model: Simulator,
    /// Forward speed, m/s.
    pub speed: f64,
    /// Front steer angle, rad.
    pub delta: f64,
    /// The window searched and drawn: |Uy| <= .0 m/s, |r| <= .1 rad/s.
    pub window: (f64, f64),
    /// The isolated equilibria found, sorted by r.
    pub equilibria: Vec<Equilibrium>,
    /// The lines of equilibria found (where both axles slide, say).
    pub continua: Vec<Continuum>,
}

impl EquilibriumStudy {
    /// Finds the equilibria of `vehicle` in `simulation` at the fixed front
    /// steer `delta` (rad): Newton from a 21 x 21 grid over |Uy| <= 0.6 Ux,
    /// |r| <= max(2 mu_peak g / Ux, 1) rad/s, residual below 1e-10; at
    /// delta = 0 each with its mirror image; the degenerate ones that lie on
    /// a line of equilibria grouped into [`Continuum`]s.
    pub fn new(vehicle: &Vehicle, simulation: &Simulation, delta: f64) -> Result<Self, ParamError> {
        vdsim::params::finite("delta", delta, "finite (rad)")?;
        let model = fixed_steer_model(vehicle, simulation, delta, Initial::default(), 1.0)?;
        let ux = model.simulation().speed.initial();
        let mu = crate::grip::friction_bound(model.tire(), 1.0);
        let window = (0.6 * ux, (2.0 * mu * simulation.g / ux).max(1.0));
        let mut study =
            EquilibriumStudy { model, speed: ux, delta, window, equilibria: Vec::new(), continua: Vec::new() };
        let f = |x: [f64; 2]| study.field(x);
        let (uy_range, r_range) = ((-window.0, window.0), (-window.1, window.1));
        let mut found = find_equilibria(&f, uy_range, r_range, 21, 1e-10);
        if delta == 0.0 {
            complete_mirror_images(&f, &mut found, [2.0 * window.0, 2.0 * window.1], 1e-10);
        }
        let (points, lines) = group_continua(&f, found, uy_range, r_range, 1e-8);
        (study.equilibria, study.continua) = (points, lines);
        Ok(study)
    }

    /// The vector field (dUy/dt, dr/dt) at (Uy, r), or None where the model
    /// faults.
    pub fn field(&self, x: [f64; 2]) -> Option<[f64; 2]> {
        let n = self.model.states().len();
        let mut state = vec![0.0; n];
        let names = self.model.states();
        let index = |name: &str| names.iter().position(|q| q.name == name);
        state[index("Uy")?] = x[0];
        state[index("r")?] = x[1];
        let mut d = vec![0.0; n];
        self.model.eval(0.0, &state, &self.model.initial_memory(), &mut d).ok()?;
        Some([d[index("Uy")?], d[index("r")?]])
    }

    /// The stable and unstable manifolds of every saddle found
    /// ([`saddle_manifolds`], up to 10 s each way): the stable ones are the
    /// separatrices of the phase portrait.
    pub fn manifolds(&self) -> Vec<Manifold> {
        let f = |x: [f64; 2]| self.field(x);
        let span = [self.window.0, self.window.1];
        self.equilibria
            .iter()
            .filter(|e| e.kind == EquilibriumType::Saddle)
            .flat_map(|e| saddle_manifolds(&f, [e.uy, e.r], span, 10.0))
            .collect()
    }

    /// Trajectories (Uy in m/s, r in rad/s) of `t_end` s from each start
    /// (fractions of the window), each cut where it leaves the window (or
    /// the envelope).
    pub fn trajectories(&self, starts: &[(f64, f64)], t_end: f64) -> Result<Vec<Trajectory>, ParamError> {
        let (uy_max, r_max) = self.window;
        let mut out = Vec::new();
        for &(a, b) in starts {
            let initial = Initial { uy: a * uy_max, r: b * r_max, ..Initial::default() };
            let sim = fixed_steer_model(self.model.vehicle(), self.model.simulation(), self.delta, initial, t_end)?;
            let mut h = History::new();
            let _ = sim.run(&mut h); // a trajectory that leaves the envelope is kept up to there
            let (Some(uy), Some(r)) = (h.column("Uy"), h.column("r")) else { continue };
            let inside = uy.iter().zip(r).take_while(|(u, v)| u.abs() <= uy_max && v.abs() <= r_max).count();
            out.push((uy[..inside].to_vec(), r[..inside].to_vec()));
        }
        Ok(out)
    }
}

#[cfg(test)]
mod tests;
