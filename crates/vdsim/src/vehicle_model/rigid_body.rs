//! [`Body`]: the vehicle body's states, a part of the loop.
//!
//! The body is a rigid body moving in the road plane: its velocities in
//! its own frame (Uy, r, and with `simulation.longitudinal` Ux and each
//! wheel's spin omega), and its pose in the world frame (E, N, psi). It
//! declares those states in that order, unpacks them into the blocks'
//! [`State`], and writes the `derivs` block's [`Derivatives`] back: its own
//! slice of the state vector is all it sees.

use crate::params::{Initial, Simulation, Vehicle};
use crate::part::Part;
use crate::quantity::Quantity;
use crate::state::{Derivatives, State};
use crate::wheel::{PerWheel, Wheel};

/// Velocities (m/s, rad/s) below this magnitude are rest: [`Body::project`]
/// snaps them to 0. A picometre per second; far below any resolution the
/// models have, far above the denormal range.
pub const REST: f64 = 1e-12;

/// Where each state sits in the body's own slice, in the order
/// [`Body::states`] declares them: Uy, r, then (with wheel spin) Ux and
/// omega per wheel, then E, N, psi.
const UY: usize = 0;
const R: usize = 1;
const UX: usize = 2;
const OMEGA: usize = 3;

/// The body's states: [Uy, r, (Ux, omega x4), E, N, psi].
#[derive(Clone, Debug, PartialEq)]
pub struct Body {
    /// Whether Ux and the wheels' spins are states (`simulation.longitudinal`).
    spin: bool,
    /// The states at the start, in the body's own order.
    x0: Vec<f64>,
}

impl Body {
    /// The body of a run of `vehicle` in `simulation` starting from
    /// `initial`: Ux defaults to the speed at t = 0, the wheels roll freely
    /// at omega = Ux / Re, and the pose defaults to the path's start (or the
    /// origin).
    pub fn new(initial: &Initial, simulation: &Simulation, vehicle: &Vehicle) -> Self {
        let spin = simulation.longitudinal;
        let start = simulation.path.as_ref().map_or((0.0, 0.0, 0.0), |p| p.start());
        let pose = [initial.east.unwrap_or(start.0), initial.north.unwrap_or(start.1), initial.psi.unwrap_or(start.2)];
        let mut x0 = vec![initial.uy, initial.r];
        if spin {
            let ux = initial.ux.unwrap_or_else(|| simulation.speed.value(simulation.t_start, 0.0));
            let rolling = ux.max(0.0) / vehicle.re.unwrap_or(1.0);
            x0.push(ux);
            x0.extend(Wheel::ALL.map(|w| initial.omega.map_or(rolling, |o| o[w])));
        }
        x0.extend(pose);
        Body { spin, x0 }
    }

    /// Where E sits in the body's slice.
    #[inline(always)]
    fn pose_at(&self) -> usize {
        if self.spin { OMEGA + 4 } else { UX }
    }

    /// The blocks' [`State`] from the body's states `x` and the speed input
    /// `ux_input` (m/s; used when Ux is not a state). A wheel spin below zero
    /// reads as 0 (a braked wheel locks, it does not turn backwards).
    #[inline(always)]
    pub fn state(&self, x: &[f64], ux_input: f64) -> State {
        let p = self.pose_at();
        State {
            ux: if self.spin { x[UX] } else { ux_input },
            uy: x[UY],
            r: x[R],
            omega: if self.spin { PerWheel::from_fn(|w| x[OMEGA + w.index()].max(0.0)) } else { PerWheel::splat(0.0) },
            east: x[p],
            north: x[p + 1],
            psi: x[p + 2],
        }
    }

    /// Ux of `state`: its state Ux when Ux is a state, else `input` (m/s).
    #[inline(always)]
    pub fn ux_or(&self, state: &State, input: f64) -> f64 {
        if self.spin { state.ux } else { input }
    }

    /// The world pose (E, N, psi) in the body's states `x` (m, m, rad).
    #[inline(always)]
    pub fn pose(&self, x: &[f64]) -> (f64, f64, f64) {
        let p = self.pose_at();
        (x[p], x[p + 1], x[p + 2])
    }

    /// The pose at the start (m, m, rad).
    pub fn initial_pose(&self) -> (f64, f64, f64) {
        self.pose(&self.x0)
    }

    /// Writes the `derivs` block's derivatives `d` into the body's slice of
    /// dx/dt.
    #[inline(always)]
    pub fn write(&self, d: &Derivatives, dxdt: &mut [f64]) {
        let p = self.pose_at();
        dxdt[UY] = d.duy;
        dxdt[R] = d.dr;
        if self.spin {
            dxdt[UX] = d.dux;
            for w in Wheel::ALL {
                dxdt[OMEGA + w.index()] = d.domega[w];
            }
        }
        dxdt[p] = d.deast;
        dxdt[p + 1] = d.dnorth;
        dxdt[p + 2] = d.dpsi;
    }

    /// Keeps the body's states admissible after a step: wheel spins and
    /// the forward speed stay >= 0 (the models drive forwards: a braked
    /// wheel locks, it does not turn backwards, and a car braked to rest
    /// stays there instead of creeping back by the integrator's overshoot),
    /// and the velocities (Uy, r, Ux, omega) that have decayed below
    /// [`REST`] are snapped to 0, so that a car at rest is at rest, not at
    /// 1e-167 m/s with every later step on denormal numbers.
    #[inline(always)]
    pub fn project(&self, x: &mut [f64]) {
        let snap = |v: &mut f64| {
            if v.abs() < REST {
                *v = 0.0;
            }
        };
        snap(&mut x[UY]);
        snap(&mut x[R]);
        if self.spin {
            for v in &mut x[UX..OMEGA + 4] {
                *v = v.max(0.0);
                snap(v);
            }
        }
    }

    /// The wheel spins in the body's states `x` as they are (rad/s; the
    /// blocks read them through [`Body::state`] as max(omega, 0)), or 0
    /// without them.
    pub fn omega(&self, x: &[f64]) -> PerWheel<f64> {
        if self.spin { PerWheel::from_fn(|w| x[OMEGA + w.index()]) } else { PerWheel::splat(0.0) }
    }

    /// The positions in the body's slice of the states held at a bound at
    /// `x`: locked wheels.
    pub fn held_states(&self, x: &[f64]) -> Vec<usize> {
        if !self.spin {
            return Vec::new();
        }
        Wheel::ALL.iter().map(|w| OMEGA + w.index()).filter(|&i| x[i] <= 0.0).collect()
    }
}

impl Part for Body {
    fn name(&self) -> &str {
        "body"
    }

    fn states(&self) -> Vec<Quantity> {
        let mut states = vec![
            Quantity::new("Uy", "m/s", "lateral velocity in the body frame, positive left"),
            Quantity::new("r", "rad/s", "yaw rate, positive counter-clockwise from above"),
        ];
        if self.spin {
            states.push(Quantity::new("Ux", "m/s", "forward velocity in the body frame"));
            states.extend(Quantity::per_wheel("omega", "rad/s", "wheel spin rate"));
        }
        states.push(Quantity::new("E", "m", "east position of the CG in the world frame"));
        states.push(Quantity::new("N", "m", "north position of the CG in the world frame"));
        states.push(Quantity::new("psi", "rad", "heading, counter-clockwise from the E axis"));
        states
    }

    fn initial_state(&self, x: &mut [f64]) {
        x.copy_from_slice(&self.x0);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_declared_order_is_the_order_the_body_reads() {
        for longitudinal in [false, true] {
            let sim = Simulation { longitudinal, ..Simulation::default() };
            let body = Body::new(&Initial::default(), &sim, &Vehicle::handout());
            let names: Vec<String> = body.states().into_iter().map(|q| q.name).collect();
            let n = names.len();
            let x: Vec<f64> = (1..=n).map(|k| k as f64).collect();
            let s = body.state(&x, 99.0);
            let at = |name: &str| (names.iter().position(|q| q == name).unwrap() + 1) as f64;
            assert_eq!((s.uy, s.r, s.east, s.north, s.psi), (at("Uy"), at("r"), at("E"), at("N"), at("psi")));
            if longitudinal {
                assert_eq!((s.ux, s.omega[Wheel::Lf], s.omega[Wheel::Rr]), (at("Ux"), at("omega_lf"), at("omega_rr")));
            } else {
                assert_eq!(s.ux, 99.0);
            }
            let d = Derivatives {
                dux: s.ux,
                duy: s.uy,
                dr: s.r,
                domega: s.omega,
                deast: s.east,
                dnorth: s.north,
                dpsi: s.psi,
            };
            let mut dxdt = vec![0.0; n];
            body.write(&d, &mut dxdt);
            assert_eq!(dxdt, x, "written where it was read");
        }
    }
}
