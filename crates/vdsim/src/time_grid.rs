//! The output grid: the times a run records, and which points it keeps.

/// The output grid t_k = k dt, k = 0..=steps.
///
/// Times print as the decimals a person wrote: where dt is a short decimal
/// m / 10^p (m an integer: `0.001`, `0.0025`, `1e-4`), t_k = (k m) / 10^p,
/// one correctly rounded division, so t_102 = 0.102 and not
/// 0.10200000000000001 (which k dt gives).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TimeGrid {
    /// Step, s.
    pub dt: f64,
    /// Number of steps N; the grid has N + 1 points.
    pub steps: usize,
    /// The first time t_0, s (`simulation.t_start`; 0 unless set).
    start: f64,
    /// dt = m / 10^p and t_0 = a / 10^p: (a, m, 10^p), if both are such
    /// decimals.
    decimal: Option<(f64, f64, f64)>,
}

impl TimeGrid {
    /// The grid of `steps` steps of `dt` (s) from t = 0.
    pub fn new(dt: f64, steps: usize) -> Self {
        TimeGrid { dt, steps, start: 0.0, decimal: None }.with_decimal()
    }

    /// The same grid starting at `t0` (s) instead.
    pub fn starting_at(self, t0: f64) -> Self {
        TimeGrid { start: t0, ..self }.with_decimal()
    }

    /// The first time t_0, s.
    pub fn start(&self) -> f64 {
        self.start
    }

    fn with_decimal(self) -> Self {
        let (dt, t0, steps) = (self.dt, self.start, self.steps);
        let decimal = (0..=15).find_map(|p| {
            let scale = 10f64.powi(p);
            let (m, a) = ((dt * scale).round(), (t0 * scale).round());
            // m / 10^p must be dt itself, a / 10^p t_0 itself, and a + k m
            // exact for every k.
            let exact = (a.abs() + steps as f64 * m) < 9.0e15;
            ((1.0..1e7).contains(&m) && m / scale == dt && a / scale == t0 && exact).then_some((a, m, scale))
        });
        TimeGrid { decimal, ..self }
    }

    /// Time of point `k`, s: (a + k m) / 10^p where dt = m / 10^p and
    /// t_0 = a / 10^p are decimals, else t_0 + k dt (computed from k, so no
    /// rounding drift).
    #[inline]
    pub fn time(&self, k: usize) -> f64 {
        match self.decimal {
            Some((a, m, scale)) => (a + k as f64 * m) / scale,
            None => self.start + k as f64 * self.dt,
        }
    }

    /// The last time, t_0 + N dt, s.
    pub fn end(&self) -> f64 {
        self.time(self.steps)
    }

    /// Whether `t` is within a hair of a grid point (so a breakpoint there
    /// needs no step of its own).
    pub(super) fn near_point(&self, t: f64) -> bool {
        let k = ((t - self.start) / self.dt).round();
        (t - self.start - k * self.dt).abs() <= 1e-9 * self.dt
    }
}

/// Which points a run records.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum OutputMode {
    /// `"grid"`: the points t_k = k dt, whatever steps the method took (an
    /// adaptive method's states there come from its dense output). Default.
    #[default]
    Grid,
    /// `"steps"`: every accepted step (and breakpoint), with a column `h`, s,
    /// the step that ended there.
    Steps,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_grid_may_start_where_a_recorded_drive_starts() {
        let g = TimeGrid::new(0.005, 100).starting_at(5.34);
        assert_eq!((g.time(0), g.time(1), g.time(100)), (5.34, 5.345, 5.84));
        assert_eq!(g.end(), 5.84);
        assert!(g.near_point(5.355) && !g.near_point(5.3575));
    }

    #[test]
    fn grid_times_are_decimals_where_dt_is_one() {
        let g = TimeGrid::new(0.001, 3000);
        assert_eq!(g.time(102), 0.102);
        assert_ne!(102.0 * 0.001, 0.102, "k dt is not the decimal");
        assert_eq!(g.time(3000), 3.0);
        let g = TimeGrid::new(0.0025, 400);
        assert_eq!(g.time(41), 0.1025);
        assert_eq!(format!("{}", TimeGrid::new(1e-4, 100_000).time(12_345)), "1.2345");
        // A dt that is no short decimal keeps k dt.
        let dt = std::f64::consts::PI / 1000.0;
        assert_eq!(TimeGrid::new(dt, 10).time(7), 7.0 * dt);
    }
}
