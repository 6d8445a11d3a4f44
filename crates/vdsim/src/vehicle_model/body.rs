//! Kinematics both vehicle models share: slip angles and slip ratios at each
//! wheel's position, tire forces turned into the body frame, and the
//! longitudinal, wheel-spin and world-frame derivatives.

use crate::params::{Simulation, Vehicle};
use crate::state::{Derivatives, Slip, State, TireForces};
use crate::wheel::{PerWheel, Wheel};

/// The contact patch's velocity angle and the weight of the steer angle in
/// the slip angle, from its lateral (`num`) and forward (`den`) velocity in
/// the body frame (m/s), with the low-speed treatment below `v_low` (m/s):
/// (atan(num / max(|den|, v_low)), clamp(den / v_low, -1, 1)); with
/// `small_angle` the ratio without the atan.
///
/// At den >= v_low this is (atan(num/den), 1): the slip angle is exactly
/// atan(num/den) - delta. Below, the denominator is held at v_low and the
/// steer angle's share shrinks with the forward speed, so that
/// alpha = atan(num/v_low) - (den/v_low) delta, the small-angle slip angle of
/// the wheel's own frame, (num - den delta)/v_low, with its denominator held:
/// the tire force becomes a stiff damper of the lateral slip velocity (the
/// kinematic limit, rolling without side slip), alpha is 0 at rest whatever
/// the steer, and stays continuous through a standstill. Driving backwards
/// (den <= -v_low) gives atan(num/|den|) + delta, the slip angle of a
/// reversing wheel.
#[inline(always)]
fn slip_angle(num: f64, den: f64, small_angle: bool, v_low: f64) -> (f64, f64) {
    if den >= v_low {
        return (if small_angle { num / den } else { (num / den).atan() }, 1.0);
    }
    let held = den.abs().max(v_low);
    let ratio = num / held;
    (if small_angle { ratio } else { ratio.atan() }, (den / v_low).clamp(-1.0, 1.0))
}

/// alpha_i = atan((Uy + x_i r)/(Ux - y_i r)) - delta_i, rad, for wheels at
/// positions (x_i, y_i) (m, x forward, y left), where the forward velocity
/// Ux - y_i r is at least `simulation.v_low`; below it, the low-speed
/// treatment of [`slip_angle`].
#[inline(always)]
pub(crate) fn slip_angles(
    sim: &Simulation,
    state: &State,
    pos: &PerWheel<(f64, f64)>,
    delta: &PerWheel<f64>,
) -> PerWheel<f64> {
    let State { ux, uy, r, .. } = *state;
    let velocity = pos.map(|_, (x, y)| (uy + x * r, ux - y * r));
    let angle = velocity.map_per_axle(|_, (num, den)| slip_angle(num, den, sim.small_angle, sim.v_low));
    PerWheel::from_fn(|w| angle[w].0 - angle[w].1 * delta[w])
}

/// kappa_i = (Re omega_i - Vx_i) / max(|Vx_i|, v_low), with Vx_i the wheel
/// centre's velocity along its heading,
/// Vx_i = (Ux - y_i r) cos(delta_i) + (Uy + x_i r) sin(delta_i). Zero when the
/// run has no wheel spin. Below `simulation.v_low` the denominator is held,
/// so near standstill kappa stays finite and goes to 0 with the slip
/// velocity instead of dividing by zero.
#[inline(always)]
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
        (re * state.omega[w] - vx) / vx.abs().max(sim.v_low)
    })
}

/// Slip angles and slip ratios of wheels at positions `pos` (the `slips`
/// block of every model).
#[inline(always)]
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
/// Without wheel spin (Fx = 0) Fx_b = -Fy sin(delta): it pushes on no held
/// speed, but a wheel off the centre line (`off_axis`: the four-wheel
/// model) turns it into a yaw moment -y Fx_b; the bicycle's wheels are on
/// the axis, so it skips the sine there (Fx_b = 0).
#[inline(always)]
pub(crate) fn body_forces(
    sim: &Simulation,
    forces: &TireForces,
    delta: &PerWheel<f64>,
    off_axis: bool,
) -> (PerWheel<f64>, PerWheel<f64>) {
    if sim.small_angle {
        return (forces.fx, forces.fy);
    }
    if !sim.longitudinal && !off_axis {
        // cos(0) = 1 exactly: unsteered wheels need no call.
        let cos = delta.map_per_axle(|_, d| if d == 0.0 { 1.0 } else { d.cos() });
        return (PerWheel::splat(0.0), PerWheel::from_fn(|w| forces.fy[w] * cos[w]));
    }
    // sin, cos of each axle's steer; (0, 1) exactly for unsteered wheels.
    let trig = delta.map_per_axle(|_, d| if d == 0.0 { (0.0, 1.0) } else { d.sin_cos() });
    let fxb = PerWheel::from_fn(|w| forces.fx[w] * trig[w].1 - forces.fy[w] * trig[w].0);
    let fyb = PerWheel::from_fn(|w| forces.fy[w] * trig[w].1 + forces.fx[w] * trig[w].0);
    (fxb, fyb)
}

/// The derivatives both models share, given the body-frame force sum along x
/// (N): dUx/dt = sum Fx_b / m + r Uy - drag Ux |Ux| / m minus
/// rolling g Ux / max(|Ux|, v_low) (longitudinal runs; else 0);
/// Jw domega/dt = T - Re Fx per wheel (the torque balance alone: the `derivs`
/// block applies the lock rule, [`crate::wheel_lock`]); dE/dt = Ux cos(psi) - Uy sin(psi),
/// dN/dt = Ux sin(psi) + Uy cos(psi), dpsi/dt = r.
#[inline(always)]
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
        let resist = vehicle.drag * ux * ux.abs() + vehicle.rolling * vehicle.m * sim.g * ux / ux.abs().max(sim.v_low);
        dux = (fx_body_sum - resist) / vehicle.m + r * uy;
        let (re, jw) = (vehicle.re.unwrap_or(0.0), vehicle.jw.unwrap_or(PerWheel::splat(1.0)));
        domega = PerWheel::from_fn(|w: Wheel| (torque[w] - re * forces.fx[w]) / jw[w]);
    }
    let (s, c) = psi.sin_cos();
    Derivatives { dux, duy: 0.0, dr: 0.0, domega, deast: ux * c - uy * s, dnorth: ux * s + uy * c, dpsi: r }
}

#[cfg(test)]
mod tests {
    use super::slip_angle;
    use proptest::prelude::*;

    const V_LOW: f64 = 1.0;

    fn alpha(num: f64, den: f64, delta: f64, small: bool) -> f64 {
        let (angle, share) = slip_angle(num, den, small, V_LOW);
        angle - share * delta
    }

    proptest! {
        #[test]
        fn above_v_low_the_slip_angle_is_exactly_the_handouts(
            num in -30.0f64..30.0, den in V_LOW..60.0, delta in -0.6f64..0.6
        ) {
            prop_assert_eq!(alpha(num, den, delta, false), (num / den).atan() - delta);
            prop_assert_eq!(alpha(num, den, delta, true), num / den - delta);
        }

        #[test]
        fn the_slip_angle_is_continuous_through_v_low_and_a_standstill(
            num in -2.0f64..2.0, den in -2.0f64..2.0, delta in -0.6f64..0.6
        ) {
            // Lipschitz in den with constant (|num| + |delta|) / v_low.
            let h = 1e-7;
            let jump = (alpha(num, den + h, delta, false) - alpha(num, den, delta, false)).abs();
            prop_assert!(jump <= 1.01 * (num.abs() + delta.abs()) * h / V_LOW + 1e-15, "jump {}", jump);
        }

        #[test]
        fn at_rest_the_slip_angle_is_zero_whatever_the_steer(delta in -0.6f64..0.6) {
            prop_assert_eq!(alpha(0.0, 0.0, delta, false), 0.0);
        }

        #[test]
        fn below_v_low_the_tire_is_a_damper_of_the_wheels_own_side_slip(
            num in -0.05f64..0.05, den in 0.0f64..1.0, delta in -0.05f64..0.05
        ) {
            // The wheel-frame lateral velocity is num cos(delta) - den sin(delta),
            // about num - den delta; alpha is that over v_low (small angles).
            let wheel_frame = (num * delta.cos() - den * delta.sin()) / V_LOW;
            prop_assert!((alpha(num, den, delta, false) - wheel_frame).abs() < 2e-3);
        }
    }

    #[test]
    fn driving_backwards_steers_the_other_way() {
        // den <= -v_low: atan(num/|den|) + delta, a reversing wheel's slip angle.
        assert_eq!(alpha(0.3, -4.0, 0.1, false), (0.3f64 / 4.0).atan() + 0.1);
    }
}
