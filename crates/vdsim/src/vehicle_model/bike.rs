//! `vmodel = "bike"`: the bicycle model. States x = [Uy, r]; the forward speed
//! Ux is a known input (`simulation.speed`). All four wheels are kept: each
//! axle's force is the sum of its two wheels.

use crate::params::{Initial, Simulation, Vehicle};
use crate::quantity::Quantity;
use crate::simulator::SignalField;
use crate::vehicle_model::{Derivatives, State};
use crate::wheel::{Axle, PerWheel, Wheel};

/// Number of integrated states: Uy, r.
pub const NUM_STATES: usize = 2;

/// The states [Uy, r] with units.
pub fn states() -> Vec<Quantity> {
    vec![
        Quantity::new("Uy", "m/s", "lateral velocity in the body frame, positive left"),
        Quantity::new("r", "rad/s", "yaw rate, positive counter-clockwise from above"),
    ]
}

/// The recorded signals, in history column order:
/// delta, alpha, Fz, Fy per wheel, dUy_dt, dr_dt, Ux, ay, beta.
pub fn signal_columns() -> Vec<(Quantity, SignalField)> {
    let mut cols = Vec::new();
    type PerWheelColumn = (&'static str, &'static str, &'static str, fn(Wheel) -> SignalField);
    let per_wheel: [PerWheelColumn; 4] = [
        ("delta", "rad", "road-wheel steer angle", SignalField::Delta),
        ("alpha", "rad", "tire slip angle", SignalField::Alpha),
        ("Fz", "N", "normal load", SignalField::Fz),
        ("Fy", "N", "lateral tire force in the wheel frame", SignalField::Fy),
    ];
    for (base, unit, what, field) in per_wheel {
        for (q, w) in Quantity::per_wheel(base, unit, what).into_iter().zip(Wheel::ALL) {
            cols.push((q, field(w)));
        }
    }
    let scalars = [
        ("dUy_dt", "m/s^2", "time derivative of Uy", SignalField::DUy),
        ("dr_dt", "rad/s^2", "time derivative of r", SignalField::Dr),
        ("Ux", "m/s", "forward velocity (input)", SignalField::Ux),
        ("ay", "m/s^2", "lateral acceleration, dUy/dt + r Ux", SignalField::Ay),
        ("beta", "rad", "sideslip angle at the CG, atan(Uy/Ux)", SignalField::Beta),
    ];
    for (name, unit, what, field) in scalars {
        cols.push((Quantity::new(name, unit, what), field));
    }
    cols
}

/// Initial state vector [Uy, r] from `[initial]` (m/s, rad/s).
pub fn initial_state(initial: &Initial) -> [f64; NUM_STATES] {
    [initial.uy, initial.r]
}

/// The block-facing [`State`] from the state vector x = [Uy, r] and the forward
/// speed `ux` (m/s).
#[inline]
pub fn state(x: &[f64], ux: f64) -> State {
    State { ux, uy: x[0], r: x[1] }
}

/// Writes dx/dt = [dUy/dt, dr/dt] into `dxdt`.
#[inline]
pub fn write_derivatives(d: &Derivatives, dxdt: &mut [f64]) {
    dxdt[0] = d.duy;
    dxdt[1] = d.dr;
}

/// Bicycle slip angles, rad:
/// alpha_lf,rf = atan((Uy + a r)/Ux) - delta_lf,rf and
/// alpha_lr,rr = atan((Uy - b r)/Ux) - delta_lr,rr;
/// with `small_angle`, the atan is dropped: (Uy + a r)/Ux - delta.
#[inline]
pub fn slip_angles(simulation: &Simulation, vehicle: &Vehicle, state: &State, delta: &PerWheel<f64>) -> PerWheel<f64> {
    let State { ux, uy, r } = *state;
    let front = (uy + vehicle.a * r) / ux;
    let rear = (uy - vehicle.b * r) / ux;
    let (front, rear) = if simulation.small_angle { (front, rear) } else { (front.atan(), rear.atan()) };
    PerWheel::from_fn(|w| match w.axle() {
        Axle::Front => front - delta[w],
        Axle::Rear => rear - delta[w],
    })
}

/// Bicycle derivatives:
/// Fyf = Fy_lf cos(delta_lf) + Fy_rf cos(delta_rf) (N), Fyr = Fy_lr cos(delta_lr) + Fy_rr cos(delta_rr)
/// (the rear delta is 0, so Fyr = Fy_lr + Fy_rr);
/// dUy/dt = (Fyf + Fyr)/m - r Ux (m/s^2); dr/dt = (a Fyf - b Fyr)/Izz (rad/s^2).
/// With `small_angle`, the cosines are 1.
#[inline]
pub fn derivatives(
    simulation: &Simulation,
    vehicle: &Vehicle,
    state: &State,
    fy: &PerWheel<f64>,
    delta: &PerWheel<f64>,
) -> Derivatives {
    let projected = if simulation.small_angle {
        *fy
    } else {
        let cos = delta.map_per_axle(|_, d| d.cos());
        PerWheel::from_fn(|w| fy[w] * cos[w])
    };
    let fyf = projected.axle_sum(Axle::Front);
    let fyr = projected.axle_sum(Axle::Rear);
    Derivatives {
        duy: (fyf + fyr) / vehicle.m - state.r * state.ux,
        dr: (vehicle.a * fyf - vehicle.b * fyr) / vehicle.izz,
    }
}
