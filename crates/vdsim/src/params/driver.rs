use super::{ParamError, finite};
use crate::steering::SteerInput;
use crate::torques::TorqueInput;
use crate::wheel::PerWheel;

/// The handout's `driver` structure: the open-loop steering manoeuvre and
/// the wheel torques.
#[derive(Clone, Debug, PartialEq)]
pub struct Driver {
    /// `steer_mode` and its parameters.
    pub steer: SteerInput,
    /// `torque_mode` and its parameters. Default: none.
    pub torque: TorqueInput,
}

impl Driver {
    /// A driver who only steers (no wheel torques).
    pub fn steering(steer: SteerInput) -> Self {
        Driver { steer, torque: TorqueInput::None }
    }

    /// Checks the modes' parameters (finite, positive frequency, ...).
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
    /// `E`, `N`: position of the CG in the world frame at t = 0, m.
    pub e: f64,
    /// North position, m.
    pub n: f64,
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
        finite("initial.E", self.e, "finite (m)")?;
        finite("initial.N", self.n, "finite (m)")?;
        finite("initial.psi", self.psi, "finite (rad)")
    }
}
