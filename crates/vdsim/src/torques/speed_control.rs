//! `torque_mode = "speed_control"`: the wheel torques that make Ux track a
//! target speed (`simulation.speed`: constant, a table over t or over s, or
//! the friction-limited profile).
//!
//! ```text
//! F = m dUx_target/dt + drag Ux |Ux| + rolling m g + k_speed (Ux_target - Ux)   (N)
//! T_total = F Re                                                          (N m)
//! ```
//!
//! A drive force (F >= 0) goes to the driven wheels (`drive`: "rwd" the
//! rear, "fwd" the front, "awd" all four, shared equally); a brake force
//! (F < 0) to all four, `brake_front` of it (default 0.6) on the front axle.
//! The target's rate is dUx/dt of a table over t, or dUx/ds Ux along s.

use crate::control::{ControlInput, Law, Own};
use crate::params::{ParamError, positive};
use crate::part::{Capability, Need, Part};
use crate::quantity::Quantity;
use crate::wheel::{PerWheel, Wheel};
use std::sync::Arc;

use crate::key::Fallback::Value;
use crate::key::Key;
use crate::key::Kind::*;

const WITH: &[(&str, &str)] = &[("torque_mode", "speed_control")];

/// `torque_mode = "speed_control"`'s keys.
#[rustfmt::skip]
pub const KEYS: [Key; 3] = [
    Key::new("driver", "k_speed", Number, "N s/m", Value("3000.0"), "finite and > 0", "proportional gain: drive force per m/s of speed error").with(WITH),
    Key::new("driver", "drive", Choice(&["rwd", "fwd", "awd"]), "", Value("\"rwd\""), "", "the driven wheels").with(WITH),
    Key::new("driver", "brake_front", Number, "1", Value("0.6"), "in [0, 1]", "front share of a brake force").with(WITH),
];

/// Which wheels drive.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Drive {
    /// `"rwd"`: the rear wheels.
    Rear,
    /// `"fwd"`: the front wheels.
    Front,
    /// `"awd"`: all four.
    All,
}

impl Drive {
    /// Accepted names for `driver.drive`.
    pub const CHOICES: [(&'static str, Drive); 3] = [("rwd", Drive::Rear), ("fwd", Drive::Front), ("awd", Drive::All)];

    /// The canonical name.
    pub fn name(self) -> &'static str {
        Drive::CHOICES.iter().find(|(_, d)| *d == self).map_or("", |(n, _)| n)
    }

    /// Each wheel's share of a drive force.
    fn shares(self) -> PerWheel<f64> {
        match self {
            Drive::Rear => PerWheel([0.0, 0.0, 0.5, 0.5]),
            Drive::Front => PerWheel([0.5, 0.5, 0.0, 0.0]),
            Drive::All => PerWheel::splat(0.25),
        }
    }
}

/// Speed control by wheel torques (see the module).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SpeedControl {
    /// `k_speed`: proportional gain, N per m/s. Default 3000.
    pub k_speed: f64,
    /// `drive`: the driven wheels. Default rear.
    pub drive: Drive,
    /// `brake_front`: front share of a brake force, 0..1. Default 0.6.
    pub brake_front: f64,
}

/// Every column the speed controller may record: its catalogue line.
pub fn columns() -> Vec<Quantity> {
    crate::part::own_columns(&SpeedControl { k_speed: 1.0, drive: Drive::Rear, brake_front: 0.5 })
}

impl SpeedControl {
    /// Default gain, N per m/s.
    pub const K_SPEED: f64 = 3000.0;
    /// Default front brake share.
    pub const BRAKE_FRONT: f64 = 0.6;
}

impl Part for SpeedControl {
    fn name(&self) -> &str {
        "speed_control"
    }

    fn signals(&self) -> Vec<Quantity> {
        vec![
            Quantity::new("Ux_target", "m/s", "target speed of the speed controller"),
            Quantity::new("F_speed", "N", "speed controller's longitudinal force demand"),
        ]
    }

    fn validate(&self) -> Result<(), ParamError> {
        positive("driver.k_speed", self.k_speed, "finite and > 0 (N per m/s)")?;
        if !(0.0..=1.0).contains(&self.brake_front) {
            return Err(ParamError::OutOfRange {
                key: "driver.brake_front".into(),
                value: self.brake_front,
                requirement: "between 0 and 1",
            });
        }
        Ok(())
    }

    fn needs(&self) -> Vec<Need> {
        vec![Need::Give(Capability::WheelSpin, "true: Ux and the wheel spins as states, for the torques to act on")]
    }

    fn provides(&self) -> Vec<Capability> {
        vec![Capability::SpeedFollowing]
    }
}

impl Law for SpeedControl {
    fn output(&self, input: &ControlInput<'_>, own: Own<'_>) -> PerWheel<f64> {
        let (v, sim, ux) = (input.vehicle, input.simulation, input.state.ux);
        let s = input.path.map_or(0.0, |p| p.s);
        let target = sim.speed.value(input.t, s);
        let rate = sim.speed.rate(input.t, s, ux);
        let resist = v.drag * ux * ux.abs() + v.rolling * v.m * sim.g * ux.signum();
        let force = v.m * rate + resist + self.k_speed * (target - ux);
        own.signals[0] = target;
        own.signals[1] = force;
        let total = force * v.re.unwrap_or(0.0);
        if total >= 0.0 {
            let shares = self.drive.shares();
            PerWheel::from_fn(|w| total * shares[w])
        } else {
            PerWheel::from_fn(|w| match w {
                Wheel::Lf | Wheel::Rf => total * self.brake_front / 2.0,
                Wheel::Lr | Wheel::Rr => total * (1.0 - self.brake_front) / 2.0,
            })
        }
    }

    fn mirrored(&self) -> Option<Arc<dyn Law>> {
        Some(Arc::new(*self))
    }
}
