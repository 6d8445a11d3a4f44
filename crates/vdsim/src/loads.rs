//! The `loads` block: normal load of each wheel.

use crate::params::{Simulation, Vehicle};
use crate::wheel::{Axle, PerWheel};

#[doc = include_str!("help/loads.md")]
#[inline]
pub fn loads(simulation: &Simulation, vehicle: &Vehicle) -> PerWheel<f64> {
    let weight = vehicle.m * simulation.g;
    let front = weight * vehicle.b / (2.0 * vehicle.l);
    let rear = weight * vehicle.a / (2.0 * vehicle.l);
    PerWheel::from_fn(|w| match w.axle() {
        Axle::Front => front,
        Axle::Rear => rear,
    })
}
