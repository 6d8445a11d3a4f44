//! Stepping from Python: `Simulator.step(steer, torque)` advances one dt of a
//! fixed-step method with the given inputs held over the step, for
//! controllers written in Python (gym-style). The inputs reach the model
//! through the config's own two laws, each wrapped: each step uses the
//! value given, or the law where none is.

use crate::{ConfigError, PyConfig};
use numpy::PyArray1;
use pyo3::prelude::*;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use vdsim::control::{ControlInput, Law, Own};
use vdsim::{Capability, Need, Part};
use vdsim::{
    Euler, ExplicitRungeKutta, Frozen, Heun, History, Integrator, IntegratorKind, Memory, Model, PerWheel, Quantity, Rk4,
    Signals,
    Simulator, Sink, StepCounts, Wheel, front_wheels,
};

/// A value set from Python, read by the model: four f64 as bits, and whether
/// it is set.
#[derive(Debug, Default)]
struct Held {
    set: AtomicBool,
    bits: [AtomicU64; 4],
}

impl Held {
    fn put(&self, v: Option<PerWheel<f64>>) {
        match v {
            Some(v) => {
                for w in Wheel::ALL {
                    self.bits[w as usize].store(v[w].to_bits(), Ordering::Relaxed);
                }
                self.set.store(true, Ordering::Relaxed);
            }
            None => self.set.store(false, Ordering::Relaxed),
        }
    }

    fn get(&self) -> Option<PerWheel<f64>> {
        self.set
            .load(Ordering::Relaxed)
            .then(|| PerWheel::from_fn(|w| f64::from_bits(self.bits[w as usize].load(Ordering::Relaxed))))
    }
}

/// A value from Python (the steer, rad per wheel, or the torques, N m per
/// wheel) or, where none is given, the config's law, which it wraps: the
/// law's part (states, signals, breakpoints, needs) is the wrapper's.
#[derive(Debug)]
struct External {
    held: Arc<Held>,
    law: Arc<dyn Law>,
}

impl Part for External {
    fn name(&self) -> &str {
        self.law.name()
    }

    fn states(&self) -> Vec<Quantity> {
        self.law.states()
    }

    fn initial_state(&self, x: &mut [f64]) {
        self.law.initial_state(x);
    }

    fn signals(&self) -> Vec<Quantity> {
        self.law.signals()
    }

    fn breakpoints(&self) -> Vec<f64> {
        self.law.breakpoints()
    }

    fn needs(&self) -> Vec<Need> {
        self.law.needs()
    }

    fn provides(&self) -> Vec<Capability> {
        self.law.provides()
    }

    fn validate(&self) -> Result<(), vdsim::ParamError> {
        self.law.validate()
    }

    fn data_span(&self) -> Option<(&'static str, f64, f64)> {
        self.law.data_span()
    }
}

impl Law for External {
    fn output(&self, input: &ControlInput<'_>, own: Own<'_>) -> PerWheel<f64> {
        match self.held.get() {
            Some(v) => v,
            None => self.law.output(input, own),
        }
    }
}

/// The fixed-step methods a stepper can use (the one stepper, compiled for
/// each tableau).
enum Method {
    Euler(ExplicitRungeKutta<Euler>),
    Heun(ExplicitRungeKutta<Heun>),
    Rk4(ExplicitRungeKutta<Rk4>),
}

/// A simulation advanced one step at a time from Python.
#[pyclass(name = "Stepper", module = "vdsim._vdsim")]
pub struct Stepper {
    sim: Simulator,
    steer: Arc<Held>,
    torque: Arc<Held>,
    method: Method,
    x: Vec<f64>,
    dxdt: Vec<f64>,
    memory: Memory,
    k: usize,
    /// The run's grid (its times t_k, decimals as written).
    grid: vdsim::TimeGrid,
    history: History,
    row: Vec<f64>,
    last: Signals,
}

impl Stepper {
    fn time(&self) -> f64 {
        self.grid.time(self.k)
    }

    /// Evaluates at the current point into `dxdt` and `last`.
    fn evaluate(&mut self) -> PyResult<()> {
        let t = self.time();
        self.sim.eval_into(t, &self.x, &self.memory, &mut self.dxdt, &mut self.last).map_err(|fault| {
            crate::SimulationError::new_err(format!(
                "the simulation went {} at t = {} s: {fault}",
                if fault.limit.is_some() { "wayward" } else { "non-finite" },
                vdsim::display::short(t)
            ))
        })
    }

    fn record(&mut self) {
        let n = self.sim.columns().len();
        self.row[0] = self.time();
        self.sim.signal_values(&self.last, &mut self.row[1..=n]);
        self.history.record(&self.row);
    }
}

#[pymethods]
impl Stepper {
    /// A stepper of `config` (a fixed-step integrator: euler, heun or rk4).
    #[new]
    fn new(config: &PyConfig) -> PyResult<Self> {
        let base = &config.inner.simulator;
        let s = base.simulation();
        let n = base.states().len();
        let method = match s.integrator {
            IntegratorKind::Euler => Method::Euler(ExplicitRungeKutta::new(n)),
            IntegratorKind::Heun => Method::Heun(ExplicitRungeKutta::new(n)),
            IntegratorKind::Rk4 => Method::Rk4(ExplicitRungeKutta::new(n)),
            IntegratorKind::Dopri5 => {
                return Err(ConfigError::new_err(format!(
                    "`simulation.integrator` = \"{}\": stepping needs a fixed-step method (euler, heun or rk4)",
                    s.integrator.name()
                )));
            }
        };
        let (steer, torque) = (Arc::new(Held::default()), Arc::new(Held::default()));
        let mut driver = base.driver().clone();
        driver.steer = Arc::new(External { held: steer.clone(), law: driver.steer.clone() });
        driver.torque = Arc::new(External { held: torque.clone(), law: driver.torque.clone() });
        // Stepping observes every point and column: the config's
        // record_every and record are for whole runs.
        let every_point = vdsim::Simulation { record: None, record_every: 1, ..s.clone() };
        let sim = Simulator::new(base.vehicle().clone(), every_point, driver, *base.initial())
            .map_err(|e| ConfigError::new_err(e.to_string()))?;
        let n = sim.states().len();
        let columns = vdsim::output_columns(&sim, vdsim::OutputMode::Grid);
        let mut stepper = Stepper {
            steer,
            torque,
            method,
            x: vec![0.0; n],
            dxdt: vec![0.0; n],
            memory: Memory::default(),
            k: 0,
            grid: sim.grid(),
            history: History::new(),
            row: vec![0.0; columns.len()],
            last: Signals::default(),
            sim,
        };
        stepper.reset()?;
        Ok(stepper)
    }

    /// Back to the initial state at t = 0 (the history emptied); returns the
    /// first observation (the config's own inputs at t = 0).
    fn reset(&mut self) -> PyResult<()> {
        self.sim.initial_state(&mut self.x);
        self.memory = self.sim.initial_memory();
        self.k = 0;
        self.history = History::new();
        let columns = vdsim::output_columns(&self.sim, vdsim::OutputMode::Grid);
        self.history.begin(&columns, 1 << 12);
        self.steer.put(None);
        self.torque.put(None);
        self.evaluate()
    }

    /// Advances one dt with the front road-wheel steer `steer` (rad, both
    /// front wheels; None: the config's steering) and the wheel torques
    /// `torque` (N m, [lf, rf, lr, rr]; None: the config's torques) held over
    /// the step. The point the step starts from is evaluated with these
    /// inputs and recorded (as `run` records it); the state reached is
    /// evaluated with them too and is what `observation` returns.
    #[pyo3(signature = (steer = None, torque = None))]
    fn step(&mut self, steer: Option<f64>, torque: Option<[f64; 4]>) -> PyResult<()> {
        if steer.is_some_and(|d| !d.is_finite()) || torque.is_some_and(|t| t.iter().any(|v| !v.is_finite())) {
            return Err(ConfigError::new_err("`steer` and `torque` must be finite"));
        }
        self.steer.put(steer.map(front_wheels));
        self.torque.put(torque.map(PerWheel));
        self.evaluate()?;
        self.sim.accept(&self.last, &mut self.memory);
        self.record();
        let (t, dt) = (self.time(), self.sim.simulation().dt);
        let frozen = Frozen { model: &self.sim, memory: &self.memory };
        let mut counts = StepCounts::default();
        let stepped = match &mut self.method {
            Method::Euler(m) => m.step(&frozen, t, dt, &mut self.x, &self.dxdt, &mut counts),
            Method::Heun(m) => m.step(&frozen, t, dt, &mut self.x, &self.dxdt, &mut counts),
            Method::Rk4(m) => m.step(&frozen, t, dt, &mut self.x, &self.dxdt, &mut counts),
        };
        stepped.map_err(|fault| crate::SimulationError::new_err(format!("the step from t = {t} s failed: {fault}")))?;
        self.sim.project(&mut self.x);
        self.k += 1;
        self.evaluate()
    }

    /// Time of the current point, s.
    #[getter]
    fn t(&self) -> f64 {
        self.time()
    }

    /// The step, s.
    #[getter]
    fn dt(&self) -> f64 {
        self.sim.simulation().dt
    }

    /// The names of the observation's values: `t`, then the model's columns.
    fn names(&self) -> Vec<String> {
        vdsim::output_columns(&self.sim, vdsim::OutputMode::Grid).into_iter().map(|q| q.name).collect()
    }

    /// The current point: t and every column (as `names`), evaluated with the
    /// last inputs given.
    fn observation<'py>(&mut self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let n = self.sim.columns().len();
        self.row[0] = self.time();
        self.sim.signal_values(&self.last, &mut self.row[1..=n]);
        PyArray1::from_slice(py, &self.row)
    }

    /// The state vector (as the model's states).
    fn state<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.x)
    }

    /// The points each step started from, then the current point: the
    /// history `run` records for the same inputs. Returns the columns and the
    /// block of values (as `run`).
    fn history<'py>(&self, py: Python<'py>) -> crate::HistoryOut<'py> {
        let mut h = self.history.clone();
        let n = self.sim.columns().len();
        let mut row = self.row.clone();
        row[0] = self.time();
        self.sim.signal_values(&self.last, &mut row[1..=n]);
        h.record(&row);
        let (columns, flat, capacity, len) = h.into_parts();
        let columns = columns.into_iter().map(|q| (q.name, q.unit.to_string(), q.description.to_string())).collect();
        (columns, PyArray1::from_vec(py, flat), capacity, len)
    }
}
