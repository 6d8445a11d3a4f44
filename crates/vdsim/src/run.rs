//! The driver loops: walk the time grid (or the accepted steps), evaluate,
//! record, integrate.

use crate::integrate::{Dopri5, Integrator, StepCounts};
use crate::model::{Fault, Model};
use crate::quantity::Quantity;
use crate::record::Sink;
use std::time::Instant;
use thiserror::Error;

/// The output grid t_k = k dt, k = 0..=steps.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TimeGrid {
    /// Step, s.
    pub dt: f64,
    /// Number of steps N; the grid has N + 1 points.
    pub steps: usize,
}

impl TimeGrid {
    /// Time of point `k`, s: k dt (computed from k, so no rounding drift).
    #[inline]
    pub fn time(&self, k: usize) -> f64 {
        k as f64 * self.dt
    }

    /// The last time, N dt, s.
    pub fn end(&self) -> f64 {
        self.time(self.steps)
    }

    /// Whether `t` is within a hair of a grid point (so a breakpoint there
    /// needs no step of its own).
    fn near_point(&self, t: f64) -> bool {
        let k = (t / self.dt).round();
        (t - k * self.dt).abs() <= 1e-9 * self.dt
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
}

/// A time for messages: at most 9 decimals, trailing zeros dropped
/// (`0.102`, not `0.10200000000000001`).
fn short_time(t: f64) -> String {
    let s = format!("{t:.9}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s.is_empty() || s == "-0" { "0".into() } else { s.to_string() }
}

impl SimError {
    /// What the run did up to the failure.
    pub fn stats(&self) -> &RunStats {
        match self {
            SimError::Wayward { stats, .. } => stats,
        }
    }
}

/// The columns a sink gets: `t`, the model's, and `h` for steps output.
pub fn output_columns<M: Model>(model: &M, mode: OutputMode) -> Vec<Quantity> {
    let mut s = vec![Quantity::new("t", "s", "time")];
    s.extend(model.columns().iter().cloned());
    if mode == OutputMode::Steps {
        s.push(Quantity::new("h", "s", "the step that ended at this point"));
    }
    s
}

/// Buffers and bookkeeping shared by the drivers.
struct Recorder<'a, M: Model, S: Sink> {
    model: &'a M,
    sink: &'a mut S,
    row: Vec<f64>,
    mode: OutputMode,
    stats: RunStats,
    start: Instant,
}

impl<'a, M: Model, S: Sink> Recorder<'a, M, S> {
    /// Announces the columns and about `points` points to `sink`; starts the
    /// clock of the step loop.
    fn begin(model: &'a M, sink: &'a mut S, mode: OutputMode, points: usize) -> Self {
        let columns = output_columns(model, mode);
        sink.begin(&columns, points);
        Recorder { model, sink, row: vec![0.0; columns.len()], mode, stats: RunStats::default(), start: Instant::now() }
    }

    #[inline(always)]
    fn record(&mut self, t: f64, signals: &M::Signals, h: f64) {
        let n = self.model.columns().len();
        self.row[0] = t;
        self.model.signal_values(signals, &mut self.row[1..=n]);
        if self.mode == OutputMode::Steps {
            self.row[n + 1] = h;
        }
        self.sink.record(&self.row);
        self.stats.points += 1;
    }

    fn fail(&mut self, t: f64, fault: Fault, counts: &StepCounts) -> SimError {
        self.finish(counts);
        SimError::Wayward { t, fault, stats: self.stats }
    }

    fn finish(&mut self, counts: &StepCounts) {
        self.stats.steps = counts.accepted;
        self.stats.rejected = counts.rejected;
        self.stats.evaluations += counts.evaluations;
        self.stats.loop_seconds = self.start.elapsed().as_secs_f64();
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
/// With [`OutputMode::Steps`] the breakpoints are recorded too. Nothing is
/// allocated inside the loop.
pub fn simulate<M: Model, I: Integrator, S: Sink>(
    model: &M,
    integrator: &mut I,
    grid: &TimeGrid,
    mode: OutputMode,
    sink: &mut S,
) -> Result<RunStats, SimError> {
    let n = model.states().len();
    let mut x = vec![0.0; n];
    let mut dxdt = vec![0.0; n];
    model.initial_state(&mut x);
    let breakpoints: Vec<f64> =
        model.breakpoints().into_iter().filter(|&b| b > 0.0 && b < grid.end() && !grid.near_point(b)).collect();
    let points = grid.steps + 1 + if mode == OutputMode::Steps { breakpoints.len() } else { 0 };
    let mut rec = Recorder::begin(model, sink, mode, points);
    let mut counts = StepCounts::default();
    let mut t = 0.0;
    rec.stats.evaluations += 1;
    let s = model.eval(t, &x, &mut dxdt).map_err(|f| rec.fail(t, f, &counts))?;
    model.accept(&s);
    rec.record(t, &s, 0.0);
    let mut next_bp = 0;
    let mut k = 1;
    while k <= grid.steps {
        let t_grid = grid.time(k);
        let on_bp = next_bp < breakpoints.len() && breakpoints[next_bp] < t_grid;
        let t_end = if on_bp { breakpoints[next_bp] } else { t_grid };
        // A whole grid step is exactly dt (the handout's x(k+1) = x(k) + dt f);
        // a step split by a breakpoint covers what is left.
        let whole = t == grid.time(k - 1) && !on_bp;
        let h = if whole { grid.dt } else { t_end - t };
        integrator.step(model, t, h, &mut x, &dxdt, &mut counts).map_err(|f| rec.fail(t_end, f, &counts))?;
        model.project(&mut x);
        counts.accepted += 1;
        t = t_end;
        rec.stats.evaluations += 1;
        let s = model.eval(t, &x, &mut dxdt).map_err(|f| rec.fail(t, f, &counts))?;
        model.accept(&s);
        if on_bp {
            next_bp += 1;
            if mode == OutputMode::Steps {
                rec.record(t, &s, h);
            }
        } else {
            rec.record(t, &s, h);
            k += 1;
        }
    }
    rec.finish(&counts);
    Ok(rec.stats)
}

/// Runs `model` with the adaptive [`Dopri5`] from 0 to `grid.end()`.
///
/// Steps are chosen by the error control and end exactly on every breakpoint
/// (where the method restarts, evaluating f on the new side of the jump).
/// With [`OutputMode::Grid`], the state at each grid time inside an accepted
/// step comes from the dense output, and the signals there are evaluated from
/// it by the same blocks; with [`OutputMode::Steps`], each accepted step's end
/// is recorded.
pub fn simulate_adaptive<M: Model, S: Sink>(
    model: &M,
    method: &mut Dopri5,
    grid: &TimeGrid,
    mode: OutputMode,
    sink: &mut S,
) -> Result<RunStats, SimError> {
    let n = model.states().len();
    let t_final = grid.end();
    let mut x = vec![0.0; n];
    let mut xg = vec![0.0; n];
    let mut scratch = vec![0.0; n];
    model.initial_state(&mut x);
    let breakpoints: Vec<f64> = model.breakpoints().into_iter().filter(|&b| b > 0.0 && b < t_final).collect();
    let points = if mode == OutputMode::Grid { grid.steps + 1 } else { (grid.steps + 1).min(1 << 16) };
    let mut rec = Recorder::begin(model, sink, mode, points);
    let mut counts = StepCounts::default();
    let mut t = 0.0;
    rec.stats.evaluations += 1;
    let s = model.eval(t, &x, method.k1_mut()).map_err(|f| rec.fail(t, f, &counts))?;
    model.accept(&s);
    rec.record(t, &s, 0.0);
    let h_max = method.tol.h_max.unwrap_or(t_final).min(t_final);
    let mut next_bp = 0;
    let stop = |next_bp: usize| if next_bp < breakpoints.len() { breakpoints[next_bp] } else { t_final };
    let mut h =
        method.initial_step(model, t, &x, h_max.min(stop(0) - t), &mut counts).map_err(|f| rec.fail(t, f, &counts))?;
    let mut k = 1; // next grid point to record
    let h_min = 1e-14 * t_final.max(1.0);
    while t < t_final {
        let t_stop = stop(next_bp);
        // End exactly on the next breakpoint (or the end) when close to it.
        let mut h_try = h.min(h_max);
        let lands = t + h_try >= t_stop - 1e-12 * t_stop.abs().max(1.0);
        if lands {
            h_try = t_stop - t;
        }
        // A stage that goes wayward inside a trial step means the step is too
        // long, not that the run failed: reject it, unless the step is already
        // as short as it can be.
        let (err, last, stage_fault) = match method.attempt(model, t, h_try, &x, &mut counts) {
            Ok((err, last)) => (err, Some(last), None),
            Err(fault) => (f64::INFINITY, None, Some(fault)),
        };
        let h_next = if stage_fault.is_some() { h_try * 0.2 } else { method.next_step(h_try, err) };
        if err > 1.0 {
            counts.rejected += 1;
            if h_next < h_min {
                let fault = stage_fault.unwrap_or(Fault {
                    block: crate::model::Block::Integrate,
                    quantity: "h".into(),
                    wheel: None,
                    value: h_next,
                    limit: Some(h_min),
                });
                return Err(rec.fail(t, fault, &counts));
            }
            h = h_next;
            continue;
        }
        counts.accepted += 1;
        let t_old = t;
        method.accept(h_try, &mut x);
        model.project(&mut x);
        if let Some(last) = &last {
            model.accept(last);
        }
        t = if lands { t_stop } else { t + h_try };
        // Grid points inside (t_old, t]: states from the dense output.
        if mode == OutputMode::Grid {
            while k <= grid.steps && grid.time(k) <= t * (1.0 + 1e-15) {
                let tg = grid.time(k);
                if (tg - t).abs() <= 1e-12 * t.abs().max(1.0) {
                    xg.copy_from_slice(&x);
                } else {
                    method.interpolate((tg - t_old) / h_try, &mut xg);
                    model.project(&mut xg);
                }
                rec.stats.evaluations += 1;
                let s = model.eval(tg, &xg, &mut scratch).map_err(|f| rec.fail(tg, f, &counts))?;
                rec.record(tg, &s, 0.0);
                k += 1;
            }
        }
        let at_breakpoint = lands && next_bp < breakpoints.len();
        if at_breakpoint {
            next_bp += 1;
        }
        if mode == OutputMode::Steps || at_breakpoint || model.has_memory() {
            // The first stage of the next step, on this side of any jump (and
            // with the model's memory updated); it is also the evaluation
            // recorded for this point.
            rec.stats.evaluations += 1;
            let s = model.eval(t, &x, method.k1_mut()).map_err(|f| rec.fail(t, f, &counts))?;
            model.accept(&s);
            if mode == OutputMode::Steps {
                rec.record(t, &s, h_try);
            }
        }
        h = h_next;
        if at_breakpoint {
            // Past a jump the old step size means nothing: start afresh.
            h = method
                .initial_step(model, t, &x, h_max.min(stop(next_bp) - t), &mut counts)
                .map_err(|f| rec.fail(t, f, &counts))?;
        }
    }
    rec.finish(&counts);
    Ok(rec.stats)
}
