//! The `loads` block: normal load of each wheel.

use crate::params::{Simulation, Vehicle};
use crate::wheel::{Axle, PerWheel, Wheel};

/// `simulation.loads`: how the normal loads are found.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum LoadModel {
    /// `"static"`: the static weight distribution. The default.
    #[default]
    Static,
    /// `"transfer"`: longitudinal and lateral load transfer from the
    /// accelerations of the previous step.
    Transfer,
}

impl LoadModel {
    /// Accepted names for `simulation.loads`.
    pub const CHOICES: [(&'static str, LoadModel); 2] =
        [("static", LoadModel::Static), ("transfer", LoadModel::Transfer)];

    /// The canonical name.
    pub fn name(self) -> &'static str {
        match self {
            LoadModel::Static => "static",
            LoadModel::Transfer => "transfer",
        }
    }
}

#[doc = include_str!("help/loads.md")]
#[inline]
pub fn loads(simulation: &Simulation, vehicle: &Vehicle, accel: [f64; 2]) -> PerWheel<f64> {
    let weight = vehicle.m * simulation.g;
    match simulation.loads {
        LoadModel::Static => {
            let front = weight * vehicle.b / (2.0 * vehicle.l);
            let rear = weight * vehicle.a / (2.0 * vehicle.l);
            PerWheel::from_fn(|w| match w.axle() {
                Axle::Front => front,
                Axle::Rear => rear,
            })
        }
        LoadModel::Transfer => {
            let [ax, ay] = accel;
            let h = vehicle.h.unwrap_or(0.0);
            let [df, dr] = vehicle.d.unwrap_or([1.0, 1.0]);
            let front = between_zero_and(weight * vehicle.b / vehicle.l - vehicle.m * ax * h / vehicle.l, weight);
            let rear = weight - front;
            let shift_f = vehicle.roll_share_front * vehicle.m * ay * h / df;
            let shift_r = (1.0 - vehicle.roll_share_front) * vehicle.m * ay * h / dr;
            // A positive ay (turning left) loads the right wheels. A wheel that
            // would lift carries nothing; its axle's load goes to the other.
            let lf = between_zero_and(front / 2.0 - shift_f, front);
            let lr = between_zero_and(rear / 2.0 - shift_r, rear);
            PerWheel::from_fn(|w| match w {
                Wheel::Lf => lf,
                Wheel::Rf => front - lf,
                Wheel::Lr => lr,
                Wheel::Rr => rear - lr,
            })
        }
    }
}

/// `x` limited to [0, `hi`], NaN if either is NaN (so that the model's
/// finiteness check reports it, instead of a clamp panicking on a NaN bound).
#[inline]
fn between_zero_and(x: f64, hi: f64) -> f64 {
    if x.is_nan() || hi.is_nan() { f64::NAN } else { x.max(0.0).min(hi.max(0.0)) }
}
