//! Wheel lock: the spin equation's rule for a wheel at rest, and its lock
//! and release as events.
//!
//! The rule (stated once, in `explain derivs` and `explain torques`): a
//! wheel does not turn backwards. With Jw domega/dt = T - Re Fx (the torque
//! balance, N m), at omega <= 0 a negative domega/dt is held at 0: the wheel
//! stays locked while the torque and the tire together would turn it
//! backwards, and turns again when they would turn it forwards.
//!
//! Read off the state at each evaluation ([`SpinMode::ByState`], what the
//! fixed-step methods do), the rule makes the right-hand side jump where a
//! braked wheel reaches omega = 0 (from the torque balance to 0). An adaptive
//! method cannot step across that jump at a tight tolerance: its error
//! estimate sees the jump and the step shrinks towards zero. So `dopri5`
//! holds each wheel's mode over a step ([`SpinMode::Spinning`] or
//! [`SpinMode::Locked`]; the right-hand side is then smooth) and locates
//! the switches as events on its dense output: lock where a spinning
//! wheel's omega falls to 0, release where a locked wheel's torque balance
//! turns positive ([`event_value`]). The step ends there and the method
//! restarts in the new mode, as it does at an input's breakpoint.

use crate::wheel::PerWheel;

/// How the spin equation treats one wheel's lock.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum SpinMode {
    /// The rule read off the state at each evaluation: at omega <= 0 a
    /// negative domega/dt is held at 0. The default (fixed-step methods).
    #[default]
    ByState,
    /// Turning: domega/dt = (T - Re Fx) / Jw, whatever omega; the mode ends
    /// (lock) where omega falls to 0.
    Spinning,
    /// Locked: domega/dt = 0 and omega stays 0; the mode ends (release)
    /// where T - Re Fx turns positive.
    Locked,
}

/// Each wheel's [`SpinMode`].
pub type SpinModes = PerWheel<SpinMode>;

/// domega/dt (rad/s^2) of a wheel spinning at `omega` (rad/s) whose torque
/// balance gives `free` = (T - Re Fx) / Jw, in `mode`.
#[inline(always)]
pub fn spin_rate(mode: SpinMode, omega: f64, free: f64) -> f64 {
    match mode {
        // The rule itself: the mode the state is in (free has the balance's sign).
        SpinMode::ByState => spin_rate(mode_at(omega, free), omega, free),
        SpinMode::Spinning => free,
        SpinMode::Locked => 0.0,
    }
}

/// The mode the rule gives a wheel at `omega` (rad/s) with torque balance
/// `balance` = T - Re Fx (N m): locked at omega <= 0 with a negative
/// balance, else spinning.
#[inline]
pub fn mode_at(omega: f64, balance: f64) -> SpinMode {
    if omega <= 0.0 && balance < 0.0 { SpinMode::Locked } else { SpinMode::Spinning }
}

/// The event function of a wheel in `mode`, positive until the mode ends:
/// omega (rad/s) while spinning (lock where it falls below 0); -(T - Re Fx)
/// (N m) while locked (release where the balance turns positive); None by
/// state (no events).
#[inline]
pub fn event_value(mode: SpinMode, omega: f64, balance: f64) -> Option<f64> {
    match mode {
        SpinMode::ByState => None,
        SpinMode::Spinning => Some(omega),
        SpinMode::Locked => Some(-balance),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn by_state_is_the_rule_and_the_held_modes_agree_with_it_where_it_says_they_hold() {
        // A braked wheel turning: the balance.
        assert_eq!(spin_rate(SpinMode::ByState, 3.0, -40.0), -40.0);
        // At rest, braked: held.
        assert_eq!(spin_rate(SpinMode::ByState, 0.0, -40.0), 0.0);
        // At rest, driven: it turns.
        assert_eq!(spin_rate(SpinMode::ByState, 0.0, 40.0), 40.0);
        for (omega, balance) in [(3.0, -40.0), (0.0, -40.0), (0.0, 40.0), (2.0, 5.0)] {
            let mode = mode_at(omega, balance);
            assert_eq!(spin_rate(mode, omega, balance), spin_rate(SpinMode::ByState, omega, balance));
            assert!(event_value(mode, omega, balance).unwrap() >= 0.0, "a mode starts before its end");
        }
        // A spinning wheel's rate is smooth through omega = 0 (no jump for
        // the error control); it is the event that ends the mode.
        assert_eq!(spin_rate(SpinMode::Spinning, -1e-9, -40.0), -40.0);
        assert!(event_value(SpinMode::Spinning, -1e-9, -40.0).unwrap() < 0.0);
        assert!(event_value(SpinMode::Locked, 0.0, 1e-6).unwrap() < 0.0);
        assert_eq!(event_value(SpinMode::ByState, 0.0, 1.0), None);
    }
}
