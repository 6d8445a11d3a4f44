//! The quasi-steady lap simulation: the fastest speed profile v(s) a point
//! mass with a g-g-v limit, drag and a drive limit can drive along a line of
//! curvature K(s), by forward and backward passes (the method of
//! Brayshaw and Harrison's quasi-steady-state lap simulation, and of
//! `calc_vel_profile` in TUM's trajectory planning helpers).
//!
//! At speed v on curvature K the lateral acceleration is ay = v^2 |K|. The
//! tires leave for the longitudinal direction
//!
//! ```text
//! ax_tire(v, K) = ax_max(v) (1 - (ay / ay_max(v))^e)^(1/e)
//! ```
//!
//! with e the combination exponent (`gg_exponent`: 1 a diamond, 2 an
//! ellipse). The limits ax_max(v), ay_max(v) are a g-g-v table, or mu (g +
//! D v^2 / m) for friction mu with downforce D v^2 (D = 0.5 rho ClA, kg/m).
//! Drag F = c v^2 (c = 0.5 rho CdA, kg/m) and rolling resistance (a
//! constant deceleration) slow the car; the drive is
//! limited to a_drive(v) (a table, or a constant) and to P_max / (m v); the
//! braking to b_max (m/s^2, positive).
//!
//! 1. Each sample's steady speed: the largest v <= v_max with v^2 |K| <=
//!    ay_max(v), by bisection.
//! 2. Forward: v_i+1 <- min(v_i+1, sqrt(v_i^2 + 2 a ds_i)) with
//!    a = min(ax_tire, a_drive(v_m), P_max / (m v_m)) - c v_m^2 / m: the
//!    tires' share at the segment's start (v_i, K_i) and again at its end
//!    with the speed that gives, the smaller (the tires must hold at both
//!    ends); the drive and drag at the mean speed v_m = (v_i + v_i+1) / 2,
//!    iterated (so the energy balance is second order in ds: evaluated at
//!    the start, as the optimiser's helpers do, it is first order).
//! 3. Backward: v_i <- min(v_i, sqrt(v_i+1^2 + 2 b ds_i)) with
//!    b = min(ax_tire, b_max) + c v_m^2 / m, likewise.
//!
//! A closed line makes each pass twice around, so the profile joins up at
//! the start. Over each segment the acceleration is constant, so
//! dt_i = 2 ds_i / (v_i + v_i+1) and ax_i = (v_i+1^2 - v_i^2) / (2 ds_i).

use vdsim::Table1D;

/// The g-g-v limit of the tires: the largest longitudinal and lateral
/// accelerations (m/s^2) at each speed.
#[derive(Clone, Debug, PartialEq)]
pub enum Grip {
    /// Friction mu on gravity g (m/s^2) with downforce D v^2 (D in kg/m) on
    /// mass m (kg): ax_max = ay_max = mu (g + D v^2 / m).
    Friction {
        /// Friction coefficient.
        mu: f64,
        /// Gravity, m/s^2.
        g: f64,
        /// Downforce coefficient D, kg/m (0.5 rho ClA).
        downforce: f64,
    },
    /// A g-g-v table (the optimiser's `ggv.csv`): v (m/s), ax_max, ay_max
    /// (m/s^2), linear between rows, held beyond its ends.
    Table {
        /// ax_max(v), m/s^2.
        ax: Table1D,
        /// ay_max(v), m/s^2.
        ay: Table1D,
    },
}

/// The car of a lap simulation.
#[derive(Clone, Debug, PartialEq)]
pub struct LapCar {
    /// Mass, kg.
    pub mass: f64,
    /// The tires' limits.
    pub grip: Grip,
    /// Combination exponent e of the g-g limit: 1 a diamond, 2 an ellipse.
    pub exponent: f64,
    /// Drag coefficient c, kg/m: F = c v^2.
    pub drag: f64,
    /// Resistance besides drag (rolling), m/s^2 of deceleration.
    pub resistance: f64,
    /// Largest drive acceleration a_drive(v) (m/s^2) without drag (the
    /// optimiser's `ax_max_machines.csv`); a one-row table for a constant.
    pub drive: Table1D,
    /// Largest drive power, W (None: no power limit).
    pub power: Option<f64>,
    /// Largest braking, m/s^2 (positive), besides the tires' limit.
    pub brake: f64,
    /// Top speed, m/s.
    pub v_max: f64,
}

impl LapCar {
    /// The tires' (ax_max, ay_max) at speed `v` (m/s), m/s^2.
    pub fn limits(&self, v: f64) -> (f64, f64) {
        match &self.grip {
            Grip::Friction { mu, g, downforce } => {
                let a = mu * (g + downforce * v * v / self.mass);
                (a, a)
            }
            Grip::Table { ax, ay } => (ax.at(v), ay.at(v)),
        }
    }

    /// The longitudinal acceleration the tires leave at speed `v` (m/s) on
    /// curvature `kappa` (1/m): ax_max (1 - (v^2 |K| / ay_max)^e)^(1/e), m/s^2.
    pub fn tire_ax(&self, v: f64, kappa: f64) -> f64 {
        let (ax_max, ay_max) = self.limits(v);
        let used = (v * v * kappa.abs() / ay_max).min(1.0);
        ax_max * (1.0 - used.powf(self.exponent)).max(0.0).powf(1.0 / self.exponent)
    }

    /// The drive's own limit at speed `v` (m/s): min(a_drive(v), P_max /
    /// (m v)), m/s^2, drag aside.
    pub fn drive_ax(&self, v: f64) -> f64 {
        let a = self.drive.at(v);
        self.power.map_or(a, |p| a.min(p / (self.mass * v.max(1e-6))))
    }

    /// The deceleration drag and the other resistance give at speed `v`
    /// (m/s): c v^2 / m + resistance, m/s^2.
    pub fn drag_ax(&self, v: f64) -> f64 {
        self.drag * v * v / self.mass + self.resistance
    }

    /// The speed at the end of a segment `ds` m long driven at full drive
    /// from speed `v0` (m/s) at its start, its curvature `k0` at the start
    /// and `k1` at the end (1/m), under constant acceleration a: the tires'
    /// share at the start, and again at the end with the speed that gives
    /// (the smaller: the tires must hold at both ends); the drive and drag at
    /// the segment's mean speed, iterated (second order in ds), m/s.
    pub fn accelerate(&self, v0: f64, k0: f64, k1: f64, ds: f64) -> f64 {
        let reach = |a: f64| (v0 * v0 + 2.0 * a * ds).max(0.0).sqrt();
        let net = |tire: f64, v1: f64| {
            let mean = 0.5 * (v0 + v1);
            tire.min(self.drive_ax(mean)) - self.drag_ax(mean)
        };
        let tire0 = self.tire_ax(v0, k0);
        let mut v1 = reach(net(tire0, v0));
        for _ in 0..4 {
            v1 = reach(net(tire0, v1));
        }
        v1.min(reach(net(tire0.min(self.tire_ax(v1, k1)), v1)))
    }

    /// The speed at the start of a segment `ds` m long whose end, at
    /// curvature `k1`, is reached at `v1` (m/s) by full braking from its
    /// start at curvature `k0`: the braking min(ax_tire, b_max) + c v^2 / m,
    /// the tires' share at both ends as in [`LapCar::accelerate`], drag at
    /// the mean speed, m/s.
    pub fn brake_into(&self, v1: f64, k1: f64, k0: f64, ds: f64) -> f64 {
        let back = |b: f64| (v1 * v1 + 2.0 * b * ds).max(0.0).sqrt();
        let net = |tire: f64, v0: f64| tire.min(self.brake) + self.drag_ax(0.5 * (v0 + v1));
        let tire1 = self.tire_ax(v1, k1);
        let mut v0 = back(net(tire1, v1));
        for _ in 0..4 {
            v0 = back(net(tire1, v0));
        }
        v0.min(back(net(tire1.min(self.tire_ax(v0, k0)), v0)))
    }

    /// The steady speed on curvature `kappa` (1/m): the largest v <= v_max
    /// with v^2 |K| <= ay_max(v), m/s (bisection to 1e-9 relative).
    pub fn cornering_speed(&self, kappa: f64) -> f64 {
        let fits = |v: f64| v * v * kappa.abs() <= self.limits(v).1;
        if fits(self.v_max) {
            return self.v_max;
        }
        let (mut lo, mut hi) = (0.0, self.v_max);
        while hi - lo > 1e-9 * self.v_max {
            let mid = 0.5 * (lo + hi);
            if fits(mid) { lo = mid } else { hi = mid }
        }
        lo
    }
}

/// A lap's speed profile: at each sample s (m) the speed v (m/s), the
/// accelerations ax (along the line) and ay (v^2 K) in m/s^2, and the time t
/// (s) since the first sample.
#[derive(Clone, Debug, PartialEq)]
pub struct LapProfile {
    /// Arc length, m.
    pub s: Vec<f64>,
    /// Speed, m/s.
    pub v: Vec<f64>,
    /// Longitudinal acceleration over the segment that starts here, m/s^2.
    pub ax: Vec<f64>,
    /// Lateral acceleration v^2 K, m/s^2.
    pub ay: Vec<f64>,
    /// Time, s.
    pub t: Vec<f64>,
    /// The lap's time (to the end of an open line, or once around a closed
    /// one), s.
    pub lap_time: f64,
}

/// The speed profile along a line sampled at arc lengths `s` (m,
/// increasing from 0) with curvature `kappa` (1/m); `length` is the line's
/// length (m): a closed line's last segment runs from the last sample to s =
/// `length`, the first sample again. An open line starts at `v_start`
/// (m/s; None: its steady speed).
pub fn lap_profile(
    car: &LapCar,
    s: &[f64],
    kappa: &[f64],
    length: f64,
    closed: bool,
    v_start: Option<f64>,
) -> LapProfile {
    let n = s.len();
    let segments = if closed { n } else { n - 1 };
    let next = |i: usize| (i + 1) % n;
    let ds: Vec<f64> =
        (0..segments).map(|i| if i + 1 < n { s[i + 1] - s[i] } else { length - s[i] }.max(1e-9)).collect();
    let mut v: Vec<f64> = kappa.iter().map(|&k| car.cornering_speed(k)).collect();
    if let (false, Some(v0)) = (closed, v_start) {
        v[0] = v[0].min(v0.max(0.0));
    }
    let laps = if closed { 2 } else { 1 };
    for step in 0..laps * segments {
        let i = step % segments;
        let j = next(i);
        v[j] = v[j].min(car.accelerate(v[i], kappa[i], kappa[j], ds[i]));
    }
    for step in 0..laps * segments {
        let i = segments - 1 - step % segments;
        let j = next(i);
        v[i] = v[i].min(car.brake_into(v[j], kappa[j], kappa[i], ds[i]));
    }
    let mut t = vec![0.0; n];
    let (mut ax, mut ay) = (vec![0.0; n], vec![0.0; n]);
    let mut time = 0.0;
    for i in 0..n {
        ay[i] = v[i] * v[i] * kappa[i];
        if i < segments {
            let j = next(i);
            ax[i] = (v[j] * v[j] - v[i] * v[i]) / (2.0 * ds[i]);
            t[i] = time;
            time += 2.0 * ds[i] / (v[i] + v[j]).max(1e-9);
        } else {
            ax[i] = ax[i - 1];
            t[i] = time;
        }
    }
    LapProfile { s: s.to_vec(), v, ax, ay, t, lap_time: time }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn car(exponent: f64) -> LapCar {
        LapCar {
            mass: 1000.0,
            grip: Grip::Friction { mu: 1.0, g: 9.81, downforce: 0.0 },
            exponent,
            drag: 0.0,
            resistance: 0.0,
            drive: Table1D::constant(100.0),
            power: None,
            brake: 100.0,
            v_max: 200.0,
        }
    }

    #[test]
    fn a_circle_laps_at_its_cornering_speed() {
        // Constant curvature: v = sqrt(mu g R) all the way, t = 2 pi R / v.
        let r = 80.0;
        let n = 500;
        let length = std::f64::consts::TAU * r;
        let s: Vec<f64> = (0..n).map(|i| i as f64 * length / n as f64).collect();
        let lap = lap_profile(&car(2.0), &s, &vec![1.0 / r; n], length, true, None);
        let want = length / (9.81 * r).sqrt();
        assert!((lap.lap_time - want).abs() < 1e-6 * want, "{} against {want}", lap.lap_time);
    }

    #[test]
    fn downforce_raises_the_cornering_speed_to_its_closed_form() {
        // v^2 K = mu (g + D v^2 / m): v^2 = mu g / (K - mu D / m).
        let (r, d) = (50.0, 3.0);
        let c = LapCar { grip: Grip::Friction { mu: 1.0, g: 9.81, downforce: d }, ..car(2.0) };
        let want = (9.81 / (1.0 / r - d / c.mass)).sqrt();
        assert!((c.cornering_speed(1.0 / r) - want).abs() < 1e-6 * want, "{}", c.cornering_speed(1.0 / r));
        assert!(want > 1.05 * (9.81 * r).sqrt());
    }

    fn power_only(p: f64) -> LapCar {
        LapCar {
            drive: Table1D::constant(1e9),
            power: Some(p),
            grip: Grip::Friction { mu: 1e6, g: 9.81, downforce: 0.0 },
            ..car(2.0)
        }
    }

    #[test]
    fn a_straight_under_power_alone_has_its_integral() {
        // m v dv/ds = P / v: v^3 = v0^3 + 3 P s / m and dt = (m v / P) dv,
        // so t(l) = m (v(l)^2 - v0^2) / 2P; from rest v(s) = (3 P s / m)^(1/3)
        // and t(l) = (3/2) (m / 3P)^(1/3) l^(2/3).
        let (c, l) = (power_only(100e3), 1000.0);
        let straight = |n: usize, v0: f64| {
            let s: Vec<f64> = (0..n).map(|i| i as f64 * l / (n - 1) as f64).collect();
            lap_profile(&c, &s, &vec![0.0; n], l, false, Some(v0)).lap_time
        };
        // From 10 m/s, samples 1 m apart: second order in ds.
        let v_end = (1000.0 + 3.0 * 100e3 * l / c.mass).cbrt();
        let want = c.mass * (v_end * v_end - 100.0) / (2.0 * 100e3);
        let got = straight(1001, 10.0);
        assert!((got - want).abs() < 1e-5 * want, "{got} against {want}");
        // From rest v ~ s^(1/3) is singular at the start: the error falls as
        // ds^(2/3), 0.4% at 0.5 m, under 0.05% at 5 mm.
        let want = 1.5 * (c.mass / (3.0 * 100e3)).cbrt() * l.powf(2.0 / 3.0);
        let got = straight(200_001, 0.0);
        assert!((got - want).abs() < 5e-4 * want, "{got} against {want}");
    }

    #[test]
    fn the_combined_acceleration_stays_inside_the_limit() {
        // A wavy line: every sample's (ax, ay) inside the diamond and the ellipse.
        for e in [1.0, 1.5, 2.0] {
            let n = 4000;
            let length = 4000.0;
            let s: Vec<f64> = (0..n).map(|i| i as f64 * length / n as f64).collect();
            let kappa: Vec<f64> = s.iter().map(|x| 0.02 * (x / 150.0).sin().powi(3)).collect();
            let lap = lap_profile(&car(e), &s, &kappa, length, true, None);
            for i in 0..n {
                let j = (i + 1) % n;
                for k in [i, j] {
                    let (ax, ay) = (lap.ax[i].abs() / 9.81, (lap.v[k].powi(2) * kappa[k]).abs() / 9.81);
                    assert!(ax.powf(e) + ay.powf(e) <= 1.0 + 1e-6, "e = {e}, sample {k}: ax {ax} g, ay {ay} g");
                }
            }
        }
    }
}
