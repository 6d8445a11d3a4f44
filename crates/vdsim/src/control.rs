//! The driver's laws: what steers the wheels and what drives or brakes
//! them, one trait, [`Law`], for both blocks. The built-in modes
//! (`steer_mode` step, ramp, sine, data, sine_dwell, lanekeeping;
//! `torque_mode` none, constant, step, data, speed_control) implement it,
//! and so can a user's own law, in a crate of its own (see
//! `crates/vdsim/examples/custom_steering.rs`).
//!
//! A law sees the time, the vehicle state and the parameter structures
//! ([`ControlInput`]). It may have continuous states of its own (an
//! integral, a filter): it names them in [`Part::states`], the integrator
//! integrates them with the vehicle's, and each evaluation hands the law its
//! slice of the state vector and of the derivatives ([`Own`]). It may also
//! publish signals of its own (the error it reacts to), recorded as history
//! columns. The [`Layout`](crate::Layout) lists them all; the law never sees
//! an offset.

use crate::params::{Simulation, Vehicle};
use crate::part::Part;
use crate::path::PathCoords;
use crate::state::State;
use crate::tire::Tire;
use crate::wheel::PerWheel;
use std::sync::Arc;

/// What a controller sees at one evaluation.
#[derive(Clone, Copy)]
pub struct ControlInput<'a> {
    /// Time, s.
    pub t: f64,
    /// The vehicle state (body velocities, wheel spins, world pose).
    pub state: &'a State,
    /// The vehicle's coordinates along the path (s, e, dpsi, K), in a run
    /// with a path.
    pub path: Option<&'a PathCoords>,
    /// The tire model the `tireforces` block evaluates (for feedforward).
    pub tire: &'a dyn Tire,
    /// The `vehicle` structure.
    pub vehicle: &'a Vehicle,
    /// The `simulation` structure.
    pub simulation: &'a Simulation,
}

/// A controller's own part of one evaluation.
#[derive(Debug)]
pub struct Own<'a> {
    /// The controller's own states, in the order of its `states()`, in their
    /// units.
    pub x: &'a [f64],
    /// Where the controller writes the time derivative of each own state.
    pub dxdt: &'a mut [f64],
    /// Where the controller writes each own signal, in the order of its
    /// `signals()`.
    pub signals: &'a mut [f64],
}

/// A law of the driver: the `steering` block's steer angle of each wheel
/// (rad, positive to the left) or the `torques` block's torque on each wheel
/// (N m, positive driving, negative braking), whichever block it is given
/// to ([`Driver`](crate::Driver)'s `steer` and `torque`). What it declares
/// (its states, signals, breakpoints, needs, parameter checks) is its
/// [`Part`].
pub trait Law: Part {
    /// The law's output at `input`: a value per wheel; writes the
    /// derivatives of its own states and its own signals into `own`.
    fn output(&self, input: &ControlInput<'_>, own: Own<'_>) -> PerWheel<f64>;

    /// The same law mirrored (a steer delta -> -delta; torques with left and
    /// right swapped), for mirror tests; None if it has no mirror image.
    /// Default: None.
    fn mirrored(&self) -> Option<Arc<dyn Law>> {
        None
    }

    /// The law this one wraps (a steering actuator wraps the law it lags),
    /// so that asking for a law's type finds the wrapped one. Default: None.
    fn inner(&self) -> Option<&dyn Law> {
        None
    }
}
