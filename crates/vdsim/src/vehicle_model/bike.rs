//! `vmodel = "bike"`: the bicycle model. Both wheels of an axle sit on the
//! axle's centre line; each axle's force is the sum of its two wheels.

use crate::params::{Simulation, Vehicle};
use crate::state::{Derivatives, Slip, State, TireForces};
use crate::vehicle_model::body::{body_forces, shared_derivatives, slips_at};
use crate::wheel::{Axle, PerWheel};

/// Wheel positions (x forward, y left), m: (a, 0) at the front, (-b, 0) at
/// the rear.
pub fn wheel_positions(vehicle: &Vehicle) -> PerWheel<(f64, f64)> {
    PerWheel([(vehicle.a, 0.0), (vehicle.a, 0.0), (-vehicle.b, 0.0), (-vehicle.b, 0.0)])
}

/// Bicycle slips: alpha_lf,rf = atan((Uy + a r)/Ux) - delta_lf,rf,
/// alpha_lr,rr = atan((Uy - b r)/Ux) - delta_lr,rr (rad; with `small_angle`
/// without the atan); slip ratios as in `slips`.
#[inline(always)]
pub fn slips(sim: &Simulation, vehicle: &Vehicle, state: &State, delta: &PerWheel<f64>) -> Slip {
    slips_at(sim, vehicle, state, &wheel_positions(vehicle), delta)
}

/// Bicycle derivatives: with the body-frame wheel forces
/// Fy_b = Fy cos(delta) + Fx sin(delta), Fx_b = Fx cos(delta) - Fy sin(delta),
/// Fyf = Fy_b,lf + Fy_b,rf and Fyr = Fy_b,lr + Fy_b,rr (N):
/// dUy/dt = (Fyf + Fyr)/m - r Ux (m/s^2), dr/dt = (a Fyf - b Fyr)/Izz (rad/s^2),
/// and the longitudinal, wheel-spin and world-frame derivatives (see `derivs`).
#[inline(always)]
pub fn derivatives(
    sim: &Simulation,
    vehicle: &Vehicle,
    state: &State,
    forces: &TireForces,
    delta: &PerWheel<f64>,
    torque: &PerWheel<f64>,
) -> Derivatives {
    let (fxb, fyb) = body_forces(sim, forces, delta, false);
    let fyf = fyb.axle_sum(Axle::Front);
    let fyr = fyb.axle_sum(Axle::Rear);
    let fx_sum = fxb.axle_sum(Axle::Front) + fxb.axle_sum(Axle::Rear);
    Derivatives {
        duy: (fyf + fyr) / vehicle.m - state.r * state.ux,
        dr: (vehicle.a * fyf - vehicle.b * fyr) / vehicle.izz,
        ..shared_derivatives(sim, vehicle, state, fx_sum, forces, torque)
    }
}
