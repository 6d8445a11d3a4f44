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
    /// NaN values are passed over (they are neither the min nor the max).
    pub fn of(t: &[f64], values: &[f64]) -> Self {
        // Two passes: the extremes by a branch-free fold that vectorises, then
        // the first point that holds each.
        let (mut min, mut max) = (values[0], values[0]);
        for &v in values {
            min = if v < min { v } else { min };
            max = if v > max { v } else { max };
        }
        let first = |target: f64| values.iter().position(|&v| v == target).map_or(t[0], |k| t[k]);
        let (t_min, t_max) = if min.is_nan() {
            // values[0] is NaN: the comparisons above never took a value.
            let finite = values.iter().copied().filter(|v| !v.is_nan());
            let lo = finite.clone().fold(f64::NAN, f64::min);
            let hi = finite.fold(f64::NAN, f64::max);
            (min, max) = (if lo.is_nan() { values[0] } else { lo }, if hi.is_nan() { values[0] } else { hi });
            (if lo.is_nan() { t[0] } else { first(min) }, if hi.is_nan() { t[0] } else { first(max) })
        } else {
            (first(min), first(max))
        };
        ColumnStats { min, t_min, max, t_max, final_value: values[values.len() - 1] }
    }

    /// The figures of a column from those of its first part (`self`) and of
    /// the part that follows (`later`): the smaller min and larger max, the
    /// first time each occurs, the later final value. NaN extremes (a part
    /// all NaN) give way to numbers.
    pub fn merge(self, later: ColumnStats) -> ColumnStats {
        let takes = |earlier: f64, next: f64, better: bool| (earlier.is_nan() && !next.is_nan()) || better;
        let (min, t_min) = if takes(self.min, later.min, later.min < self.min) {
            (later.min, later.t_min)
        } else {
            (self.min, self.t_min)
        };
        let (max, t_max) = if takes(self.max, later.max, later.max > self.max) {
            (later.max, later.t_max)
        } else {
            (self.max, self.t_max)
        };
        ColumnStats { min, t_min, max, t_max, final_value: later.final_value }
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

#[cfg(test)]
mod tests {
    use super::*;

    /// The one-pass definition, as a run accumulates it
    /// ([`RunningStats`](crate::record::RunningStats)): the first occurrence
    /// of a strictly smaller (larger) value, NaNs never taken.
    fn reference(t: &[f64], values: &[f64]) -> ColumnStats {
        let mut running = crate::record::RunningStats::default();
        for (&ti, &v) in t.iter().zip(values) {
            running.add(ti, &[v]);
        }
        running.stats()[0]
    }

    proptest::proptest! {
        #[test]
        fn figures_merged_part_by_part_are_those_of_the_whole(
            values in proptest::collection::vec(
                proptest::prop_oneof![-5.0f64..5.0, proptest::strategy::Just(f64::NAN), proptest::strategy::Just(1.0)],
                2..60,
            ),
            cut in 1usize..59,
        ) {
            let cut = cut.min(values.len() - 1);
            let t: Vec<f64> = (0..values.len()).map(|k| k as f64 * 0.1).collect();
            let whole = reference(&t, &values);
            let merged = ColumnStats::of(&t[..cut], &values[..cut]).merge(ColumnStats::of(&t[cut..], &values[cut..]));
            let same = |a: f64, b: f64| a == b || (a.is_nan() && b.is_nan());
            proptest::prop_assert!(
                same(merged.min, whole.min) && same(merged.max, whole.max) && merged.t_min == whole.t_min
                    && merged.t_max == whole.t_max && same(merged.final_value, whole.final_value),
                "{:?} against {:?}", merged, whole
            );
        }

        #[test]
        fn the_two_pass_figures_are_the_one_pass_ones(
            values in proptest::collection::vec(
                proptest::prop_oneof![-5.0f64..5.0, proptest::strategy::Just(f64::NAN), proptest::strategy::Just(1.0)],
                1..60,
            )
        ) {
            let t: Vec<f64> = (0..values.len()).map(|k| k as f64 * 0.1).collect();
            let (got, want) = (ColumnStats::of(&t, &values), reference(&t, &values));
            let same = |a: f64, b: f64| a == b || (a.is_nan() && b.is_nan());
            proptest::prop_assert!(
                same(got.min, want.min) && same(got.max, want.max) && got.t_min == want.t_min
                    && got.t_max == want.t_max && same(got.final_value, want.final_value),
                "{:?} against {:?}", got, want
            );
        }
    }
}
