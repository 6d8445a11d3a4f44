use super::{ParamError, finite};
use crate::steering::SteerInput;

/// The handout's `driver` structure: the open-loop steering manoeuvre.
#[derive(Clone, Debug, PartialEq)]
pub struct Driver {
    /// `steer_mode` and its parameters.
    pub steer: SteerInput,
}

impl Driver {
    /// Checks the steer mode's parameters (finite, positive frequency, ...).
    pub fn validate(&self) -> Result<(), ParamError> {
        self.steer.validate()
    }
}

/// Initial values of the lateral states. Default: all zero.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Initial {
    /// `Uy`: lateral velocity at t = 0, m/s.
    pub uy: f64,
    /// `r`: yaw rate at t = 0, rad/s.
    pub r: f64,
}

impl Initial {
    /// Checks that both values are finite.
    pub fn validate(&self) -> Result<(), ParamError> {
        finite("initial.Uy", self.uy, "finite (m/s)")?;
        finite("initial.r", self.r, "finite (rad/s)")
    }
}
