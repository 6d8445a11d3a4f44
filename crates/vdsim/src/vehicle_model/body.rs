//! Kinematics both vehicle models share: slip angles and slip ratios at each
//! wheel's position, tire forces turned into the body frame, and the
//! longitudinal, wheel-spin and world-frame derivatives.

use crate::params::{Simulation, Vehicle};
use crate::state::{Derivatives, Slip, State, TireForces};
use crate::wheel::{PerWheel, Wheel};

/// Below this wheel speed (m/s) the slip ratio's denominator is held at it:
/// kappa = (Re omega - Vx) / max(|Vx|, V_LOW). Near standstill the slip ratio
/// thus stays finite and goes to 0 with the slip velocity, instead of
/// dividing by zero.
pub const V_LOW: f64 = 0.5;

/// A slip angle from the contact patch's velocity (num lateral, den forward):
/// atan(num/den) while den > 0, atan2(num, den) otherwise (defined through a
/// standstill); with `small_angle` just num/den.
#[inline]
fn slip_angle(num: f64, den: f64, small_angle: bool) -> f64 {
    if small_angle {
        num / den
    } else if den > 0.0 {
        (num / den).atan()
    } else {
        num.atan2(den)
    }
}

/// alpha_i = atan((Uy + x_i r)/(Ux - y_i r)) - delta_i, rad, for wheels at
/// positions (x_i, y_i) (m, x forward, y left).
#[inline]
pub(crate) fn slip_angles(
    sim: &Simulation,
    state: &State,
    pos: &PerWheel<(f64, f64)>,
    delta: &PerWheel<f64>,
) -> PerWheel<f64> {
    let State { ux, uy, r, .. } = *state;
    let velocity = pos.map(|_, (x, y)| (uy + x * r, ux - y * r));
    let angle = velocity.map_per_axle(|_, (num, den)| slip_angle(num, den, sim.small_angle));
    PerWheel::from_fn(|w| angle[w] - delta[w])
}

/// kappa_i = (Re omega_i - Vx_i) / max(|Vx_i|, V_LOW), with Vx_i the wheel
/// centre's velocity along its heading,
/// Vx_i = (Ux - y_i r) cos(delta_i) + (Uy + x_i r) sin(delta_i). Zero when the
/// run has no wheel spin.
#[inline]
pub(crate) fn slip_ratios(
    sim: &Simulation,
    vehicle: &Vehicle,
    state: &State,
    pos: &PerWheel<(f64, f64)>,
    delta: &PerWheel<f64>,
) -> PerWheel<f64> {
    if !sim.longitudinal {
        return PerWheel::splat(0.0);
    }
    let re = vehicle.re.unwrap_or(0.0);
    PerWheel::from_fn(|w| {
        let (x, y) = pos[w];
        let (s, c) = delta[w].sin_cos();
        let vx = (state.ux - y * state.r) * c + (state.uy + x * state.r) * s;
        (re * state.omega[w] - vx) / vx.abs().max(V_LOW)
    })
}

/// Slip angles and slip ratios of wheels at positions `pos` (the `slips`
/// block of every model).
#[inline]
pub(crate) fn slips_at(
    sim: &Simulation,
    vehicle: &Vehicle,
    state: &State,
    pos: &PerWheel<(f64, f64)>,
    delta: &PerWheel<f64>,
) -> Slip {
    Slip { alpha: slip_angles(sim, state, pos, delta), kappa: slip_ratios(sim, vehicle, state, pos, delta) }
}

/// Tire forces turned from each wheel's frame into the body frame by its
/// steer angle: Fx_b = Fx cos(delta) - Fy sin(delta),
/// Fy_b = Fy cos(delta) + Fx sin(delta) (N). With `small_angle`, no rotation.
#[inline]
pub(crate) fn body_forces(
    sim: &Simulation,
    forces: &TireForces,
    delta: &PerWheel<f64>,
) -> (PerWheel<f64>, PerWheel<f64>) {
    if sim.small_angle {
        return (forces.fx, forces.fy);
    }
    if !sim.longitudinal {
        // No wheel spin, no Fx: only the cosine projection of Fy is left.
        // cos(0) = 1 exactly: unsteered wheels need no call.
        let cos = delta.map_per_axle(|_, d| if d == 0.0 { 1.0 } else { d.cos() });
        return (PerWheel::splat(0.0), PerWheel::from_fn(|w| forces.fy[w] * cos[w]));
    }
    let trig = delta.map_per_axle(|_, d| if d == 0.0 { (0.0, 1.0) } else { d.sin_cos() });
    let fxb = PerWheel::from_fn(|w| forces.fx[w] * trig[w].1 - forces.fy[w] * trig[w].0);
    let fyb = PerWheel::from_fn(|w| forces.fy[w] * trig[w].1 + forces.fx[w] * trig[w].0);
    (fxb, fyb)
}

/// The derivatives both models share, given the body-frame force sum along x
/// (N): dUx/dt = sum Fx_b / m + r Uy - drag Ux |Ux| / m minus
/// rolling g Ux / max(|Ux|, V_LOW) (longitudinal runs; else 0);
/// Jw domega/dt = T - Re Fx per wheel, held at 0 for a locked wheel that the
/// torque would turn backwards; dE/dt = Ux cos(psi) - Uy sin(psi),
/// dN/dt = Ux sin(psi) + Uy cos(psi), dpsi/dt = r.
#[inline]
pub(crate) fn shared_derivatives(
    sim: &Simulation,
    vehicle: &Vehicle,
    state: &State,
    fx_body_sum: f64,
    forces: &TireForces,
    torque: &PerWheel<f64>,
) -> Derivatives {
    let State { ux, uy, r, psi, .. } = *state;
    let (mut dux, mut domega) = (0.0, PerWheel::splat(0.0));
    if sim.longitudinal {
        let resist = vehicle.drag * ux * ux.abs() + vehicle.rolling * vehicle.m * sim.g * ux / ux.abs().max(V_LOW);
        dux = (fx_body_sum - resist) / vehicle.m + r * uy;
        let (re, jw) = (vehicle.re.unwrap_or(0.0), vehicle.jw.unwrap_or(PerWheel::splat(1.0)));
        domega = PerWheel::from_fn(|w: Wheel| {
            let d = (torque[w] - re * forces.fx[w]) / jw[w];
            if state.omega[w] <= 0.0 && d < 0.0 { 0.0 } else { d }
        });
    }
    let (s, c) = psi.sin_cos();
    Derivatives { dux, duy: 0.0, dr: 0.0, domega, deast: ux * c - uy * s, dnorth: ux * s + uy * c, dpsi: r }
}
