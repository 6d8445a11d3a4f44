//! Integrators: advance the state of a [`Model`]. One file per method.
//!
//! Fixed-step methods are data: explicit Runge-Kutta tableaux ([`EULER`],
//! [`HEUN`], [`RK4`]) driven by one stepper, [`ExplicitRungeKutta`], which
//! implements [`Integrator`] and is driven over the output grid by
//! [`crate::run::simulate`];
//! [`Dopri5`] chooses its own steps, implements [`AdaptiveIntegrator`] and is
//! driven by [`crate::run::simulate_adaptive`]. Every method ends a step exactly on each
//! breakpoint of the inputs ([`Model::breakpoints`]), and evaluates stages at
//! the end of a step just before it (the left limit), so a step steer is
//! resolved the same whatever the step.

// The stage formulas index several state-sized arrays at once; index loops
// read like the equations.
#![allow(clippy::needless_range_loop)]

pub use crate::complex::Complex;

mod dopri5;
mod explicit_rk;

pub use dopri5::{Dopri5, Tolerances, stability_function as dopri5_stability_function};
pub use explicit_rk::{EULER, Euler, ExplicitRungeKutta, HEUN, Heun, MAX_STAGES, RK4, Rk4, RungeKuttaMethod, Tableau};

use crate::model::{Fault, Frozen, Model};

/// `simulation.integrator`: the integration method.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum IntegratorKind {
    /// `"euler"`: forward Euler, first order. The default.
    Euler,
    /// `"heun"`: Heun's method (explicit trapezoid), second order.
    Heun,
    /// `"rk4"`: the classical Runge-Kutta method, fourth order.
    Rk4,
    /// `"dopri5"`: adaptive Dormand-Prince 5(4) with PI step control and dense
    /// output, as MATLAB's ode45.
    Dopri5,
}

impl IntegratorKind {
    /// Accepted names for `simulation.integrator`, with the method each selects.
    pub const CHOICES: [(&'static str, IntegratorKind); 4] = [
        ("euler", IntegratorKind::Euler),
        ("heun", IntegratorKind::Heun),
        ("rk4", IntegratorKind::Rk4),
        ("dopri5", IntegratorKind::Dopri5),
    ];

    /// Every method, each once: what the conformance tests run over.
    pub const ALL: [IntegratorKind; 4] =
        [IntegratorKind::Euler, IntegratorKind::Heun, IntegratorKind::Rk4, IntegratorKind::Dopri5];

    /// The method named `name` (case-insensitive), if there is one.
    pub fn from_name(name: &str) -> Option<Self> {
        crate::quantity::by_name(&Self::CHOICES, name)
    }

    /// The method's canonical name.
    pub fn name(self) -> &'static str {
        match self.tableau() {
            Some(tableau) => tableau.name,
            None => "dopri5",
        }
    }

    /// The Butcher tableau of a fixed-step method (None for the adaptive
    /// one, which has its own stepper).
    pub fn tableau(self) -> Option<&'static Tableau> {
        match self {
            IntegratorKind::Euler => Some(&EULER),
            IntegratorKind::Heun => Some(&HEUN),
            IntegratorKind::Rk4 => Some(&RK4),
            IntegratorKind::Dopri5 => None,
        }
    }

    /// The method's order of accuracy (global error ~ h^order).
    pub fn order(self) -> u32 {
        self.tableau().map_or(5, |t| t.order)
    }

    /// The stability function R(z) of a fixed-step method, from its tableau
    /// ([`Tableau::stability`]): one step of x' = lambda x multiplies x by
    /// R(h lambda); the step is stable where |R| <= 1. None for the adaptive
    /// method, whose error control keeps it stable.
    pub fn stability_function(self) -> Option<fn(Complex) -> Complex> {
        match self {
            IntegratorKind::Euler => Some(|z| EULER.stability(z)),
            IntegratorKind::Heun => Some(|z| HEUN.stability(z)),
            IntegratorKind::Rk4 => Some(|z| RK4.stability(z)),
            IntegratorKind::Dopri5 => None,
        }
    }
}

/// Counts of what an integration did.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct StepCounts {
    /// Accepted steps (for fixed-step methods, every step, breakpoint substeps
    /// included).
    pub accepted: usize,
    /// Rejected step attempts (adaptive method only).
    pub rejected: usize,
    /// Model evaluations by the method (stages), and those that located
    /// events.
    pub evaluations: usize,
    /// Events located (adaptive method only): mode switches such as a
    /// wheel's lock or release, where the method ended a step and restarted.
    pub events: usize,
}

/// A fixed-step one-step method for dx/dt = f(t, x).
pub trait Integrator {
    /// Advances `x` in place from `t` to `t + h` (s). On entry `dxdt` holds
    /// f(t, x), already evaluated when the point at `t` was; methods with more
    /// stages evaluate `model` again (stages at `t + h` just before it, the left
    /// limit) and count them in `counts`.
    fn step<M: Model>(
        &mut self,
        f: &Frozen<'_, M>,
        t: f64,
        h: f64,
        x: &mut [f64],
        dxdt: &[f64],
        counts: &mut StepCounts,
    ) -> Result<(), Fault>;
}

/// An adaptive one-step method with error control and dense output: the
/// driver loop [`crate::run::simulate_adaptive`] asks it for trial steps,
/// accepts or rejects them by their error, and reads states between accepted
/// steps from its interpolant. [`Dopri5`] implements it.
pub trait AdaptiveIntegrator {
    /// f(t, x) at the start of the next step, k1: set by the caller after an
    /// evaluation at the step's start (the first point, or a breakpoint).
    fn k1_mut(&mut self) -> &mut [f64];

    /// The largest step allowed, s, if any.
    fn h_max(&self) -> Option<f64>;

    /// The error control's settings, for messages (`rtol = 1e-6, atol =
    /// 1e-9`). Default: empty.
    fn settings(&self) -> String {
        String::new()
    }

    /// A first step size from `x` and k1 (already set), at most `limit` (s).
    fn initial_step<M: Model>(
        &mut self,
        f: &Frozen<'_, M>,
        t: f64,
        x: &[f64],
        limit: f64,
        counts: &mut StepCounts,
    ) -> Result<f64, Fault>;

    /// Attempts the step `[t, t + h]` from `x`: returns the scaled error norm
    /// (accept when <= 1) and the signals of the evaluation at the new state.
    fn attempt<M: Model>(
        &mut self,
        f: &Frozen<'_, M>,
        t: f64,
        h: f64,
        x: &[f64],
        counts: &mut StepCounts,
    ) -> Result<(f64, M::Signals), Fault>;

    /// The next step size after an attempt of size `h` (s) with error `err`.
    fn next_step(&mut self, h: f64, err: f64) -> f64;

    /// After an accepted step of size `h` from `x`: prepares the interpolant
    /// and moves the new state into `x`.
    fn accept(&mut self, h: f64, x: &mut [f64]);

    /// The state at fraction `theta` (0..=1) of the last accepted step, into
    /// `out`.
    fn interpolate(&self, theta: f64, out: &mut [f64]);

    /// Some(h |lambda|) when the method finds its steps held by stability
    /// rather than accuracy (the problem is stiff for it) and the run should
    /// stop. Default: never.
    fn stiffness(&self) -> Option<f64> {
        None
    }

    /// The method's stability function, if it has one, to say how long a
    /// step a mode allows. Default: none.
    fn stability_function(&self) -> Option<fn(Complex) -> Complex> {
        None
    }
}

/// The time of a stage at the end of a step `[t, t + h]`: just before `t + h`,
/// so that an input that jumps at `t + h` is seen with its value before the
/// jump (the next step starts after it).
#[inline]
pub(crate) fn end_of_step(t: f64, h: f64) -> f64 {
    (t + h).next_down()
}
