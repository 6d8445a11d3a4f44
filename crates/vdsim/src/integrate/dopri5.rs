//! The adaptive Dormand-Prince 5(4) method with PI step-size control and
//! continuous (dense) output, after Hairer, Norsett and Wanner's DOPRI5 (the
//! method of MATLAB's ode45).

use super::{AdaptiveIntegrator, StepCounts, end_of_step};
use crate::model::{Fault, Frozen, Model};

/// Error tolerances and step limits of [`Dopri5`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tolerances {
    /// Relative tolerance. Default 1e-6.
    pub rtol: f64,
    /// Absolute tolerance, in the states' units. Default 1e-9.
    pub atol: f64,
    /// Largest step, s. Default: no limit but the run's length.
    pub h_max: Option<f64>,
    /// First step, s. Default: chosen from the derivatives (Hairer's rule).
    pub h_init: Option<f64>,
    /// Whether a run stops when Hairer's stiffness test finds the step held
    /// by stability, not accuracy ([`Dopri5::stiffness`]). Default true.
    pub stop_when_stiff: bool,
}

impl Default for Tolerances {
    fn default() -> Self {
        Tolerances { rtol: 1e-6, atol: 1e-9, h_max: None, h_init: None, stop_when_stiff: true }
    }
}

// Butcher tableau (Dormand and Prince 1980).
const C2: f64 = 1.0 / 5.0;
const C3: f64 = 3.0 / 10.0;
const C4: f64 = 4.0 / 5.0;
const C5: f64 = 8.0 / 9.0;
const A21: f64 = 1.0 / 5.0;
const A31: f64 = 3.0 / 40.0;
const A32: f64 = 9.0 / 40.0;
const A41: f64 = 44.0 / 45.0;
const A42: f64 = -56.0 / 15.0;
const A43: f64 = 32.0 / 9.0;
const A51: f64 = 19372.0 / 6561.0;
const A52: f64 = -25360.0 / 2187.0;
const A53: f64 = 64448.0 / 6561.0;
const A54: f64 = -212.0 / 729.0;
const A61: f64 = 9017.0 / 3168.0;
const A62: f64 = -355.0 / 33.0;
const A63: f64 = 46732.0 / 5247.0;
const A64: f64 = 49.0 / 176.0;
const A65: f64 = -5103.0 / 18656.0;
const A71: f64 = 35.0 / 384.0;
const A73: f64 = 500.0 / 1113.0;
const A74: f64 = 125.0 / 192.0;
const A75: f64 = -2187.0 / 6784.0;
const A76: f64 = 11.0 / 84.0;
// Error estimate: fifth- minus fourth-order weights.
const E1: f64 = 71.0 / 57600.0;
const E3: f64 = -71.0 / 16695.0;
const E4: f64 = 71.0 / 1920.0;
const E5: f64 = -17253.0 / 339200.0;
const E6: f64 = 22.0 / 525.0;
const E7: f64 = -1.0 / 40.0;
// Dense output (Hairer's contd5).
const D1: f64 = -12715105075.0 / 11282082432.0;
const D3: f64 = 87487479700.0 / 32700410799.0;
const D4: f64 = -10690763975.0 / 1880347072.0;
const D5: f64 = 701980252875.0 / 199316789632.0;
const D6: f64 = -1453857185.0 / 822651844.0;
const D7: f64 = 69997945.0 / 29380423.0;
// Step-size control (Hairer's defaults).
const SAFETY: f64 = 0.9;
const BETA: f64 = 0.04;
const EXPO1: f64 = 0.2 - BETA * 0.75;
const FAC_MIN: f64 = 0.2; // the step shrinks at most 5x
const FAC_MAX: f64 = 10.0; // and grows at most 10x
// Stiffness detection (Hairer's DOPRI5, section IV.2 of Hairer and Wanner,
// Solving ODEs II): h |lambda| estimated on the accepted step by
// ||k7 - k6|| / ||x_new - x_stage6||; above 3.25 (near where the stability
// region meets the negative real axis, -3.31) the step is held by stability.
// Tested every NSTIFF accepted steps, and on every step once one was stiff;
// 15 stiff ones before 6 in a row that are not make the problem stiff.
const STIFF_H_LAMBDA: f64 = 3.25;
const NSTIFF: u64 = 1000;
const STIFF_STEPS: u32 = 15;
const NONSTIFF_RESET: u32 = 6;

/// The stability function of the fifth-order solution of Dormand-Prince:
/// R(z) = 1 + z + z^2/2 + z^3/6 + z^4/24 + z^5/120 + z^6/600 (one step of
/// x' = lambda x multiplies x by R(h lambda)).
pub fn stability_function(z: super::Complex) -> super::Complex {
    let mut sum = super::Complex::ONE;
    let mut power = super::Complex::ONE;
    for c in [1.0, 0.5, 1.0 / 6.0, 1.0 / 24.0, 1.0 / 120.0, 1.0 / 600.0] {
        power = power * z;
        sum = sum + power.scale(c);
    }
    sum
}

/// Dormand-Prince 5(4): seven stages (the last one reused as the first of the
/// next step), an embedded fourth-order error estimate, a PI controller
/// h_new = h * 0.9 * err^-(0.2 - 0.75 beta) * err_prev^beta (beta = 0.04), and
/// a fourth-order interpolant over each accepted step.
#[derive(Clone, Debug)]
pub struct Dopri5 {
    /// Tolerances and step limits.
    pub tol: Tolerances,
    k: [Vec<f64>; 7],
    xs: Vec<f64>,
    x_new: Vec<f64>,
    dense: [Vec<f64>; 5],
    err_prev: f64,
    rejected_last: bool,
    /// Accepted steps, and the stiffness test's counts (stiff steps, and
    /// non-stiff ones in a row since the last stiff one).
    accepted: u64,
    stiff_steps: u32,
    nonstiff_run: u32,
    /// h |lambda| of the last test, once the problem tested stiff.
    stiff: Option<f64>,
}

impl Dopri5 {
    /// Work space for `n` states.
    pub fn new(n: usize, tol: Tolerances) -> Self {
        let v = || vec![0.0; n];
        Dopri5 {
            tol,
            k: [v(), v(), v(), v(), v(), v(), v()],
            xs: v(),
            x_new: v(),
            dense: [v(), v(), v(), v(), v()],
            err_prev: 1e-4,
            rejected_last: false,
            accepted: 0,
            stiff_steps: 0,
            nonstiff_run: 0,
            stiff: None,
        }
    }

    /// The state at the end of the last attempted step.
    pub fn x_new(&self) -> &[f64] {
        &self.x_new
    }

    fn scale(&self, a: f64, b: f64) -> f64 {
        self.tol.atol + self.tol.rtol * a.abs().max(b.abs())
    }

    /// One stiffness test on the step of size `h` just accepted (x_new,
    /// k7 and the sixth stage's state still in place).
    fn test_stiffness(&mut self, h: f64) {
        let (mut num, mut den) = (0.0, 0.0);
        for i in 0..self.x_new.len() {
            num += (self.k[6][i] - self.k[5][i]).powi(2);
            den += (self.x_new[i] - self.xs[i]).powi(2);
        }
        if den <= 0.0 {
            return;
        }
        let h_lambda = h * (num / den).sqrt();
        if h_lambda > STIFF_H_LAMBDA {
            self.nonstiff_run = 0;
            self.stiff_steps += 1;
            if self.stiff_steps >= STIFF_STEPS {
                self.stiff = Some(h_lambda);
            }
        } else {
            self.nonstiff_run += 1;
            if self.nonstiff_run >= NONSTIFF_RESET {
                self.stiff_steps = 0;
            }
        }
    }

    fn norm(&self, v: &[f64], x: &[f64]) -> f64 {
        let n = v.len().max(1) as f64;
        (v.iter().zip(x).map(|(vi, xi)| (vi / self.scale(*xi, *xi)).powi(2)).sum::<f64>() / n).sqrt()
    }
}

impl AdaptiveIntegrator for Dopri5 {
    /// f(t, x) at the start of the next step, k1. Set by the caller after an
    /// evaluation at the step's start (the first point, or a breakpoint).
    fn k1_mut(&mut self) -> &mut [f64] {
        &mut self.k[0]
    }

    fn h_max(&self) -> Option<f64> {
        self.tol.h_max
    }

    fn settings(&self) -> String {
        format!(
            "simulation.rtol = {}, simulation.atol = {}",
            crate::display::short(self.tol.rtol),
            crate::display::short(self.tol.atol)
        )
    }

    /// A first step size (Hairer's `hinit`): from the sizes of x, f(t, x) and
    /// an estimate of the second derivative, at most `limit`.
    fn initial_step<M: Model>(
        &mut self,
        f: &Frozen<'_, M>,
        t: f64,
        x: &[f64],
        limit: f64,
        counts: &mut StepCounts,
    ) -> Result<f64, Fault> {
        if let Some(h) = self.tol.h_init {
            return Ok(h.min(limit));
        }
        let d0 = self.norm(x, x);
        let d1 = self.norm(&self.k[0], x);
        let h0 = if d0 < 1e-10 || d1 < 1e-10 { 1e-6 } else { 0.01 * d0 / d1 };
        let h0 = h0.min(limit);
        for i in 0..x.len() {
            self.xs[i] = x[i] + h0 * self.k[0][i];
        }
        let (k0, rest) = self.k.split_at_mut(1);
        f.derivatives(t + h0, &self.xs, &mut rest[0])?;
        counts.evaluations += 1;
        let diff: Vec<f64> = rest[0].iter().zip(&k0[0]).map(|(a, b)| a - b).collect();
        let d2 = self.norm(&diff, x) / h0;
        let h1 = if d1.max(d2) <= 1e-15 { (h0 * 1e-3).max(1e-6) } else { (0.01 / d1.max(d2)).powf(0.2) };
        Ok((100.0 * h0).min(h1).min(limit))
    }

    /// Attempts the step `[t, t + h]` from `x` (k1 already set). Returns the
    /// scaled error norm (accept when <= 1) and the signals of the last stage,
    /// the evaluation at the new state; the new state is [`Dopri5::x_new`] and
    /// k7 = f(t + h, x_new).
    fn attempt<M: Model>(
        &mut self,
        f: &Frozen<'_, M>,
        t: f64,
        h: f64,
        x: &[f64],
        counts: &mut StepCounts,
    ) -> Result<(f64, M::Signals), Fault> {
        let n = x.len();
        let stage = |s: &mut Self, coeffs: &[f64], c: f64, into: usize| -> Result<(), Fault> {
            for i in 0..n {
                let mut acc = 0.0;
                for (j, a) in coeffs.iter().enumerate() {
                    acc += a * s.k[j][i];
                }
                s.xs[i] = x[i] + h * acc;
            }
            let (head, tail) = s.k.split_at_mut(into);
            let _ = head;
            f.derivatives(c, &s.xs, &mut tail[0])
        };
        stage(self, &[A21], t + C2 * h, 1)?;
        stage(self, &[A31, A32], t + C3 * h, 2)?;
        stage(self, &[A41, A42, A43], t + C4 * h, 3)?;
        stage(self, &[A51, A52, A53, A54], t + C5 * h, 4)?;
        stage(self, &[A61, A62, A63, A64, A65], end_of_step(t, h), 5)?;
        for i in 0..n {
            let k = &self.k;
            self.x_new[i] = x[i] + h * (A71 * k[0][i] + A73 * k[2][i] + A74 * k[3][i] + A75 * k[4][i] + A76 * k[5][i]);
        }
        let last = {
            let (head, tail) = self.k.split_at_mut(6);
            let _ = head;
            f.eval(end_of_step(t, h), &self.x_new, &mut tail[0])?
        };
        counts.evaluations += 6;
        let mut sum = 0.0;
        for i in 0..n {
            let k = &self.k;
            let e = h * (E1 * k[0][i] + E3 * k[2][i] + E4 * k[3][i] + E5 * k[4][i] + E6 * k[5][i] + E7 * k[6][i]);
            sum += (e / self.scale(x[i], self.x_new[i])).powi(2);
        }
        Ok(((sum / n.max(1) as f64).sqrt(), last))
    }

    /// The PI controller's next step after an attempt of size `h` with error
    /// `err`: on acceptance (err <= 1) it may grow, after a rejection it only
    /// shrinks.
    fn next_step(&mut self, h: f64, err: f64) -> f64 {
        let err = err.max(1e-10);
        let fac11 = err.powf(EXPO1);
        if err <= 1.0 {
            let fac = (fac11 / self.err_prev.powf(BETA) / SAFETY).clamp(1.0 / FAC_MAX, 1.0 / FAC_MIN);
            self.err_prev = err.max(1e-4);
            let grow = if self.rejected_last { 1.0f64.min(1.0 / fac) } else { 1.0 / fac };
            self.rejected_last = false;
            h * grow
        } else {
            self.rejected_last = true;
            h / (fac11 / SAFETY).min(1.0 / FAC_MIN)
        }
    }

    /// After an accepted step `[t, t + h]` from `x`: the stiffness test
    /// (see [`Dopri5::stiffness`]), the interpolant; moves x_new into `x` and
    /// k7 into k1 (first same as last).
    fn accept(&mut self, h: f64, x: &mut [f64]) {
        self.accepted += 1;
        if self.accepted % NSTIFF == 0 || self.stiff_steps > 0 {
            self.test_stiffness(h);
        }
        for i in 0..x.len() {
            let k = &self.k;
            let dx = self.x_new[i] - x[i];
            let bspl = h * k[0][i] - dx;
            self.dense[0][i] = x[i];
            self.dense[1][i] = dx;
            self.dense[2][i] = bspl;
            self.dense[3][i] = dx - h * k[6][i] - bspl;
            self.dense[4][i] =
                h * (D1 * k[0][i] + D3 * k[2][i] + D4 * k[3][i] + D5 * k[4][i] + D6 * k[5][i] + D7 * k[6][i]);
        }
        x.copy_from_slice(&self.x_new);
        let (first, rest) = self.k.split_at_mut(1);
        first[0].copy_from_slice(&rest[5]);
    }

    /// h |lambda| once Hairer's test has found the problem stiff (and
    /// [`Tolerances::stop_when_stiff`]): the dominant eigenvalue times the
    /// step, estimated as h ||k7 - k6|| / ||x_new - x_6|| (k6 and k7 are f
    /// at the same time t + h, at the sixth stage's state x_6 and at the new
    /// state), above 3.25 on 15 tested steps with no 6 in a row below it.
    fn stiffness(&self) -> Option<f64> {
        if self.tol.stop_when_stiff { self.stiff } else { None }
    }

    fn stability_function(&self) -> Option<fn(super::Complex) -> super::Complex> {
        Some(stability_function)
    }

    /// The state at fraction `theta` (0..=1) of the last accepted step, from
    /// the fourth-order interpolant, into `out`.
    fn interpolate(&self, theta: f64, out: &mut [f64]) {
        let t1 = 1.0 - theta;
        let d = &self.dense;
        for (i, o) in out.iter_mut().enumerate() {
            *o = d[0][i] + theta * (d[1][i] + t1 * (d[2][i] + theta * (d[3][i] + t1 * d[4][i])));
        }
    }
}
