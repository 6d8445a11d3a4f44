//! The `torques` block and the built-in torque modes (`driver.torque_mode`),
//! each a [`Law`].

pub mod speed_control;
pub use speed_control::{Drive, SpeedControl};

use crate::control::{ControlInput, Law, Own};
use crate::params::{ParamError, finite};
use crate::part::Part;
use crate::table::Table1D;
use crate::wheel::{PerWheel, Wheel};
use std::sync::Arc;

use crate::key::Fallback::{None as Absent, Value};
use crate::key::Key;
use crate::key::Kind::{self, *};

const CONSTANT: &[(&str, &str)] = &[("torque_mode", "constant")];
const STEP: &[(&str, &str)] = &[("torque_mode", "step")];
const SPLIT: &[(&str, &str)] = &[("torque_mode", "constant"), ("torque_mode", "step")];
const DATA: &[(&str, &str)] = &[("torque_mode", "data")];

/// The keys of `torque_mode = "constant"`, `"step"` and `"data"`.
#[rustfmt::skip]
pub const KEYS: [Key; 13] = [
    Key::new("driver", "T", Kind::PerWheel, "N m", Absent, "finite", "each wheel's torque, positive driving (or T_total with front_share)").with(CONSTANT),
    Key::new("driver", "T_total", Number, "N m", Absent, "finite", "the total torque, spread by front_share").with(CONSTANT),
    Key::new("driver", "front_share", Number, "1", Absent, "in [0, 1]", "front share of a total torque").with(SPLIT),
    Key::new("driver", "T0", Kind::PerWheel, "N m", Value("0.0"), "finite", "each wheel's torque before the step").with(STEP),
    Key::new("driver", "Tf", Kind::PerWheel, "N m", Absent, "finite", "each wheel's torque after the step (or Tf_total with front_share)").with(STEP),
    Key::new("driver", "T0_total", Number, "N m", Absent, "finite", "the total torque before the step").with(STEP),
    Key::new("driver", "Tf_total", Number, "N m", Absent, "finite", "the total torque after the step").with(STEP),
    Key::new("driver", "torquetime", Number, "s", Value("0.0"), "finite", "time of the step").with(STEP),
    Key::new("driver", "torque_t", Numbers, "s", Absent, "increasing", "the torque table's times (or give torque_file)").with(DATA),
    Key::new("driver", "torque_T", Other, "N m", Absent, "finite", "each time's torques, rows [lf, rf, lr, rr]").with(DATA),
    Key::new("driver", "torque_file", File, "", Absent, "", "a CSV with the torque table's columns").with(DATA),
    Key::new("driver", "torque_t_column", Text, "", Value("\"t\""), "", "the file's time column, s").with(DATA),
    Key::new("driver", "torque_columns", Other, "", Value("[\"T_lf\", \"T_rf\", \"T_lr\", \"T_rr\"]"), "4 column names", "the file's torque columns [lf, rf, lr, rr], N m").with(DATA),
];

/// `torque_mode = "none"`: no torque on any wheel. The default.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct NoTorque;

/// `torque_mode = "constant"`: `T = [lf, rf, lr, rr]` (N m) throughout.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ConstantTorque(pub PerWheel<f64>);

/// `torque_mode = "step"`: `T0` before `torquetime`, `Tf` from then on.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepTorque {
    /// Torques before the step, N m.
    pub t0: PerWheel<f64>,
    /// Torques from the step on, N m.
    pub tf: PerWheel<f64>,
    /// Time of the step, s.
    pub torquetime: f64,
}

/// `torque_mode = "data"`: a table of the four torques (N m) against time
/// (s), linearly interpolated, end values held.
#[derive(Clone, Debug, PartialEq)]
pub struct DataTorque(pub PerWheel<Table1D>);

/// `T_total` (N m) spread over the axles: `front_share` of it on the front
/// wheels, the rest on the rear, each axle's half on each of its wheels.
pub fn split_torque(total: f64, front_share: f64) -> PerWheel<f64> {
    PerWheel::from_fn(|w| match w {
        Wheel::Lf | Wheel::Rf => total * front_share / 2.0,
        Wheel::Lr | Wheel::Rr => total * (1.0 - front_share) / 2.0,
    })
}

/// Checks that every torque of `tq` is finite; errors name `driver.KEY[wheel]`.
fn check_finite(key: &str, tq: &PerWheel<f64>) -> Result<(), ParamError> {
    for w in Wheel::ALL {
        finite(&format!("driver.{key}[{}]", w.name()), tq[w], "finite (N m)")?;
    }
    Ok(())
}

impl Part for NoTorque {
    fn name(&self) -> &str {
        "none"
    }
}

impl Law for NoTorque {
    #[inline]
    fn output(&self, _input: &ControlInput<'_>, _own: Own<'_>) -> PerWheel<f64> {
        PerWheel::splat(0.0)
    }

    fn mirrored(&self) -> Option<Arc<dyn Law>> {
        Some(Arc::new(NoTorque))
    }
}

impl Part for ConstantTorque {
    fn name(&self) -> &str {
        "constant"
    }

    fn validate(&self) -> Result<(), ParamError> {
        check_finite("T", &self.0)
    }
}

impl Law for ConstantTorque {
    #[inline]
    fn output(&self, _input: &ControlInput<'_>, _own: Own<'_>) -> PerWheel<f64> {
        self.0
    }

    fn mirrored(&self) -> Option<Arc<dyn Law>> {
        Some(Arc::new(ConstantTorque(self.0.mirrored())))
    }
}

impl Part for StepTorque {
    fn name(&self) -> &str {
        "step"
    }

    fn breakpoints(&self) -> Vec<f64> {
        vec![self.torquetime]
    }

    fn validate(&self) -> Result<(), ParamError> {
        check_finite("T0", &self.t0)?;
        check_finite("Tf", &self.tf)?;
        finite("driver.torquetime", self.torquetime, "finite (s)")
    }
}

impl Law for StepTorque {
    #[inline]
    fn output(&self, input: &ControlInput<'_>, _own: Own<'_>) -> PerWheel<f64> {
        if input.t < self.torquetime { self.t0 } else { self.tf }
    }

    fn mirrored(&self) -> Option<Arc<dyn Law>> {
        Some(Arc::new(StepTorque { t0: self.t0.mirrored(), tf: self.tf.mirrored(), torquetime: self.torquetime }))
    }
}

impl DataTorque {
    /// Four tables from one column of times (s) and four of torques (N m).
    pub fn new(t: &[f64], torques: [Vec<f64>; 4]) -> Result<Self, crate::TableError> {
        let [lf, rf, lr, rr] = torques;
        Ok(DataTorque(PerWheel([
            Table1D::new(t.to_vec(), lf)?,
            Table1D::new(t.to_vec(), rf)?,
            Table1D::new(t.to_vec(), lr)?,
            Table1D::new(t.to_vec(), rr)?,
        ])))
    }
}

impl Part for DataTorque {
    fn name(&self) -> &str {
        "data"
    }

    fn breakpoints(&self) -> Vec<f64> {
        self.0[Wheel::Lf].times().to_vec()
    }
}

impl Law for DataTorque {
    #[inline]
    fn output(&self, input: &ControlInput<'_>, _own: Own<'_>) -> PerWheel<f64> {
        PerWheel::from_fn(|w| self.0[w].at(input.t))
    }

    fn mirrored(&self) -> Option<Arc<dyn Law>> {
        let t = &self.0;
        Some(Arc::new(DataTorque(PerWheel([
            t[Wheel::Rf].clone(),
            t[Wheel::Lf].clone(),
            t[Wheel::Rr].clone(),
            t[Wheel::Lr].clone(),
        ]))))
    }
}

#[doc = include_str!("../help/torques.md")]
#[inline]
pub fn torques(law: &dyn Law, input: &ControlInput<'_>, own: Own<'_>) -> PerWheel<f64> {
    law.output(input, own)
}
