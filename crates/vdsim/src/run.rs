//! The driver loop: walk the time grid, evaluate, record, integrate.

use crate::integrate::Integrator;
use crate::model::{Fault, Model};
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
}

/// What a run did.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RunStats {
    /// Steps taken.
    pub steps: usize,
    /// Points handed to the sink.
    pub points: usize,
    /// Model evaluations.
    pub evaluations: usize,
    /// Wall-clock time of the step loop alone (no setup, no output), s.
    pub loop_seconds: f64,
}

/// A run that could not finish.
#[derive(Debug, Clone, Error)]
pub enum SimError {
    /// A value turned NaN or infinite; the points before it were recorded.
    #[error("the simulation went non-finite at t = {t} s: {fault}")]
    NonFinite {
        /// Time of the evaluation that failed, s.
        t: f64,
        /// Which block, quantity and wheel.
        fault: Fault,
        /// What the run did up to there.
        stats: RunStats,
    },
}

/// Runs `model` over `grid` with `integrator`, handing each grid point to `sink`.
///
/// For each k = 0..=N: evaluate the model at (t_k, x_k), record t_k, x_k and
/// its signals, then (for k < N) step to x_{k+1}. Row k thus holds the state at
/// t_k and every value computed from it. Nothing is allocated inside the loop.
pub fn simulate<M: Model, I: Integrator, S: Sink>(
    model: &M,
    integrator: &mut I,
    grid: &TimeGrid,
    sink: &mut S,
) -> Result<RunStats, SimError> {
    let mut x = vec![0.0; model.states().len()];
    let mut dxdt = vec![0.0; x.len()];
    let mut row = vec![0.0; model.signals().len()];
    model.initial_state(&mut x);
    sink.begin(model.states(), model.signals(), grid.steps + 1);
    let mut stats = RunStats { steps: 0, points: 0, evaluations: 0, loop_seconds: 0.0 };
    let start = Instant::now();
    let fail = |t, fault, mut stats: RunStats| {
        stats.loop_seconds = start.elapsed().as_secs_f64();
        Err(SimError::NonFinite { t, fault, stats })
    };
    for k in 0..=grid.steps {
        let t = grid.time(k);
        stats.evaluations += 1;
        let signals = match model.eval(t, &x, &mut dxdt) {
            Ok(s) => s,
            Err(fault) => return fail(t, fault, stats),
        };
        model.signal_values(&signals, &mut row);
        sink.record(t, &x, &row);
        stats.points += 1;
        if k < grid.steps {
            if let Err(fault) = integrator.step(model, t, grid.dt, &mut x, &dxdt) {
                return fail(t, fault, stats);
            }
            stats.steps += 1;
        }
    }
    stats.loop_seconds = start.elapsed().as_secs_f64();
    Ok(stats)
}
