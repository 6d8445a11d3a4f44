//! The state vector and the history's columns, which depend on whether the
//! run is `longitudinal`, not on the vehicle model.
//!
//! - lateral runs: x = [Uy, r, E, N, psi], with Ux the input `simulation.speed`;
//! - longitudinal runs: x = [Uy, r, Ux, omega_lf, omega_rf, omega_lr, omega_rr, E, N, psi].

use crate::params::{Initial, Simulation, Vehicle};
use crate::quantity::Quantity;
use crate::signals::SignalField;
use crate::vehicle_model::{Derivatives, State};
use crate::wheel::{PerWheel, Wheel};

/// Where each state lives in the state vector.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Layout {
    /// Ux and the wheel spins are states.
    pub longitudinal: bool,
}

impl Layout {
    /// The layout of `simulation`.
    pub fn of(simulation: &Simulation) -> Self {
        Layout { longitudinal: simulation.longitudinal }
    }

    /// Number of states.
    pub fn len(self) -> usize {
        if self.longitudinal { 10 } else { 5 }
    }

    /// Always false: every layout has states.
    pub fn is_empty(self) -> bool {
        false
    }

    fn world(self) -> usize {
        if self.longitudinal { 7 } else { 2 }
    }

    /// Names, units and meanings of the states, in state-vector order.
    pub fn states(self) -> Vec<Quantity> {
        let mut q = vec![
            Quantity::new("Uy", "m/s", "lateral velocity in the body frame, positive left"),
            Quantity::new("r", "rad/s", "yaw rate, positive counter-clockwise from above"),
        ];
        if self.longitudinal {
            q.push(Quantity::new("Ux", "m/s", "forward velocity in the body frame"));
            q.extend(Quantity::per_wheel("omega", "rad/s", "wheel spin rate"));
        }
        q.extend(world_quantities());
        q
    }

    /// The block-facing [`State`] from the state vector `x` and the speed
    /// input `ux_input` (m/s; used when Ux is not a state). A wheel spin below
    /// zero reads as 0 (a braked wheel locks, it does not turn backwards).
    #[inline]
    pub fn state(self, x: &[f64], ux_input: f64) -> State {
        let w = self.world();
        let (ux, omega) = if self.longitudinal {
            (x[2], PerWheel([x[3].max(0.0), x[4].max(0.0), x[5].max(0.0), x[6].max(0.0)]))
        } else {
            (ux_input, PerWheel::splat(0.0))
        };
        State { ux, uy: x[0], r: x[1], omega, e: x[w], n: x[w + 1], psi: x[w + 2] }
    }

    /// Writes `d` into the vector `dxdt`, in state order.
    #[inline]
    pub fn write_derivatives(self, d: &Derivatives, dxdt: &mut [f64]) {
        dxdt[0] = d.duy;
        dxdt[1] = d.dr;
        if self.longitudinal {
            dxdt[2] = d.dux;
            dxdt[3..7].copy_from_slice(&d.domega.0);
        }
        let w = self.world();
        dxdt[w] = d.de;
        dxdt[w + 1] = d.dn;
        dxdt[w + 2] = d.dpsi;
    }

    /// The initial state vector: `initial`, with Ux defaulting to the speed at
    /// t = 0 and the wheels rolling freely at omega = Ux / Re.
    pub fn initial_state(self, initial: &Initial, simulation: &Simulation, vehicle: &Vehicle, x: &mut [f64]) {
        x[0] = initial.uy;
        x[1] = initial.r;
        if self.longitudinal {
            let ux = initial.ux.unwrap_or_else(|| simulation.speed.initial());
            x[2] = ux;
            let rolling = ux.max(0.0) / vehicle.re.unwrap_or(1.0);
            let omega = initial.omega.unwrap_or(PerWheel::splat(rolling));
            x[3..7].copy_from_slice(&omega.0);
        }
        let w = self.world();
        x[w] = initial.e;
        x[w + 1] = initial.n;
        x[w + 2] = initial.psi;
    }

    /// Keeps `x` admissible after a step: wheel spins stay >= 0.
    #[inline]
    pub fn project(self, x: &mut [f64]) {
        if self.longitudinal {
            for o in &mut x[3..7] {
                *o = o.max(0.0);
            }
        }
    }
}

fn world_quantities() -> [Quantity; 3] {
    [
        Quantity::new("E", "m", "east position of the CG in the world frame"),
        Quantity::new("N", "m", "north position of the CG in the world frame"),
        Quantity::new("psi", "rad", "heading, counter-clockwise from the E axis"),
    ]
}

/// The history's columns after `t`, in order, with how to read each from the
/// signals: the bicycle issue's columns first (Uy, r, delta, alpha, Fz, Fy,
/// dUy_dt, dr_dt, Ux, ay, beta), then E, N, psi, then for longitudinal runs
/// omega, kappa, T, Fx per wheel, dUx_dt and ax.
pub fn columns(simulation: &Simulation) -> Vec<(Quantity, SignalField)> {
    type PerWheelColumn = (&'static str, &'static str, &'static str, fn(Wheel) -> SignalField);
    let mut cols = Vec::new();
    let per_wheel = |cols: &mut Vec<(Quantity, SignalField)>, list: &[PerWheelColumn]| {
        for &(base, unit, what, field) in list {
            for (q, w) in Quantity::per_wheel(base, unit, what).into_iter().zip(Wheel::ALL) {
                cols.push((q, field(w)));
            }
        }
    };
    let states = Layout { longitudinal: false }.states();
    cols.push((states[0].clone(), SignalField::Uy));
    cols.push((states[1].clone(), SignalField::R));
    per_wheel(
        &mut cols,
        &[
            ("delta", "rad", "road-wheel steer angle", SignalField::Delta),
            ("alpha", "rad", "tire slip angle", SignalField::Alpha),
            ("Fz", "N", "normal load", SignalField::Fz),
            ("Fy", "N", "lateral tire force in the wheel frame", SignalField::Fy),
        ],
    );
    let ux_meaning = if simulation.longitudinal { "forward velocity (state)" } else { "forward velocity (input)" };
    let scalars = [
        ("dUy_dt", "m/s^2", "time derivative of Uy", SignalField::DUy),
        ("dr_dt", "rad/s^2", "time derivative of r", SignalField::Dr),
        ("Ux", "m/s", ux_meaning, SignalField::Ux),
        ("ay", "m/s^2", "lateral acceleration, dUy/dt + r Ux", SignalField::Ay),
        ("beta", "rad", "sideslip angle at the CG, atan(Uy/Ux)", SignalField::Beta),
    ];
    for (name, unit, what, field) in scalars {
        cols.push((Quantity::new(name, unit, what), field));
    }
    let [e, n, psi] = world_quantities();
    cols.extend([(e, SignalField::E), (n, SignalField::N), (psi, SignalField::Psi)]);
    if simulation.longitudinal {
        per_wheel(
            &mut cols,
            &[
                ("omega", "rad/s", "wheel spin rate", SignalField::Omega),
                ("kappa", "1", "longitudinal slip ratio", SignalField::Kappa),
                ("T", "N m", "wheel torque, positive driving", SignalField::Torque),
                ("Fx", "N", "longitudinal tire force in the wheel frame", SignalField::Fx),
            ],
        );
        cols.push((Quantity::new("dUx_dt", "m/s^2", "time derivative of Ux"), SignalField::DUx));
        cols.push((Quantity::new("ax", "m/s^2", "longitudinal acceleration, dUx/dt - r Uy"), SignalField::Ax));
    }
    cols
}
