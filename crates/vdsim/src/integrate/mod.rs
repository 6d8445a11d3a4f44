//! Integrators: advance the state of a [`Model`] by one step. One file per
//! method.

mod euler;

pub use euler::Euler;

use crate::model::{Fault, Model};

/// `simulation.integrator`: the integration method.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum IntegratorKind {
    /// `"euler"`: forward Euler, x(k+1) = x(k) + dt dx/dt(k). The default.
    Euler,
}

impl IntegratorKind {
    /// Accepted names for `simulation.integrator`, with the method each selects.
    pub const CHOICES: [(&'static str, IntegratorKind); 1] = [("euler", IntegratorKind::Euler)];

    /// The method named `name` (case-insensitive), if there is one.
    pub fn from_name(name: &str) -> Option<Self> {
        crate::quantity::by_name(&Self::CHOICES, name)
    }

    /// The method's canonical name.
    pub fn name(self) -> &'static str {
        match self {
            IntegratorKind::Euler => "euler",
        }
    }
}

/// A one-step method for dx/dt = f(t, x).
pub trait Integrator {
    /// Advances `x` in place from `t` to `t + h` (s). On entry `dxdt` holds
    /// f(t, x), already evaluated when the point at `t` was recorded; methods
    /// with more stages evaluate `model` again. Returns the fault of a stage
    /// evaluation that went non-finite.
    fn step<M: Model>(&mut self, model: &M, t: f64, h: f64, x: &mut [f64], dxdt: &[f64]) -> Result<(), Fault>;
}
