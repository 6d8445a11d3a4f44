//! [`SimError`]: a run that could not finish, and what its message says.

use super::RunStats;
use super::adaptive::STIFF_STEP_BUDGET;
use crate::display::short;
use crate::model::Fault;
use thiserror::Error;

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
        limiting: crate::complex::Complex,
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
