//! [`Simulator`]: the handout's step loop as one model evaluation.
//!
//! [`Simulator::eval`](Model::eval) is the one place where a step reads top to
//! bottom like the handout's loop: steering, torques, slips, loads,
//! tireforces, derivs. The integrator and the recorder are outside it.

use crate::control::ControlInput;
use crate::driver::Driver;
use crate::error::Error;
use crate::integrate::{Dopri5, Euler, ExplicitRungeKutta, Heun, IntegratorKind, Rk4};
use crate::layout::{Layout, Placed};
use crate::loads::{LoadModel, solve as solve_loads};
use crate::model::{Block, Fault, Model};
use crate::params::{Initial, ParamError, Simulation, Speed, Vehicle};
use crate::part::Part;
use crate::path::PathCoords;
use crate::path::states::PathStates;
use crate::quantity::Quantity;
use crate::record::{Recording, Sink};
use crate::relaxation::Relaxation;
use crate::run::{RunStats, SimError, TimeGrid, simulate, simulate_adaptive};
use crate::signals::Signals;
use crate::sprung_body::SprungBody;
use crate::tire::Tire;
use crate::vehicle_model::rigid_body::Body;
use crate::wheel::PerWheel;
use crate::{derivs, relaxation, rolling_share, slips, steering, tireforces, torques};
use std::sync::Arc;

mod assembly;
mod guards;
mod sprung;
mod warnings;

use assembly::{check_model_needs, declarations, recording_of};
pub use guards::Envelope;
use guards::{check_steer, friction_of, static_grip_of};

/// The simulator's discrete memory between accepted points (not a state):
/// what load transfer reads.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Memory {
    /// ax, ay (m/s^2) of the last accepted point; [0, 0] at the start.
    pub accel: [f64; 2],
    /// Path coordinate s (m) of the last accepted point, where the next
    /// projection onto the path starts its search.
    pub s: f64,
    /// Each wheel's lock mode: by state (fixed-step methods), or held over
    /// each step by the adaptive method, which locates lock and release as
    /// events ([`crate::wheel_lock`]).
    pub spin: crate::wheel_lock::SpinModes,
}

/// A vehicle simulation: the three parameter structures, the initial state,
/// the tire model and the table of the model's states and columns. `Send +
/// Sync`: one simulator can serve many threads.
#[derive(Clone, Debug)]
pub struct Simulator {
    vehicle: Vehicle,
    simulation: Simulation,
    driver: Driver,
    initial: Initial,
    layout: Layout,
    /// The body's states (velocities, wheel spins, pose).
    body: Placed<Body>,
    /// The path coordinates as states (`simulation.path_states`).
    path_states: Option<Placed<PathStates>>,
    tire: Arc<dyn Tire>,
    envelope: Envelope,
    /// Each wheel's friction limit (mu_peak) if every tire saturates.
    friction: Option<PerWheel<f64>>,
    /// With static loads, the friction-limited acceleration
    /// (sum mu_i Fz_i) / m (m/s^2) of the physics guard, the same at every
    /// evaluation: computed once.
    static_grip: Option<f64>,
    /// The tires' relaxation (`simulation.relaxation`).
    relaxation: Option<Placed<Relaxation>>,
    /// The rolling body's states (`simulation.body = "roll"`).
    sprung: Option<Placed<SprungBody>>,
    /// The quasi-static roll's geometry (`simulation.body = "roll_static"`),
    /// computed once.
    static_roll: Option<crate::body_roll::RollGeometry>,
    /// What a run records (`simulation.record_every`, `simulation.record`).
    recording: Recording,
}

/// The model's parts in state-vector order (the body, then those the
/// config switches on): the one list [`Layout::new`] places and
/// [`Simulator::start_state`] starts.
fn model_parts<'a>(
    body: &'a Body,
    path_states: Option<&'a PathStates>,
    relaxation: Option<&'a Relaxation>,
    sprung: Option<&'a SprungBody>,
) -> Vec<&'a dyn Part> {
    let mut parts: Vec<&dyn Part> = vec![body];
    parts.extend(path_states.map(|p| p as &dyn Part));
    parts.extend(relaxation.map(|p| p as &dyn Part));
    parts.extend(sprung.map(|p| p as &dyn Part));
    parts
}

/// The driver's laws, in the order the table has them: the steering law,
/// then the torque law ([`Layout::own`]).
const LAWS: usize = 2;
const STEER: usize = 0;
const TORQUE: usize = 1;

impl Simulator {
    /// Validates the parameters (including those the chosen models need) and
    /// builds the model's table of states and columns, with the tire model
    /// `simulation.tmodel`.
    pub fn new(vehicle: Vehicle, simulation: Simulation, driver: Driver, initial: Initial) -> Result<Self, ParamError> {
        vehicle.validate()?;
        simulation.validate()?;
        driver.validate()?;
        initial.validate()?;
        check_model_needs(&vehicle, &simulation)?;
        if !(vehicle.m * simulation.g).is_finite() {
            return Err(ParamError::OutOfRange {
                key: "vehicle.m".into(),
                value: vehicle.m,
                requirement: "small enough that the weight m g is finite (kg)",
            });
        }
        crate::part::check(&declarations(&simulation, &driver), simulation.dt)?;
        let tire = simulation.tmodel.build(&vehicle, simulation.g)?;
        let envelope = Envelope::of(&*tire, &simulation, &initial);
        let friction = friction_of(&*tire, simulation.longitudinal);
        // The model's parts, in state-vector order, then the laws.
        let body = Body::new(&initial, &simulation, &vehicle);
        let path_states = (simulation.path.as_ref())
            .filter(|_| simulation.path_states)
            .map(|path| PathStates::new(path, body.initial_pose()));
        let relaxation = Relaxation::new(&vehicle, &simulation, &*tire)?;
        let sprung = SprungBody::new(&vehicle, &simulation, &initial)?;
        let static_roll = (simulation.body == crate::BodyModel::RollStatic)
            .then(|| crate::body_roll::RollGeometry::of(&vehicle, simulation.g, simulation.body))
            .transpose()?;
        let parts = model_parts(&body, path_states.as_ref(), relaxation.as_ref(), sprung.as_ref());
        let laws: [(&dyn Part, Block); LAWS] = [(&*driver.steer, Block::Steering), (&*driver.torque, Block::Torques)];
        let layout = Layout::new(&simulation, &vehicle, &parts, &laws)?;
        let mut spans = layout.spans().iter().copied();
        let body = Placed::at(&mut spans, body);
        let path_states = path_states.map(|p| Placed::at(&mut spans, p));
        let relaxation = relaxation.map(|p| Placed::at(&mut spans, p));
        let sprung = sprung.map(|p| Placed::at(&mut spans, p));
        let recording = recording_of(&simulation, &layout)?;
        let static_grip = static_grip_of(friction.as_ref(), &vehicle, &simulation);
        Ok(Simulator {
            vehicle,
            simulation,
            driver,
            initial,
            layout,
            body,
            path_states,
            tire,
            envelope,
            friction,
            static_grip,
            relaxation,
            sprung,
            static_roll,
            recording,
        })
    }

    /// The same simulation with the tire model `tire` on every wheel instead
    /// of `simulation.tmodel` (a user's own model, or a built-in one with
    /// other parameters). Fails, with `simulation.relaxation`, if the new
    /// tire has no relaxation lengths of its own and the vehicle gives none.
    pub fn with_tire(mut self, tire: Arc<dyn Tire>) -> Result<Self, ParamError> {
        let relaxation = Relaxation::new(&self.vehicle, &self.simulation, &*tire)?;
        // The same states (they depend on longitudinal alone), the same place.
        let span = self.relaxation.as_ref().map(|r| r.span);
        self.relaxation = relaxation.zip(span).map(|(part, span)| Placed { part, span });
        self.friction = friction_of(&*tire, self.simulation.longitudinal);
        self.static_grip = static_grip_of(self.friction.as_ref(), &self.vehicle, &self.simulation);
        self.tire = tire;
        Ok(self)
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

    /// The tire model the `tireforces` block evaluates.
    pub fn tire(&self) -> &dyn Tire {
        &*self.tire
    }

    /// The table of the model's states and recorded columns.
    pub fn layout(&self) -> &Layout {
        &self.layout
    }

    /// The sane envelope of the state (see [`Envelope`]).
    pub fn envelope(&self) -> Envelope {
        self.envelope
    }

    /// The `path` block: the vehicle's coordinates along the path (None
    /// without a path), the projection seeded by the last accepted s. Fails
    /// if the car is further than `driver.e_abort` from the path.
    #[inline(always)]
    fn path_coordinates(&self, x: &[f64], memory: &Memory) -> Result<Option<PathCoords>, Fault> {
        let Some(path) = &self.simulation.path else { return Ok(None) };
        let coords = match &self.path_states {
            Some(p) => p.part.coordinates(path, p.span.of(x)),
            None => {
                // The pose from x itself: `state` was just written field by
                // field, and reading two of its fields as one would stall.
                let (east, north, psi) = self.body.part.pose(self.body.span.of(x));
                path.coordinates(east, north, psi, memory.s)
            }
        };
        if coords.e.abs() > self.driver.e_abort {
            return Err(Fault {
                block: Block::Path,
                quantity: format!("e (lateral error from the path at s = {:.3} m)", coords.s),
                wheel: None,
                value: coords.e,
                limit: Some(self.driver.e_abort),
            });
        }
        Ok(Some(coords))
    }

    /// Each wheel's torque balance T - Re Fx (N m) in an evaluation's
    /// signals: what turns it (Jw domega/dt).
    fn torque_balance(&self, s: &Signals) -> crate::PerWheel<f64> {
        let re = self.vehicle.re.unwrap_or(0.0);
        crate::PerWheel::from_fn(|w| s.torque[w] - re * s.fx[w])
    }

    /// The memory at the start of a run from `x`: no accelerations yet, and
    /// the path coordinate of the position in `x` (searched over the whole
    /// path).
    fn memory_at(&self, x: &[f64]) -> Memory {
        let state =
            self.body.part.state(self.body.span.of(x), self.simulation.speed.value(self.simulation.t_start, 0.0));
        let s = self.simulation.path.as_ref().map_or(0.0, |p| p.nearest_global(state.east, state.north));
        Memory { accel: [0.0, 0.0], s, spin: Default::default() }
    }

    /// Every part's states at the start, each written by the part into its
    /// own slice of `x` (the lagged slips zero: [`Model::initial_state`]
    /// then sets them to the kinematic slips).
    fn start_state(&self, x: &mut [f64]) {
        x.fill(0.0);
        let spans = self.layout.spans();
        let mut parts = model_parts(
            &self.body.part,
            self.path_states.as_ref().map(|p| &p.part),
            self.relaxation.as_ref().map(|p| &p.part),
            self.sprung.as_ref().map(|p| &p.part),
        );
        parts.extend([&*self.driver.steer as &dyn Part, &*self.driver.torque]);
        for (part, span) in parts.into_iter().zip(spans) {
            part.initial_state(span.of_mut(x));
        }
    }

    /// The output grid t_k = t_start + k dt, k = 0..=N,
    /// N = round((t_end - t_start) / dt).
    pub fn grid(&self) -> TimeGrid {
        self.simulation.grid()
    }

    /// Runs the whole simulation with `simulation.integrator`, handing every
    /// recorded point to `sink`.
    pub fn run<S: Sink>(&self, sink: &mut S) -> Result<RunStats, SimError> {
        let grid = self.grid();
        let (n, mode) = (self.layout.len(), self.simulation.output);
        match self.simulation.integrator {
            IntegratorKind::Euler => simulate(self, &mut ExplicitRungeKutta::<Euler>::new(n), &grid, mode, sink),
            IntegratorKind::Heun => simulate(self, &mut ExplicitRungeKutta::<Heun>::new(n), &grid, mode, sink),
            IntegratorKind::Rk4 => simulate(self, &mut ExplicitRungeKutta::<Rk4>::new(n), &grid, mode, sink),
            IntegratorKind::Dopri5 => {
                simulate_adaptive(self, &mut Dopri5::new(n, self.simulation.tolerances), &grid, mode, sink)
            }
        }
    }

    /// Replays the evaluations of recorded rows: for each row of `rows`
    /// (states in state order, with their times), the signals or the fault,
    /// each evaluated with the memory the row before it left (the first with
    /// the initial memory), as a run on that grid computes them.
    pub fn replay(&self, rows: &[(f64, Vec<f64>)]) -> Vec<Result<Signals, Fault>> {
        let mut memory = self.initial_memory();
        let mut dxdt = vec![0.0; self.layout.len()];
        rows.iter()
            .map(|(t, x)| {
                let s = self.eval(*t, x, &memory, &mut dxdt);
                if let Ok(s) = &s {
                    self.accept(s, &mut memory);
                }
                s
            })
            .collect()
    }
}

/// Runs `simulation` of `vehicle` with `driver` from `initial` into a new
/// [`History`](crate::History): the shortest way from parameters to results,
/// with one error type for bad parameters and failed runs.
pub fn run_to_history(
    vehicle: Vehicle,
    simulation: Simulation,
    driver: Driver,
    initial: Initial,
) -> Result<crate::History, Error> {
    let sim = Simulator::new(vehicle, simulation, driver, initial)?;
    let mut history = crate::History::new();
    sim.run(&mut history)?;
    Ok(history)
}

impl Model for Simulator {
    type Signals = Signals;
    type Memory = Memory;

    fn states(&self) -> &[Quantity] {
        self.layout.state_quantities()
    }

    fn columns(&self) -> &[Quantity] {
        self.layout.column_quantities()
    }

    /// The initial state; with relaxation, each tire starts at its
    /// kinematic slips at t = 0 (a run from a steady state starts steady).
    fn initial_state(&self, x: &mut [f64]) {
        self.start_state(x);
        if let Some(relax) = &self.relaxation {
            let mut dxdt = vec![0.0; x.len()];
            let mut out = Signals::default();
            let t0 = self.simulation.t_start;
            if self.eval_into(t0, x, &self.memory_at(x), &mut dxdt, &mut out).is_ok() {
                let kinematic = crate::state::Slip { alpha: out.alpha_kin, kappa: out.kappa_kin };
                relax.part.set_lagged(&kinematic, relax.span.of_mut(x));
            }
        }
    }

    /// One pass of the handout's loop at time `t` (s), state `x` and the
    /// memory of the last accepted point.
    #[inline(always)]
    fn eval_into(&self, t: f64, x: &[f64], memory: &Memory, dxdt: &mut [f64], out: &mut Signals) -> Result<(), Fault> {
        let (sim, veh, drv, lay, body) = (&self.simulation, &self.vehicle, &self.driver, &self.layout, &self.body);
        let mut state = body.part.state(body.span.of(x), sim.speed.value(t, memory.s));
        let coords = self.path_coordinates(x, memory)?; // s, e, dpsi, K
        if let (Some(c), Speed::AlongPath(_)) = (&coords, &sim.speed) {
            state.ux = body.part.ux_or(&state, sim.speed.value(t, c.s)); // a speed input along s
        }
        let input =
            ControlInput { t, state: &state, path: coords.as_ref(), tire: &*self.tire, vehicle: veh, simulation: sim };
        let roll = self.roll(x); // phi, p (body = "roll")
        let delta = self.roll_steer(roll, steering(&*drv.steer, &input, lay.own(STEER, x, dxdt, &mut out.own))); // rad per wheel
        check_steer(&delta)?;
        let torque = torques(&*drv.torque, &input, lay.own(TORQUE, x, dxdt, &mut out.own)); // N m per wheel
        let kinematic = slips(sim, veh, &state, &delta); // alpha (rad), kappa
        let rolling = rolling_share(state.ux, state.uy, sim.v_low); // the zero-slip forces' share
        let kinematic_accel = [-state.r * state.uy, state.r * state.ux]; // the first guess of ax, ay
        // The loop from the loads to the derivatives, written in place (the
        // outputs of the last pass are those the loads settled on).
        let (mut fz, mut rolled, mut relaxed, mut forces, mut d, mut dp) = Default::default();
        solve_loads(sim.loads, memory.accel, kinematic_accel, |accel| {
            (fz, rolled) = self.loads(accel, roll, state.ux); // N per wheel, from ax, ay (m/s^2), the body's roll, the downforce
            relaxed = (self.relaxation.as_ref())
                .map(|r| relaxation(&r.part, r.span.own(x, dxdt), &kinematic, &state, &fz, &*self.tire));
            let slip = relaxed.as_ref().map_or(&kinematic, |r| &r.seen); // what the tires see: lagged, or kinematic
            forces = tireforces(&*self.tire, slip, &fz, sim.longitudinal, rolling); // Fx, Fy (N) per wheel
            (d, dp) = self.with_roll(derivs(sim, veh, &state, &forces, &delta, &torque, &memory.spin), &state, roll);
            [d.dux - state.r * state.uy, d.duy + state.r * state.ux] // ax, ay
        })?;
        let slip = relaxed.as_ref().map_or(&kinematic, |r| &r.seen);
        body.part.write(&d, body.span.of_mut(dxdt));
        self.write_roll(roll, dp, dxdt);
        if let (Some(p), Some(c)) = (&self.path_states, &coords) {
            p.part.write_rates(c.rates(state.ux, state.uy, state.r), p.span.of_mut(dxdt));
        }
        // Field by field: an aggregate assigned to `*out` would be built
        // aside and copied.
        out.state = state;
        out.delta = delta;
        out.torque = torque;
        out.alpha = slip.alpha;
        out.kappa = slip.kappa;
        out.alpha_kin = kinematic.alpha;
        out.kappa_kin = kinematic.kappa;
        let lagged = relaxed.as_ref().map_or(&kinematic, |r| &r.lagged);
        out.alpha_t = lagged.alpha;
        out.kappa_t = lagged.kappa;
        out.fz = fz;
        out.body = crate::state::BodyRoll { dp_dt: dp[0], dq_dt: dp[1], ..rolled }; // the roll the loads came from
        out.fx = forces.fx;
        out.fy = forces.fy;
        out.derivs = d;
        out.ay = d.duy + state.r * state.ux;
        out.ax = d.dux - state.r * state.uy;
        out.beta = (state.uy / state.ux.abs().max(sim.v_low)).atan(); // held at standstill, as alpha
        out.delta_sw = delta[crate::Wheel::Lf] * veh.steering_ratio.unwrap_or(0.0);
        out.path = coords.unwrap_or_default();
        self.check_signals(out)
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

    #[inline(always)]
    fn column_slots<'a>(&'a self, signals: &'a Signals) -> Option<(&'a [f64], &'a crate::Slots)> {
        Some((signals.flat(), self.layout.column_slots()))
    }

    #[inline(always)]
    fn project(&self, x: &mut [f64]) {
        self.body.part.project(self.body.span.of_mut(x));
    }

    fn held_states(&self, x: &[f64]) -> Vec<usize> {
        let first = self.body.span.range().start;
        self.body.part.held_states(self.body.span.of(x)).into_iter().map(|i| first + i).collect()
    }

    #[inline]
    fn accept(&self, signals: &Signals, memory: &mut Memory) {
        memory.accel = [signals.ax, signals.ay];
        memory.s = signals.path.s;
    }

    /// At the start: no accelerations yet, and the path coordinate of the
    /// initial position (searched over the whole path).
    fn initial_memory(&self) -> Memory {
        let mut x = vec![0.0; self.layout.len()];
        self.start_state(&mut x);
        self.memory_at(&x)
    }

    fn has_memory(&self) -> bool {
        self.simulation.loads == LoadModel::TransferLagged
    }

    /// One event per wheel with spin (longitudinal runs): its lock and
    /// release ([`crate::wheel_lock::event_value`]).
    fn event_count(&self) -> usize {
        if self.simulation.longitudinal { 4 } else { 0 }
    }

    /// Each wheel's mode from the lock rule at `(t, x)`
    /// ([`crate::wheel_lock::mode_at`]).
    fn hold_modes(&self, t: f64, x: &[f64], memory: &mut Memory, scratch: &mut [f64]) -> Result<(), Fault> {
        if !self.simulation.longitudinal {
            return Ok(());
        }
        let mut out = Signals::default();
        self.eval_into(t, x, memory, scratch, &mut out)?;
        let balance = self.torque_balance(&out);
        memory.spin = crate::PerWheel::from_fn(|w| crate::wheel_lock::mode_at(out.state.omega[w], balance[w]));
        Ok(())
    }

    /// The wheel's spin in `x` (the blocks see max(omega, 0); the state
    /// itself goes below 0 past a lock) and its torque balance T - Re Fx.
    fn events(&self, x: &[f64], signals: &Signals, memory: &Memory, out: &mut [f64]) {
        let (omega, balance) = (self.body.part.omega(self.body.span.of(x)), self.torque_balance(signals));
        for (k, w) in crate::Wheel::ALL.into_iter().enumerate().take(out.len()) {
            out[k] = crate::wheel_lock::event_value(memory.spin[w], omega[w], balance[w]).unwrap_or(f64::INFINITY);
        }
    }

    fn recording(&self) -> Recording {
        self.recording.clone()
    }
}
