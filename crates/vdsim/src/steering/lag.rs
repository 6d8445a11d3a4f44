//! `driver.steer_lag`: a first-order steering actuator between the steering
//! law and the road wheels.
//!
//! A real steering system does not take up its command at once: the rack,
//! its motor and the tires' turning resistance make the road-wheel angle
//! follow the command with a lag. Its first-order model, with time
//! constant tau = `driver.steer_lag` (s), makes each wheel's steer a state:
//!
//! ```text
//! d(delta_act)/dt = (delta_cmd - delta_act) / tau
//! ```
//!
//! where delta_cmd is the steering law's command and delta_act what the
//! `steering` block hands on (the `delta_*` columns). The actuator starts
//! with the wheels straight (delta_act = 0 at t_start); a step of the
//! command reaches 63% after tau, 95% after 3 tau. At tau -> 0 the run tends
//! to the one without the lag.
//!
//! It wraps the configured law (any steer mode, or a user's own): a part of
//! its own with its states `delta_act_*` and signals `delta_cmd_*`, whose
//! name, needs and breakpoints are the law's.

use crate::control::{ControlInput, Law, Own};
use crate::key::Fallback::None as Absent;
use crate::key::Key;
use crate::key::Kind::Number;
use crate::params::{ParamError, positive};
use crate::part::{Capability, Need, Part};
use crate::quantity::Quantity;
use crate::wheel::{PerWheel, Wheel};
use std::sync::Arc;

/// `driver.steer_lag`'s key (with any steer mode).
#[rustfmt::skip]
pub const KEYS: [Key; 1] = [
    Key::new("driver", "steer_lag", Number, "s", Absent, "finite and > 0", "time constant of a first-order steering actuator between the law's command and the road wheels (absent: none)"),
];

/// A steering law whose command reaches the road wheels through a
/// first-order lag of time constant `tau` (s).
#[derive(Clone, Debug)]
pub struct SteerLag {
    law: Arc<dyn Law>,
    tau: f64,
    /// The law's own states and signals, counted once (the loop must not
    /// ask for the lists, which allocate).
    law_states: usize,
    law_signals: usize,
}

/// Every column the actuator lag adds to its law's: its catalogue line.
pub fn columns() -> Vec<Quantity> {
    let lag = SteerLag::new(Arc::new(super::StepSteer { delta0: 0.0, deltaf: 0.0, steertime: 0.0 }), 0.1);
    crate::part::own_columns(&lag)
}

impl SteerLag {
    /// `law` behind an actuator of time constant `tau` (s).
    pub fn new(law: Arc<dyn Law>, tau: f64) -> Self {
        let (law_states, law_signals) = (law.states().len(), law.signals().len());
        SteerLag { law, tau, law_states, law_signals }
    }

    /// The time constant, s.
    pub fn tau(&self) -> f64 {
        self.tau
    }
}

impl Part for SteerLag {
    fn name(&self) -> &str {
        self.law.name()
    }

    /// The law's states, then each wheel's actuator angle.
    fn states(&self) -> Vec<Quantity> {
        let mut states = self.law.states();
        states.extend(Quantity::per_wheel("delta_act", "rad", "road-wheel steer the actuator has reached"));
        states
    }

    /// The law's, and the wheels straight.
    fn initial_state(&self, x: &mut [f64]) {
        self.law.initial_state(&mut x[..self.law_states]);
    }

    /// The law's signals, then its command to each wheel.
    fn signals(&self) -> Vec<Quantity> {
        let mut signals = self.law.signals();
        signals.extend(Quantity::per_wheel("delta_cmd", "rad", "the steering law's command, before the actuator"));
        signals
    }

    fn breakpoints(&self) -> Vec<f64> {
        self.law.breakpoints()
    }

    fn needs(&self) -> Vec<Need> {
        self.law.needs()
    }

    fn provides(&self) -> Vec<Capability> {
        self.law.provides()
    }

    fn validate(&self) -> Result<(), ParamError> {
        self.law.validate()?;
        positive("driver.steer_lag", self.tau, "finite and > 0 (s)")
    }

    fn data_span(&self) -> Option<(&'static str, f64, f64)> {
        self.law.data_span()
    }
}

impl Law for SteerLag {
    /// The actuator's angles; their rates (delta_cmd - delta_act) / tau.
    #[inline]
    fn output(&self, input: &ControlInput<'_>, own: Own<'_>) -> PerWheel<f64> {
        let (n, m) = (self.law_states, self.law_signals);
        let (law_x, act) = own.x.split_at(n);
        let (law_dxdt, act_rate) = own.dxdt.split_at_mut(n);
        let (law_signals, cmd_out) = own.signals.split_at_mut(m);
        let cmd = self.law.output(input, Own { x: law_x, dxdt: law_dxdt, signals: law_signals });
        for w in Wheel::ALL {
            let i = w.index();
            act_rate[i] = (cmd[w] - act[i]) / self.tau;
            cmd_out[i] = cmd[w];
        }
        PerWheel::from_fn(|w| act[w.index()])
    }

    fn mirrored(&self) -> Option<Arc<dyn Law>> {
        Some(Arc::new(SteerLag::new(self.law.mirrored()?, self.tau)))
    }

    fn inner(&self) -> Option<&dyn Law> {
        Some(&*self.law)
    }
}
