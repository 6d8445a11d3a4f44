use super::front_wheels;
use crate::control::{ControlInput, Own, SteeringController};
use crate::table::Table1D;
use crate::wheel::PerWheel;
use std::sync::Arc;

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
}

impl SteeringController for DataSteer {
    fn name(&self) -> &str {
        "data"
    }

    #[inline]
    fn steer(&self, input: &ControlInput<'_>, _own: Own<'_>) -> PerWheel<f64> {
        front_wheels(self.angle(input.t))
    }

    fn breakpoints(&self) -> Vec<f64> {
        self.table.times().to_vec()
    }

    fn mirrored(&self) -> Option<Arc<dyn SteeringController>> {
        Some(Arc::new(DataSteer { table: self.table.negated() }))
    }
}
