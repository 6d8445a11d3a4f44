//! [`Recording`]: which of a run's computed points and columns reach the
//! sink (`simulation.record_every`, `simulation.record`), and the statistics
//! of the recorded columns over every point, kept as the run goes.

use super::ColumnStats;

/// What a run records of the points it computes. The integration is the
/// same whatever it says.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Recording {
    /// Record every `every`-th computed point (the first and the last always).
    pub every: usize,
    /// Record only these of the model's columns (indices into
    /// [`Model::columns`](crate::Model::columns), ascending), `t` always;
    /// None: every column.
    pub columns: Option<Vec<usize>>,
}

impl Default for Recording {
    /// Every point, every column.
    fn default() -> Self {
        Recording { every: 1, columns: None }
    }
}

impl Recording {
    /// Whether it records every point and every column.
    pub fn is_all(&self) -> bool {
        self.every <= 1 && self.columns.is_none()
    }
}

/// The statistics of a row's columns over every point, accumulated one row at
/// a time: min, max (each with its first time), final value. NaN values are
/// passed over, as [`ColumnStats::of`] does.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RunningStats {
    stats: Vec<ColumnStats>,
}

impl RunningStats {
    /// Adds the row `values` (one per column, after `t`) at time `t` (s).
    #[inline]
    pub fn add(&mut self, t: f64, values: &[f64]) {
        if self.stats.is_empty() {
            self.stats =
                values.iter().map(|&v| ColumnStats { min: v, t_min: t, max: v, t_max: t, final_value: v }).collect();
        }
        for (s, &v) in self.stats.iter_mut().zip(values) {
            if v < s.min || (s.min.is_nan() && !v.is_nan()) {
                s.min = v;
                s.t_min = t;
            }
            if v > s.max || (s.max.is_nan() && !v.is_nan()) {
                s.max = v;
                s.t_max = t;
            }
            s.final_value = v;
        }
    }

    /// The statistics so far, one per column (empty before the first row).
    pub fn stats(&self) -> &[ColumnStats] {
        &self.stats
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn running_statistics_are_those_of_the_whole_column() {
        let t = [0.0, 0.1, 0.2, 0.3, 0.4];
        let columns = [[1.0, -2.0, 3.0, 3.0, 0.5], [f64::NAN, 4.0, -1.0, 2.0, f64::NAN]];
        let mut running = RunningStats::default();
        for k in 0..t.len() {
            running.add(t[k], &[columns[0][k], columns[1][k]]);
        }
        let first = ColumnStats::of(&t, &columns[0]);
        assert_eq!(running.stats()[0], first);
        let second = running.stats()[1];
        assert_eq!((second.min, second.t_min, second.max, second.t_max), (-1.0, 0.2, 4.0, 0.1));
        assert!(second.final_value.is_nan());
    }
}
