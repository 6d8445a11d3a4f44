//! `vmodel = "bike"`: the bicycle model. States x = [Uy, r]; the forward speed
//! Ux is a known input (`simulation.speed`). All four wheels are kept: each
//! axle's force is the sum of its two wheels.

use crate::params::{Initial, Simulation, Vehicle};
use crate::quantity::Quantity;
use crate::simulator::{Accessor, Signals};
use crate::vehicle_model::{Derivatives, State};
use crate::wheel::{Axle, PerWheel, Wheel};

/// Number of integrated states: Uy, r.
pub const NUM_STATES: usize = 2;

/// The states [Uy, r] with units.
pub fn states() -> Vec<Quantity> {
    vec![
        Quantity::new(
            "Uy",
            "m/s",
            "lateral velocity in the body frame, positive left",
        ),
        Quantity::new(
            "r",
            "rad/s",
            "yaw rate, positive counter-clockwise from above",
        ),
    ]
}

/// The recorded signals, in history column order:
/// delta, alpha, Fz, Fy per wheel, dUy_dt, dr_dt, Ux, ay, beta.
pub fn signal_columns() -> Vec<(Quantity, Accessor)> {
    let mut cols = Vec::new();
    let mut per_wheel = |base: &str, unit, what: &str, get: fn(&Signals) -> &PerWheel<f64>| {
        for (q, w) in Quantity::per_wheel(base, unit, what)
            .into_iter()
            .zip(Wheel::ALL)
        {
            cols.push((q, Accessor::Wheel(get, w)));
        }
    };
    per_wheel("delta", "rad", "road-wheel steer angle", |s| &s.delta);
    per_wheel("alpha", "rad", "tire slip angle", |s| &s.alpha);
    per_wheel("Fz", "N", "normal load", |s| &s.fz);
    per_wheel("Fy", "N", "lateral tire force in the wheel frame", |s| {
        &s.fy
    });
    type Scalar = (
        &'static str,
        &'static str,
        &'static str,
        fn(&Signals) -> f64,
    );
    let scalars: [Scalar; 5] = [
        ("dUy_dt", "m/s^2", "time derivative of Uy", |s| s.derivs.duy),
        ("dr_dt", "rad/s^2", "time derivative of r", |s| s.derivs.dr),
        ("Ux", "m/s", "forward velocity (input)", |s| s.state.ux),
        ("ay", "m/s^2", "lateral acceleration, dUy/dt + r Ux", |s| {
            s.ay
        }),
        (
            "beta",
            "rad",
            "sideslip angle at the CG, atan(Uy/Ux)",
            |s| s.beta,
        ),
    ];
    for (name, unit, what, get) in scalars {
        cols.push((Quantity::new(name, unit, what), Accessor::Scalar(get)));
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
    State {
        ux,
        uy: x[0],
        r: x[1],
    }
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
pub fn slip_angles(
    simulation: &Simulation,
    vehicle: &Vehicle,
    state: &State,
    delta: &PerWheel<f64>,
) -> PerWheel<f64> {
    let State { ux, uy, r } = *state;
    let front = (uy + vehicle.a * r) / ux;
    let rear = (uy - vehicle.b * r) / ux;
    let (front, rear) = if simulation.small_angle {
        (front, rear)
    } else {
        (front.atan(), rear.atan())
    };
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
        PerWheel::from_fn(|w| fy[w] * delta[w].cos())
    };
    let fyf = projected.axle_sum(Axle::Front);
    let fyr = projected.axle_sum(Axle::Rear);
    Derivatives {
        duy: (fyf + fyr) / vehicle.m - state.r * state.ux,
        dr: (vehicle.a * fyf - vehicle.b * fyr) / vehicle.izz,
    }
}
