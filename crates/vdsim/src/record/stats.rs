/// Summary figures of one recorded column, in the column's unit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ColumnStats {
    /// Smallest value.
    pub min: f64,
    /// Time of the first occurrence of the smallest value, s.
    pub t_min: f64,
    /// Largest value.
    pub max: f64,
    /// Time of the first occurrence of the largest value, s.
    pub t_max: f64,
    /// Value at the last recorded point.
    pub final_value: f64,
}

impl ColumnStats {
    /// Figures of `values` sampled at times `t` (s); both non-empty, same length.
    pub fn of(t: &[f64], values: &[f64]) -> Self {
        let mut s = ColumnStats {
            min: values[0],
            t_min: t[0],
            max: values[0],
            t_max: t[0],
            final_value: values[values.len() - 1],
        };
        for (&ti, &v) in t.iter().zip(values) {
            if v < s.min {
                s.min = v;
                s.t_min = ti;
            }
            if v > s.max {
                s.max = v;
                s.t_max = ti;
            }
        }
        s
    }

    /// The value of largest magnitude (min or max), e.g. the peak yaw rate.
    pub fn peak(&self) -> f64 {
        if self.max.abs() >= self.min.abs() { self.max } else { self.min }
    }

    /// The time of [`ColumnStats::peak`], s.
    pub fn t_peak(&self) -> f64 {
        if self.max.abs() >= self.min.abs() { self.t_max } else { self.t_min }
    }
}
