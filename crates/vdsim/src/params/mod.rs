//! The handout's three parameter structures, `vehicle`, `simulation` and
//! `driver`, plus the initial state, and their validation.
//!
//! Field names follow the handout (`m`, `Ca`, `Izz`, ...) in snake case; the
//! configuration keys keep the handout's spelling exactly. Validation errors
//! name the configuration key (`vehicle.m`), the value and what is allowed.

mod driver;
mod simulation;
mod vehicle;

pub use driver::{Driver, Initial};
pub use simulation::{Simulation, Speed};
pub use vehicle::Vehicle;

use crate::table::TableError;
use thiserror::Error;

/// A parameter value that the models cannot use.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum ParamError {
    /// A number outside its allowed range.
    #[error("`{key}` = {value}: must be {requirement}")]
    OutOfRange {
        /// Dotted configuration key, with the wheel for per-wheel values (`vehicle.Ca[lr]`).
        key: String,
        /// The offending value.
        value: f64,
        /// What is allowed, with the unit.
        requirement: &'static str,
    },
    /// `a + b` does not match `L`.
    #[error(
        "`vehicle.a` + `vehicle.b` = {a} + {b} = {} m, but `vehicle.L` = {l} m; they must agree to within 1e-6 relative",
        short(*.sum)
    )]
    Wheelbase {
        /// CG to front axle, m.
        a: f64,
        /// CG to rear axle, m.
        b: f64,
        /// a + b, m.
        sum: f64,
        /// Wheelbase, m.
        l: f64,
    },
    /// Sliding friction above peak friction.
    #[error(
        "`vehicle.mu_slide` = {mu_slide} exceeds `vehicle.mu_peak` = {mu_peak} on wheel {wheel}; mu_slide must be <= mu_peak"
    )]
    Friction {
        /// Wheel name (`lf` ...).
        wheel: &'static str,
        /// Peak friction coefficient there.
        mu_peak: f64,
        /// Sliding friction coefficient there.
        mu_slide: f64,
    },
    /// Run shorter than one step.
    #[error(
        "`simulation.t_end` = {t_end} s is less than `simulation.dt` = {dt} s; the run must be at least one step long"
    )]
    Duration {
        /// End time, s.
        t_end: f64,
        /// Step, s.
        dt: f64,
    },
    /// More steps than can be recorded.
    #[error(
        "`simulation.t_end` / `simulation.dt` = {t_end} s / {dt} s = {steps} steps; at most {max} steps can be recorded (choose a larger dt or a shorter run)"
    )]
    TooManySteps {
        /// round(t_end / dt).
        steps: f64,
        /// End time, s.
        t_end: f64,
        /// Step, s.
        dt: f64,
        /// The limit.
        max: f64,
    },
    /// A parameter the chosen model needs is absent.
    #[error("`{key}` is needed by {needed_by}: {what}")]
    Missing {
        /// Dotted configuration key.
        key: &'static str,
        /// The model or option that needs it.
        needed_by: String,
        /// What it is, with its unit.
        what: &'static str,
    },
    /// A controller's own states and signals do not fit the model.
    #[error("{0}")]
    Controller(String),
    /// A tabulated input is malformed.
    #[error("`{key}`: {source}")]
    Table {
        /// Dotted configuration key of the table.
        key: String,
        /// What is wrong with it.
        #[source]
        source: TableError,
    },
}

/// `x` with at most 10 significant digits, trailing zeros dropped (for messages:
/// `2.709`, not `2.7089999999999996`).
fn short(x: f64) -> String {
    let s = format!("{:.*}", (9 - x.abs().log10().floor().clamp(-9.0, 9.0) as i32).max(0) as usize, x);
    if s.contains('.') { s.trim_end_matches('0').trim_end_matches('.').to_string() } else { s }
}

/// Requires `value` finite and strictly positive.
pub(crate) fn positive(key: &str, value: f64, unit_hint: &'static str) -> Result<(), ParamError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(ParamError::OutOfRange { key: key.to_string(), value, requirement: unit_hint })
    }
}

/// Requires `value` finite.
pub(crate) fn finite(key: &str, value: f64, unit_hint: &'static str) -> Result<(), ParamError> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(ParamError::OutOfRange { key: key.to_string(), value, requirement: unit_hint })
    }
}
