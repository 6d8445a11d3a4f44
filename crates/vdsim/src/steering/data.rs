use super::OpenLoopSteer;
use crate::table::Table1D;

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
