//! [`Simulator`]: the handout's step loop as one model evaluation.
//!
//! [`Simulator::eval`](Model::eval) is the one place where a step reads top to
//! bottom like the handout's loop: steering, torques, slips, loads,
//! tireforces, derivs. The integrator and the recorder are outside it.

use crate::control::ControlInput;
use crate::error::Error;
use crate::integrate::{Dopri5, Euler, ExplicitRungeKutta, Heun, IntegratorKind, Rk4};
use crate::layout::Layout;
use crate::loads::{LoadModel, solve as solve_loads};
use crate::model::{Block, Fault, Model};
use crate::params::{Driver, Initial, ParamError, Simulation, Speed, Vehicle};
use crate::path::PathCoords;
use crate::quantity::Quantity;
use crate::record::{Recording, Sink};
use crate::run::{RunStats, SimError, TimeGrid, simulate, simulate_adaptive};
use crate::signals::Signals;
use crate::state::State;
use crate::tire::Tire;
use crate::tire::relaxation::Relaxation;
use crate::vehicle_model::VehicleModel;
use crate::wheel::PerWheel;
use crate::{derivs, loads, relaxation, rolling_share, slips, steering, tireforces, torques};
use std::sync::Arc;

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
    tire: Arc<dyn Tire>,
    envelope: Envelope,
    /// Each wheel's friction limit (mu_peak) if every tire saturates.
    friction: Option<PerWheel<f64>>,
    /// With static loads, the friction-limited acceleration
    /// (sum mu_i Fz_i) / m (m/s^2) of the physics guard, the same at every
    /// evaluation: computed once.
    static_grip: Option<f64>,
    /// The tires' relaxation (`simulation.relaxation`).
    relaxation: Option<Relaxation>,
    /// What a run records (`simulation.record_every`, `simulation.record`).
    recording: Recording,
}

/// Each wheel's [`Tire::friction_limit`], if every wheel has one.
/// Each wheel's friction bound for the physics guard: the tire's real peak
/// in pure side slip for a run without slip ratios ([`Tire::lateral_peak`]:
/// 0.72 mu_peak for the handout's Fiala tire, not mu_peak), its limit in
/// any direction with them ([`Tire::friction_limit`]).
fn friction_of(tire: &dyn Tire, longitudinal: bool) -> Option<PerWheel<f64>> {
    let mu = PerWheel::from_fn(|w| if longitudinal { tire.friction_limit(w) } else { tire.lateral_peak(w) });
    if mu.0.iter().all(|m| m.is_some_and(f64::is_finite)) { Some(mu.map(|_, m| m.unwrap_or(0.0))) } else { None }
}

/// (sum mu_i max(Fz_i, 0)) / m, m/s^2: the friction-limited acceleration
/// of tires with limits `mu` under loads `fz` on a vehicle of mass `m`.
#[inline]
fn grip(mu: &PerWheel<f64>, fz: &PerWheel<f64>, m: f64) -> f64 {
    crate::Wheel::ALL.iter().map(|&w| mu[w] * fz[w].max(0.0)).sum::<f64>() / m
}

/// [`grip`] at the static loads, for a run whose loads are static.
fn static_grip_of(mu: Option<&PerWheel<f64>>, vehicle: &Vehicle, simulation: &Simulation) -> Option<f64> {
    let mu = mu?;
    (simulation.loads == LoadModel::Static).then(|| grip(mu, &loads(simulation, vehicle, [0.0, 0.0]), vehicle.m))
}

/// The physics guard's margin on the friction-limited acceleration: 2% and
/// 0.05 m/s^2 beyond (sum mu_i Fz_i) / m, for round-off in the sums and the
/// body-frame projection.
const FRICTION_MARGIN: (f64, f64) = (1.02, 0.05);

/// The most a road wheel steers, rad: 90 deg. Beyond it a steer is no
/// angle a wheel can take but a command gone wrong (a gain far too large, a
/// steer in degrees read as radians), and the slips it gives mean nothing.
pub const MAX_STEER: f64 = std::f64::consts::FRAC_PI_2;

/// The `steering` block's check: fails if a wheel's steer is beyond
/// [`MAX_STEER`] (a NaN passes: the finite check after the loop names the
/// block that made it).
#[inline(always)]
fn check_steer(delta: &PerWheel<f64>) -> Result<(), Fault> {
    let largest = delta.iter().fold(0.0f64, |m, (_, d)| m.max(d.abs()));
    if largest <= MAX_STEER {
        return Ok(());
    }
    let (wheel, value) = delta.iter().find(|(_, d)| d.abs() > MAX_STEER).unwrap_or((crate::Wheel::Lf, largest));
    Err(Fault {
        block: Block::Steering,
        quantity: format!("delta_{}", wheel.name()),
        wheel: Some(wheel),
        value,
        limit: Some(MAX_STEER),
    })
}

fn needs(ok: bool, key: &'static str, needed_by: &str, what: &'static str) -> Result<(), ParamError> {
    if ok { Ok(()) } else { Err(ParamError::Missing { key, needed_by: needed_by.to_string(), what }) }
}

/// Checks that `vehicle` has the parameters the models `simulation` chooses
/// need.
fn check_model_needs(vehicle: &Vehicle, simulation: &Simulation) -> Result<(), ParamError> {
    if simulation.tmodel == crate::TireModel::Pacejka {
        let what = "a .tir property file (or tir_front and tir_rear), relative to the config";
        needs(vehicle.magic_formula.is_some(), "vehicle.tir", "tmodel = \"pacejka\"", what)?;
    }
    if simulation.vmodel == VehicleModel::FourWheel {
        needs(vehicle.d.is_some(), "vehicle.d", "vmodel = \"fourwheel\"", "track widths [front, rear], m")?;
    }
    if simulation.longitudinal {
        let by = "simulation.longitudinal = true";
        needs(vehicle.re.is_some(), "vehicle.Re", by, "the effective rolling radius, m")?;
        let what = "each wheel's longitudinal slip stiffness, N per unit slip (a number or [lf, rf, lr, rr])";
        needs(vehicle.cx.is_some(), "vehicle.Cx", by, what)?;
        needs(vehicle.jw.is_some(), "vehicle.Jw", by, "each wheel's spin inertia, kg m^2")?;
    }
    if simulation.loads.transfers() {
        let by = &format!("simulation.loads = \"{}\"", simulation.loads.name());
        needs(vehicle.h.is_some(), "vehicle.h", by, "the CG height, m")?;
        needs(vehicle.d.is_some(), "vehicle.d", by, "track widths [front, rear], m")?;
    }
    Ok(())
}

/// The points and columns a run of `simulation` records, with the names of
/// `simulation.record` looked up in the table. Fails on a name the model
/// does not record.
fn recording_of(simulation: &Simulation, layout: &Layout) -> Result<Recording, ParamError> {
    let columns = match &simulation.record {
        None => None,
        Some(names) => {
            let all = layout.column_quantities();
            let mut chosen = Vec::new();
            for name in names {
                if name == "t" {
                    continue; // always recorded
                }
                let Some(i) = all.iter().position(|q| &q.name == name) else {
                    let lower = name.to_ascii_lowercase();
                    let near = all
                        .iter()
                        .find(|q| q.name.to_ascii_lowercase() == lower)
                        .or_else(|| all.iter().find(|q| q.name.starts_with(name.as_str())));
                    return Err(ParamError::UnknownColumn {
                        key: "simulation.record",
                        name: name.clone(),
                        hint: near.map_or(String::new(), |q| format!(" (did you mean `{}`?)", q.name)),
                        available: all.iter().map(|q| q.name.as_str()).collect::<Vec<_>>().join(", "),
                    });
                };
                chosen.push(i);
            }
            chosen.sort_unstable();
            chosen.dedup();
            Some(chosen)
        }
    };
    Ok(Recording { every: simulation.record_every, columns })
}

/// Every part of a run of `simulation` driven by `driver`, for the
/// compatibility pass ([`crate::part::check`]): the driver's two laws, and
/// the settings that give or need what laws need (wheel spin, a path, a
/// speed to follow, the loads' source of ax).
fn declarations(simulation: &Simulation, driver: &Driver) -> Vec<crate::part::Declaration> {
    use crate::part::{Capability, Declaration, Need};
    let mut parts = vec![
        Declaration::of(&*driver.steer, "driver.steer_mode", format!("steer_mode = \"{}\"", driver.steer.name())),
        Declaration::of(&*driver.torque, "driver.torque_mode", format!("torque_mode = \"{}\"", driver.torque.name())),
    ];
    if simulation.longitudinal {
        parts.push(Declaration::setting(
            "simulation.longitudinal",
            "simulation.longitudinal = true",
            vec![],
            vec![Capability::WheelSpin],
        ));
    }
    if simulation.path.is_some() {
        parts.push(Declaration::setting("[path]", "[path]", vec![], vec![Capability::Path]));
    }
    match &simulation.speed {
        Speed::AlongPath(_) => parts.push(Declaration::setting(
            "simulation.speed",
            "a speed along the path (simulation.speed over s)",
            vec![Need::Give(Capability::Path, "the path the speed is given along")],
            vec![],
        )),
        Speed::Table(_) => parts.push(Declaration::setting(
            "simulation.speed",
            "simulation.speed (a table over t)",
            vec![Need::GiveWith {
                capability: Capability::SpeedFollowing,
                with: Capability::WheelSpin,
                why: format!(
                    "with longitudinal = true Ux is a state, so a speed table (Ux over t) would only set Ux at t = 0 and the car would coast (torque_mode = \"{}\"); to follow the table, drive with driver.torque_mode = \"speed_control\" (it tracks simulation.speed), or replay it with longitudinal = false (Ux the table itself)",
                    driver.torque.name()
                ),
            }],
            vec![],
        )),
        _ => {}
    }
    if simulation.loads == LoadModel::TransferState {
        parts.push(Declaration::setting(
            "simulation.loads",
            "loads = \"transfer_state\"",
            vec![Need::Exclude(
                Capability::WheelSpin,
                "loads = \"transfer_state\" reads ax = -r Uy off the state, without dUx/dt: with longitudinal = true it would leave out the braking and driving load transfer; use loads = \"transfer\" (solved with the forces), or \"transfer_lagged\"".into(),
            )],
            vec![],
        ));
    }
    parts
}

impl Envelope {
    /// The envelope of a run on `tire` in `simulation` from `initial`:
    /// the friction from the tire itself (2 for a tire without a limit).
    fn of(tire: &dyn Tire, simulation: &Simulation, initial: &Initial) -> Self {
        let mu = crate::tire::friction_bound(tire, 2.0);
        let top_speed = simulation.speed.max().max(initial.ux.unwrap_or(0.0));
        // Ux as an input never goes below its smallest value; as a state it may
        // reach standstill, where the yaw rate is bounded at 1 m/s.
        let low_speed = if simulation.longitudinal { 1.0 } else { simulation.speed.min() };
        Envelope { uy_max: 3.0 * top_speed + 5.0, r_max: 10.0 + 5.0 * mu * simulation.g / low_speed }
    }
}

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
        let layout = Layout::new(&simulation, &vehicle, &driver)?;
        let tire = simulation.tmodel.build(&vehicle)?;
        let envelope = Envelope::of(&*tire, &simulation, &initial);
        let friction = friction_of(&*tire, simulation.longitudinal);
        let relaxation = Relaxation::new(&vehicle, &simulation, &*tire)?;
        let recording = recording_of(&simulation, &layout)?;
        let static_grip = static_grip_of(friction.as_ref(), &vehicle, &simulation);
        Ok(Simulator {
            vehicle,
            simulation,
            driver,
            initial,
            layout,
            tire,
            envelope,
            friction,
            static_grip,
            relaxation,
            recording,
        })
    }

    /// The same simulation with the tire model `tire` on every wheel instead
    /// of `simulation.tmodel` (a user's own model, or a built-in one with
    /// other parameters). Fails, with `simulation.relaxation`, if the new
    /// tire has no relaxation lengths of its own and the vehicle gives none.
    pub fn with_tire(mut self, tire: Arc<dyn Tire>) -> Result<Self, ParamError> {
        self.relaxation = Relaxation::new(&self.vehicle, &self.simulation, &*tire)?;
        self.friction = friction_of(&*tire, self.simulation.longitudinal);
        self.static_grip = static_grip_of(self.friction.as_ref(), &self.vehicle, &self.simulation);
        self.tire = tire;
        Ok(self)
    }

    /// What the user should know before trusting the run, one sentence each:
    /// a run that starts before or ends after a table it replays (the steer
    /// data, a speed table), whose end values are then held.
    pub fn warnings(&self) -> Vec<String> {
        let sim = &self.simulation;
        let mut spans = Vec::new();
        spans.extend(self.driver.steer.data_span());
        if let Speed::Table(table) = &sim.speed {
            let t = table.times();
            if let (Some(&a), Some(&b)) = (t.first(), t.last()) {
                spans.push(("simulation.speed (a table over t)", a, b));
            }
        }
        let show = crate::display::time;
        let mut out = Vec::new();
        let hair = 0.5 * sim.dt;
        for (what, first, last) in spans {
            if sim.t_end > last + hair {
                out.push(format!(
                    "simulation.t_end = {} s is past the end of {what} at {} s: its last value is held for the last {} s",
                    show(sim.t_end),
                    show(last),
                    show(sim.t_end - last)
                ));
            }
            if sim.t_start < first - hair {
                out.push(format!(
                    "simulation.t_start = {} s is before the start of {what} at {} s: its first value is held for the first {} s",
                    show(sim.t_start),
                    show(first),
                    show(first - sim.t_start)
                ));
            }
        }
        out.extend(self.plausibility());
        out
    }

    /// Values that run but that no real vehicle has, with the likely
    /// mistake (a unit): a mass in tonnes, a speed in km/h, a steer angle in
    /// degrees given to a key in radians.
    fn plausibility(&self) -> Vec<String> {
        let (veh, sim) = (&self.vehicle, &self.simulation);
        let mut out = Vec::new();
        if veh.m < 100.0 {
            out.push(format!(
                "vehicle.m = {} kg is not the mass of a road vehicle: masses are in kg (did you mean {} kg, the value in tonnes?)",
                crate::display::short(veh.m),
                crate::display::short(veh.m * 1000.0)
            ));
        }
        let top = sim.speed.max();
        if top > 60.0 && top.is_finite() {
            out.push(format!(
                "simulation.speed reaches {} m/s = {:.0} km/h: speeds are in m/s (if you meant {} km/h, that is {} m/s)",
                crate::display::short(top),
                top * 3.6,
                crate::display::short(top),
                crate::display::short(top / 3.6)
            ));
        }
        // An open-loop steer's largest road-wheel angle over the run.
        let open_loop = ["step", "ramp", "sine", "sine_dwell", "data"].contains(&self.driver.steer.name());
        if open_loop {
            let n = 400;
            let largest = (0..=n)
                .map(|k| sim.t_start + (sim.t_end - sim.t_start) * k as f64 / n as f64)
                .chain(self.driver.steer.breakpoints())
                .map(|t| self.driver.open_loop_at(t).0[crate::Wheel::Lf].abs())
                .filter(|d| d.is_finite())
                .fold(0.0f64, f64::max);
            if largest > 0.6 {
                let key = match self.driver.steer_as::<crate::StepSteer>() {
                    Some(s) if s.deltaf.abs() > 0.6 => {
                        format!(" (did you mean deltaf_deg = {}?)", crate::display::short(s.deltaf))
                    }
                    _ => String::new(),
                };
                out.push(format!(
                    "driver.steer_mode = \"{}\": the road-wheel angle reaches {} rad = {:.0} deg, more than a car's \
                     wheels turn: angles are in rad, and a key ending in _deg takes degrees{key}",
                    self.driver.steer.name(),
                    crate::display::short(largest),
                    largest.to_degrees()
                ));
            }
        }
        out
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
        let coords = match self.layout.path_states(x) {
            Some([s, e, dpsi]) => PathCoords { s: path.wrap(s), e, dpsi, kappa: path.at(s).kappa },
            None => {
                // The pose from x itself: `state` was just written field by
                // field, and reading two of its fields as one would stall.
                let (east, north, psi) = self.layout.pose(x);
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

    /// Fails if the state is outside the sane envelope.
    #[inline(always)]
    fn check_envelope(&self, state: &State) -> Result<(), Fault> {
        let e = &self.envelope;
        // One test for both (a NaN fails neither: the finite check has it).
        if state.uy.abs() > e.uy_max || state.r.abs() > e.r_max { Err(self.envelope_fault(state)) } else { Ok(()) }
    }

    /// The fault of a state outside the envelope: the first quantity beyond
    /// its limit.
    #[cold]
    fn envelope_fault(&self, state: &State) -> Fault {
        let e = &self.envelope;
        let (name, value, limit) =
            if state.uy.abs() > e.uy_max { ("Uy", state.uy, e.uy_max) } else { ("r", state.r, e.r_max) };
        Fault { block: Block::Integrate, quantity: name.into(), wheel: None, value, limit: Some(limit) }
    }

    /// The physics guard, for tires that saturate: fails if |ay|, or in a
    /// run with longitudinal states |ax| less the drag and rolling
    /// deceleration, exceeds (sum mu_i Fz_i) / m (with a margin of 2% and
    /// 0.05 m/s^2): an acceleration no such tires can give is an artefact of
    /// the integration, not the vehicle's.
    #[inline(always)]
    fn check_friction(&self, mu: &PerWheel<f64>, s: &Signals) -> Result<(), Fault> {
        let veh = &self.vehicle;
        let grip = self.static_grip.unwrap_or_else(|| grip(mu, &s.fz, veh.m));
        let limit = FRICTION_MARGIN.0 * grip + FRICTION_MARGIN.1;
        let fault = |quantity: &str, value: f64, limit: f64| {
            Err(Fault { block: Block::Derivs, quantity: quantity.into(), wheel: None, value, limit: Some(limit) })
        };
        if s.ay.abs() > limit {
            return fault("ay (beyond the tires' friction limit)", s.ay, limit);
        }
        if self.simulation.longitudinal {
            let ux = s.state.ux;
            let resist = (veh.drag * ux * ux + veh.rolling * veh.m * self.simulation.g) / veh.m;
            if s.ax.abs() > limit + resist {
                return fault("ax (beyond the tires' friction limit and the resistances)", s.ax, limit + resist);
            }
        }
        Ok(())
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
        let state = self.layout.state(x, self.simulation.speed.value(self.simulation.t_start, 0.0));
        let s = self.simulation.path.as_ref().map_or(0.0, |p| p.nearest_global(state.east, state.north));
        Memory { accel: [0.0, 0.0], s, spin: Default::default() }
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
        self.layout.initial_state(&self.initial, &self.simulation, &self.vehicle, &self.driver, x);
        if self.relaxation.is_some() {
            let mut dxdt = vec![0.0; x.len()];
            let mut out = Signals::default();
            let t0 = self.simulation.t_start;
            if self.eval_into(t0, x, &self.memory_at(x), &mut dxdt, &mut out).is_ok() {
                let kinematic = crate::state::Slip { alpha: out.alpha_kin, kappa: out.kappa_kin };
                self.layout.set_lagged_slips(&kinematic, x);
            }
        }
    }

    /// One pass of the handout's loop at time `t` (s), state `x` and the
    /// memory of the last accepted point.
    #[inline(always)]
    fn eval_into(&self, t: f64, x: &[f64], memory: &Memory, dxdt: &mut [f64], out: &mut Signals) -> Result<(), Fault> {
        let (sim, veh, drv, lay) = (&self.simulation, &self.vehicle, &self.driver, &self.layout);
        let mut state = lay.state(x, sim.speed.value(t, memory.s));
        let coords = self.path_coordinates(x, memory)?; // s, e, dpsi, K
        if let (Some(c), Speed::AlongPath(_)) = (&coords, &sim.speed) {
            state.ux = lay.ux_input(&state, sim.speed.value(t, c.s)); // a speed input along s
        }
        let input =
            ControlInput { t, state: &state, path: coords.as_ref(), tire: &*self.tire, vehicle: veh, simulation: sim };
        let (steer_own, torque_own) = lay.controller_parts(x, dxdt, &mut out.own);
        let delta = steering(drv, &input, steer_own); // rad per wheel
        check_steer(&delta)?;
        let torque = torques(drv, &input, torque_own); // N m per wheel
        let kinematic = slips(sim, veh, &state, &delta); // alpha (rad), kappa
        let rolling = rolling_share(state.ux, state.uy, sim.v_low); // the zero-slip forces' share
        let kinematic_accel = [-state.r * state.uy, state.r * state.ux]; // the first guess of ax, ay
        // The loop from the loads to the derivatives, written in place (the
        // outputs of the last pass are those the loads settled on).
        let (mut fz, mut relaxed, mut forces, mut d) = Default::default();
        solve_loads(sim.loads, memory.accel, kinematic_accel, |accel| {
            fz = loads(sim, veh, accel); // N per wheel
            relaxed = relaxation(self.relaxation.as_ref(), lay, x, &kinematic, &state, &fz, &*self.tire, dxdt);
            let slip = relaxed.as_ref().map_or(&kinematic, |r| &r.seen); // what the tires see: lagged, or kinematic
            forces = tireforces(&*self.tire, slip, &fz, sim.longitudinal, rolling); // Fx, Fy (N) per wheel
            d = derivs(sim, veh, &state, &forces, &delta, &torque, &memory.spin);
            [d.dux - state.r * state.uy, d.duy + state.r * state.ux] // ax, ay
        })?;
        let slip = relaxed.as_ref().map_or(&kinematic, |r| &r.seen);
        lay.write_derivatives(&d, dxdt);
        if let Some(c) = &coords {
            lay.write_path_rates(c.rates(state.ux, state.uy, state.r), dxdt);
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
        out.fx = forces.fx;
        out.fy = forces.fy;
        out.derivs = d;
        out.ay = d.duy + state.r * state.ux;
        out.ax = d.dux - state.r * state.uy;
        out.beta = (state.uy / state.ux.abs().max(sim.v_low)).atan(); // held at standstill, as alpha
        out.delta_sw = delta[crate::Wheel::Lf] * veh.steering_ratio.unwrap_or(0.0);
        out.path = coords.unwrap_or_default();
        lay.check(out)?;
        if let Some(mu) = &self.friction {
            self.check_friction(mu, out)?;
        }
        self.check_envelope(&out.state)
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
        self.layout.project(x);
    }

    fn held_states(&self, x: &[f64]) -> Vec<usize> {
        self.layout.held_states(x)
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
        self.layout.initial_state(&self.initial, &self.simulation, &self.vehicle, &self.driver, &mut x);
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
        let (omega, balance) = (self.layout.omega(x), self.torque_balance(signals));
        for (k, w) in crate::Wheel::ALL.into_iter().enumerate().take(out.len()) {
            out[k] = crate::wheel_lock::event_value(memory.spin[w], omega[w], balance[w]).unwrap_or(f64::INFINITY);
        }
    }

    fn recording(&self) -> Recording {
        self.recording.clone()
    }
}
