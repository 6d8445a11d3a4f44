//! Equilibria of a two-state system x' = f(x), x = [Uy, r]: Newton's method
//! with a finite-difference Jacobian from a grid of starting points,
//! deduplicated, each classified by the eigenvalues of its Jacobian.

use crate::integrate::{Complex, IntegratorKind};
use crate::model::Model;
use crate::{Driver, History, Initial, LoadModel, ParamError, Simulation, Simulator, Speed, StepSteer, Vehicle};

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
/// falls below `tol` within 60 iterations.
pub fn newton(f: &dyn Fn([f64; 2]) -> Option<[f64; 2]>, x0: [f64; 2], tol: f64) -> Option<[f64; 2]> {
    let mut x = x0;
    let mut fx = f(x)?;
    for _ in 0..60 {
        if norm(fx) < tol {
            return Some(x);
        }
        let j = jacobian(f, x)?;
        let det = j[0][0] * j[1][1] - j[0][1] * j[1][0];
        if det == 0.0 || !det.is_finite() {
            return None;
        }
        let dx = [(j[1][1] * fx[0] - j[0][1] * fx[1]) / det, (-j[1][0] * fx[0] + j[0][0] * fx[1]) / det];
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
/// over `uy_range` x `r_range`, deduplicated (closer than 1e-6 of the ranges),
/// sorted by r, each with residual below `tol`.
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
            let duplicate =
                found.iter().any(|e| ((e.uy - x[0]) / span[0]).abs() < 1e-6 && ((e.r - x[1]) / span[1]).abs() < 1e-6);
            if duplicate {
                continue;
            }
            let (Some(fx), Some(j)) = (f(x), jacobian(f, x)) else { continue };
            let eig = eigenvalues(j);
            found.push(Equilibrium {
                uy: x[0],
                r: x[1],
                residual: norm(fx),
                eigenvalues: eig,
                kind: EquilibriumType::classify(eig),
            });
        }
    }
    found.sort_by(|a, b| a.r.total_cmp(&b.r));
    found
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
    /// The equilibria found, sorted by r.
    pub equilibria: Vec<Equilibrium>,
}

impl EquilibriumStudy {
    /// Finds the equilibria of `vehicle` in `simulation` at the fixed front
    /// steer `delta` (rad): Newton from a 21 x 21 grid over |Uy| <= 0.6 Ux,
    /// |r| <= max(2 mu_peak g / Ux, 1) rad/s, residual below 1e-10.
    pub fn new(vehicle: &Vehicle, simulation: &Simulation, delta: f64) -> Result<Self, ParamError> {
        crate::params::finite("delta", delta, "finite (rad)")?;
        let model = fixed_steer_model(vehicle, simulation, delta, Initial::default(), 1.0)?;
        let ux = model.simulation().speed.initial();
        let mu = vehicle.mu_peak.0.iter().fold(0.0f64, |m, &v| m.max(v));
        let window = (0.6 * ux, (2.0 * mu * simulation.g / ux).max(1.0));
        let mut study = EquilibriumStudy { model, speed: ux, delta, window, equilibria: Vec::new() };
        let f = |x: [f64; 2]| study.field(x);
        let found = find_equilibria(&f, (-window.0, window.0), (-window.1, window.1), 21, 1e-10);
        study.equilibria = found;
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
mod tests {
    use super::*;

    #[test]
    fn classification_follows_the_eigenvalue_signs() {
        let c = Complex::new;
        assert_eq!(EquilibriumType::classify([c(-2.0, 0.0), c(-1.0, 0.0)]), EquilibriumType::StableNode);
        assert_eq!(EquilibriumType::classify([c(1.0, 0.0), c(2.0, 0.0)]), EquilibriumType::UnstableNode);
        assert_eq!(EquilibriumType::classify([c(-1.0, 0.0), c(2.0, 0.0)]), EquilibriumType::Saddle);
        assert_eq!(EquilibriumType::classify([c(-1.0, -3.0), c(-1.0, 3.0)]), EquilibriumType::StableFocus);
        assert_eq!(EquilibriumType::classify([c(1.0, -3.0), c(1.0, 3.0)]), EquilibriumType::UnstableFocus);
    }

    #[test]
    fn finds_every_root_of_a_known_system() {
        // x' = y, y' = x - x^3 - y: a saddle at 0, stable foci at +-1.
        let f = |x: [f64; 2]| Some([x[1], x[0] - x[0].powi(3) - x[1]]);
        let eq = find_equilibria(&f, (-2.0, 2.0), (-2.0, 2.0), 9, 1e-12);
        let mut xs: Vec<f64> = eq.iter().map(|e| e.uy).collect();
        xs.sort_by(f64::total_cmp);
        assert_eq!(xs.len(), 3, "{eq:?}");
        for (x, want) in xs.iter().zip([-1.0, 0.0, 1.0]) {
            assert!((x - want).abs() < 1e-9);
        }
        for e in &eq {
            assert!(e.residual < 1e-12);
            let want = if e.uy.abs() < 0.5 { EquilibriumType::Saddle } else { EquilibriumType::StableFocus };
            assert_eq!(e.kind, want);
        }
    }
}
