//! The stability guard of a fixed-step run (the advisor above the core's
//! linearisation): a step checked against the eigenvalues of the linearised
//! model at its start and along the run ([`StabilityCheck`]), and a run
//! behind it ([`run_checked`]) that fails, before it starts or at the point
//! where it goes wrong, when dt is outside the method's stability region
//! (within [`MARGIN`] of its edge), naming the mode and the largest stable
//! step.

use vdsim::integrate::IntegratorKind;
pub use vdsim::stability::MARGIN;
use vdsim::stability::{Linearization, linearize, max_stable_step};
use vdsim::{Complex, History, Model, RunStats, SimError, Simulator};

/// A step size checked against the eigenvalues at one point.
#[derive(Clone, Debug, PartialEq)]
pub struct StabilityCheck {
    /// Where the model was linearised.
    pub linearization: Linearization,
    /// The method.
    pub method: IntegratorKind,
    /// The step used, s.
    pub dt: f64,
    /// The largest stable step over the decaying modes, s (None if no mode
    /// limits it).
    pub max_stable_dt: Option<f64>,
    /// The eigenvalue that sets `max_stable_dt`.
    pub limiting: Option<Complex>,
}

impl StabilityCheck {
    /// Checks `dt` for `method` at `linearization`.
    pub fn new(linearization: Linearization, method: IntegratorKind, dt: f64) -> Self {
        let (mut max_stable_dt, mut limiting) = (None, None);
        for &lambda in &linearization.eigenvalues {
            if let Some(h) = max_stable_step(method, lambda) {
                if max_stable_dt.is_none_or(|m| h < m) {
                    max_stable_dt = Some(h);
                    limiting = Some(lambda);
                }
            }
        }
        StabilityCheck { linearization, method, dt, max_stable_dt, limiting }
    }

    /// Whether `dt` is within the stability region for every decaying mode.
    pub fn is_stable(&self) -> bool {
        self.max_stable_dt.is_none_or(|h| self.dt <= h)
    }

    /// Eigenvalues with a positive real part (beyond round-off, 1e-9 of the
    /// largest eigenvalue): modes the model itself amplifies.
    pub fn growing_modes(&self) -> Vec<Complex> {
        let scale = self.linearization.eigenvalues.iter().fold(0.0f64, |m, l| m.max(l.abs()));
        self.linearization.eigenvalues.iter().copied().filter(|l| l.re > 1e-9 * scale).collect()
    }
}

/// Stability checks along a finished run: at the initial state, then at a
/// quarter, half, three quarters and the end of `history` wherever the state
/// has moved far (any state by more than 20% of its range over the run) from
/// the last point checked. The model's memory at a point is what the point
/// itself leaves ([`Model::accept`] of its own evaluation). Points where
/// linearising fails are skipped.
pub fn checks_along_run<M: Model>(
    model: &M,
    history: &History,
    method: IntegratorKind,
    dt: f64,
) -> Vec<StabilityCheck> {
    let names: Vec<&str> = model.states().iter().map(|q| q.name.as_str()).collect();
    let (Some(t), Some(columns)) =
        (history.column("t"), names.iter().map(|n| history.column(n)).collect::<Option<Vec<_>>>())
    else {
        return Vec::new();
    };
    if t.is_empty() {
        return Vec::new();
    }
    let state_at = |k: usize| columns.iter().map(|c| c[k]).collect::<Vec<f64>>();
    let range: Vec<f64> = columns
        .iter()
        .map(|c| {
            let (lo, hi) = c.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &v| (l.min(v), h.max(v)));
            (hi - lo).max(1e-12)
        })
        .collect();
    let linearize_at = |t: f64, x: &[f64]| {
        let mut memory = model.initial_memory();
        let mut dxdt = vec![0.0; x.len()];
        let signals = model.eval(t, x, &memory, &mut dxdt)?;
        model.accept(&signals, &mut memory);
        linearize(model, t, x, &memory)
    };
    let mut checks = Vec::new();
    let mut last = state_at(0);
    if let Ok(lin) = linearize(model, t[0], &last, &model.initial_memory()) {
        checks.push(StabilityCheck::new(lin, method, dt));
    }
    let n = t.len();
    for k in [n / 4, n / 2, 3 * n / 4, n - 1] {
        let x = state_at(k);
        let far = x.iter().zip(&last).zip(&range).any(|((a, b), r)| (a - b).abs() > 0.2 * r);
        if far && k > 0 {
            if let Ok(lin) = linearize_at(t[k], &x) {
                checks.push(StabilityCheck::new(lin, method, dt));
            }
            last = x;
        }
    }
    checks
}

impl StabilityCheck {
    /// Whether `dt` is within [`MARGIN`] of the largest stable step for every
    /// decaying mode: what the guard requires.
    pub fn is_within_margin(&self) -> bool {
        self.max_stable_dt.is_none_or(|h| self.dt <= MARGIN * h)
    }

    /// The run's failure if the step is outside the guard's margin of the
    /// stability region here ([`SimError::Unstable`], with `stats`: what the
    /// run did).
    pub fn failure(&self, stats: RunStats) -> Option<SimError> {
        if self.is_within_margin() {
            return None;
        }
        Some(SimError::Unstable {
            t: self.linearization.t,
            dt: self.dt,
            method: self.method,
            max_stable_dt: self.max_stable_dt?,
            limiting: self.limiting?,
            stats,
        })
    }
}

/// The stability check of `sim` at its initial state, before a run (None for
/// the adaptive method, whose error control chooses stable steps, and where
/// the model cannot be linearised there).
pub fn check_before_run(sim: &Simulator) -> Option<StabilityCheck> {
    let s = sim.simulation();
    s.integrator.stability_function()?;
    let mut x = vec![0.0; sim.states().len()];
    sim.initial_state(&mut x);
    let lin = linearize(sim, s.t_start, &x, &sim.initial_memory()).ok()?;
    Some(StabilityCheck::new(lin, s.integrator, s.dt))
}

/// A run with its stability guard ([`run_checked`]).
#[derive(Clone, Debug)]
pub struct CheckedRun {
    /// What the run did.
    pub stats: RunStats,
    /// Why it failed, if it did: the model's fault, or a step outside the
    /// stability region.
    pub error: Option<SimError>,
    /// The checks made: at the initial state, then along the run (see
    /// [`checks_along_run`]); empty for the adaptive method.
    pub checks: Vec<StabilityCheck>,
}

/// Runs `sim` into `history` behind the stability guard. With a fixed-step
/// method, a step outside the stability region at the initial state (or
/// within the [`MARGIN`] of its edge) fails the run before it starts (nothing recorded), and one outside it at a later
/// check point fails the run after it (the history kept, the failure at that
/// point's time, unless the run had failed earlier for another reason). With
/// `allow_unstable` the checks are still made and returned, but fail nothing.
pub fn run_checked(sim: &Simulator, history: &mut History, allow_unstable: bool) -> CheckedRun {
    run_checked_into(sim, history, allow_unstable, |h| h)
}

/// [`run_checked`] into any sink; `states` gives the recorded states the
/// checks along the run look at (a history with `t` and the state columns,
/// every point or a sample of them; a sink that streams its rows keeps such a
/// sample).
pub fn run_checked_into<S: vdsim::Sink>(
    sim: &Simulator,
    sink: &mut S,
    allow_unstable: bool,
    states: impl Fn(&S) -> &History,
) -> CheckedRun {
    let initial = check_before_run(sim);
    if let Some(failure) = initial.as_ref().and_then(|c| c.failure(RunStats::default())) {
        if !allow_unstable {
            return CheckedRun {
                stats: RunStats::default(),
                error: Some(failure),
                checks: initial.into_iter().collect(),
            };
        }
    }
    let (stats, mut error) = match sim.run(sink) {
        Ok(stats) => (stats, None),
        Err(e) => (*e.stats(), Some(e)),
    };
    let s = sim.simulation();
    let checks = if s.integrator.stability_function().is_some() {
        checks_along_run(sim, states(sink), s.integrator, s.dt)
    } else {
        Vec::new()
    };
    if !allow_unstable {
        let failed_at = error.as_ref().map_or(f64::INFINITY, SimError::time);
        if let Some(unstable) =
            checks.iter().skip(1).filter(|c| c.linearization.t <= failed_at).find_map(|c| c.failure(stats))
        {
            error = Some(unstable);
        }
    }
    CheckedRun { stats, error, checks }
}
