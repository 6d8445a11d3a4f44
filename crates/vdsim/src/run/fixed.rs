//! The fixed-step driver loop: walk the time grid, evaluate, record,
//! integrate.

use super::recorder::Recorder;
use super::{OutputMode, RunStats, SimError, TimeGrid};
use crate::integrate::{Integrator, StepCounts};
use crate::model::{Frozen, Model};
use crate::record::Sink;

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
