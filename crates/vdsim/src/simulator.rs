//! [`Simulator`]: the handout's step loop as one model evaluation.
//!
//! [`Simulator::eval`](Model::eval) is the one place where a step reads top to
//! bottom like the handout's loop: steering, torques, slips, loads,
//! tireforces, derivs. The integrator and the recorder are outside it.

use crate::integrate::{Dopri5, Euler, Heun, IntegratorKind, Rk4};
use crate::loads::LoadModel;
use crate::model::{Block, Fault, Model};
use crate::params::{Driver, Initial, ParamError, Simulation, Vehicle};
use crate::quantity::Quantity;
use crate::record::Sink;
use crate::run::{RunStats, SimError, TimeGrid, simulate, simulate_adaptive};
use crate::signals::Signals;
use crate::vehicle_model::layout::{self, Layout};
use crate::vehicle_model::{State, VehicleModel};
use crate::{derivs, loads, slips, steering, tireforces, torques};
use std::cell::Cell;

/// The sane envelope of the state: beyond it the simulation has gone wayward
/// (a step far too large, a model pushed past its assumptions), whatever the
/// numbers still say.
///
/// |Uy| <= 3 max(Ux) + 5 m/s: sliding sideways at three times the forward
/// speed is no car's motion. |r| <= 10 + 5 max(mu_peak) g / min(Ux) rad/s:
/// five times the yaw rate at which the friction-limited lateral acceleration
/// mu g would turn the car at its lowest speed, plus a spin's 10 rad/s. For
/// longitudinal runs, max(Ux) is the larger of the speed input and the
/// initial Ux, and min(Ux) is taken as 1 m/s.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Envelope {
    /// Largest sane |Uy|, m/s.
    pub uy_max: f64,
    /// Largest sane |r|, rad/s.
    pub r_max: f64,
}

/// A vehicle simulation: the three parameter structures, the initial state,
/// and the column lists of the chosen model.
#[derive(Clone, Debug)]
pub struct Simulator {
    vehicle: Vehicle,
    simulation: Simulation,
    driver: Driver,
    initial: Initial,
    layout: Layout,
    states: Vec<Quantity>,
    columns: Vec<Quantity>,
    envelope: Envelope,
    /// ax, ay (m/s^2) of the last accepted point, for load transfer.
    last_accel: Cell<[f64; 2]>,
}

fn needs(ok: bool, key: &'static str, needed_by: &str, what: &'static str) -> Result<(), ParamError> {
    if ok { Ok(()) } else { Err(ParamError::Missing { key, needed_by: needed_by.to_string(), what }) }
}

impl Simulator {
    /// Validates the parameters (including those the chosen models need) and
    /// sets up the model's states and columns.
    pub fn new(vehicle: Vehicle, simulation: Simulation, driver: Driver, initial: Initial) -> Result<Self, ParamError> {
        vehicle.validate()?;
        simulation.validate()?;
        driver.validate()?;
        initial.validate()?;
        if simulation.vmodel == VehicleModel::FourWheel {
            needs(vehicle.d.is_some(), "vehicle.d", "vmodel = \"fourwheel\"", "track widths [front, rear], m")?;
        }
        if simulation.longitudinal {
            let by = "simulation.longitudinal = true";
            needs(vehicle.re.is_some(), "vehicle.Re", by, "the effective rolling radius, m")?;
            needs(vehicle.jw.is_some(), "vehicle.Jw", by, "each wheel's spin inertia, kg m^2")?;
        }
        if simulation.loads == LoadModel::Transfer {
            let by = "simulation.loads = \"transfer\"";
            needs(vehicle.h.is_some(), "vehicle.h", by, "the CG height, m")?;
            needs(vehicle.d.is_some(), "vehicle.d", by, "track widths [front, rear], m")?;
        }
        let layout = Layout::of(&simulation);
        let states = layout.states();
        let columns: Vec<Quantity> = layout::columns(&simulation).into_iter().map(|(q, _)| q).collect();
        let mu = vehicle.mu_peak.0.iter().fold(0.0f64, |m, &v| m.max(v));
        let top_speed = simulation.speed.max().max(initial.ux.unwrap_or(0.0));
        // Ux as an input never goes below its smallest value; as a state it may
        // reach standstill, where the yaw rate is bounded at 1 m/s.
        let low_speed = if simulation.longitudinal { 1.0 } else { simulation.speed.min() };
        let envelope = Envelope { uy_max: 3.0 * top_speed + 5.0, r_max: 10.0 + 5.0 * mu * simulation.g / low_speed };
        Ok(Simulator {
            vehicle,
            simulation,
            driver,
            initial,
            layout,
            states,
            columns,
            envelope,
            last_accel: Cell::new([0.0, 0.0]),
        })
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

    /// Sets the accelerations [ax, ay] (m/s^2) that load transfer uses for the
    /// next evaluation, as [`Model::accept`] does during a run; for replaying
    /// one point of a recorded run (`--trace`).
    pub fn set_previous_accelerations(&self, accel: [f64; 2]) {
        self.last_accel.set(accel);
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
    /// recorded point to `sink`.
    pub fn run<S: Sink>(&self, sink: &mut S) -> Result<RunStats, SimError> {
        self.last_accel.set([0.0, 0.0]);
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

impl Model for Simulator {
    type Signals = Signals;

    fn states(&self) -> &[Quantity] {
        &self.states
    }

    fn columns(&self) -> &[Quantity] {
        &self.columns
    }

    fn initial_state(&self, x: &mut [f64]) {
        self.layout.initial_state(&self.initial, &self.simulation, &self.vehicle, x);
    }

    /// One pass of the handout's loop at time `t` (s) and state `x`.
    #[inline(always)]
    fn eval(&self, t: f64, x: &[f64], dxdt: &mut [f64]) -> Result<Signals, Fault> {
        let (sim, veh, drv) = (&self.simulation, &self.vehicle, &self.driver);
        let state = self.layout.state(x, sim.speed.at(t));
        let delta = steering(sim, drv, &state, t);
        let torque = torques(sim, drv, &state, t);
        let slip = slips(sim, veh, &state, &delta);
        let fz = loads(sim, veh, self.last_accel.get());
        let forces = tireforces(sim, veh, &slip, &fz);
        let d = derivs(sim, veh, &state, &forces, &delta, &torque);
        self.layout.write_derivatives(&d, dxdt);
        let signals = Signals {
            state,
            delta,
            torque,
            alpha: slip.alpha,
            kappa: slip.kappa,
            fz,
            fx: forces.fx,
            fy: forces.fy,
            derivs: d,
            ay: d.duy + state.r * state.ux,
            ax: d.dux - state.r * state.uy,
            beta: (state.uy / state.ux).atan(),
        };
        signals.check()?;
        self.check_envelope(&state)?;
        Ok(signals)
    }

    fn breakpoints(&self) -> Vec<f64> {
        let mut b = self.driver.steer.breakpoints();
        b.extend(self.driver.torque.breakpoints());
        b.extend(self.simulation.speed.breakpoints());
        b.retain(|t| t.is_finite());
        b.sort_by(f64::total_cmp);
        b.dedup();
        b
    }

    #[inline(always)]
    fn signal_values(&self, signals: &Signals, out: &mut [f64]) {
        self.layout.write_row(signals, out);
    }

    #[inline]
    fn project(&self, x: &mut [f64]) {
        self.layout.project(x);
    }

    fn held_states(&self, x: &[f64]) -> Vec<usize> {
        if self.simulation.longitudinal { (3..7).filter(|&i| x[i] <= 0.0).collect() } else { Vec::new() }
    }

    #[inline]
    fn accept(&self, signals: &Signals) {
        self.last_accel.set([signals.ax, signals.ay]);
    }

    fn has_memory(&self) -> bool {
        self.simulation.loads == LoadModel::Transfer
    }
}
