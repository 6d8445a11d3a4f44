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

/// `simulation.vmodel`: the vehicle model.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum VehicleModel {
    /// `"bike"`: the bicycle model: both wheels of an axle at the axle's
    /// centre line.
    Bike,
    /// `"fourwheel"`: four wheels at their track positions `vehicle.d`.
    FourWheel,
}

impl VehicleModel {
    /// Accepted names for `simulation.vmodel`, with the model each selects.
    pub const CHOICES: [(&'static str, VehicleModel); 2] =
        [("bike", VehicleModel::Bike), ("fourwheel", VehicleModel::FourWheel)];

    /// The model named `name` (case-insensitive), if there is one.
    pub fn from_name(name: &str) -> Option<Self> {
        crate::quantity::by_name(&Self::CHOICES, name)
    }

    /// The model's canonical name.
    pub fn name(self) -> &'static str {
        match self {
            VehicleModel::Bike => "bike",
            VehicleModel::FourWheel => "fourwheel",
        }
    }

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
