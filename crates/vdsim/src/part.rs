//! [`Part`]: what every piece of the loop that has states, signals or needs
//! declares about itself, and the one compatibility pass over those needs.
//!
//! A part names its own continuous states and recorded signals (the
//! [`Layout`](crate::Layout) lists them, and each evaluation hands the part
//! its own slices, [`Own`](crate::Own): it never sees an offset), the times
//! where its inputs jump, and what it needs of the rest of the run: a
//! capability another part gives ([`Need::Give`]: a path follower needs a
//! path, a torque law needs wheels that spin), one that no other part may
//! give ([`Need::Exclude`]), one another must give once a third gives
//! another ([`Need::GiveWith`]), or a step short enough to sample it
//! ([`Need::SampleRate`]). [`check`] runs once, when the simulator is built,
//! over every part's [`Declaration`]; each failure names both parts.

use crate::param_error::ParamError;
use crate::quantity::Quantity;
use std::any::Any;
use std::fmt;

/// What a part can give the others.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Capability {
    /// Ux and each wheel's spin as states (`simulation.longitudinal = true`):
    /// what torques act on.
    WheelSpin,
    /// A path the run follows (`[path]`).
    Path,
    /// Ux driven to follow `simulation.speed` (a speed controller).
    SpeedFollowing,
}

impl Capability {
    /// The key that gives it, as the config names it.
    pub fn key(self) -> &'static str {
        match self {
            Capability::WheelSpin => "simulation.longitudinal",
            Capability::Path => "[path]",
            Capability::SpeedFollowing => "driver.torque_mode",
        }
    }
}

/// One thing a part needs of the rest of the run.
#[derive(Clone, Debug, PartialEq)]
pub enum Need {
    /// The capability from another part; the text says what to give (for
    /// the message).
    Give(Capability, &'static str),
    /// No other part may give the capability; the text says what would go
    /// wrong with it, and what to use instead.
    Exclude(Capability, String),
    /// `capability` from another part whenever a part gives `with` (a speed
    /// table needs a speed controller once Ux is a state); `why` says what
    /// goes wrong without it, and what to use instead.
    GiveWith {
        /// What another part must give.
        capability: Capability,
        /// When a part gives this.
        with: Capability,
        /// Why, and what to use instead.
        why: String,
    },
    /// A step that samples the part's highest input frequency at least
    /// twice a period (Nyquist: 2 f dt <= 1), `frequency` in Hz, set by `key`.
    SampleRate {
        /// The key that sets the frequency.
        key: &'static str,
        /// The frequency, Hz.
        frequency: f64,
    },
}

/// The columns `part` records of its own: its states, then its signals, as
/// the [`Layout`](crate::Layout) places them (what a part's
/// [`catalogue`](crate::catalogue) line lists).
pub fn own_columns(part: &dyn Part) -> Vec<Quantity> {
    [part.states(), part.signals()].concat()
}

/// A part of the loop: a steering or torque law, or a piece of the model.
/// Everything here has a default, so a part declares only what it has.
pub trait Part: Any + Send + Sync + fmt::Debug {
    /// The part's name (`step`, `lanekeeping`, `speed_control`, ...).
    fn name(&self) -> &str;

    /// Names, units and meanings of the part's own continuous states.
    /// Default: none.
    fn states(&self) -> Vec<Quantity> {
        Vec::new()
    }

    /// Writes the own states' values at t = 0 into `x` (zeros on entry).
    /// Default: zeros.
    fn initial_state(&self, _x: &mut [f64]) {}

    /// Names, units and meanings of the part's own recorded signals.
    /// Default: none.
    fn signals(&self) -> Vec<Quantity> {
        Vec::new()
    }

    /// Times (s) where the part's output jumps or kinks in time (a step's
    /// time, a table's knots): integrators end a step exactly there.
    /// Default: none.
    fn breakpoints(&self) -> Vec<f64> {
        Vec::new()
    }

    /// What the part needs of the rest of the run ([`check`]). Default:
    /// nothing.
    fn needs(&self) -> Vec<Need> {
        Vec::new()
    }

    /// What the part gives the others. Default: nothing.
    fn provides(&self) -> Vec<Capability> {
        Vec::new()
    }

    /// Checks the part's parameters. Default: nothing to check.
    fn validate(&self) -> Result<(), ParamError> {
        Ok(())
    }

    /// For a part that replays a table (a recorded steer angle): its key and
    /// the table's first and last time, s, so that a run can start and end
    /// with the data (`t_start = "data"`) and say when it runs past them.
    /// Default: None.
    fn data_span(&self) -> Option<(&'static str, f64, f64)> {
        None
    }
}

/// One part as the compatibility pass sees it.
#[derive(Clone, Debug, PartialEq)]
pub struct Declaration {
    /// What selects the part, as the config says it
    /// (`steer_mode = "lanekeeping"`): how messages name it.
    pub selected_by: String,
    /// The key of that selection (`driver.steer_mode`), for a message about
    /// two keys.
    pub key: &'static str,
    /// What it needs.
    pub needs: Vec<Need>,
    /// What it gives.
    pub provides: Vec<Capability>,
}

impl Declaration {
    /// The declaration of `part`, selected by `selected_by` (`key`).
    pub fn of(part: &dyn Part, key: &'static str, selected_by: String) -> Self {
        Declaration { selected_by, key, needs: part.needs(), provides: part.provides() }
    }

    /// A setting of the config that gives `provides` (and needs `needs`).
    pub fn setting(key: &'static str, selected_by: &str, needs: Vec<Need>, provides: Vec<Capability>) -> Self {
        Declaration { selected_by: selected_by.to_string(), key, needs, provides }
    }
}

/// The compatibility pass: every need of every part in `parts` met, for a
/// run of step `dt` (s). The first that is not is the error, naming the
/// part that needs and the key (or part) that would give, or not give, it.
pub fn check(parts: &[Declaration], dt: f64) -> Result<(), ParamError> {
    for part in parts {
        for need in &part.needs {
            match need {
                Need::Give(capability, what) => {
                    if !parts.iter().any(|p| p.provides.contains(capability)) {
                        return Err(ParamError::Missing {
                            key: capability.key(),
                            needed_by: part.selected_by.clone(),
                            what,
                        });
                    }
                }
                Need::Exclude(capability, why) => {
                    if let Some(other) =
                        parts.iter().find(|p| !std::ptr::eq(*p, part) && p.provides.contains(capability))
                    {
                        return Err(ParamError::Incompatible { keys: [part.key, other.key], why: why.clone() });
                    }
                }
                Need::GiveWith { capability, with, why } => {
                    let given = parts.iter().any(|p| p.provides.contains(capability));
                    if let Some(other) = parts.iter().find(|p| p.provides.contains(with)).filter(|_| !given) {
                        return Err(ParamError::Incompatible { keys: [other.key, part.key], why: why.clone() });
                    }
                }
                Need::SampleRate { key, frequency } => {
                    if frequency * 2.0 * dt > 1.0 {
                        return Err(ParamError::Aliased { key, frequency: *frequency, dt });
                    }
                }
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn follower() -> Declaration {
        Declaration::setting(
            "driver.steer_mode",
            "steer_mode = \"lanekeeping\"",
            vec![Need::Give(Capability::Path, "the path to follow")],
            vec![],
        )
    }

    #[test]
    fn a_need_no_part_gives_names_the_part_and_the_key_that_would() {
        let err = check(&[follower()], 1e-3).unwrap_err().to_string();
        assert_eq!(err, "`[path]` is needed by steer_mode = \"lanekeeping\": the path to follow");
        let path = Declaration::setting("[path]", "[path]", vec![], vec![Capability::Path]);
        assert_eq!(check(&[follower(), path], 1e-3), Ok(()));
    }

    #[test]
    fn an_excluded_capability_names_both_keys_and_a_fast_input_the_step() {
        let loads = Declaration::setting(
            "simulation.loads",
            "loads = \"transfer_state\"",
            vec![Need::Exclude(Capability::WheelSpin, "it reads ax off the state".into())],
            vec![],
        );
        let spin =
            Declaration::setting("simulation.longitudinal", "longitudinal = true", vec![], vec![Capability::WheelSpin]);
        let err = check(&[loads.clone(), spin], 1e-3).unwrap_err();
        assert_eq!(err.keys(), ["simulation.loads", "simulation.longitudinal"]);
        assert_eq!(check(&[loads], 1e-3), Ok(()));
        let sine = Declaration::setting(
            "driver.steer_mode",
            "steer_mode = \"sine\"",
            vec![Need::SampleRate { key: "driver.frequency", frequency: 300.0 }],
            vec![],
        );
        assert!(matches!(check(std::slice::from_ref(&sine), 1e-3), Ok(())));
        assert!(matches!(check(&[sine], 2e-3), Err(ParamError::Aliased { frequency: 300.0, .. })));
    }
}
