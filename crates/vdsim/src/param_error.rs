//! [`ParamError`]: what is wrong with a parameter, naming its key, and the
//! checks every part's parameters use ([`positive`], [`finite`]). Below
//! every module that checks parameters.

use crate::table::TableError;
use thiserror::Error;

/// A parameter value that the models cannot use.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum ParamError {
    /// A number outside its allowed range.
    #[error("`{key}` = {}: must be {requirement}", short(*.value))]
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
        "`vehicle.a` + `vehicle.b` = {} + {} = {} m, but `vehicle.L` = {} m; they must agree to within 1e-6 relative",
        short(*.a), short(*.b), short(*.sum), short(*.l)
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
        "`vehicle.mu_slide` = {} exceeds `vehicle.mu_peak` = {} on wheel {wheel}; mu_slide must be <= mu_peak", short(*.mu_slide), short(*.mu_peak)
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
    #[error("{}; the run must be at least one step long", duration_text(*.t_start, *.t_end, *.dt))]
    Duration {
        /// Start time, s.
        t_start: f64,
        /// End time, s.
        t_end: f64,
        /// Step, s.
        dt: f64,
    },
    /// More steps than can be recorded.
    #[error(
        "`simulation.t_end` / `simulation.dt` = {} s / {} s = {} steps; at most {} steps can be recorded (choose a larger dt or a shorter run)", short(*.t_end), short(*.dt), short(*.steps), short(*.max)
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
    /// A constant speed below the low-speed threshold in a run whose Ux is an
    /// input: the lateral model is a model of rolling tires, not defined at
    /// walking pace.
    #[error(
        "`simulation.speed` = {} m/s is below `simulation.v_low` = {} m/s, the lowest constant speed of a run without longitudinal states: the lateral model's slip angles are not defined near standstill (choose speed >= {} m/s, or longitudinal = true with a speed controller)",
        short(*.speed), short(*.v_low), short(*.v_low)
    )]
    BelowMinimumSpeed {
        /// The speed, m/s.
        speed: f64,
        /// The threshold, m/s.
        v_low: f64,
    },
    /// A periodic input faster than the step can sample.
    #[error(
        "`{key}` = {} Hz is above the Nyquist frequency of `simulation.dt` = {} s, 1 / (2 dt) = {} Hz: the steps would sample the input fewer than twice a period and see another signal (aliasing); use dt <= {} s (10 steps a period) or a lower frequency",
        short(*.frequency), short(*.dt), short(0.5 / *.dt), short(0.1 / *.frequency)
    )]
    Aliased {
        /// The key of the frequency.
        key: &'static str,
        /// The frequency, Hz.
        frequency: f64,
        /// The step, s.
        dt: f64,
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
    /// Two settings that do not go together.
    #[error("`{}` and `{}` do not go together: {why}", .keys[0], .keys[1])]
    Incompatible {
        /// The two dotted keys.
        keys: [&'static str; 2],
        /// Why, and what to use instead.
        why: String,
    },
    /// A column asked for that the model does not record.
    #[error("`{key}`: the model has no column `{name}`{hint}; its columns are: {available}")]
    UnknownColumn {
        /// Dotted configuration key.
        key: &'static str,
        /// The name given.
        name: String,
        /// ", did you mean `...`?" or empty.
        hint: String,
        /// The model's columns, comma separated.
        available: String,
    },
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

impl ParamError {
    /// The configuration keys the error is about (`vehicle.Ca` for
    /// `vehicle.Ca[lr]`; several for a rule between keys), so that a caller
    /// can say which of its inputs gave them.
    pub fn keys(&self) -> Vec<String> {
        let base = |k: &str| k.split('[').next().unwrap_or(k).to_string();
        match self {
            ParamError::OutOfRange { key, .. } | ParamError::Table { key, .. } => vec![base(key)],
            ParamError::Wheelbase { .. } => ["vehicle.a", "vehicle.b", "vehicle.L"].map(String::from).to_vec(),
            ParamError::Friction { .. } => ["vehicle.mu_slide", "vehicle.mu_peak"].map(String::from).to_vec(),
            ParamError::Duration { .. } | ParamError::TooManySteps { .. } => {
                ["simulation.t_end", "simulation.dt", "simulation.t_start"].map(String::from).to_vec()
            }
            ParamError::BelowMinimumSpeed { .. } => ["simulation.speed", "simulation.v_low"].map(String::from).to_vec(),
            ParamError::Aliased { key, .. } => vec![base(key), "simulation.dt".into()],
            ParamError::Missing { key, .. } | ParamError::UnknownColumn { key, .. } => vec![base(key)],
            ParamError::Controller(_) => Vec::new(),
            ParamError::Incompatible { keys, .. } => keys.iter().map(|k| k.to_string()).collect(),
        }
    }
}

use crate::display::short;

/// `t_end` (less `t_start`, where the run does not start at 0) against `dt`.
fn duration_text(t_start: f64, t_end: f64, dt: f64) -> String {
    if t_start == 0.0 {
        format!("`simulation.t_end` = {} s is less than `simulation.dt` = {} s", short(t_end), short(dt))
    } else {
        format!(
            "`simulation.t_end` - `simulation.t_start` = {} s - {} s is less than `simulation.dt` = {} s",
            short(t_end),
            short(t_start),
            short(dt)
        )
    }
}

/// Requires `value` finite and strictly positive: else the error names
/// `key`, the value and `unit_hint` (what is allowed, with its unit).
pub fn positive(key: &str, value: f64, unit_hint: &'static str) -> Result<(), ParamError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(ParamError::OutOfRange { key: key.to_string(), value, requirement: unit_hint })
    }
}

/// Requires `value` finite: else the error names `key`, the value and
/// `unit_hint` (what is allowed, with its unit).
pub fn finite(key: &str, value: f64, unit_hint: &'static str) -> Result<(), ParamError> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(ParamError::OutOfRange { key: key.to_string(), value, requirement: unit_hint })
    }
}
