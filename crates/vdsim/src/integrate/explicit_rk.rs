//! The fixed-step methods as data: each an explicit Runge-Kutta method's
//! Butcher tableau, all driven by one stepper ([`ExplicitRungeKutta`]), as
//! diffsol keeps its methods.
//!
//! A tableau (c, A, b) of s stages advances dx/dt = f(t, x) by
//!
//! ```text
//! k_i = f(t + c_i h, x + h sum_{j<i} a_ij k_j),   i = 1..s
//! x(k+1) = x + h sum_i b_i k_i
//! ```
//!
//! and its stability function, one step of x' = lambda x, is the polynomial
//! R(z) = 1 + sum_{j=1..s} z^j b^T A^(j-1) 1 (z = h lambda), computed from
//! the tableau itself ([`Tableau::stability`]).

use super::{Complex, Integrator, StepCounts, end_of_step};
use crate::model::{Fault, Frozen, Model};

/// An explicit Runge-Kutta method: its Butcher tableau, b written as
/// `weights / denominator` so that the update is the textbook's own
/// arithmetic (RK4's h/6 (k1 + 2 k2 + 2 k3 + k4)).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tableau {
    /// `simulation.integrator`'s name for it.
    pub name: &'static str,
    /// The order of accuracy: the global error ~ h^order.
    pub order: u32,
    /// The stages' times, as fractions of the step.
    pub c: &'static [f64],
    /// The strictly lower triangle of A: row i holds a_i1 .. a_i(i-1) (row 0
    /// is empty).
    pub a: &'static [&'static [f64]],
    /// b times `denominator`.
    pub weights: &'static [f64],
    /// The common denominator of b.
    pub denominator: f64,
}

/// Forward Euler: x(k+1) = x(k) + h f(t_k, x(k)). First order: halving the
/// step halves the error. Stable for an eigenvalue lambda where
/// |1 + h lambda| <= 1. One evaluation per step, the one recorded.
pub const EULER: Tableau = Tableau { name: "euler", order: 1, c: &[0.0], a: &[&[]], weights: &[1.0], denominator: 1.0 };

/// Heun's method (the explicit trapezoid rule), second order:
/// k1 = f(t, x), k2 = f(t + h, x + h k1), x(k+1) = x + h (k1 + k2)/2.
/// Stable where |1 + z + z^2/2| <= 1, z = h lambda.
pub const HEUN: Tableau =
    Tableau { name: "heun", order: 2, c: &[0.0, 1.0], a: &[&[], &[1.0]], weights: &[1.0, 1.0], denominator: 2.0 };

/// The classical fourth-order Runge-Kutta method:
/// k1 = f(t, x), k2 = f(t + h/2, x + h k1/2), k3 = f(t + h/2, x + h k2/2),
/// k4 = f(t + h, x + h k3), x(k+1) = x + h (k1 + 2 k2 + 2 k3 + k4)/6.
/// Stable where |1 + z + z^2/2 + z^3/6 + z^4/24| <= 1, z = h lambda.
pub const RK4: Tableau = Tableau {
    name: "rk4",
    order: 4,
    c: &[0.0, 0.5, 0.5, 1.0],
    a: &[&[], &[0.5], &[0.0, 0.5], &[0.0, 0.0, 1.0]],
    weights: &[1.0, 2.0, 2.0, 1.0],
    denominator: 6.0,
};

impl Tableau {
    /// The number of stages s.
    pub fn stages(&self) -> usize {
        self.c.len()
    }

    /// b_i.
    pub fn b(&self, i: usize) -> f64 {
        self.weights[i] / self.denominator
    }

    /// a_ij (0 on and above the diagonal).
    pub fn a(&self, i: usize, j: usize) -> f64 {
        self.a[i].get(j).copied().unwrap_or(0.0)
    }

    /// The stability function R(z) = 1 + sum_{j=1..s} z^j b^T A^(j-1) 1.
    pub fn stability(&self, z: Complex) -> Complex {
        let s = self.stages();
        // v = A^(j-1) 1, starting from the ones.
        let mut v = [1.0; MAX_STAGES];
        let (mut r, mut power) = (Complex::ONE, Complex::ONE);
        for _ in 0..s {
            power = power * z;
            let coefficient: f64 = (0..s).map(|i| self.b(i) * v[i]).sum();
            r = r + power.scale(coefficient);
            let mut next = [0.0; MAX_STAGES];
            for (i, n) in next.iter_mut().enumerate().take(s) {
                *n = (0..s).map(|j| self.a(i, j) * v[j]).sum();
            }
            v = next;
        }
        r
    }
}

/// The most stages a [`Tableau`] may have.
pub const MAX_STAGES: usize = 7;

/// A method given by its tableau, as a type: the stepper is compiled for
/// each (its tableau's numbers constants, its loops of known length), as
/// fast as the hand-written steps it replaced (measured: the integrators
/// bench's euler, heun and rk4 3 to 7% slower with the tableau read at run
/// time).
pub trait RungeKuttaMethod {
    /// Its tableau.
    const TABLEAU: Tableau;
}

/// Forward Euler ([`EULER`]).
#[derive(Clone, Copy, Debug, Default)]
pub struct Euler;
/// Heun's method ([`HEUN`]).
#[derive(Clone, Copy, Debug, Default)]
pub struct Heun;
/// The classical Runge-Kutta method ([`RK4`]).
#[derive(Clone, Copy, Debug, Default)]
pub struct Rk4;

impl RungeKuttaMethod for Euler {
    const TABLEAU: Tableau = EULER;
}
impl RungeKuttaMethod for Heun {
    const TABLEAU: Tableau = HEUN;
}
impl RungeKuttaMethod for Rk4 {
    const TABLEAU: Tableau = RK4;
}

/// One stepper for every [`Tableau`] (method `T`): its work space allocated
/// once, for `n` states.
#[derive(Clone, Debug)]
pub struct ExplicitRungeKutta<T> {
    /// The stage's state x + h sum a_ij k_j.
    xs: Vec<f64>,
    /// k_2 .. k_s (k_1 is the caller's dxdt).
    k: Vec<Vec<f64>>,
    method: std::marker::PhantomData<T>,
}

impl<T: RungeKuttaMethod> ExplicitRungeKutta<T> {
    /// The method `T`, with work space for `n` states.
    pub fn new(n: usize) -> Self {
        let stages = T::TABLEAU.stages();
        assert!((1..=MAX_STAGES).contains(&stages), "a tableau of 1 to {MAX_STAGES} stages");
        ExplicitRungeKutta { xs: vec![0.0; n], k: vec![vec![0.0; n]; stages - 1], method: std::marker::PhantomData }
    }

    /// Its tableau.
    pub fn tableau(&self) -> &'static Tableau {
        &T::TABLEAU
    }
}

impl<T: RungeKuttaMethod> Integrator for ExplicitRungeKutta<T> {
    /// The stages k_2 .. k_s, then the update. Each sum runs over the
    /// tableau's nonzero coefficients only (a zero one is no term: 0 * inf
    /// would be NaN where a stage was inf), from its first term (a sum from
    /// 0 would turn a -0 increment into +0); the tableau being a constant,
    /// the compiler unrolls the stages and drops the zeros.
    #[inline]
    fn step<M: Model>(
        &mut self,
        f: &Frozen<'_, M>,
        t: f64,
        h: f64,
        x: &mut [f64],
        k1: &[f64],
        counts: &mut StepCounts,
    ) -> Result<(), Fault> {
        let tab = &T::TABLEAU;
        let n = x.len();
        for i in 1..tab.stages() {
            let (done, rest) = self.k.split_at_mut(i - 1);
            let stage = |j: usize| if j == 0 { k1 } else { &done[j - 1][..n] };
            let xs = &mut self.xs[..n];
            for (m, out) in xs.iter_mut().enumerate() {
                let mut acc: Option<f64> = None;
                for (j, &a) in tab.a[i].iter().enumerate() {
                    if a != 0.0 {
                        let term = a * stage(j)[m];
                        acc = Some(acc.map_or(term, |sum| sum + term));
                    }
                }
                *out = x[m] + h * acc.unwrap_or(0.0);
            }
            // A stage at the end of the step sees the inputs just before it.
            let ti = if tab.c[i] == 1.0 { end_of_step(t, h) } else { t + tab.c[i] * h };
            f.derivatives(ti, &self.xs, &mut rest[0])?;
            counts.evaluations += 1;
        }
        let scale = h / tab.denominator;
        let k = &self.k;
        for (m, xm) in x.iter_mut().enumerate() {
            let mut acc = tab.weights[0] * k1[m];
            for (j, &w) in tab.weights.iter().enumerate().skip(1) {
                acc += w * k[j - 1][m];
            }
            *xm += scale * acc;
        }
        Ok(())
    }
}
