//! Vehicle models (`simulation.vmodel`): each says how slip angles and slip
//! ratios follow from the state (the `slips` block) and how the tire forces
//! move the state (the `derivs` block). One file per model; `layout.rs` maps
//! the state vector, `body.rs` holds the kinematics both models share.

pub mod bike;
pub(crate) mod body;
pub mod fourwheel;
pub mod layout;

use crate::params::{Simulation, Vehicle};
use crate::quantity::Quantity;
use crate::wheel::PerWheel;

/// The vehicle state at one instant, as the blocks read it.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct State {
    /// Forward velocity Ux in the body frame, m/s.
    pub ux: f64,
    /// Lateral velocity Uy in the body frame (positive to the left), m/s.
    pub uy: f64,
    /// Yaw rate r (positive counter-clockwise seen from above), rad/s.
    pub r: f64,
    /// Wheel spin rates, rad/s (0 when the model has no wheel spin).
    pub omega: PerWheel<f64>,
    /// East position of the CG in the world frame, m.
    pub e: f64,
    /// North position of the CG in the world frame, m.
    pub n: f64,
    /// Heading psi, rad, counter-clockwise from the E axis.
    pub psi: f64,
}

/// Time derivatives of the state, the output of the `derivs` block.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Derivatives {
    /// dUx/dt, m/s^2 (0 when Ux is an input).
    pub dux: f64,
    /// dUy/dt, m/s^2.
    pub duy: f64,
    /// dr/dt, rad/s^2.
    pub dr: f64,
    /// domega/dt per wheel, rad/s^2.
    pub domega: PerWheel<f64>,
    /// dE/dt = Ux cos psi - Uy sin psi, m/s.
    pub de: f64,
    /// dN/dt = Ux sin psi + Uy cos psi, m/s.
    pub dn: f64,
    /// dpsi/dt = r, rad/s.
    pub dpsi: f64,
}

/// Slip of each tire, the output of the `slips` block.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Slip {
    /// Slip angle per wheel, rad.
    pub alpha: PerWheel<f64>,
    /// Slip ratio per wheel, dimensionless (0 without wheel spin).
    pub kappa: PerWheel<f64>,
}

/// Tire forces in each wheel's own frame, the output of the `tireforces` block.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct TireForces {
    /// Longitudinal force per wheel, N.
    pub fx: PerWheel<f64>,
    /// Lateral force per wheel, N.
    pub fy: PerWheel<f64>,
}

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
    #[inline]
    pub fn slips(self, sim: &Simulation, vehicle: &Vehicle, state: &State, delta: &PerWheel<f64>) -> Slip {
        match self {
            VehicleModel::Bike => bike::slips(sim, vehicle, state, delta),
            VehicleModel::FourWheel => fourwheel::slips(sim, vehicle, state, delta),
        }
    }

    /// The `derivs` block's equations for this model.
    #[inline]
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

/// The description (unit, meaning) of a history column named `name` in any
/// configuration, or `t`.
pub fn known_quantity(name: &str) -> Option<Quantity> {
    if name == "t" {
        return Some(Quantity::new("t", "s", "time"));
    }
    let widest = Simulation { longitudinal: true, ..Simulation::default() };
    layout::columns(&widest).into_iter().map(|(q, _)| q).find(|q| q.name == name)
}
