//! Vehicle models (`simulation.vmodel`): each says how slip angles and slip
//! ratios follow from the state (the `slips` block) and how the tire forces
//! move the state (the `derivs` block). One file per model; `body.rs` holds the kinematics both models share,
//! `rigid_body.rs` the body's states (the [`rigid_body::Body`] part).

pub mod bike;
pub(crate) mod body;
pub mod fourwheel;
pub mod rigid_body;

use crate::params::{Simulation, Vehicle};
use crate::state::{Derivatives, Slip, State, TireForces};
use crate::wheel::PerWheel;

pub use crate::params::VehicleModel;

impl VehicleModel {
    /// Each wheel's contact-patch position from the CG, (x forward, y left), m.
    pub fn wheel_positions(self, vehicle: &Vehicle) -> PerWheel<(f64, f64)> {
        match self {
            VehicleModel::Bike => bike::wheel_positions(vehicle),
            VehicleModel::FourWheel => fourwheel::wheel_positions(vehicle),
        }
    }

    /// The `slips` block's equations for this model.
    #[inline(always)]
    pub fn slips(self, sim: &Simulation, vehicle: &Vehicle, state: &State, delta: &PerWheel<f64>) -> Slip {
        match self {
            VehicleModel::Bike => bike::slips(sim, vehicle, state, delta),
            VehicleModel::FourWheel => fourwheel::slips(sim, vehicle, state, delta),
        }
    }

    /// The `derivs` block's equations for this model.
    #[inline(always)]
    pub fn derivatives(
        self,
        sim: &Simulation,
        vehicle: &Vehicle,
        state: &State,
        forces: &TireForces,
        delta: &PerWheel<f64>,
        torque: &PerWheel<f64>,
    ) -> Derivatives {
        match self {
            VehicleModel::Bike => bike::derivatives(sim, vehicle, state, forces, delta, torque),
            VehicleModel::FourWheel => fourwheel::derivatives(sim, vehicle, state, forces, delta, torque),
        }
    }
}
