//! [`Simulator`]: the handout's step loop as one model evaluation.
//!
//! [`Simulator::eval`](Model::eval) is the one place where a step reads top to
//! bottom like the handout's loop: steering, torques, slips, loads,
//! tireforces, derivs. The integrator and the recorder are outside it.

use crate::integrate::{Dopri5, Euler, Heun, IntegratorKind, Rk4};
use crate::model::{Block, Fault, Model};
use crate::params::{Driver, Initial, ParamError, Simulation, Vehicle};
use crate::quantity::Quantity;
use crate::record::Sink;
use crate::run::{RunStats, SimError, TimeGrid, simulate, simulate_adaptive};
use crate::vehicle_model::{Derivatives, State};
use crate::wheel::{PerWheel, Wheel};
use crate::{derivs, loads, slips, steering, tireforces, torques};

/// Every intermediate value of one evaluation of the loop, at one instant.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Signals {
    /// The state the blocks read (Ux, Uy in m/s; r in rad/s).
    pub state: State,
    /// Steer angle per wheel, rad.
    pub delta: PerWheel<f64>,
    /// Wheel torque per wheel, N m.
    pub torque: PerWheel<f64>,
    /// Slip angle per wheel, rad.
    pub alpha: PerWheel<f64>,
    /// Normal load per wheel, N.
    pub fz: PerWheel<f64>,
    /// Lateral tire force per wheel (wheel frame), N.
    pub fy: PerWheel<f64>,
    /// State derivatives (dUy/dt in m/s^2, dr/dt in rad/s^2).
    pub derivs: Derivatives,
    /// Lateral acceleration ay = dUy/dt + r Ux, m/s^2.
    pub ay: f64,
    /// Sideslip at the CG beta = atan(Uy/Ux), rad.
    pub beta: f64,
}

/// One recordable value of [`Signals`]: what a history column shows.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SignalField {
    /// Forward velocity Ux, m/s.
    Ux,
    /// Lateral velocity Uy, m/s.
    Uy,
    /// Yaw rate r, rad/s.
    R,
    /// Steer angle of a wheel, rad.
    Delta(Wheel),
    /// Torque of a wheel, N m.
    Torque(Wheel),
    /// Slip angle of a wheel, rad.
    Alpha(Wheel),
    /// Normal load of a wheel, N.
    Fz(Wheel),
    /// Lateral force of a wheel, N.
    Fy(Wheel),
    /// dUy/dt, m/s^2.
    DUy,
    /// dr/dt, rad/s^2.
    Dr,
    /// Lateral acceleration, m/s^2.
    Ay,
    /// Sideslip angle, rad.
    Beta,
}

impl SignalField {
    /// Index of this field in [`Signals::slots`].
    pub fn slot(self) -> usize {
        match self {
            SignalField::Ux => 0,
            SignalField::Uy => 1,
            SignalField::R => 2,
            SignalField::Delta(w) => 3 + w.index(),
            SignalField::Torque(w) => 7 + w.index(),
            SignalField::Alpha(w) => 11 + w.index(),
            SignalField::Fz(w) => 15 + w.index(),
            SignalField::Fy(w) => 19 + w.index(),
            SignalField::DUy => 23,
            SignalField::Dr => 24,
            SignalField::Ay => 25,
            SignalField::Beta => 26,
        }
    }
}

impl Signals {
    /// Number of values in [`Signals::slots`].
    pub const SLOTS: usize = 27;

    /// Every value as a flat array, in the order of [`SignalField::slot`]:
    /// Ux, Uy, r, delta[4], T[4], alpha[4], Fz[4], Fy[4], dUy/dt, dr/dt, ay, beta.
    #[inline]
    pub fn slots(&self) -> [f64; Self::SLOTS] {
        let [d0, d1, d2, d3] = self.delta.0;
        let [t0, t1, t2, t3] = self.torque.0;
        let [a0, a1, a2, a3] = self.alpha.0;
        let [z0, z1, z2, z3] = self.fz.0;
        let [y0, y1, y2, y3] = self.fy.0;
        [
            self.state.ux,
            self.state.uy,
            self.state.r,
            d0,
            d1,
            d2,
            d3,
            t0,
            t1,
            t2,
            t3,
            a0,
            a1,
            a2,
            a3,
            z0,
            z1,
            z2,
            z3,
            y0,
            y1,
            y2,
            y3,
            self.derivs.duy,
            self.derivs.dr,
            self.ay,
            self.beta,
        ]
    }

    /// The step's blocks in loop order, each with its inputs and outputs and
    /// their units, one line each (the `--trace` view of one evaluation).
    pub fn trace(&self) -> String {
        let wheels = |v: &PerWheel<f64>| {
            Wheel::ALL.iter().map(|&w| format!("{} {:.6e}", w.name(), v[w])).collect::<Vec<_>>().join(", ")
        };
        let s = &self.state;
        [
            format!("  state       Ux = {:.6e} m/s, Uy = {:.6e} m/s, r = {:.6e} rad/s", s.ux, s.uy, s.r),
            format!("  steering    (t) -> delta [rad]: {}", wheels(&self.delta)),
            format!("  torques     (t) -> T [N m]: {}", wheels(&self.torque)),
            format!("  slips       (state, delta) -> alpha [rad]: {}", wheels(&self.alpha)),
            format!("  loads       () -> Fz [N]: {}", wheels(&self.fz)),
            format!("  tireforces  (alpha, Fz) -> Fy [N]: {}", wheels(&self.fy)),
            format!(
                "  derivs      (state, Fy, delta) -> dUy/dt = {:.6e} m/s^2, dr/dt = {:.6e} rad/s^2; ay = {:.6e} m/s^2, beta = {:.6e} rad",
                self.derivs.duy, self.derivs.dr, self.ay, self.beta
            ),
        ]
        .join("\n")
    }

    /// The value of `field`.
    pub fn get(&self, field: SignalField) -> f64 {
        self.slots()[field.slot()]
    }
}

/// A vehicle simulation: the three parameter structures, the initial state,
/// and the column lists of the chosen model.
#[derive(Clone, Debug)]
pub struct Simulator {
    vehicle: Vehicle,
    simulation: Simulation,
    driver: Driver,
    initial: Initial,
    states: Vec<Quantity>,
    signals: Vec<Quantity>,
    slots: Vec<usize>,
    envelope: Envelope,
}

/// The sane envelope of the state: beyond it the simulation has gone wayward
/// (a step far too large, a model pushed past its assumptions), whatever the
/// numbers still say.
///
/// |Uy| <= 3 max(Ux) + 5 m/s: sliding sideways at three times the forward
/// speed is no car's motion. |r| <= 10 + 5 max(mu_peak) g / min(Ux) rad/s:
/// five times the yaw rate at which the friction-limited lateral acceleration
/// mu g would turn the car at its lowest speed, plus a spin's 10 rad/s.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Envelope {
    /// Largest sane |Uy|, m/s.
    pub uy_max: f64,
    /// Largest sane |r|, rad/s.
    pub r_max: f64,
}

impl Simulator {
    /// Validates the parameters and sets up the model's states and signals.
    pub fn new(vehicle: Vehicle, simulation: Simulation, driver: Driver, initial: Initial) -> Result<Self, ParamError> {
        vehicle.validate()?;
        simulation.validate()?;
        driver.validate()?;
        initial.validate()?;
        let states = simulation.vmodel.states();
        let (signals, fields): (Vec<_>, Vec<SignalField>) = simulation.vmodel.signal_columns().into_iter().unzip();
        let slots = fields.into_iter().map(SignalField::slot).collect();
        let mu = vehicle.mu_peak.0.iter().fold(0.0f64, |m, &v| m.max(v));
        let envelope = Envelope {
            uy_max: 3.0 * simulation.speed.max() + 5.0,
            r_max: 10.0 + 5.0 * mu * simulation.g / simulation.speed.min(),
        };
        Ok(Simulator { vehicle, simulation, driver, initial, states, signals, slots, envelope })
    }

    /// The `vehicle` structure.
    pub fn vehicle(&self) -> &Vehicle {
        &self.vehicle
    }

    /// The `simulation` structure.
    pub fn simulation(&self) -> &Simulation {
        &self.simulation
    }

    /// The `driver` structure.
    pub fn driver(&self) -> &Driver {
        &self.driver
    }

    /// The initial state.
    pub fn initial(&self) -> &Initial {
        &self.initial
    }

    /// The sane envelope of the state (see [`Envelope`]).
    pub fn envelope(&self) -> Envelope {
        self.envelope
    }

    /// Fails if the state is outside the sane envelope.
    #[inline]
    fn check_envelope(&self, state: &State) -> Result<(), Fault> {
        let e = &self.envelope;
        for (name, value, limit) in [("Uy", state.uy, e.uy_max), ("r", state.r, e.r_max)] {
            if value.abs() > limit {
                return Err(Fault {
                    block: Block::Integrate,
                    quantity: name.into(),
                    wheel: None,
                    value,
                    limit: Some(limit),
                });
            }
        }
        Ok(())
    }

    /// The output grid t_k = k dt, k = 0..=N, N = round(t_end/dt).
    pub fn grid(&self) -> TimeGrid {
        TimeGrid { dt: self.simulation.dt, steps: self.simulation.steps() }
    }

    /// Runs the whole simulation with `simulation.integrator`, handing every
    /// grid point to `sink`.
    pub fn run<S: Sink>(&self, sink: &mut S) -> Result<RunStats, SimError> {
        let grid = self.grid();
        let (n, mode) = (self.states.len(), self.simulation.output);
        match self.simulation.integrator {
            IntegratorKind::Euler => simulate(self, &mut Euler, &grid, mode, sink),
            IntegratorKind::Heun => simulate(self, &mut Heun::new(n), &grid, mode, sink),
            IntegratorKind::Rk4 => simulate(self, &mut Rk4::new(n), &grid, mode, sink),
            IntegratorKind::Dopri5 => {
                simulate_adaptive(self, &mut Dopri5::new(n, self.simulation.tolerances), &grid, mode, sink)
            }
        }
    }
}

/// The first non-finite per-wheel value of a block's output.
#[inline]
fn check_wheels(block: Block, base: &str, values: &PerWheel<f64>) -> Result<(), Fault> {
    match values.first_non_finite() {
        None => Ok(()),
        Some(w) => Err(Fault {
            block,
            quantity: format!("{base}_{}", w.name()),
            wheel: Some(w),
            value: values[w],
            limit: None,
        }),
    }
}

#[inline]
fn check_scalar(block: Block, name: &str, value: f64) -> Result<(), Fault> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(Fault { block, quantity: name.to_string(), wheel: None, value, limit: None })
    }
}

impl Signals {
    /// The first non-finite value, checked in the order the blocks run, so the
    /// fault names the block that produced it from finite inputs.
    #[inline]
    fn check(&self) -> Result<(), Fault> {
        // Fast path: x * 0 is 0 for finite x and NaN for NaN or +-inf, so the sum
        // of those products is finite exactly when every value is. Four lanes
        // keep the additions independent.
        let slots = self.slots();
        let mut lanes = [0.0f64; 4];
        for chunk in slots.chunks(4) {
            for (lane, &x) in lanes.iter_mut().zip(chunk) {
                *lane += x * 0.0;
            }
        }
        if (lanes[0] + lanes[1] + lanes[2] + lanes[3]).is_finite() {
            return Ok(());
        }
        self.check_each()
    }

    #[cold]
    fn check_each(&self) -> Result<(), Fault> {
        check_scalar(Block::Integrate, "Ux", self.state.ux)?;
        check_scalar(Block::Integrate, "Uy", self.state.uy)?;
        check_scalar(Block::Integrate, "r", self.state.r)?;
        check_wheels(Block::Steering, "delta", &self.delta)?;
        check_wheels(Block::Torques, "T", &self.torque)?;
        check_wheels(Block::Slips, "alpha", &self.alpha)?;
        check_wheels(Block::Loads, "Fz", &self.fz)?;
        check_wheels(Block::Tireforces, "Fy", &self.fy)?;
        check_scalar(Block::Derivs, "dUy_dt", self.derivs.duy)?;
        check_scalar(Block::Derivs, "dr_dt", self.derivs.dr)?;
        check_scalar(Block::Derivs, "ay", self.ay)?;
        check_scalar(Block::Derivs, "beta", self.beta)
    }
}

impl Model for Simulator {
    type Signals = Signals;

    fn states(&self) -> &[Quantity] {
        &self.states
    }

    fn signals(&self) -> &[Quantity] {
        &self.signals
    }

    fn initial_state(&self, x: &mut [f64]) {
        self.simulation.vmodel.initial_state(&self.initial, x);
    }

    /// One pass of the handout's loop at time `t` (s) and state `x`.
    #[inline]
    fn eval(&self, t: f64, x: &[f64], dxdt: &mut [f64]) -> Result<Signals, Fault> {
        let (sim, veh, drv) = (&self.simulation, &self.vehicle, &self.driver);
        let state = sim.vmodel.state(x, sim.speed.at(t));
        let delta = steering(sim, drv, &state, t);
        let torque = torques(sim, drv, &state, t);
        let alpha = slips(sim, veh, &state, &delta);
        let fz = loads(sim, veh);
        let fy = tireforces(sim, veh, &alpha, &fz);
        let d = derivs(sim, veh, &state, &fy, &delta);
        sim.vmodel.write_derivatives(&d, dxdt);
        let signals = Signals {
            state,
            delta,
            torque,
            alpha,
            fz,
            fy,
            derivs: d,
            ay: d.duy + state.r * state.ux,
            beta: (state.uy / state.ux).atan(),
        };
        signals.check()?;
        self.check_envelope(&state)?;
        Ok(signals)
    }

    fn breakpoints(&self) -> Vec<f64> {
        let mut b = self.driver.steer.breakpoints();
        b.extend(self.simulation.speed.breakpoints());
        b.retain(|t| t.is_finite());
        b.sort_by(f64::total_cmp);
        b.dedup();
        b
    }

    #[inline]
    fn signal_values(&self, signals: &Signals, out: &mut [f64]) {
        let all = signals.slots();
        for (value, &slot) in out.iter_mut().zip(&self.slots) {
            *value = all[slot];
        }
    }
}
