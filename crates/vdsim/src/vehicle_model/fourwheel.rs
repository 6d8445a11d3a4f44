//! `vmodel = "fourwheel"`: four wheels at their track positions, each with its
//! own slip angle, slip ratio and forces.

use crate::params::{Simulation, Vehicle};
use crate::state::{Derivatives, Slip, State, TireForces};
use crate::vehicle_model::body::{body_forces, shared_derivatives, slips_at};
use crate::wheel::{PerWheel, Wheel};

/// Wheel positions (x forward, y left), m: lf (a, d_f/2), rf (a, -d_f/2),
/// lr (-b, d_r/2), rr (-b, -d_r/2), with `vehicle.d` = [d_f, d_r].
pub fn wheel_positions(vehicle: &Vehicle) -> PerWheel<(f64, f64)> {
    let [df, dr] = vehicle.d.unwrap_or([0.0, 0.0]);
    let (a, b) = (vehicle.a, vehicle.b);
    PerWheel([(a, df / 2.0), (a, -df / 2.0), (-b, dr / 2.0), (-b, -dr / 2.0)])
}

/// Four-wheel slips: alpha_lf = atan((Uy + a r)/(Ux - d_f r/2)) - delta_lf,
/// alpha_rf = atan((Uy + a r)/(Ux + d_f r/2)) - delta_rf,
/// alpha_lr = atan((Uy - b r)/(Ux - d_r r/2)) - delta_lr,
/// alpha_rr = atan((Uy - b r)/(Ux + d_r r/2)) - delta_rr (rad); slip ratios
/// as in `slips`.
#[inline]
pub fn slips(sim: &Simulation, vehicle: &Vehicle, state: &State, delta: &PerWheel<f64>) -> Slip {
    slips_at(sim, vehicle, state, &wheel_positions(vehicle), delta)
}

/// Four-wheel derivatives from each wheel's body-frame forces
/// Fx_b = Fx cos(delta) - Fy sin(delta), Fy_b = Fy cos(delta) + Fx sin(delta)
/// at (x_i, y_i): dUy/dt = sum Fy_b / m - r Ux,
/// dr/dt = sum (x_i Fy_b,i - y_i Fx_b,i) / Izz (the left/right Fx difference
/// makes a yaw moment), and the longitudinal, wheel-spin and world-frame
/// derivatives (see `derivs`).
#[inline]
pub fn derivatives(
    sim: &Simulation,
    vehicle: &Vehicle,
    state: &State,
    forces: &TireForces,
    delta: &PerWheel<f64>,
    torque: &PerWheel<f64>,
) -> Derivatives {
    let pos = wheel_positions(vehicle);
    let (fxb, fyb) = body_forces(sim, forces, delta, true);
    let (mut fx_sum, mut fy_sum, mut mz) = (0.0, 0.0, 0.0);
    for w in Wheel::ALL {
        let (x, y) = pos[w];
        fx_sum += fxb[w];
        fy_sum += fyb[w];
        mz += x * fyb[w] - y * fxb[w];
    }
    Derivatives {
        duy: fy_sum / vehicle.m - state.r * state.ux,
        dr: mz / vehicle.izz,
        ..shared_derivatives(sim, vehicle, state, fx_sum, forces, torque)
    }
}
