//! The sprung body's steps of [`Simulator::eval`](super::Simulator): its
//! roll from the state, the roll steer, the loads through its suspension,
//! its coupling into the car's equations, its rates, and the wheel-lift and
//! rollover check. Each is the identity (or nothing) for a body that does
//! not roll as a state.

use super::Simulator;
use crate::loads::loads_and_roll;
use crate::model::{Block, Fault};
use crate::signals::Signals;
use crate::sprung_body::Roll;
use crate::state::{BodyRoll, Derivatives, State};
use crate::wheel::{PerWheel, Wheel};

impl Simulator {
    /// The rolling body's states in `x` (`simulation.body = "roll"`).
    #[inline(always)]
    pub(super) fn roll(&self, x: &[f64]) -> Option<Roll> {
        self.sprung.as_ref().map(|b| b.part.roll(b.span.of(x)))
    }

    /// `delta` with each axle's roll steer at `roll`.
    #[inline(always)]
    pub(super) fn roll_steer(&self, roll: Option<Roll>, delta: PerWheel<f64>) -> PerWheel<f64> {
        match (&self.sprung, roll) {
            (Some(b), Some(roll)) => b.part.steer(roll, delta),
            _ => delta,
        }
    }

    /// The `loads` block at accelerations `accel` = [ax, ay] (m/s^2): each
    /// wheel's load, and the body's roll it came from.
    #[inline(always)]
    pub(super) fn loads(&self, accel: [f64; 2], roll: Option<Roll>, ux: f64) -> (PerWheel<f64>, BodyRoll) {
        let (mut fz, rolled) = self.body_loads(accel, roll);
        if self.vehicle.downforce > 0.0 {
            let aero = self.vehicle.downforce_at(ux);
            fz = PerWheel::from_fn(|w| fz[w] + aero[w]);
        }
        (fz, rolled)
    }

    /// The loads of the body's model (rigid, quasi-static roll, rolling).
    #[inline(always)]
    fn body_loads(&self, accel: [f64; 2], roll: Option<Roll>) -> (PerWheel<f64>, BodyRoll) {
        let (sim, veh) = (&self.simulation, &self.vehicle);
        match (&self.sprung, roll, &self.static_roll) {
            (Some(b), Some(roll), _) => b.part.loads(sim, veh, accel, roll),
            // `loads_and_roll`'s quasi-static roll, its geometry kept.
            (_, _, Some(geometry)) => {
                let body = geometry.at(accel[1], sim.g);
                let to_front = -veh.m * accel[0] * veh.h.unwrap_or(0.0) / veh.l;
                (crate::loads::wheel_loads(sim, veh, to_front, body.transfer), body)
            }
            _ => loads_and_roll(sim, veh, accel),
        }
    }

    /// The derivatives `d` of `state` with the body's roll (and pitch) in
    /// them, and the accelerations [dp/dt, dq/dt] (rad/s^2; 0 without the
    /// rolling body).
    #[inline(always)]
    pub(super) fn with_roll(&self, d: Derivatives, state: &State, roll: Option<Roll>) -> (Derivatives, [f64; 2]) {
        match (&self.sprung, roll) {
            (Some(b), Some(roll)) => b.part.couple(d, state, roll),
            _ => (d, [0.0; 2]),
        }
    }

    /// With the rolling body, the accelerations of the whole car's mass
    /// centre in `s`, m/s^2: sum Fy / m = ay - (m_s h' / m) dp/dt, and with
    /// the pitch sum Fx / m = ax + (m_s h'_theta / m) dq/dt (without them,
    /// ay and ax).
    #[inline(always)]
    pub(super) fn mass_centre_accel(&self, s: &Signals) -> Option<[f64; 2]> {
        let b = self.sprung.as_ref()?;
        let (geometry, m) = (b.part.geometry(), self.vehicle.m);
        let ax = match b.part.pitch() {
            Some(pitch) if pitch.longitudinal => {
                s.ax + pitch.m_s * (1.0 - pitch.anti_at(s.ax)) * pitch.h_s / m * s.body.dq_dt
            }
            _ => s.ax,
        };
        Some([ax, s.ay - geometry.m_s * geometry.arm / m * s.body.dp_dt])
    }

    /// Writes the rolling body's rates into its slice of `dxdt`.
    #[inline(always)]
    pub(super) fn write_roll(&self, roll: Option<Roll>, rates: [f64; 2], dxdt: &mut [f64]) {
        if let (Some(b), Some(roll)) = (&self.sprung, roll) {
            b.part.write(roll, rates, b.span.of_mut(dxdt));
        }
    }

    /// With a rolling body: each wheel's lift in `out` (1 where its load is
    /// 0), and a rollover, both wheels of one side lifted, as a fault of
    /// the `loads` block.
    #[inline(always)]
    pub(super) fn check_lift(&self, out: &mut Signals) -> Result<(), Fault> {
        if !self.simulation.body.rolls() {
            return Ok(());
        }
        out.body.lift = out.fz.map(|_, fz| if fz <= 0.0 { 1.0 } else { 0.0 });
        let lifted = |w: Wheel| out.body.lift[w] > 0.0;
        for (side, [front, rear]) in [("left", [Wheel::Lf, Wheel::Lr]), ("right", [Wheel::Rf, Wheel::Rr])] {
            if lifted(front) && lifted(rear) {
                return Err(Fault {
                    block: Block::Loads,
                    quantity: format!(
                        "both {side} wheels off the ground (lift_{} = lift_{} = 1)",
                        front.name(),
                        rear.name()
                    ),
                    wheel: Some(front),
                    value: out.body.phi,
                    limit: Some(0.0),
                });
            }
        }
        Ok(())
    }
}
