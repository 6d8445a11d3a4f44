//! Vehicle models (`simulation.vmodel`): each says which states it integrates,
//! how slip angles follow from the state (the `slips` block) and how the tire
//! forces move the state (the `derivs` block). One file per model.

pub mod bike;

use crate::quantity::Quantity;
use crate::simulator::SignalField;

/// The body velocities that the blocks read: the vehicle state at one instant.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct State {
    /// Forward velocity Ux in the body frame, m/s.
    pub ux: f64,
    /// Lateral velocity Uy in the body frame (positive to the left), m/s.
    pub uy: f64,
    /// Yaw rate r (positive counter-clockwise seen from above), rad/s.
    pub r: f64,
}

/// Time derivatives of the lateral states, the output of the `derivs` block.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Derivatives {
    /// dUy/dt, m/s^2.
    pub duy: f64,
    /// dr/dt, rad/s^2.
    pub dr: f64,
}

/// `simulation.vmodel`: the vehicle model.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum VehicleModel {
    /// `"bike"`: the linear-geometry bicycle model with states [Uy, r] and the
    /// forward speed Ux as a known input.
    Bike,
}

impl VehicleModel {
    /// Accepted names for `simulation.vmodel`, with the model each selects.
    pub const CHOICES: [(&'static str, VehicleModel); 1] = [("bike", VehicleModel::Bike)];

    /// The model named `name` (case-insensitive), if there is one.
    pub fn from_name(name: &str) -> Option<Self> {
        crate::quantity::by_name(&Self::CHOICES, name)
    }

    /// The model's canonical name.
    pub fn name(self) -> &'static str {
        match self {
            VehicleModel::Bike => "bike",
        }
    }

    /// Names, units and meanings of the integrated states, in state-vector order.
    pub fn states(self) -> Vec<Quantity> {
        match self {
            VehicleModel::Bike => bike::states(),
        }
    }

    /// The signals this model records, in column order, with how to read each
    /// from [`Signals`](crate::Signals).
    pub fn signal_columns(self) -> Vec<(Quantity, SignalField)> {
        match self {
            VehicleModel::Bike => bike::signal_columns(),
        }
    }
}

/// The description (unit, meaning) of a history column named `name`, from
/// any vehicle model's states and signals, or `t`.
pub fn known_quantity(name: &str) -> Option<Quantity> {
    if name == "t" {
        return Some(Quantity::new("t", "s", "time"));
    }
    VehicleModel::CHOICES.iter().find_map(|&(_, model)| {
        model.states().into_iter().chain(model.signal_columns().into_iter().map(|(q, _)| q)).find(|q| q.name == name)
    })
}

impl VehicleModel {
    /// Number of integrated states.
    pub fn num_states(self) -> usize {
        match self {
            VehicleModel::Bike => bike::NUM_STATES,
        }
    }

    /// Writes the initial state vector into `x` (length [`Self::num_states`]).
    pub fn initial_state(self, initial: &crate::params::Initial, x: &mut [f64]) {
        match self {
            VehicleModel::Bike => x.copy_from_slice(&bike::initial_state(initial)),
        }
    }

    /// The block-facing [`State`] from the state vector `x` and the forward
    /// speed input `ux` (m/s) at the same instant.
    #[inline]
    pub fn state(self, x: &[f64], ux: f64) -> State {
        match self {
            VehicleModel::Bike => bike::state(x, ux),
        }
    }

    /// Writes the state derivatives `d` into the vector `dxdt`, in state order.
    #[inline]
    pub fn write_derivatives(self, d: &Derivatives, dxdt: &mut [f64]) {
        match self {
            VehicleModel::Bike => bike::write_derivatives(d, dxdt),
        }
    }
}
