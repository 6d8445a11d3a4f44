//! Linear stability of a run: the model linearised about a state (a
//! finite-difference Jacobian), its eigenvalues, and the largest step a
//! fixed-step method can take on them.
//!
//! One step of a method on x' = lambda x multiplies x by R(h lambda), the
//! method's stability function ([`IntegratorKind::stability_function`]); the
//! step h is stable for every decaying mode (Re lambda < 0) where
//! |R(h lambda)| <= 1. Modes with Re lambda >= 0 grow (or oscillate) in the
//! model itself: no step size is at fault there, so they do not limit h.

use crate::integrate::{Complex, IntegratorKind};
use crate::model::{Fault, Model};
use crate::run::{RunStats, SimError};
use crate::{History, Simulator};

/// The model linearised at one point.
#[derive(Clone, Debug, PartialEq)]
pub struct Linearization {
    /// Time, s.
    pub t: f64,
    /// The state linearised about.
    pub x: Vec<f64>,
    /// `J[i][j]` = d(dx_i/dt)/dx_j by central differences.
    pub jacobian: Vec<Vec<f64>>,
    /// Eigenvalues of J, 1/s, sorted by real part (most negative first).
    pub eigenvalues: Vec<Complex>,
}

/// Linearises `model` at (`t`, `x`) with its discrete memory held at
/// `memory`: J by central differences with steps 1e-6 max(|x_j|, 1) (states
/// the model holds at a bound, such as locked wheels, left out), then its
/// eigenvalues.
pub fn linearize<M: Model>(model: &M, t: f64, x: &[f64], memory: &M::Memory) -> Result<Linearization, Fault> {
    let n = x.len();
    let mut jacobian = vec![vec![0.0; n]; n];
    let (mut xp, mut xm) = (x.to_vec(), x.to_vec());
    let (mut fp, mut fm) = (vec![0.0; n], vec![0.0; n]);
    for j in 0..n {
        let h = 1e-6 * x[j].abs().max(1.0);
        xp[j] = x[j] + h;
        xm[j] = x[j] - h;
        model.eval(t, &xp, memory, &mut fp)?;
        model.eval(t, &xm, memory, &mut fm)?;
        for i in 0..n {
            jacobian[i][j] = (fp[i] - fm[i]) / (2.0 * h);
        }
        xp[j] = x[j];
        xm[j] = x[j];
    }
    // A state held at a bound (a locked wheel) is a constraint: its row and
    // column drop out (the derivative across the bound is a jump, not a rate).
    for j in model.held_states(x) {
        for row in jacobian.iter_mut() {
            row[j] = 0.0;
        }
        jacobian[j].fill(0.0);
    }
    let matrix = nalgebra::DMatrix::from_fn(n, n, |i, j| jacobian[i][j]);
    let eigenvalues = eigenvalues(matrix).ok_or_else(|| Fault {
        block: crate::model::Block::Integrate,
        quantity: "the Jacobian's eigenvalues (non-finite entries, or no convergence)".into(),
        wheel: None,
        value: f64::NAN,
        limit: None,
    })?;
    Ok(Linearization { t, x: x.to_vec(), jacobian, eigenvalues })
}

/// The most QR iterations the eigenvalue computation may take.
pub const MAX_EIGEN_ITERATIONS: usize = 10_000;

/// The eigenvalues of the square `matrix`, sorted by real part (most negative
/// first), by the real Schur decomposition with at most
/// [`MAX_EIGEN_ITERATIONS`] iterations; None if an entry is not finite or the
/// iteration does not converge (instead of iterating forever).
pub fn eigenvalues(matrix: nalgebra::DMatrix<f64>) -> Option<Vec<Complex>> {
    if !matrix.iter().all(|v| v.is_finite()) {
        return None;
    }
    let schur = nalgebra::linalg::Schur::try_new(matrix, f64::EPSILON, MAX_EIGEN_ITERATIONS)?;
    let mut values: Vec<Complex> = schur.complex_eigenvalues().iter().map(|c| Complex::new(c.re, c.im)).collect();
    if !values.iter().all(|c| c.re.is_finite() && c.im.is_finite()) {
        return None;
    }
    values.sort_by(|a, b| a.re.total_cmp(&b.re).then(a.im.total_cmp(&b.im)));
    Some(values)
}

/// The largest step (s) for which `method` is stable on the decaying mode
/// `lambda` (Re < 0): the first h along the ray h lambda where |R| exceeds 1,
/// found by a scan and refined by bisection. None for modes that do not decay
/// and for the adaptive method.
pub fn max_stable_step(method: IntegratorKind, lambda: Complex) -> Option<f64> {
    max_stable_step_of(method.stability_function()?, lambda)
}

/// [`max_stable_step`] for the stability function `r` (|R| <= 1 stable).
pub fn max_stable_step_of(r: fn(Complex) -> Complex, lambda: Complex) -> Option<f64> {
    let modulus = lambda.abs();
    if modulus == 0.0 || lambda.re >= -1e-9 * modulus {
        return None;
    }
    let unstable = |h: f64| r(lambda.scale(h)).abs() > 1.0 + 1e-12;
    // Every method here is unstable beyond |h lambda| = 4 on a decaying ray.
    let (mut lo, steps) = (0.0, 4000);
    let mut hi = None;
    for i in 1..=steps {
        let h = 4.0 / modulus * i as f64 / steps as f64;
        if unstable(h) {
            hi = Some(h);
            break;
        }
        lo = h;
    }
    let mut hi = hi?;
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if unstable(mid) {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    Some(lo)
}

/// The decaying mode that allows the shortest stable step of the method
/// with stability function `r`: its eigenvalue (1/s), that step (s), and
/// the states it moves most (those with at least a tenth of the largest
/// component of its eigenvector, in the states' units, largest first).
#[derive(Clone, Debug, PartialEq)]
pub struct FastestMode {
    /// The eigenvalue, 1/s.
    pub lambda: Complex,
    /// The longest step the method is stable on it, s.
    pub max_step: f64,
    /// The states it moves most, largest first.
    pub states: Vec<String>,
}

/// The [`FastestMode`] of `lin` for the stability function `r`, with the
/// model's state `names`; None if no mode decays.
pub fn fastest_mode(lin: &Linearization, r: fn(Complex) -> Complex, names: &[&str]) -> Option<FastestMode> {
    let (lambda, max_step) = lin
        .eigenvalues
        .iter()
        .filter_map(|&l| max_stable_step_of(r, l).map(|h| (l, h)))
        .min_by(|a, b| a.1.total_cmp(&b.1))?;
    let vector = eigenvector(&lin.jacobian, lambda);
    let largest = vector.iter().copied().fold(0.0, f64::max);
    let mut order: Vec<usize> = (0..vector.len()).filter(|&i| vector[i] >= 0.1 * largest && largest > 0.0).collect();
    order.sort_by(|&a, &b| vector[b].total_cmp(&vector[a]));
    let states = order.into_iter().filter_map(|i| names.get(i).map(|n| n.to_string())).collect();
    Some(FastestMode { lambda, max_step, states })
}

/// The moduli of the components of the eigenvector of `jacobian` for its
/// eigenvalue `lambda`, by three steps of inverse iteration on
/// (J - mu I) v = v_old with mu a hair off lambda (complex LU); empty if
/// the solve fails.
fn eigenvector(jacobian: &[Vec<f64>], lambda: Complex) -> Vec<f64> {
    use nalgebra::{Complex as C, DMatrix, DVector};
    let n = jacobian.len();
    let mu = C::new(lambda.re * (1.0 + 1e-9) + 1e-12, lambda.im * (1.0 + 1e-9));
    let shifted =
        DMatrix::from_fn(n, n, |i, j| C::new(jacobian[i][j], 0.0) - if i == j { mu } else { C::new(0.0, 0.0) });
    let lu = shifted.lu();
    let mut v = DVector::from_element(n, C::new(1.0, 0.0));
    for _ in 0..3 {
        match lu.solve(&v) {
            Some(next) => {
                let norm = next.norm();
                if !(norm.is_finite() && norm > 0.0) {
                    return Vec::new();
                }
                v = next.unscale(norm);
            }
            None => return Vec::new(),
        }
    }
    v.iter().map(|c| c.norm()).collect()
}

/// A step size checked against the eigenvalues at one point.
#[derive(Clone, Debug, PartialEq)]
pub struct StabilityCheck {
    /// Where the model was linearised.
    pub linearization: Linearization,
    /// The method.
    pub method: IntegratorKind,
    /// The step used, s.
    pub dt: f64,
    /// The largest stable step over the decaying modes, s (None if no mode
    /// limits it).
    pub max_stable_dt: Option<f64>,
    /// The eigenvalue that sets `max_stable_dt`.
    pub limiting: Option<Complex>,
}

impl StabilityCheck {
    /// Checks `dt` for `method` at `linearization`.
    pub fn new(linearization: Linearization, method: IntegratorKind, dt: f64) -> Self {
        let (mut max_stable_dt, mut limiting) = (None, None);
        for &lambda in &linearization.eigenvalues {
            if let Some(h) = max_stable_step(method, lambda) {
                if max_stable_dt.is_none_or(|m| h < m) {
                    max_stable_dt = Some(h);
                    limiting = Some(lambda);
                }
            }
        }
        StabilityCheck { linearization, method, dt, max_stable_dt, limiting }
    }

    /// Whether `dt` is within the stability region for every decaying mode.
    pub fn is_stable(&self) -> bool {
        self.max_stable_dt.is_none_or(|h| self.dt <= h)
    }

    /// Eigenvalues with a positive real part (beyond round-off, 1e-9 of the
    /// largest eigenvalue): modes the model itself amplifies.
    pub fn growing_modes(&self) -> Vec<Complex> {
        let scale = self.linearization.eigenvalues.iter().fold(0.0f64, |m, l| m.max(l.abs()));
        self.linearization.eigenvalues.iter().copied().filter(|l| l.re > 1e-9 * scale).collect()
    }
}

/// Stability checks along a finished run: at the initial state, then at a
/// quarter, half, three quarters and the end of `history` wherever the state
/// has moved far (any state by more than 20% of its range over the run) from
/// the last point checked. The model's memory at a point is what the point
/// itself leaves ([`Model::accept`] of its own evaluation). Points where
/// linearising fails are skipped.
pub fn checks_along_run<M: Model>(
    model: &M,
    history: &crate::History,
    method: IntegratorKind,
    dt: f64,
) -> Vec<StabilityCheck> {
    let names: Vec<&str> = model.states().iter().map(|q| q.name.as_str()).collect();
    let (Some(t), Some(columns)) =
        (history.column("t"), names.iter().map(|n| history.column(n)).collect::<Option<Vec<_>>>())
    else {
        return Vec::new();
    };
    if t.is_empty() {
        return Vec::new();
    }
    let state_at = |k: usize| columns.iter().map(|c| c[k]).collect::<Vec<f64>>();
    let range: Vec<f64> = columns
        .iter()
        .map(|c| {
            let (lo, hi) = c.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &v| (l.min(v), h.max(v)));
            (hi - lo).max(1e-12)
        })
        .collect();
    let linearize_at = |t: f64, x: &[f64]| {
        let mut memory = model.initial_memory();
        let mut dxdt = vec![0.0; x.len()];
        let signals = model.eval(t, x, &memory, &mut dxdt)?;
        model.accept(&signals, &mut memory);
        linearize(model, t, x, &memory)
    };
    let mut checks = Vec::new();
    let mut last = state_at(0);
    if let Ok(lin) = linearize(model, t[0], &last, &model.initial_memory()) {
        checks.push(StabilityCheck::new(lin, method, dt));
    }
    let n = t.len();
    for k in [n / 4, n / 2, 3 * n / 4, n - 1] {
        let x = state_at(k);
        let far = x.iter().zip(&last).zip(&range).any(|((a, b), r)| (a - b).abs() > 0.2 * r);
        if far && k > 0 {
            if let Ok(lin) = linearize_at(t[k], &x) {
                checks.push(StabilityCheck::new(lin, method, dt));
            }
            last = x;
        }
    }
    checks
}

/// The guard's margin: a run fails where dt exceeds this fraction of the
/// largest stable step. The checks see the eigenvalues at a few points of the
/// run only, and between them the largest stable step may be smaller; and a
/// step at the very edge of the region barely damps the mode (a method's
/// error there is many times what its order predicts).
pub const MARGIN: f64 = 0.9;

impl StabilityCheck {
    /// Whether `dt` is within [`MARGIN`] of the largest stable step for every
    /// decaying mode: what the guard requires.
    pub fn is_within_margin(&self) -> bool {
        self.max_stable_dt.is_none_or(|h| self.dt <= MARGIN * h)
    }

    /// The run's failure if the step is outside the guard's margin of the
    /// stability region here ([`SimError::Unstable`], with `stats`: what the
    /// run did).
    pub fn failure(&self, stats: RunStats) -> Option<SimError> {
        if self.is_within_margin() {
            return None;
        }
        Some(SimError::Unstable {
            t: self.linearization.t,
            dt: self.dt,
            method: self.method,
            max_stable_dt: self.max_stable_dt?,
            limiting: self.limiting?,
            stats,
        })
    }
}

/// The stability check of `sim` at its initial state, before a run (None for
/// the adaptive method, whose error control chooses stable steps, and where
/// the model cannot be linearised there).
pub fn check_before_run(sim: &Simulator) -> Option<StabilityCheck> {
    let s = sim.simulation();
    s.integrator.stability_function()?;
    let mut x = vec![0.0; sim.states().len()];
    sim.initial_state(&mut x);
    let lin = linearize(sim, s.t_start, &x, &sim.initial_memory()).ok()?;
    Some(StabilityCheck::new(lin, s.integrator, s.dt))
}

/// A run with its stability guard ([`run_checked`]).
#[derive(Clone, Debug)]
pub struct CheckedRun {
    /// What the run did.
    pub stats: RunStats,
    /// Why it failed, if it did: the model's fault, or a step outside the
    /// stability region.
    pub error: Option<SimError>,
    /// The checks made: at the initial state, then along the run (see
    /// [`checks_along_run`]); empty for the adaptive method.
    pub checks: Vec<StabilityCheck>,
}

/// Runs `sim` into `history` behind the stability guard. With a fixed-step
/// method, a step outside the stability region at the initial state (or
/// within the [`MARGIN`] of its edge) fails the run before it starts (nothing recorded), and one outside it at a later
/// check point fails the run after it (the history kept, the failure at that
/// point's time, unless the run had failed earlier for another reason). With
/// `allow_unstable` the checks are still made and returned, but fail nothing.
pub fn run_checked(sim: &Simulator, history: &mut History, allow_unstable: bool) -> CheckedRun {
    run_checked_into(sim, history, allow_unstable, |h| h)
}

/// [`run_checked`] into any sink; `states` gives the recorded states the
/// checks along the run look at (a history with `t` and the state columns,
/// every point or a sample of them; a sink that streams its rows keeps such a
/// sample).
pub fn run_checked_into<S: crate::Sink>(
    sim: &Simulator,
    sink: &mut S,
    allow_unstable: bool,
    states: impl Fn(&S) -> &History,
) -> CheckedRun {
    let initial = check_before_run(sim);
    if let Some(failure) = initial.as_ref().and_then(|c| c.failure(RunStats::default())) {
        if !allow_unstable {
            return CheckedRun {
                stats: RunStats::default(),
                error: Some(failure),
                checks: initial.into_iter().collect(),
            };
        }
    }
    let (stats, mut error) = match sim.run(sink) {
        Ok(stats) => (stats, None),
        Err(e) => (*e.stats(), Some(e)),
    };
    let s = sim.simulation();
    let checks = if s.integrator.stability_function().is_some() {
        checks_along_run(sim, states(sink), s.integrator, s.dt)
    } else {
        Vec::new()
    };
    if !allow_unstable {
        let failed_at = error.as_ref().map_or(f64::INFINITY, SimError::time);
        if let Some(unstable) =
            checks.iter().skip(1).filter(|c| c.linearization.t <= failed_at).find_map(|c| c.failure(stats))
        {
            error = Some(unstable);
        }
    }
    CheckedRun { stats, error, checks }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stability_limits_of_the_classical_methods_on_the_real_axis() {
        let lambda = Complex::new(-10.0, 0.0);
        let euler = max_stable_step(IntegratorKind::Euler, lambda).unwrap();
        let heun = max_stable_step(IntegratorKind::Heun, lambda).unwrap();
        let rk4 = max_stable_step(IntegratorKind::Rk4, lambda).unwrap();
        assert!((euler - 0.2).abs() < 1e-9, "{euler}"); // |1 + z| <= 1: z >= -2
        assert!((heun - 0.2).abs() < 1e-9, "{heun}"); // 1 + z + z^2/2: z >= -2
        assert!((rk4 - 0.2785293563).abs() < 1e-6, "{rk4}"); // z >= -2.7853
        assert_eq!(max_stable_step(IntegratorKind::Dopri5, lambda), None);
        assert_eq!(max_stable_step(IntegratorKind::Euler, Complex::new(1.0, 0.0)), None);
    }

    #[test]
    fn eigenvalues_refuse_non_finite_matrices_and_end_on_extreme_ones() {
        // Before: no iteration cap (vehicle.Izz = 1e-100 never finished).
        let m = |v: [f64; 4]| nalgebra::DMatrix::from_row_slice(2, 2, &v);
        assert_eq!(eigenvalues(m([1.0, f64::NAN, 0.0, 1.0])), None);
        assert_eq!(eigenvalues(m([f64::INFINITY, 0.0, 0.0, 1.0])), None);
        let e = eigenvalues(m([-3.0, 1.0, 0.0, -1.0])).unwrap();
        assert_eq!((e[0].re, e[1].re), (-3.0, -1.0));
        // Entries 200 orders of magnitude apart: an answer or None, promptly.
        let _ = eigenvalues(m([-1e104, 1e-100, 1e100, -1e-104]));
        let _ = eigenvalues(nalgebra::DMatrix::from_fn(
            8,
            8,
            |i, j| if i == j { -(10f64.powi(40 * i as i32)) } else { 1.0 },
        ));
    }

    #[test]
    fn oscillatory_modes_shrink_the_euler_limit() {
        // |1 + h(-a + i w)|^2 <= 1  <=>  h <= 2a / (a^2 + w^2).
        let (a, w) = (2.0, 5.0);
        let h = max_stable_step(IntegratorKind::Euler, Complex::new(-a, w)).unwrap();
        assert!((h - 2.0 * a / (a * a + w * w)).abs() < 1e-9, "{h}");
    }
}
