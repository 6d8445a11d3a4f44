use super::{ParamError, finite};
use super::{Simulation, Vehicle};
use crate::control::{ControlInput, Own, SteeringController, TorqueController};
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
    pub steer: Arc<dyn SteeringController>,
    /// The torque law (`torque_mode` and its parameters). Default: none.
    pub torque: Arc<dyn TorqueController>,
}

impl Driver {
    /// A driver who only steers, by `steer` (no wheel torques).
    pub fn steering(steer: impl SteeringController) -> Self {
        Driver { steer: Arc::new(steer), torque: Arc::new(NoTorque) }
    }

    /// A driver who steers by `steer` and drives or brakes by `torque`.
    pub fn new(steer: impl SteeringController, torque: impl TorqueController) -> Self {
        Driver { steer: Arc::new(steer), torque: Arc::new(torque) }
    }

    /// The built-in steering law of type `T`, if that is the law in use
    /// (e.g. `driver.steer_as::<StepSteer>()`).
    pub fn steer_as<T: SteeringController>(&self) -> Option<&T> {
        let any: &dyn std::any::Any = &*self.steer;
        any.downcast_ref::<T>()
    }

    /// The torque law of type `T`, if that is the law in use.
    pub fn torque_as<T: TorqueController>(&self) -> Option<&T> {
        let any: &dyn std::any::Any = &*self.torque;
        any.downcast_ref::<T>()
    }

    /// The same driver steering the other way and with left and right
    /// torques swapped, if both laws have a mirror image.
    pub fn mirrored(&self) -> Option<Self> {
        Some(Driver { steer: self.steer.mirrored()?, torque: self.torque.mirrored()? })
    }

    /// The steer angles (rad per wheel) and torques (N m per wheel) the laws
    /// command at time `t` (s) for the vehicle at rest at the origin, their
    /// own states zero: what an open-loop law (a function of time only)
    /// commands at `t`.
    pub fn open_loop_at(&self, t: f64) -> (PerWheel<f64>, PerWheel<f64>) {
        let (vehicle, simulation, state) = (Vehicle::handout(), Simulation::default(), State::default());
        let input = ControlInput { t, state: &state, vehicle: &vehicle, simulation: &simulation };
        let own = |xs: &mut Vec<f64>, ds: &mut Vec<f64>, ss: &mut Vec<f64>, n: usize, m: usize| {
            xs.resize(n, 0.0);
            ds.resize(n, 0.0);
            ss.resize(m, 0.0);
        };
        let (mut x, mut d, mut s) = (Vec::new(), Vec::new(), Vec::new());
        own(&mut x, &mut d, &mut s, self.steer.states().len(), self.steer.signals().len());
        let delta = self.steer.steer(&input, Own { x: &x, dxdt: &mut d, signals: &mut s });
        own(&mut x, &mut d, &mut s, self.torque.states().len(), self.torque.signals().len());
        let torque = self.torque.torques(&input, Own { x: &x, dxdt: &mut d, signals: &mut s });
        (delta, torque)
    }

    /// Checks the laws' parameters (finite, positive frequency, ...).
    pub fn validate(&self) -> Result<(), ParamError> {
        self.steer.validate()?;
        self.torque.validate()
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
    /// `E`: east position of the CG in the world frame at t = 0, m.
    pub east: f64,
    /// `N`: north position of the CG in the world frame at t = 0, m.
    pub north: f64,
    /// `psi`: heading at t = 0, rad, from the E axis counter-clockwise.
    pub psi: f64,
}

impl Initial {
    /// Checks that every value is finite.
    pub fn validate(&self) -> Result<(), ParamError> {
        finite("initial.Uy", self.uy, "finite (m/s)")?;
        finite("initial.r", self.r, "finite (rad/s)")?;
        if let Some(ux) = self.ux {
            finite("initial.Ux", ux, "finite (m/s)")?;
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
        finite("initial.E", self.east, "finite (m)")?;
        finite("initial.N", self.north, "finite (m)")?;
        finite("initial.psi", self.psi, "finite (rad)")
    }
}
