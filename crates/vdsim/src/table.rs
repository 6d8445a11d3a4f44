//! [`Table1D`]: a tabulated signal y(t), linearly interpolated, held constant
//! outside its range (as MATLAB's `interp1` with the end values extrapolated).

use thiserror::Error;

/// What is wrong with a table's samples.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum TableError {
    /// Fewer than two samples.
    #[error("needs at least 2 samples, has {len}")]
    TooShort {
        /// Number of samples given.
        len: usize,
    },
    /// The two columns differ in length.
    #[error("the time column has {t_len} values but the value column has {y_len}")]
    LengthMismatch {
        /// Length of the time column.
        t_len: usize,
        /// Length of the value column.
        y_len: usize,
    },
    /// A time or value is NaN or infinite.
    #[error("sample {index} (0-based) is not finite: t = {t}, value = {y}")]
    NonFinite {
        /// 0-based sample index.
        index: usize,
        /// The time there, s.
        t: f64,
        /// The value there.
        y: f64,
    },
    /// Times do not strictly increase.
    #[error("times must strictly increase, but sample {index} (0-based) has t = {t} after t = {t_prev}")]
    NotIncreasing {
        /// 0-based index of the offending sample.
        index: usize,
        /// The previous time, s.
        t_prev: f64,
        /// The offending time, s.
        t: f64,
    },
}

/// A signal sampled at strictly increasing times `t` (s), with values `y` in the
/// signal's own unit.
///
/// [`Table1D::at`] interpolates linearly between samples:
/// `y(t) = y_i + (y_{i+1} - y_i) (t - t_i) / (t_{i+1} - t_i)` for `t_i <= t <= t_{i+1}`;
/// before the first sample it returns `y_0`, after the last `y_{n-1}`.
#[derive(Clone, Debug, PartialEq)]
pub struct Table1D {
    t: Vec<f64>,
    y: Vec<f64>,
}

impl Table1D {
    /// Checks and builds a table: at least two samples, equal lengths, all finite,
    /// times strictly increasing.
    pub fn new(t: Vec<f64>, y: Vec<f64>) -> Result<Self, TableError> {
        if t.len() != y.len() {
            return Err(TableError::LengthMismatch { t_len: t.len(), y_len: y.len() });
        }
        if t.len() < 2 {
            return Err(TableError::TooShort { len: t.len() });
        }
        for (index, (&ti, &yi)) in t.iter().zip(&y).enumerate() {
            if !ti.is_finite() || !yi.is_finite() {
                return Err(TableError::NonFinite { index, t: ti, y: yi });
            }
            if index > 0 && ti <= t[index - 1] {
                return Err(TableError::NotIncreasing { index, t_prev: t[index - 1], t: ti });
            }
        }
        Ok(Table1D { t, y })
    }

    /// The constant `y`: a two-sample table over t in [0, 1] (the value
    /// holds beyond it). `y` must be finite.
    pub fn constant(y: f64) -> Self {
        assert!(y.is_finite(), "a constant table's value must be finite");
        Table1D { t: vec![0.0, 1.0], y: vec![y, y] }
    }

    /// Sample times, s.
    pub fn times(&self) -> &[f64] {
        &self.t
    }

    /// Sample values, in the signal's unit.
    pub fn values(&self) -> &[f64] {
        &self.y
    }

    /// The value at time `t` (s): linear interpolation inside the table, the end
    /// values outside it.
    pub fn at(&self, t: f64) -> f64 {
        let n = self.t.len();
        if t <= self.t[0] {
            return self.y[0];
        }
        if t >= self.t[n - 1] {
            return self.y[n - 1];
        }
        // First index with t_i > t; 1 <= i <= n - 1 here.
        let i = self.t.partition_point(|&ti| ti <= t);
        let (t0, t1, y0, y1) = (self.t[i - 1], self.t[i], self.y[i - 1], self.y[i]);
        y0 + (y1 - y0) * (t - t0) / (t1 - t0)
    }

    /// The slope dy/dt at `t` of the linear interpolation (0 outside the
    /// range; at a knot, the slope of the segment after it).
    pub fn slope(&self, t: f64) -> f64 {
        let n = self.t.len();
        if t < self.t[0] || t >= self.t[n - 1] {
            return 0.0;
        }
        let i = self.t.partition_point(|&x| x <= t).saturating_sub(1).min(n - 2);
        (self.y[i + 1] - self.y[i]) / (self.t[i + 1] - self.t[i])
    }

    /// The same table with every value negated, y -> -y (still valid: negation
    /// keeps values finite).
    pub fn negated(&self) -> Table1D {
        Table1D { t: self.t.clone(), y: self.y.iter().map(|v| -v).collect() }
    }

    /// Smallest and largest value, in the signal's unit.
    pub fn value_range(&self) -> (f64, f64) {
        self.y.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| (lo.min(v), hi.max(v)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn interpolates_and_clamps() {
        let tab = Table1D::new(vec![0.0, 1.0, 3.0], vec![0.0, 2.0, -2.0]).unwrap();
        assert_eq!(tab.at(-5.0), 0.0);
        assert_eq!(tab.at(0.5), 1.0);
        assert_eq!(tab.at(1.0), 2.0);
        assert_eq!(tab.at(2.0), 0.0);
        assert_eq!(tab.at(3.0), -2.0);
        assert_eq!(tab.at(100.0), -2.0);
    }

    #[test]
    fn rejects_bad_samples() {
        assert_eq!(Table1D::new(vec![0.0], vec![1.0]), Err(TableError::TooShort { len: 1 }));
        assert_eq!(Table1D::new(vec![0.0, 1.0], vec![1.0]), Err(TableError::LengthMismatch { t_len: 2, y_len: 1 }));
        assert!(matches!(
            Table1D::new(vec![0.0, 1.0, 1.0], vec![1.0, 2.0, 3.0]),
            Err(TableError::NotIncreasing { index: 2, .. })
        ));
        assert!(matches!(
            Table1D::new(vec![0.0, f64::NAN], vec![1.0, 2.0]),
            Err(TableError::NonFinite { index: 1, .. })
        ));
    }

    proptest! {
        #[test]
        fn interpolant_stays_within_neighbouring_samples(
            steps in prop::collection::vec(1e-3f64..10.0, 1..20),
            ys in prop::collection::vec(-100.0f64..100.0, 21),
            frac in 0.0f64..1.0,
        ) {
            let mut t = vec![0.0];
            for s in &steps { t.push(t.last().unwrap() + s); }
            let y = ys[..t.len()].to_vec();
            let tab = Table1D::new(t.clone(), y.clone()).unwrap();
            // Exact at the knots.
            for (ti, yi) in t.iter().zip(&y) {
                prop_assert_eq!(tab.at(*ti), *yi);
            }
            // Between knots i and i+1, the value lies between y_i and y_{i+1}.
            let i = ((t.len() - 1) as f64 * frac) as usize;
            let i = i.min(t.len() - 2);
            let tq = t[i] + frac * (t[i + 1] - t[i]);
            let v = tab.at(tq);
            let (lo, hi) = (y[i].min(y[i + 1]), y[i].max(y[i + 1]));
            prop_assert!(v >= lo - 1e-9 && v <= hi + 1e-9);
        }
    }
}
