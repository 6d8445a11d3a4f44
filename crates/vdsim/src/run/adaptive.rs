//! The adaptive driver loop: the error control chooses the steps, which
//! end on every breakpoint and event; the grid is recorded from the dense
//! output.

use super::recorder::Recorder;
use super::{OutputMode, RunStats, SimError, TimeGrid};
use crate::integrate::{AdaptiveIntegrator, StepCounts};
use crate::model::{Frozen, Model};
use crate::record::Sink;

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
