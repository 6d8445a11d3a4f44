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

impl Layout {
    /// Writes the values of [`columns`] for `s` into `out`, in column order:
    /// the same values as reading each column's [`SignalField`], written
    /// straight from the fields (the step loop's recording path).
    #[inline]
    pub fn write_row(self, s: &crate::signals::Signals, out: &mut [f64]) {
        let st = &s.state;
        let d = &s.derivs;
        let [d0, d1, d2, d3] = s.delta.0;
        let [a0, a1, a2, a3] = s.alpha.0;
        let [z0, z1, z2, z3] = s.fz.0;
        let [y0, y1, y2, y3] = s.fy.0;
        #[rustfmt::skip]
        let common = [
            st.uy, st.r, d0, d1, d2, d3, a0, a1, a2, a3, z0, z1, z2, z3, y0, y1, y2, y3,
            d.duy, d.dr, st.ux, s.ay, s.beta, st.e, st.n, st.psi,
        ];
        out[..common.len()].copy_from_slice(&common);
        if self.longitudinal {
            let [o0, o1, o2, o3] = st.omega.0;
            let [k0, k1, k2, k3] = s.kappa.0;
            let [t0, t1, t2, t3] = s.torque.0;
            let [x0, x1, x2, x3] = s.fx.0;
            #[rustfmt::skip]
            let extra = [o0, o1, o2, o3, k0, k1, k2, k3, t0, t1, t2, t3, x0, x1, x2, x3, d.dux, s.ax];
            out[common.len()..common.len() + extra.len()].copy_from_slice(&extra);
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::signals::Signals;

    #[test]
    fn the_fast_row_writer_agrees_with_the_column_list() {
        // Distinct values in every slot, so any misplaced column shows.
        let mut s = Signals::default();
        let v = |i: usize| 1.0 + i as f64;
        s.state = State {
            ux: v(0),
            uy: v(1),
            r: v(2),
            omega: PerWheel([v(3), v(4), v(5), v(6)]),
            e: v(7),
            n: v(8),
            psi: v(9),
        };
        s.delta = PerWheel([v(10), v(11), v(12), v(13)]);
        s.torque = PerWheel([v(14), v(15), v(16), v(17)]);
        s.alpha = PerWheel([v(18), v(19), v(20), v(21)]);
        s.kappa = PerWheel([v(22), v(23), v(24), v(25)]);
        s.fz = PerWheel([v(26), v(27), v(28), v(29)]);
        s.fx = PerWheel([v(30), v(31), v(32), v(33)]);
        s.fy = PerWheel([v(34), v(35), v(36), v(37)]);
        s.derivs.dux = v(38);
        s.derivs.duy = v(39);
        s.derivs.dr = v(40);
        s.ay = v(41);
        s.ax = v(42);
        s.beta = v(43);
        for longitudinal in [false, true] {
            let sim = Simulation { longitudinal, ..Simulation::default() };
            let cols = columns(&sim);
            let mut fast = vec![0.0; cols.len()];
            Layout::of(&sim).write_row(&s, &mut fast);
            let slow: Vec<f64> = cols.iter().map(|(_, f)| s.get(*f)).collect();
            assert_eq!(fast, slow, "longitudinal = {longitudinal}");
        }
    }
}
