//! Linear stability of a run: the model linearised about a state (a
//! finite-difference Jacobian), its eigenvalues, and the largest step a
//! fixed-step method can take on them.
//!
//! One step of a method on x' = lambda x multiplies x by R(h lambda), the
//! method's stability function ([`IntegratorKind::stability_function`]); the
//! step h is stable for every decaying mode (Re lambda < 0) where
//! |R(h lambda)| <= 1. Modes with Re lambda >= 0 grow (or oscillate) in the
//! model itself: no step size is at fault there, so they do not limit h.

use crate::complex::Complex;
use crate::integrate::IntegratorKind;
use crate::model::{Fault, Model};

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

/// The guard's margin: a run fails where dt exceeds this fraction of the
/// largest stable step. The checks see the eigenvalues at a few points of the
/// run only, and between them the largest stable step may be smaller; and a
/// step at the very edge of the region barely damps the mode (a method's
/// error there is many times what its order predicts).
pub const MARGIN: f64 = 0.9;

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
