use super::TireModel;
use super::VehicleModel;
use super::{ParamError, finite, positive};
use crate::integrate::{IntegratorKind, Tolerances};
use crate::table::Table1D;
use crate::time_grid::{OutputMode, TimeGrid};

/// Forward speed Ux (m/s): the known input of a model without longitudinal
/// states, or the target of a speed controller.
#[derive(Clone, Debug, PartialEq)]
pub enum Speed {
    /// The same speed throughout, m/s.
    Constant(f64),
    /// Ux(t) in m/s from a table (a recorded test drive), linearly interpolated,
    /// end values held outside its range.
    Table(Table1D),
    /// Ux(s) in m/s along the path (a table over the arc length s, m, or the
    /// friction-limited profile of `vdsim_analysis::speed_profile`).
    AlongPath(Table1D),
}

impl Speed {
    /// Ux at time `t` (s) and path coordinate `s` (m; 0 without a path), m/s.
    #[inline]
    pub fn value(&self, t: f64, s: f64) -> f64 {
        match self {
            Speed::Constant(ux) => *ux,
            Speed::Table(table) => table.at(t),
            Speed::AlongPath(table) => table.at(s),
        }
    }

    /// The rate of change of the speed, m/s^2, at `t` and `s` moving at
    /// `ux` (m/s): dUx/dt of a table over time, dUx/ds Ux along the path.
    pub fn rate(&self, t: f64, s: f64, ux: f64) -> f64 {
        match self {
            Speed::Constant(_) => 0.0,
            Speed::Table(table) => table.slope(t),
            Speed::AlongPath(table) => table.slope(s) * ux,
        }
    }

    /// Speed at the start of the run (t = 0, s = 0), m/s.
    pub fn initial(&self) -> f64 {
        self.value(0.0, 0.0)
    }

    /// Times (s) where the speed input kinks: a time table's knots.
    pub fn breakpoints(&self) -> Vec<f64> {
        match self {
            Speed::Constant(_) | Speed::AlongPath(_) => Vec::new(),
            Speed::Table(table) => table.times().to_vec(),
        }
    }

    /// Smallest speed over the run, m/s.
    pub fn min(&self) -> f64 {
        match self {
            Speed::Constant(ux) => *ux,
            Speed::Table(table) | Speed::AlongPath(table) => table.value_range().0,
        }
    }

    /// Largest speed over the run, m/s.
    pub fn max(&self) -> f64 {
        match self {
            Speed::Constant(ux) => *ux,
            Speed::Table(table) | Speed::AlongPath(table) => table.value_range().1,
        }
    }
}

/// The handout's `simulation` structure: which models run, the constants and the
/// time grid.
#[derive(Clone, Debug, PartialEq)]
pub struct Simulation {
    /// `vmodel`: the vehicle model. Default: `bike`.
    pub vmodel: VehicleModel,
    /// `tmodel`: the tire model. Default: `linear`.
    pub tmodel: TireModel,
    /// `speed`: forward speed Ux, m/s, constant or tabulated. Default: 20 m/s.
    pub speed: Speed,
    /// `g`: gravitational acceleration, m/s^2. Default: 9.81.
    pub g: f64,
    /// `dt`: time step of the output grid t_k = t_start + k dt, s. Default: 0.001.
    pub dt: f64,
    /// `t_start`: start time, s (a recorded drive's first time, so that its
    /// tables need no shifting). Default: 0.
    pub t_start: f64,
    /// `t_end`: end time, s; the run has N = round((t_end - t_start) / dt)
    /// steps. Default: 3.
    pub t_end: f64,
    /// `integrator`: the integration method. Default: `euler`.
    pub integrator: IntegratorKind,
    /// `small_angle`: if true, slip angles are `(Uy + a r)/Ux - delta` (no atan)
    /// and the front force is not projected by `cos(delta)`. Default: false.
    pub small_angle: bool,
    /// `v_low`: the low-speed threshold, m/s. Where a wheel's forward velocity
    /// is below it, the slip angle's and slip ratio's denominators are held at
    /// it and the steer angle's share of the slip angle shrinks in proportion
    /// (the kinematic limit; see the `slips` block), and rolling resistance
    /// fades in linearly. It is also the lowest constant `speed` of a run
    /// without longitudinal states. Default: 1 m/s.
    pub v_low: f64,
    /// `rtol`, `atol`, `h_max`, `h_init`, `stop_when_stiff`: the adaptive method's tolerances and
    /// step limits (see [`Tolerances`] for the defaults).
    pub tolerances: Tolerances,
    /// `output`: record the grid t_k = k dt (default) or the accepted steps.
    pub output: OutputMode,
    /// `longitudinal`: Ux and each wheel's spin omega become states, driven by
    /// the `torques` block and the tires' Fx. Default: false (Ux is the input
    /// `speed`).
    pub longitudinal: bool,
    /// `loads`: static normal loads (default) or load transfer.
    pub loads: super::LoadModel,
    /// `body`: the sprung body, rigid (default) or rolling quasi-statically
    /// (`"roll_static"`).
    pub body: super::BodyModel,
    /// `[path]`: the path the run follows and records its coordinates
    /// along (s, e, dpsi, K). Default: none.
    pub path: Option<std::sync::Arc<crate::path::Path>>,
    /// `path_states`: s, e, dpsi become states, integrated by the exact
    /// curvilinear kinematics, instead of projections of the position.
    /// Default: false.
    pub path_states: bool,
    /// `relaxation`: each tire's slip angle (and, with longitudinal states,
    /// slip ratio) follows the kinematic one through a first-order lag over
    /// its relaxation length, d(alpha_t)/dt = (max(|Vx|, v_low) / sigma_alpha)
    /// (alpha - alpha_t), as per-wheel states (see
    /// [`Relaxation`](crate::relaxation::Relaxation)). Default: false
    /// (the tire sees the kinematic slips).
    pub relaxation: bool,
    /// `record_every`: record every N-th computed point (and the last one);
    /// the summary's statistics are still over every point. Does not change
    /// the integration. Default: 1 (every point).
    pub record_every: usize,
    /// `record`: record only these columns (with `t`, in the model's order);
    /// the summary's statistics are of these columns over every point. Does
    /// not change the integration. Default: None (every column).
    pub record: Option<Vec<String>>,
}

impl Default for Simulation {
    /// The handout's Simulation #1: bike, linear tires, 20 m/s, g = 9.81 m/s^2,
    /// dt = 0.001 s, 3 s, Euler, full trigonometry.
    fn default() -> Self {
        Simulation {
            vmodel: VehicleModel::Bike,
            tmodel: TireModel::Linear,
            speed: Speed::Constant(20.0),
            g: 9.81,
            dt: 0.001,
            t_start: 0.0,
            t_end: 3.0,
            integrator: IntegratorKind::Euler,
            small_angle: false,
            v_low: 1.0,
            tolerances: Tolerances::default(),
            output: OutputMode::Grid,
            longitudinal: false,
            loads: super::LoadModel::Static,
            body: super::BodyModel::Rigid,
            path: None,
            path_states: false,
            relaxation: false,
            record_every: 1,
            record: None,
        }
    }
}

impl Simulation {
    /// The most steps a run may have: 20 million, so that the full history of
    /// the widest model stays within a few GB of memory.
    pub const MAX_STEPS: f64 = 2e7;

    /// The same models and numerics for an experiment of the analyses and
    /// standard tests: the lateral model (Ux the input `speed`, no wheel
    /// spin) from t = 0 to `t_end` s, recording the grid, without the
    /// config's path.
    pub fn experiment(&self, speed: Speed, t_end: f64) -> Simulation {
        Simulation {
            longitudinal: false,
            speed,
            t_start: 0.0,
            t_end,
            output: OutputMode::Grid,
            path: None,
            path_states: false,
            ..self.clone()
        }
    }

    /// Number of steps N = round((t_end - t_start) / dt); the grid has N + 1
    /// points t_k = t_start + k dt.
    pub fn steps(&self) -> usize {
        ((self.t_end - self.t_start) / self.dt).round().max(0.0) as usize
    }

    /// The run's length t_end - t_start, s.
    pub fn duration(&self) -> f64 {
        self.t_end - self.t_start
    }

    /// Time of grid point `k`, s: t_k = t_start + k dt, as the run's
    /// [`TimeGrid`] computes it (the decimal a person
    /// wrote: 0.102, not 0.10200000000000001).
    #[inline]
    pub fn time(&self, k: usize) -> f64 {
        self.grid().time(k)
    }

    /// The output grid t_k = t_start + k dt, k = 0..=N.
    pub fn grid(&self) -> TimeGrid {
        TimeGrid::new(self.dt, self.steps()).starting_at(self.t_start)
    }

    /// Checks g, dt, t_end, v_low and speed: finite and positive, t_end >= dt,
    /// a constant speed of a run without longitudinal states at least v_low,
    /// and every tabulated speed finite and >= 0.
    pub fn validate(&self) -> Result<(), ParamError> {
        positive("simulation.g", self.g, "finite and > 0 (m/s^2)")?;
        positive("simulation.dt", self.dt, "finite and > 0 (s)")?;
        finite("simulation.t_start", self.t_start, "finite (s)")?;
        finite("simulation.t_end", self.t_end, "finite (s)")?;
        if self.t_start == 0.0 {
            positive("simulation.t_end", self.t_end, "finite and > 0 (s)")?;
        }
        if self.record_every == 0 {
            return Err(ParamError::OutOfRange {
                key: "simulation.record_every".into(),
                value: 0.0,
                requirement: "a whole number >= 1 (record every N-th point)",
            });
        }
        if self.t_end - self.t_start < self.dt {
            return Err(ParamError::Duration { t_start: self.t_start, t_end: self.t_end, dt: self.dt });
        }
        self.validate_tolerances()?;
        let steps = (self.duration() / self.dt).round();
        if steps > Self::MAX_STEPS {
            return Err(ParamError::TooManySteps { steps, t_end: self.t_end, dt: self.dt, max: Self::MAX_STEPS });
        }
        self.validate_speed()?;
        Ok(())
    }

    /// The adaptive method's tolerances and step bounds.
    fn validate_tolerances(&self) -> Result<(), ParamError> {
        let tol = &self.tolerances;
        let at_least = |key: &str, value: f64, min: f64, requirement: &'static str| {
            if value.is_finite() && value >= min {
                Ok(())
            } else {
                Err(ParamError::OutOfRange { key: key.to_string(), value, requirement })
            }
        };
        // Finer tolerances than f64 resolves only shrink the steps forever.
        at_least("simulation.rtol", tol.rtol, 1e-13, "finite and >= 1e-13 (f64 resolves about 1e-16)")?;
        at_least("simulation.atol", tol.atol, 1e-20, "finite and >= 1e-20 (in the states' units)")?;
        if let Some(h) = tol.h_max {
            positive("simulation.h_max", h, "finite and > 0 (s)")?;
            let steps = (self.duration() / h).ceil();
            if steps > Self::MAX_STEPS {
                return Err(ParamError::OutOfRange {
                    key: "simulation.h_max".into(),
                    value: h,
                    requirement: "at least t_end / 2e7 (s): a run may take at most 2e7 steps",
                });
            }
        }
        if let Some(h) = tol.h_init {
            positive("simulation.h_init", h, "finite and > 0 (s)")?;
        }
        Ok(())
    }

    /// v_low, and the speed: > 0 (and at least v_low without longitudinal
    /// states) if constant, >= 0 at every sample of a table.
    fn validate_speed(&self) -> Result<(), ParamError> {
        positive("simulation.v_low", self.v_low, "finite and > 0 (m/s)")?;
        match &self.speed {
            Speed::Constant(ux) => {
                positive("simulation.speed", *ux, "finite and > 0 (m/s)")?;
                if !self.longitudinal && *ux < self.v_low {
                    return Err(ParamError::BelowMinimumSpeed { speed: *ux, v_low: self.v_low });
                }
            }
            Speed::Table(table) | Speed::AlongPath(table) => {
                for &ux in table.values() {
                    if !(ux.is_finite() && ux >= 0.0) {
                        return Err(ParamError::OutOfRange {
                            key: "simulation.speed.Ux".into(),
                            value: ux,
                            requirement: "finite and >= 0 at every sample (m/s)",
                        });
                    }
                }
            }
        }
        Ok(())
    }
}
