use super::{ParamError, finite};
use super::{Simulation, Vehicle};
use crate::control::{ControlInput, Law, Own};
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
        super::positive("driver.e_abort", self.e_abort, "finite and > 0 (m)")
    }
}

/// Initial state. Default: all zero, and for `longitudinal` runs Ux from
/// `simulation.speed` and the wheels rolling freely (omega = Ux / Re).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Initial {
    /// `Uy`: lateral velocity at t = 0, m/s.
    pub uy: f64,
    /// `r`: yaw rate at t = 0, rad/s.
    pub r: f64,
    /// `Ux`: forward velocity at t = 0, m/s (longitudinal runs).
    pub ux: Option<f64>,
    /// `omega`: wheel spin rates at t = 0, rad/s (longitudinal runs).
    pub omega: Option<PerWheel<f64>>,
    /// `E`: east position of the CG in the world frame at t = 0, m. Default:
    /// the path's start, or 0.
    pub east: Option<f64>,
    /// `N`: north position of the CG in the world frame at t = 0, m. Default:
    /// the path's start, or 0.
    pub north: Option<f64>,
    /// `psi`: heading at t = 0, rad, from the E axis counter-clockwise.
    /// Default: the path's heading at its start, or 0.
    pub psi: Option<f64>,
}

impl Initial {
    /// Checks that every value is finite.
    pub fn validate(&self) -> Result<(), ParamError> {
        finite("initial.Uy", self.uy, "finite (m/s)")?;
        finite("initial.r", self.r, "finite (rad/s)")?;
        if let Some(ux) = self.ux {
            if !(ux.is_finite() && ux >= 0.0) {
                return Err(ParamError::OutOfRange {
                    key: "initial.Ux".into(),
                    value: ux,
                    requirement: "finite and >= 0 (m/s; vdsim's models drive forwards)",
                });
            }
        }
        if let Some(omega) = self.omega {
            for w in crate::Wheel::ALL {
                finite(&format!("initial.omega[{}]", w.name()), omega[w], "finite and >= 0 (rad/s)")?;
                if omega[w] < 0.0 {
                    return Err(ParamError::OutOfRange {
                        key: format!("initial.omega[{}]", w.name()),
                        value: omega[w],
                        requirement: "finite and >= 0 (rad/s)",
                    });
                }
            }
        }
        for (key, value, unit) in [
            ("initial.E", self.east, "finite (m)"),
            ("initial.N", self.north, "finite (m)"),
            ("initial.psi", self.psi, "finite (rad)"),
        ] {
            if let Some(v) = value {
                finite(key, v, unit)?;
            }
        }
        Ok(())
    }
}
