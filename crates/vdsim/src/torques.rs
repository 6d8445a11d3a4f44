//! The `torques` block and its torque modes (`driver.torque_mode`).

use crate::params::{Driver, ParamError, Simulation, finite};
use crate::table::Table1D;
use crate::vehicle_model::State;
use crate::wheel::{PerWheel, Wheel};

/// `driver.torque_mode` with its parameters: the drive (positive) or brake
/// (negative) torque on each wheel against time, N m.
#[derive(Clone, Debug, PartialEq)]
pub enum TorqueInput {
    /// `"none"`: no torque on any wheel. The default.
    None,
    /// `"constant"`: `T = [lf, rf, lr, rr]` throughout.
    Constant(PerWheel<f64>),
    /// `"step"`: `T0` before `torquetime`, `Tf` from then on.
    Step {
        /// Torques before the step, N m.
        t0: PerWheel<f64>,
        /// Torques from the step on, N m.
        tf: PerWheel<f64>,
        /// Time of the step, s.
        torquetime: f64,
    },
    /// `"data"`: a table of the four torques against time, linearly
    /// interpolated, end values held.
    Data(PerWheel<Table1D>),
}

impl TorqueInput {
    /// The mode names accepted for `driver.torque_mode`.
    pub const NAMES: [&'static str; 4] = ["none", "constant", "step", "data"];

    /// This mode's name.
    pub fn name(&self) -> &'static str {
        match self {
            TorqueInput::None => "none",
            TorqueInput::Constant(_) => "constant",
            TorqueInput::Step { .. } => "step",
            TorqueInput::Data(_) => "data",
        }
    }

    /// `T_total` (N m) spread over the axles: `front_share` of it on the front
    /// wheels, the rest on the rear, each axle's half on each of its wheels.
    pub fn split(total: f64, front_share: f64) -> PerWheel<f64> {
        PerWheel::from_fn(|w| match w {
            Wheel::Lf | Wheel::Rf => total * front_share / 2.0,
            Wheel::Lr | Wheel::Rr => total * (1.0 - front_share) / 2.0,
        })
    }

    /// The torques at time `t` (s), N m.
    #[inline]
    pub fn at(&self, t: f64) -> PerWheel<f64> {
        match self {
            TorqueInput::None => PerWheel::splat(0.0),
            TorqueInput::Constant(tq) => *tq,
            TorqueInput::Step { t0, tf, torquetime } => {
                if t < *torquetime {
                    *t0
                } else {
                    *tf
                }
            }
            TorqueInput::Data(tables) => PerWheel::from_fn(|w| tables[w].at(t)),
        }
    }

    /// Times (s) where the torques jump or kink.
    pub fn breakpoints(&self) -> Vec<f64> {
        match self {
            TorqueInput::None | TorqueInput::Constant(_) => Vec::new(),
            TorqueInput::Step { torquetime, .. } => vec![*torquetime],
            TorqueInput::Data(tables) => tables[Wheel::Lf].times().to_vec(),
        }
    }

    /// The same torques with left and right swapped.
    pub fn mirrored(&self) -> Self {
        match self {
            TorqueInput::None => TorqueInput::None,
            TorqueInput::Constant(tq) => TorqueInput::Constant(tq.mirrored()),
            TorqueInput::Step { t0, tf, torquetime } => {
                TorqueInput::Step { t0: t0.mirrored(), tf: tf.mirrored(), torquetime: *torquetime }
            }
            TorqueInput::Data(tables) => TorqueInput::Data(PerWheel::from_fn_tables(|w| tables[w.mirror()].clone())),
        }
    }

    /// Checks that every torque and time is finite.
    pub fn validate(&self) -> Result<(), ParamError> {
        let check = |key: &str, tq: &PerWheel<f64>| {
            for w in Wheel::ALL {
                finite(&format!("driver.{key}[{}]", w.name()), tq[w], "finite (N m)")?;
            }
            Ok(())
        };
        match self {
            TorqueInput::None | TorqueInput::Data(_) => Ok(()),
            TorqueInput::Constant(tq) => check("T", tq),
            TorqueInput::Step { t0, tf, torquetime } => {
                check("T0", t0)?;
                check("Tf", tf)?;
                finite("driver.torquetime", *torquetime, "finite (s)")
            }
        }
    }
}

impl PerWheel<Table1D> {
    /// Four tables built by `f`, wheel by wheel (tables are not `Copy`).
    fn from_fn_tables(mut f: impl FnMut(Wheel) -> Table1D) -> Self {
        PerWheel([f(Wheel::Lf), f(Wheel::Rf), f(Wheel::Lr), f(Wheel::Rr)])
    }

    /// Four tables from one column of times (s) and four of torques (N m).
    pub fn torque_tables(t: &[f64], torques: [Vec<f64>; 4]) -> Result<Self, crate::TableError> {
        let [lf, rf, lr, rr] = torques;
        Ok(PerWheel([
            Table1D::new(t.to_vec(), lf)?,
            Table1D::new(t.to_vec(), rf)?,
            Table1D::new(t.to_vec(), lr)?,
            Table1D::new(t.to_vec(), rr)?,
        ]))
    }
}

#[doc = include_str!("help/torques.md")]
#[inline]
pub fn torques(_simulation: &Simulation, driver: &Driver, _state: &State, t: f64) -> PerWheel<f64> {
    driver.torque.at(t)
}
