//! `steer_mode = "data"`: the road-wheel steer replayed from a table.

use super::OpenLoopSteer;
use crate::table::Table1D;

use crate::key::Fallback::{None as Absent, Value};
use crate::key::Key;
use crate::key::Kind::*;

const WITH: &[(&str, &str)] = &[("steer_mode", "data")];

/// `steer_mode = "data"`'s keys: the table inline, or from a file.
#[rustfmt::skip]
pub const KEYS: [Key; 5] = [
    Key::new("driver", "t_exp", Numbers, "s", Absent, "increasing", "the table's times (or give a file)").with(WITH),
    Key::new("driver", "delta_exp", Angles, "rad", Absent, "finite", "the road-wheel steer at each time").with(WITH),
    Key::new("driver", "file", File, "", Absent, "", "a CSV with the table's columns").with(WITH),
    Key::new("driver", "t_column", Text, "", Value("\"t\""), "", "the file's time column, s").with(WITH),
    Key::new("driver", "delta_column", Text, "", Value("\"delta\""), "", "the file's steer column, rad").with(WITH),
];

/// `steer_mode = "data"`: the steer angle tabulated against time (`t_exp` in s,
/// `delta_exp` in rad), linearly interpolated; before the first sample and after
/// the last, the end values hold.
#[derive(Clone, Debug, PartialEq)]
pub struct DataSteer {
    /// The table delta(t), rad against s.
    pub table: Table1D,
}

impl OpenLoopSteer for DataSteer {
    const NAME: &'static str = "data";

    #[inline]
    fn angle(&self, t: f64) -> f64 {
        self.table.at(t)
    }

    fn breakpoints(&self) -> Vec<f64> {
        self.table.times().to_vec()
    }

    fn data_span(&self) -> Option<(&'static str, f64, f64)> {
        let t = self.table.times();
        Some(("driver (steer_mode = \"data\")", *t.first()?, *t.last()?))
    }

    fn mirror(&self) -> Self {
        DataSteer { table: self.table.negated() }
    }
}
