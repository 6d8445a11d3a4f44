//! The driver loops: walk the time grid (or the accepted steps), evaluate,
//! record, integrate. One concept per file: the grid ([`TimeGrid`],
//! [`OutputMode`]), the error ([`SimError`]), the recorder (and
//! [`RunStats`]), the fixed-step loop ([`simulate`]) and the adaptive one
//! ([`simulate_adaptive`]).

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

mod adaptive;
mod error;
mod fixed;
mod recorder;

pub use crate::time_grid::{OutputMode, TimeGrid};
pub use adaptive::{EVENT_TIME_TOLERANCE, MAX_ADAPTIVE_STEPS, STIFF_STEP_BUDGET, simulate_adaptive};
pub use error::SimError;
pub use fixed::simulate;
pub use recorder::{RunStats, output_columns};
