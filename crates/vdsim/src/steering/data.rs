use crate::table::Table1D;

/// `steer_mode = "data"`: the steer angle tabulated against time (`t_exp` in s,
/// `delta_exp` in rad), linearly interpolated; before the first sample and after
/// the last, the end values hold.
#[derive(Clone, Debug, PartialEq)]
pub struct DataSteer {
    /// The table delta(t), rad against s.
    pub table: Table1D,
}

impl DataSteer {
    /// Steer angle at `t` (s), rad.
    #[inline]
    pub fn angle(&self, t: f64) -> f64 {
        self.table.at(t)
    }

    pub(crate) fn mirrored(&self) -> Self {
        DataSteer { table: self.table.negated() }
    }
}
