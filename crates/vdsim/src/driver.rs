//! [`Driver`]: the handout's `driver` structure, the steering law and the
//! torque law the run is driven by (above the laws and the parameters they
//! read).

use crate::control::{ControlInput, Law, Own};
use crate::params::{ParamError, Simulation, Vehicle, positive};
use crate::state::State;
use crate::torques::NoTorque;
use crate::wheel::PerWheel;
use std::sync::Arc;

/// The handout's `driver` structure: the steering law and the torque law,
/// each a controller (the built-in `steer_mode`s and `torque_mode`s, or a
/// user's own).
#[derive(Clone, Debug)]
pub struct Driver {
    /// The steering law (`steer_mode` and its parameters).
    pub steer: Arc<dyn Law>,
    /// The torque law (`torque_mode` and its parameters). Default: none.
    pub torque: Arc<dyn Law>,
    /// `e_abort`: in a run with a path, the largest lateral error |e| (m)
    /// before the run stops as failed. Default 10 m.
    pub e_abort: f64,
}

impl Driver {
    /// The default `e_abort`, m.
    pub const E_ABORT: f64 = 10.0;

    /// A driver who only steers, by `steer` (no wheel torques).
    pub fn steering(steer: impl Law) -> Self {
        Driver { steer: Arc::new(steer), torque: Arc::new(NoTorque), e_abort: Driver::E_ABORT }
    }

    /// A driver who steers by `steer` and drives or brakes by `torque`.
    pub fn new(steer: impl Law, torque: impl Law) -> Self {
        Driver { steer: Arc::new(steer), torque: Arc::new(torque), e_abort: Driver::E_ABORT }
    }

    /// The built-in steering law of type `T`, if that is the law in use
    /// (e.g. `driver.steer_as::<StepSteer>()`).
    pub fn steer_as<T: Law>(&self) -> Option<&T> {
        let mut law: &dyn Law = &*self.steer;
        loop {
            let any: &dyn std::any::Any = law;
            if let Some(found) = any.downcast_ref::<T>() {
                return Some(found);
            }
            law = law.inner()?; // the law a wrapper (an actuator) wraps
        }
    }

    /// The torque law of type `T`, if that is the law in use.
    pub fn torque_as<T: Law>(&self) -> Option<&T> {
        let any: &dyn std::any::Any = &*self.torque;
        any.downcast_ref::<T>()
    }

    /// The same driver steering the other way and with left and right
    /// torques swapped, if both laws have a mirror image.
    pub fn mirrored(&self) -> Option<Self> {
        Some(Driver { steer: self.steer.mirrored()?, torque: self.torque.mirrored()?, e_abort: self.e_abort })
    }

    /// The steer angles (rad per wheel) and torques (N m per wheel) the laws
    /// command at time `t` (s) for the vehicle at rest at the origin, their
    /// own states zero: what an open-loop law (a function of time only)
    /// commands at `t`.
    pub fn open_loop_at(&self, t: f64) -> (PerWheel<f64>, PerWheel<f64>) {
        let (vehicle, simulation, state) = (Vehicle::handout(), Simulation::default(), State::default());
        let tire = crate::tire::linear::LinearTire::new(crate::TireParams::per_wheel(&vehicle));
        let input =
            ControlInput { t, state: &state, path: None, tire: &tire, vehicle: &vehicle, simulation: &simulation };
        let own = |xs: &mut Vec<f64>, ds: &mut Vec<f64>, ss: &mut Vec<f64>, n: usize, m: usize| {
            xs.resize(n, 0.0);
            ds.resize(n, 0.0);
            ss.resize(m, 0.0);
        };
        let (mut x, mut d, mut s) = (Vec::new(), Vec::new(), Vec::new());
        own(&mut x, &mut d, &mut s, self.steer.states().len(), self.steer.signals().len());
        let delta = self.steer.output(&input, Own { x: &x, dxdt: &mut d, signals: &mut s });
        own(&mut x, &mut d, &mut s, self.torque.states().len(), self.torque.signals().len());
        let torque = self.torque.output(&input, Own { x: &x, dxdt: &mut d, signals: &mut s });
        (delta, torque)
    }

    /// Checks the laws' parameters (finite, positive frequency, ...) and
    /// `e_abort` (> 0).
    pub fn validate(&self) -> Result<(), ParamError> {
        self.steer.validate()?;
        self.torque.validate()?;
        positive("driver.e_abort", self.e_abort, "finite and > 0 (m)")
    }
}
