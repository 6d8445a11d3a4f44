//! The driver's controllers as traits: what steers the wheels and what
//! drives or brakes them. The built-in modes (`steer_mode` step, ramp, sine,
//! data; `torque_mode` none, constant, step, data) implement them, and so can
//! a user's own law, in a crate of its own (see
//! `crates/vdsim/examples/custom_steering.rs`).
//!
//! A controller sees the time, the vehicle state and the parameter structures
//! ([`ControlInput`]). It may have continuous states of its own (an
//! integral, a filter): it names them in [`SteeringController::states`], the
//! integrator integrates them with the vehicle's, and each evaluation hands
//! the controller its slice of the state vector and of the derivatives
//! ([`Own`]). It may also publish signals of its own (the error it reacts
//! to), recorded as history columns. The [`Layout`](crate::Layout) lists them
//! all; the controller never sees an offset.

use crate::params::{ParamError, Simulation, Vehicle};
use crate::path::PathCoords;
use crate::quantity::Quantity;
use crate::state::State;
use crate::tire::Tire;
use crate::wheel::PerWheel;
use std::any::Any;
use std::fmt;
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

/// The `steering` block's law: the road-wheel steer angle of each wheel.
pub trait SteeringController: Any + Send + Sync + fmt::Debug {
    /// The law's name (`step`, `ramp`, ... for the built-in `steer_mode`s).
    fn name(&self) -> &str;

    /// Steer angle of each wheel, rad (positive to the left), at `input`;
    /// writes the derivatives of the own states and the own signals into
    /// `own`.
    fn steer(&self, input: &ControlInput<'_>, own: Own<'_>) -> PerWheel<f64>;

    /// Times (s) where the law jumps or kinks in time (a step's time, a
    /// table's knots): integrators end a step exactly there. Default: none.
    fn breakpoints(&self) -> Vec<f64> {
        Vec::new()
    }

    /// Names, units and meanings of the law's own continuous states. Default:
    /// none.
    fn states(&self) -> Vec<Quantity> {
        Vec::new()
    }

    /// Writes the own states' values at t = 0 into `x` (zeros on entry).
    /// Default: zeros.
    fn initial_state(&self, _x: &mut [f64]) {}

    /// Names, units and meanings of the law's own recorded signals. Default:
    /// none.
    fn signals(&self) -> Vec<Quantity> {
        Vec::new()
    }

    /// The same law steering the other way (delta -> -delta), for mirror
    /// tests; None if the law has no mirror image. Default: None.
    fn mirrored(&self) -> Option<Arc<dyn SteeringController>> {
        None
    }

    /// Checks the law's parameters. Default: nothing to check.
    fn validate(&self) -> Result<(), ParamError> {
        Ok(())
    }

    /// Whether the law needs a path (a path follower). Default: false.
    fn needs_path(&self) -> bool {
        false
    }

    /// The highest frequency in the steer input, Hz, with the key that sets
    /// it, for a law that is a known periodic signal: a run whose step
    /// samples it fewer than twice a period is refused (the samples alias).
    /// Default: None.
    fn frequency(&self) -> Option<(&'static str, f64)> {
        None
    }

    /// For a law that replays a table (a recorded steer angle): its key and
    /// the table's first and last time, s, so that a run can start and end
    /// with the data (`t_start = "data"`) and say when it runs past them.
    /// Default: None.
    fn data_span(&self) -> Option<(&'static str, f64, f64)> {
        None
    }
}

/// The `torques` block's law: the drive (positive) or brake (negative) torque
/// on each wheel.
pub trait TorqueController: Any + Send + Sync + fmt::Debug {
    /// The law's name (`none`, `constant`, `step`, `data` for the built-in
    /// `torque_mode`s).
    fn name(&self) -> &str;

    /// Torque on each wheel, N m, at `input`; writes the derivatives of the
    /// own states and the own signals into `own`.
    fn torques(&self, input: &ControlInput<'_>, own: Own<'_>) -> PerWheel<f64>;

    /// Times (s) where the torques jump or kink. Default: none.
    fn breakpoints(&self) -> Vec<f64> {
        Vec::new()
    }

    /// The law's own continuous states. Default: none.
    fn states(&self) -> Vec<Quantity> {
        Vec::new()
    }

    /// Writes the own states' values at t = 0 into `x`. Default: zeros.
    fn initial_state(&self, _x: &mut [f64]) {}

    /// The law's own recorded signals. Default: none.
    fn signals(&self) -> Vec<Quantity> {
        Vec::new()
    }

    /// The same torques with left and right swapped; None if the law has no
    /// mirror image. Default: None.
    fn mirrored(&self) -> Option<Arc<dyn TorqueController>> {
        None
    }

    /// Whether the law needs the longitudinal model (Ux and the wheel spins
    /// as states) to act on. Default: false.
    fn needs_longitudinal(&self) -> bool {
        false
    }

    /// Whether the law makes Ux follow `simulation.speed` (so a speed table
    /// means something with longitudinal states). Default: false.
    fn follows_speed(&self) -> bool {
        false
    }

    /// Checks the law's parameters. Default: nothing to check.
    fn validate(&self) -> Result<(), ParamError> {
        Ok(())
    }
}
