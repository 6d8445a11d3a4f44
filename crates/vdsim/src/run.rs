//! The driver loops: walk the time grid (or the accepted steps), evaluate,
//! record, integrate.

use crate::display::short;
use crate::integrate::{AdaptiveIntegrator, Integrator, StepCounts};
use crate::model::{Fault, Frozen, Model};
use crate::quantity::Quantity;
use crate::record::{Gathered, Sink};
use std::time::Instant;
use thiserror::Error;

/// Evaluates `$model` at (`$t`, `$x`, `$memory`) into `$dxdt`, counting the
/// evaluation in `$rec`; a fault ends the run (returns the error) there. A
/// macro rather than a method: the signals stay where the model wrote them,
/// instead of being copied from one `Result` into another.
macro_rules! eval_or_fail {
    ($rec:expr, $model:expr, $t:expr, $x:expr, $memory:expr, $dxdt:expr, $counts:expr) => {{
        $rec.stats.evaluations += 1;
        match $model.eval($t, $x, $memory, $dxdt) {
            Ok(signals) => signals,
            Err(fault) => return Err($rec.fail($t, fault, $counts)),
        }
    }};
    ($rec:expr, $model:expr, $t:expr, $x:expr, $memory:expr, $dxdt:expr, $counts:expr => $into:expr) => {{
        $rec.stats.evaluations += 1;
        if let Err(fault) = $model.eval_into($t, $x, $memory, $dxdt, $into) {
            return Err($rec.fail($t, fault, $counts));
        }
    }};
}

/// The output grid t_k = k dt, k = 0..=steps.
///
/// Times print as the decimals a person wrote: where dt is a short decimal
/// m / 10^p (m an integer: `0.001`, `0.0025`, `1e-4`), t_k = (k m) / 10^p,
/// one correctly rounded division, so t_102 = 0.102 and not
/// 0.10200000000000001 (which k dt gives).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TimeGrid {
    /// Step, s.
    pub dt: f64,
    /// Number of steps N; the grid has N + 1 points.
    pub steps: usize,
    /// The first time t_0, s (`simulation.t_start`; 0 unless set).
    start: f64,
    /// dt = m / 10^p and t_0 = a / 10^p: (a, m, 10^p), if both are such
    /// decimals.
    decimal: Option<(f64, f64, f64)>,
}

impl TimeGrid {
    /// The grid of `steps` steps of `dt` (s) from t = 0.
    pub fn new(dt: f64, steps: usize) -> Self {
        TimeGrid { dt, steps, start: 0.0, decimal: None }.with_decimal()
    }

    /// The same grid starting at `t0` (s) instead.
    pub fn starting_at(self, t0: f64) -> Self {
        TimeGrid { start: t0, ..self }.with_decimal()
    }

    /// The first time t_0, s.
    pub fn start(&self) -> f64 {
        self.start
    }

    fn with_decimal(self) -> Self {
        let (dt, t0, steps) = (self.dt, self.start, self.steps);
        let decimal = (0..=15).find_map(|p| {
            let scale = 10f64.powi(p);
            let (m, a) = ((dt * scale).round(), (t0 * scale).round());
            // m / 10^p must be dt itself, a / 10^p t_0 itself, and a + k m
            // exact for every k.
            let exact = (a.abs() + steps as f64 * m) < 9.0e15;
            ((1.0..1e7).contains(&m) && m / scale == dt && a / scale == t0 && exact).then_some((a, m, scale))
        });
        TimeGrid { decimal, ..self }
    }

    /// Time of point `k`, s: (a + k m) / 10^p where dt = m / 10^p and
    /// t_0 = a / 10^p are decimals, else t_0 + k dt (computed from k, so no
    /// rounding drift).
    #[inline]
    pub fn time(&self, k: usize) -> f64 {
        match self.decimal {
            Some((a, m, scale)) => (a + k as f64 * m) / scale,
            None => self.start + k as f64 * self.dt,
        }
    }

    /// The last time, t_0 + N dt, s.
    pub fn end(&self) -> f64 {
        self.time(self.steps)
    }

    /// Whether `t` is within a hair of a grid point (so a breakpoint there
    /// needs no step of its own).
    fn near_point(&self, t: f64) -> bool {
        let k = ((t - self.start) / self.dt).round();
        (t - self.start - k * self.dt).abs() <= 1e-9 * self.dt
    }
}

/// Which points a run records.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum OutputMode {
    /// `"grid"`: the points t_k = k dt, whatever steps the method took (an
    /// adaptive method's states there come from its dense output). Default.
    #[default]
    Grid,
    /// `"steps"`: every accepted step (and breakpoint), with a column `h`, s,
    /// the step that ended there.
    Steps,
}

/// What a run did.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RunStats {
    /// Accepted steps (breakpoint substeps included).
    pub steps: usize,
    /// Rejected step attempts (adaptive method).
    pub rejected: usize,
    /// Events located (adaptive method): a wheel's lock or release, where a
    /// step ended and the method restarted ([`crate::Model::events`]).
    pub events: usize,
    /// Points handed to the sink.
    pub points: usize,
    /// Model evaluations, all of them: the integrator's stages and those made
    /// to record the signals at output points.
    pub evaluations: usize,
    /// Wall-clock time of the step loop alone (no setup, no output), s.
    pub loop_seconds: f64,
}

/// A run that could not finish.
#[derive(Debug, Clone, Error)]
#[non_exhaustive]
pub enum SimError {
    /// A value turned NaN or infinite, or the state left the sane envelope;
    /// the points before it were recorded.
    #[error(
        "the simulation went {} at t = {} s: {fault}",
        if fault.limit.is_some() { "wayward" } else { "non-finite" },
        short_time(*t)
    )]
    Wayward {
        /// Time of the evaluation that failed, s.
        t: f64,
        /// Which block, quantity and wheel.
        fault: Fault,
        /// What the run did up to there.
        stats: RunStats,
    },
    /// The adaptive method's step fell below its smallest allowed step: the
    /// error control cannot meet the tolerances there.
    #[error(
        "the adaptive step fell to {} s at t = {} s, below its least allowed step {} s (1e-12 of the run's length): the error control cannot meet {settings} there (the model is too stiff or jumps; loosen the tolerances, or use a fixed-step method)",
        short(*h), short_time(*t), short(*h_min)
    )]
    StepTooSmall {
        /// Time, s.
        t: f64,
        /// The step the error control asked for, s.
        h: f64,
        /// The least allowed step, s.
        h_min: f64,
        /// The tolerances, as the config names them.
        settings: String,
        /// What the run did up to there.
        stats: RunStats,
    },
    /// The adaptive method took as many steps (accepted and rejected) as a
    /// run may take.
    #[error(
        "the adaptive method took {} steps (accepted and rejected) by t = {} s of {} s, the most a run may take ({}): with {settings} the model is too stiff for it (loosen the tolerances, or check the parameters: stiffness comes from large stiffnesses over small masses and inertias)",
        short(*steps as f64), short_time(*t), short(*t_end), short(*max as f64)
    )]
    TooManySteps {
        /// Time reached, s.
        t: f64,
        /// End of the run, s.
        t_end: f64,
        /// Steps taken.
        steps: usize,
        /// The limit.
        max: usize,
        /// The tolerances, as the config names them.
        settings: String,
        /// What the run did up to there.
        stats: RunStats,
    },
    /// The adaptive method found its steps held by stability, not accuracy
    /// (Hairer's stiffness test): the run would take a step per fastest
    /// time constant to its end.
    #[error(
        "the run is stiff at t = {} s: dopri5's steps are held near {} s by stability, not accuracy (Hairer's test: h |lambda| = {} above 3.25 on 15 steps), so the {} s left would take about {} more steps (more than {}); {}. So fast a mode comes from a large gain or stiffness over a small mass, inertia or speed: check the parameters (or set simulation.stop_when_stiff = false to run on)",
        short_time(*t),
        short(floor_to(*h, 3)),
        short(floor_to(*h_lambda, 3)),
        short_time(*t_end - *t),
        short(floor_to((*t_end - *t) / h.max(1e-300), 2)),
        short(STIFF_STEP_BUDGET),
        match fastest {
            Some(m) => format!(
                "the linearised model's fastest mode there is {} 1/s{}, on which dopri5 is stable up to h = {} s",
                crate::display::complex(m.lambda),
                if m.states.is_empty() { String::new() } else { format!(" (mostly {})", m.states.join(", ")) },
                short(floor_to(m.max_step, 3))
            ),
            None => "the model could not be linearised there to name its fastest mode".into(),
        }
    )]
    Stiff {
        /// Time of the test that found it, s.
        t: f64,
        /// End of the run, s.
        t_end: f64,
        /// The step there, s.
        h: f64,
        /// The test's estimate of h |lambda|.
        h_lambda: f64,
        /// The fastest mode of the model linearised there (boxed: it is
        /// large, and the error travels by value).
        fastest: Option<Box<crate::stability::FastestMode>>,
        /// What the run did up to there.
        stats: RunStats,
    },
    /// The step lies outside the fixed-step method's stability region at a
    /// point of the run, or within the guard's margin of its edge (at t = 0:
    /// the run did not start): the integration amplifies, or barely damps, a
    /// mode the model damps, and what it computes is no solution.
    #[error(
        "the integration is unstable at t = {} s: simulation.dt = {} s is {} {}'s stability region there: the linearised model's mode {} 1/s needs dt <= {} s, and the guard keeps a margin of {}% below that (the eigenvalues change between its check points); use simulation.dt <= {} s or simulation.integrator = \"dopri5\"",
        short_time(*t),
        short(*dt),
        if dt > max_stable_dt { "outside" } else { "at the edge of" },
        method.name(),
        crate::display::complex(*limiting),
        short(floor_to(*max_stable_dt, 4)),
        short(((1.0 - crate::stability::MARGIN) * 100.0).round()),
        short(floor_to(crate::stability::MARGIN * max_stable_dt, 4))
    )]
    Unstable {
        /// Time of the check that failed, s.
        t: f64,
        /// The step, s.
        dt: f64,
        /// The method.
        method: crate::IntegratorKind,
        /// The largest stable step there, s.
        max_stable_dt: f64,
        /// The eigenvalue that sets it, 1/s.
        limiting: crate::Complex,
        /// What the run did (nothing, for a check at t = 0).
        stats: RunStats,
    },
}

/// `x` > 0 rounded down to `digits` significant digits (a suggested step that
/// is still stable).
fn floor_to(x: f64, digits: i32) -> f64 {
    if x <= 0.0 || !x.is_finite() {
        return x;
    }
    let scale = 10f64.powi(digits - 1 - x.log10().floor() as i32);
    if scale.is_finite() && scale > 0.0 { (x * scale).floor() / scale } else { x }
}

/// A time for messages (see [`crate::display::time`]).
fn short_time(t: f64) -> String {
    crate::display::time(t)
}

impl SimError {
    /// When the run failed, s.
    pub fn time(&self) -> f64 {
        match self {
            SimError::Wayward { t, .. }
            | SimError::Stiff { t, .. }
            | SimError::Unstable { t, .. }
            | SimError::StepTooSmall { t, .. }
            | SimError::TooManySteps { t, .. } => *t,
        }
    }

    /// What the run did up to the failure.
    pub fn stats(&self) -> &RunStats {
        match self {
            SimError::Wayward { stats, .. }
            | SimError::Stiff { stats, .. }
            | SimError::Unstable { stats, .. }
            | SimError::StepTooSmall { stats, .. }
            | SimError::TooManySteps { stats, .. } => stats,
        }
    }
}

/// The columns a sink gets: `t`, the model's, and `h` for steps output.
pub fn output_columns<M: Model>(model: &M, mode: OutputMode) -> Vec<Quantity> {
    let mut s = vec![Quantity::new("t", "s", "time")];
    match model.recording().columns {
        Some(chosen) => s.extend(chosen.iter().map(|&i| model.columns()[i].clone())),
        None => s.extend(model.columns().iter().cloned()),
    }
    if mode == OutputMode::Steps {
        s.push(Quantity::new("h", "s", "the step that ended at this point"));
    }
    s
}

/// Buffers and bookkeeping shared by the drivers.
struct Recorder<'a, M: Model, S: Sink> {
    model: &'a M,
    sink: &'a mut S,
    /// Every column of one point (t, the model's columns, h).
    row: Vec<f64>,
    mode: OutputMode,
    stats: RunStats,
    start: Instant,
    /// Fewer points or columns than computed: what is kept, and the
    /// statistics over every point.
    thinned: Option<Thinned>,
}

/// The recorder's state when it records fewer points or columns than the run
/// computes.
struct Thinned {
    every: usize,
    /// Positions in `row` of the recorded columns (t first, h last in steps
    /// mode).
    keep: Vec<usize>,
    /// The recorded columns' values of the current point.
    out: Vec<f64>,
    /// Points computed so far.
    computed: usize,
    /// Whether the last computed point was recorded.
    last_recorded: bool,
    running: crate::record::RunningStats,
}

impl<'a, M: Model, S: Sink> Recorder<'a, M, S> {
    /// Announces the columns and about `points` points to `sink`; starts the
    /// clock of the step loop.
    fn begin(model: &'a M, sink: &'a mut S, mode: OutputMode, points: usize) -> Self {
        let recording = model.recording();
        let n = model.columns().len();
        let width = n + 1 + usize::from(mode == OutputMode::Steps);
        let thinned = (!recording.is_all()).then(|| {
            let mut keep = vec![0];
            match &recording.columns {
                Some(chosen) => keep.extend(chosen.iter().map(|&i| i + 1)),
                None => keep.extend(1..=n),
            }
            if mode == OutputMode::Steps {
                keep.push(n + 1);
            }
            Thinned {
                every: recording.every.max(1),
                out: vec![0.0; keep.len()],
                keep,
                computed: 0,
                last_recorded: true,
                running: Default::default(),
            }
        });
        let every = thinned.as_ref().map_or(1, |t| t.every);
        sink.begin(&output_columns(model, mode), if every == 1 { points } else { points.div_ceil(every) + 1 });
        Recorder {
            model,
            sink,
            row: vec![0.0; width],
            mode,
            stats: RunStats::default(),
            start: Instant::now(),
            thinned,
        }
    }

    #[inline(always)]
    fn record(&mut self, t: f64, signals: &M::Signals, h: f64) {
        if self.thinned.is_none() {
            if let Some((values, slots)) = self.model.column_slots(signals) {
                let h = (self.mode == OutputMode::Steps).then_some(h);
                self.sink.record_gathered(&Gathered::new(t, values, slots, h), &mut self.row);
                self.stats.points += 1;
                return;
            }
        }
        let n = self.model.columns().len();
        self.row[0] = t;
        self.model.signal_values(signals, &mut self.row[1..=n]);
        if self.mode == OutputMode::Steps {
            self.row[n + 1] = h;
        }
        match &mut self.thinned {
            None => {
                self.sink.record(&self.row);
                self.stats.points += 1;
            }
            Some(thin) => {
                for (o, &i) in thin.out.iter_mut().zip(&thin.keep) {
                    *o = self.row[i];
                }
                thin.running.add(t, &thin.out[1..]);
                thin.last_recorded = thin.computed % thin.every == 0;
                if thin.last_recorded {
                    self.sink.record(&thin.out);
                    self.stats.points += 1;
                }
                thin.computed += 1;
            }
        }
    }

    fn fail(&mut self, t: f64, fault: Fault, counts: &StepCounts) -> SimError {
        self.stop(counts, |stats| SimError::Wayward { t, fault, stats })
    }

    /// Ends the run with the error `make` builds from what the run did.
    fn stop(&mut self, counts: &StepCounts, make: impl FnOnce(RunStats) -> SimError) -> SimError {
        self.finish(counts);
        make(self.stats)
    }

    /// Counts, the clock, and the sink's end: the last computed point if
    /// thinning skipped it, the statistics over every point, `finish`.
    fn finish(&mut self, counts: &StepCounts) {
        self.stats.steps = counts.accepted;
        self.stats.rejected = counts.rejected;
        self.stats.events = counts.events;
        self.stats.evaluations += counts.evaluations;
        self.stats.loop_seconds = self.start.elapsed().as_secs_f64();
        if let Some(thin) = &mut self.thinned {
            if !thin.last_recorded && thin.computed > 0 {
                self.sink.record(&thin.out);
                self.stats.points += 1;
                thin.last_recorded = true;
            }
            self.sink.every_point_stats(thin.running.stats());
        }
        self.sink.finish();
    }
}

/// Runs `model` with the fixed-step `integrator` over `grid`, handing points
/// to `sink`.
///
/// The state is evaluated at t_0 = 0 and recorded; then each step goes to the
/// next grid point, or to a breakpoint before it (inputs that jump or kink
/// there are never stepped across). The evaluation at the end of a step
/// gives both the next step's f(t, x) and, at a grid point, the recorded
/// signals: row k holds the state at t_k and every value computed from it.
/// Each point the run goes on from updates the model's memory
/// ([`Model::accept`]). With [`OutputMode::Steps`] the breakpoints are
/// recorded too. Nothing is allocated inside the loop.
pub fn simulate<M: Model, I: Integrator, S: Sink>(
    model: &M,
    integrator: &mut I,
    grid: &TimeGrid,
    mode: OutputMode,
    sink: &mut S,
) -> Result<RunStats, SimError> {
    let n = model.states().len();
    let (mut x, mut dxdt) = (vec![0.0; n], vec![0.0; n]);
    model.initial_state(&mut x);
    let mut memory = model.initial_memory();
    let t0 = grid.start();
    let breakpoints: Vec<f64> =
        model.breakpoints().into_iter().filter(|&b| b > t0 && b < grid.end() && !grid.near_point(b)).collect();
    let points = grid.steps + 1 + if mode == OutputMode::Steps { breakpoints.len() } else { 0 };
    let mut rec = Recorder::begin(model, sink, mode, points);
    let mut counts = StepCounts::default();
    let mut t = grid.time(0);
    let mut s = M::Signals::default();
    eval_or_fail!(rec, model, t, &x, &memory, &mut dxdt, &counts => &mut s);
    model.accept(&s, &mut memory);
    rec.record(t, &s, 0.0);
    let (mut next_bp, mut k) = (0, 1);
    let mut t_last_grid = t; // t_{k-1}
    // t_k, computed a step ahead: the division behind a decimal grid's time
    // (TimeGrid::time) then never holds up the step that needs it.
    let mut t_next = grid.time(k);
    while k <= grid.steps {
        let t_grid = t_next;
        let on_bp = next_bp < breakpoints.len() && breakpoints[next_bp] < t_grid;
        if !on_bp {
            t_next = grid.time(k + 1); // for the next step
        }
        let t_end = if on_bp { breakpoints[next_bp] } else { t_grid };
        // A whole grid step is exactly dt (the handout's x(k+1) = x(k) + dt f);
        // a step split by a breakpoint covers what is left.
        let whole = t == t_last_grid && !on_bp;
        let h = if whole { grid.dt } else { t_end - t };
        integrator
            .step(&Frozen { model, memory: &memory }, t, h, &mut x, &dxdt, &mut counts)
            .map_err(|f| rec.fail(t_end, f, &counts))?;
        model.project(&mut x);
        counts.accepted += 1;
        t = t_end;
        eval_or_fail!(rec, model, t, &x, &memory, &mut dxdt, &counts => &mut s);
        model.accept(&s, &mut memory);
        if on_bp {
            next_bp += 1;
            if mode == OutputMode::Steps {
                rec.record(t, &s, h);
            }
        } else {
            rec.record(t, &s, h);
            t_last_grid = t;
            k += 1;
        }
    }
    rec.finish(&counts);
    Ok(rec.stats)
}

/// The adaptive method's least step, as a fraction of the run's length.
const H_MIN_FRACTION: f64 = 1e-12;

/// A stiff run (see [`AdaptiveIntegrator::stiffness`]) stops when the rest of
/// it would take more than this many steps at the step stability holds it to
/// (several seconds of work); a shorter stiff stretch runs on.
pub const STIFF_STEP_BUDGET: f64 = 4e6;

/// How closely an adaptive run locates an event in time: to this fraction
/// of max(1 s, |t|) (about 1e-12 s in a run of seconds), far inside any
/// tolerance a run may ask for.
pub const EVENT_TIME_TOLERANCE: f64 = 1e-12;

/// Most iterations locating one event (the Illinois method takes a few
/// dozen at most on a smooth event function; bisection would take 40).
const MAX_EVENT_ITERATIONS: usize = 200;

/// The most steps (accepted and rejected) an adaptive run may take: the
/// fixed-step grid's limit, [`crate::Simulation::MAX_STEPS`].
pub const MAX_ADAPTIVE_STEPS: usize = crate::Simulation::MAX_STEPS as usize;

/// The state of an adaptive run between steps.
struct Adaptive<'a, M: Model, A: AdaptiveIntegrator, S: Sink> {
    model: &'a M,
    method: &'a mut A,
    rec: Recorder<'a, M, S>,
    grid: TimeGrid,
    counts: StepCounts,
    memory: M::Memory,
    x: Vec<f64>,
    xg: Vec<f64>,
    scratch: Vec<f64>,
    breakpoints: Vec<f64>,
    next_bp: usize,
    /// The event functions at the current point, and at a trial point.
    g: Vec<f64>,
    g_trial: Vec<f64>,
    /// Time, s, and the next step to try, s.
    t: f64,
    h: f64,
    h_max: f64,
    /// Next grid point to record.
    k: usize,
}

/// An accepted trial step.
struct Accepted<Sg> {
    t_old: f64,
    h: f64,
    h_next: f64,
    lands: bool,
    last: Sg,
}

impl<M: Model, A: AdaptiveIntegrator, S: Sink> Adaptive<'_, M, A, S> {
    /// The next breakpoint, or the end.
    fn stop(&self) -> f64 {
        self.breakpoints.get(self.next_bp).copied().unwrap_or(self.grid.end())
    }

    /// Evaluates at the current point into k1 and updates the memory; the
    /// signals are also the point's record. With events, the event
    /// functions are read, after the modes to hold from here are set when
    /// `new_modes` (the start, a breakpoint, an event; not a restart for the
    /// memory alone, where no mode has changed).
    fn restart_here(&mut self, new_modes: bool) -> Result<M::Signals, SimError> {
        if new_modes && !self.g.is_empty() {
            let (t, counts) = (self.t, self.counts);
            self.rec.stats.evaluations += 1;
            self.model
                .hold_modes(t, &self.x, &mut self.memory, &mut self.scratch)
                .map_err(|f| self.rec.fail(t, f, &counts))?;
        }
        let s = eval_or_fail!(self.rec, self.model, self.t, &self.x, &self.memory, self.method.k1_mut(), &self.counts);
        self.model.accept(&s, &mut self.memory);
        self.model.events(&self.x, &s, &self.memory, &mut self.g);
        Ok(s)
    }

    /// The fraction of the step `[t_old, t_old + h]` just accepted at which
    /// its first event happens, if one does: an event function that was >= 0
    /// at the step's start and is < 0 at its end (`last`, the evaluation at
    /// the end). Located on the dense output by the Illinois method (regula
    /// falsi that halves the stale end's value) on the least of the crossing
    /// functions, to [`EVENT_TIME_TOLERANCE`]; the fraction returned is the
    /// bracket's far end, just past the switch, where the model's rules
    /// already give the new mode. `self.x` is the step's end, not yet
    /// projected; without an event its event functions become the current
    /// ones.
    fn locate_event(&mut self, t_old: f64, h: f64, last: &M::Signals) -> Result<Option<f64>, SimError> {
        if self.g.is_empty() {
            return Ok(None);
        }
        self.model.events(&self.x, last, &self.memory, &mut self.g_trial);
        // The crossing functions, as a set of bits (no allocation in the loop).
        let crossing: u64 = (0..self.g.len().min(64))
            .filter(|&j| self.g[j] >= 0.0 && self.g_trial[j] < 0.0)
            .fold(0, |set, j| set | (1 << j));
        if crossing == 0 {
            std::mem::swap(&mut self.g, &mut self.g_trial);
            return Ok(None);
        }
        let least = |g: &[f64]| {
            (0..g.len().min(64)).filter(|j| crossing & (1 << j) != 0).map(|j| g[j]).fold(f64::INFINITY, f64::min)
        };
        let (mut lo, mut hi) = (0.0, 1.0);
        let (mut g_lo, mut g_hi) = (least(&self.g), least(&self.g_trial));
        let mut side = 0;
        let tolerance = EVENT_TIME_TOLERANCE * t_old.abs().max(1.0);
        for _ in 0..MAX_EVENT_ITERATIONS {
            if (hi - lo) * h <= tolerance {
                break;
            }
            let mut theta = hi - g_hi * (hi - lo) / (g_hi - g_lo);
            if !(theta > lo && theta < hi) {
                theta = 0.5 * (lo + hi);
            }
            self.method.interpolate(theta, &mut self.xg);
            let t = t_old + theta * h;
            let s = eval_or_fail!(self.rec, self.model, t, &self.xg, &self.memory, &mut self.scratch, &self.counts);
            self.model.events(&self.xg, &s, &self.memory, &mut self.g_trial);
            let g = least(&self.g_trial);
            if g >= 0.0 {
                (lo, g_lo) = (theta, g);
                if side == -1 {
                    g_hi *= 0.5;
                }
                side = -1;
            } else {
                (hi, g_hi) = (theta, g);
                if side == 1 {
                    g_lo *= 0.5;
                }
                side = 1;
            }
        }
        Ok(Some(hi))
    }

    /// Ends the step just accepted at its event, at fraction `theta`: the
    /// state there from the dense output, the grid points before it
    /// recorded, and a restart in the new modes. (An event at the very end
    /// of a step that landed on a breakpoint is at the breakpoint.)
    fn restart_at_event(&mut self, step: &Accepted<M::Signals>, theta: f64, mode: OutputMode) -> Result<(), SimError> {
        let (t_old, h) = (step.t_old, step.h);
        self.method.interpolate(theta, &mut self.x);
        self.model.project(&mut self.x);
        self.t = t_old + theta * h;
        if step.lands && theta >= 1.0 {
            self.t = self.stop();
            self.next_bp = (self.next_bp + 1).min(self.breakpoints.len());
        }
        self.counts.events += 1;
        if mode == OutputMode::Grid {
            self.record_grid(t_old, h)?;
        }
        let s = self.restart_here(true)?;
        if mode == OutputMode::Steps {
            self.rec.record(self.t, &s, self.t - t_old);
        }
        self.h = self.fresh_step()?;
        Ok(())
    }

    /// A fresh first step from the current point, up to the next stop (past
    /// knots it would cross two or more of, see [`Self::pass_dense_knots`]).
    fn fresh_step(&mut self) -> Result<f64, SimError> {
        let t = self.t;
        let limit = self.h_max.min(self.grid.end() - t);
        let frozen = Frozen { model: self.model, memory: &self.memory };
        let h = self
            .method
            .initial_step(&frozen, t, &self.x, limit, &mut self.counts)
            .map_err(|f| self.rec.fail(t, f, &self.counts))?;
        self.pass_dense_knots(h);
        Ok(h.min(self.stop() - t))
    }

    /// Dense tables: if a step of `h` from here would cross two or more
    /// breakpoints (a table whose knots are closer than the step the error
    /// control wants, as a logged signal's), the input is smooth on the
    /// step's scale: the step goes over those knots instead of stopping at
    /// each (their kinks are below the error control's notice). A single
    /// breakpoint ahead (a step input, a sparse table's knot) is still
    /// landed on exactly.
    fn pass_dense_knots(&mut self, h: f64) {
        let reach = self.t + h;
        let ahead = self.breakpoints[self.next_bp..].iter().take_while(|&&b| b <= reach).count();
        if ahead >= 2 {
            self.next_bp += ahead;
        }
    }

    /// Trial steps until one is accepted. A stage that goes wayward inside a
    /// trial step means the step is too long, not that the run failed:
    /// reject it, unless the step is already as short as it can be.
    fn accepted_step(&mut self) -> Result<Accepted<M::Signals>, SimError> {
        let h_min = H_MIN_FRACTION * self.grid.end().abs().max(self.grid.end() - self.grid.start());
        loop {
            if self.counts.accepted + self.counts.rejected >= MAX_ADAPTIVE_STEPS {
                let (t, t_end, settings) = (self.t, self.grid.end(), self.method.settings());
                let steps = self.counts.accepted + self.counts.rejected;
                return Err(self.rec.stop(&self.counts, |stats| SimError::TooManySteps {
                    t,
                    t_end,
                    steps,
                    max: MAX_ADAPTIVE_STEPS,
                    settings,
                    stats,
                }));
            }
            self.pass_dense_knots(self.h.min(self.h_max));
            let t_stop = self.stop();
            // End exactly on the next breakpoint (or the end) when close to it.
            let mut h_try = self.h.min(self.h_max);
            let lands = self.t + h_try >= t_stop - 1e-12 * t_stop.abs().max(1.0);
            if lands {
                h_try = t_stop - self.t;
            }
            let frozen = Frozen { model: self.model, memory: &self.memory };
            let attempt = self.method.attempt(&frozen, self.t, h_try, &self.x, &mut self.counts);
            let (err, h_next, result) = match attempt {
                Ok((err, last)) => (err, self.method.next_step(h_try, err), Ok(last)),
                Err(fault) => (f64::INFINITY, h_try * 0.2, Err(fault)),
            };
            match result {
                // A NaN error norm is not a rejection (the stages were checked).
                Ok(last) if err.is_nan() || err <= 1.0 => {
                    return Ok(Accepted { t_old: self.t, h: h_try, h_next, lands, last });
                }
                outcome => {
                    self.counts.rejected += 1;
                    // A step that lands on a breakpoint may be short by itself.
                    if h_next < h_min && !(lands && h_try < h_min) {
                        let t = self.t;
                        return Err(match outcome {
                            // A stage that went wayward even in the shortest step.
                            Err(fault) => self.rec.fail(t, fault, &self.counts),
                            Ok(_) => {
                                let settings = self.method.settings();
                                self.rec.stop(&self.counts, |stats| SimError::StepTooSmall {
                                    t,
                                    h: h_next,
                                    h_min,
                                    settings,
                                    stats,
                                })
                            }
                        });
                    }
                    self.h = h_next;
                }
            }
        }
    }

    /// The run stopped as stiff after a step of `h` (s): the fastest mode of
    /// the model linearised at the current point, for the message.
    fn stiff(&mut self, h: f64, h_lambda: f64) -> SimError {
        let (t, t_end) = (self.t, self.grid.end());
        let names: Vec<&str> = self.model.states().iter().map(|q| q.name.as_str()).collect();
        let fastest =
            match (crate::stability::linearize(self.model, t, &self.x, &self.memory), self.method.stability_function())
            {
                (Ok(lin), Some(r)) => crate::stability::fastest_mode(&lin, r, &names).map(Box::new),
                _ => None,
            };
        self.rec.stop(&self.counts, |stats| SimError::Stiff { t, t_end, h, h_lambda, fastest, stats })
    }

    /// Records the grid points inside (t_old, t] of the step just accepted,
    /// their states from the dense output.
    fn record_grid(&mut self, t_old: f64, h: f64) -> Result<(), SimError> {
        let t = self.t;
        while self.k <= self.grid.steps && self.grid.time(self.k) <= t * (1.0 + 1e-15) {
            let tg = self.grid.time(self.k);
            if (tg - t).abs() <= 1e-12 * t.abs().max(1.0) {
                self.xg.copy_from_slice(&self.x);
            } else {
                self.method.interpolate((tg - t_old) / h, &mut self.xg);
                self.model.project(&mut self.xg);
            }
            let s = eval_or_fail!(self.rec, self.model, tg, &self.xg, &self.memory, &mut self.scratch, &self.counts);
            self.rec.record(tg, &s, 0.0);
            self.k += 1;
        }
        Ok(())
    }

    /// One accepted step and what follows it: the recorded points, and at a
    /// breakpoint (or for a model with memory, or steps output) a new first
    /// stage on this side of it.
    fn advance(&mut self, mode: OutputMode) -> Result<(), SimError> {
        let step = self.accepted_step()?;
        self.counts.accepted += 1;
        self.method.accept(step.h, &mut self.x);
        if let Some(theta) = self.locate_event(step.t_old, step.h, &step.last)? {
            return self.restart_at_event(&step, theta, mode);
        }
        self.model.project(&mut self.x);
        self.model.accept(&step.last, &mut self.memory);
        self.t = if step.lands { self.stop() } else { self.t + step.h };
        if let Some(h_lambda) = self.method.stiffness() {
            if (self.grid.end() - self.t) / step.h > STIFF_STEP_BUDGET {
                return Err(self.stiff(step.h, h_lambda));
            }
        }
        if mode == OutputMode::Grid {
            self.record_grid(step.t_old, step.h)?;
        }
        let at_breakpoint = step.lands && self.next_bp < self.breakpoints.len();
        if at_breakpoint {
            self.next_bp += 1;
        }
        if mode == OutputMode::Steps || at_breakpoint || self.model.has_memory() {
            // The first stage of the next step, on this side of any jump (and
            // with the model's memory updated); also this point's record.
            let s = self.restart_here(at_breakpoint)?;
            if mode == OutputMode::Steps {
                self.rec.record(self.t, &s, step.h);
            }
        }
        // Past a jump the old step size means nothing: start afresh.
        self.h = if at_breakpoint { self.fresh_step()? } else { step.h_next };
        Ok(())
    }
}

/// Runs `model` with an adaptive `method` from 0 to `grid.end()`.
///
/// Steps are chosen by the error control and end exactly on every breakpoint
/// (where the method restarts, evaluating f on the new side of the jump),
/// except the knots of dense tables, where a step would cross two or more
/// of them: those it steps over, the input being smooth on its scale.
/// With [`OutputMode::Grid`], the state at each grid time inside an accepted
/// step comes from the dense output, and the signals there are evaluated from
/// it by the same blocks; with [`OutputMode::Steps`], each accepted step's end
/// is recorded.
pub fn simulate_adaptive<M: Model, A: AdaptiveIntegrator, S: Sink>(
    model: &M,
    method: &mut A,
    grid: &TimeGrid,
    mode: OutputMode,
    sink: &mut S,
) -> Result<RunStats, SimError> {
    let n = model.states().len();
    let t_final = grid.end();
    let mut x = vec![0.0; n];
    model.initial_state(&mut x);
    let t0 = grid.start();
    let breakpoints: Vec<f64> = model.breakpoints().into_iter().filter(|&b| b > t0 && b < t_final).collect();
    let points = if mode == OutputMode::Grid { grid.steps + 1 } else { (grid.steps + 1).min(1 << 16) };
    let length = t_final - t0;
    let h_max = method.h_max().unwrap_or(length).min(length);
    let mut run = Adaptive {
        model,
        method,
        rec: Recorder::begin(model, sink, mode, points),
        grid: *grid,
        counts: StepCounts::default(),
        memory: model.initial_memory(),
        x,
        xg: vec![0.0; n],
        scratch: vec![0.0; n],
        breakpoints,
        next_bp: 0,
        g: vec![0.0; model.event_count()],
        g_trial: vec![0.0; model.event_count()],
        t: t0,
        h: 0.0,
        h_max,
        k: 1,
    };
    let s = run.restart_here(true)?;
    run.rec.record(t0, &s, 0.0);
    run.h = run.fresh_step()?;
    while run.t < t_final {
        run.advance(mode)?;
    }
    run.rec.finish(&run.counts);
    Ok(run.rec.stats)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_grid_may_start_where_a_recorded_drive_starts() {
        let g = TimeGrid::new(0.005, 100).starting_at(5.34);
        assert_eq!((g.time(0), g.time(1), g.time(100)), (5.34, 5.345, 5.84));
        assert_eq!(g.end(), 5.84);
        assert!(g.near_point(5.355) && !g.near_point(5.3575));
    }

    #[test]
    fn grid_times_are_decimals_where_dt_is_one() {
        let g = TimeGrid::new(0.001, 3000);
        assert_eq!(g.time(102), 0.102);
        assert_ne!(102.0 * 0.001, 0.102, "k dt is not the decimal");
        assert_eq!(g.time(3000), 3.0);
        let g = TimeGrid::new(0.0025, 400);
        assert_eq!(g.time(41), 0.1025);
        assert_eq!(format!("{}", TimeGrid::new(1e-4, 100_000).time(12_345)), "1.2345");
        // A dt that is no short decimal keeps k dt.
        let dt = std::f64::consts::PI / 1000.0;
        assert_eq!(TimeGrid::new(dt, 10).time(7), 7.0 * dt);
    }
}
