//! The friction-limited speed profile of a path (`speed = "profile"`): the
//! lap simulation of [`crate::lap`] on the path's curvature, sampled every
//! 0.5 m.
//!
//! With mu = mu_profile mu_peak (mu_profile default 0.9, the share of the peak
//! friction the profile may use), the tires' limit is the friction ellipse
//! of radius mu (g + D v^2 / m), D the vehicle's downforce (`gg_exponent`
//! 2; 1 a diamond), or a g-g-v table (`ggv`);
//! the drive is limited to `ax_max` (or a table against speed,
//! `drive_limit`) and to `P_max` / (m v), the braking to -`ax_min`; the
//! vehicle's drag and rolling resistance slow the car. Forward and backward
//! passes then give the fastest profile inside those limits: the car brakes
//! into corners while it turns in (trail braking). A closed path makes each
//! pass twice around, so the profile joins up at the start; an open path
//! starts at its steady-state speed at s = 0.

use crate::lap::{Grip, LapCar, lap_profile};
use vdsim::path::Path;
use vdsim::{Table1D, Vehicle};

/// The limits of a speed profile.
#[derive(Clone, Debug, PartialEq)]
pub struct ProfileLimits {
    /// `mu_profile`: share of mu_peak the profile uses, 0..1. Default 0.9.
    pub mu_profile: f64,
    /// `v_max`: top speed, m/s. Default 50.
    pub v_max: f64,
    /// `ax_max`: largest forward acceleration, m/s^2. Default 3.
    pub ax_max: f64,
    /// `ax_min`: largest braking, m/s^2 (negative). Default -8.
    pub ax_min: f64,
    /// `gg_exponent`: the g-g limit's combination exponent, 1 (a diamond)
    /// to 2 (an ellipse). Default 2.
    pub gg_exponent: f64,
    /// `ggv`: a g-g-v table (v in m/s; ax_max, ay_max in m/s^2) in place of
    /// mu_profile mu_peak g. Default none.
    pub ggv: Option<(Table1D, Table1D)>,
    /// `drive_limit`: the drive's largest acceleration against speed (v in
    /// m/s, m/s^2) in place of ax_max. Default none.
    pub drive_limit: Option<Table1D>,
    /// `P_max`: the drive's largest power, W. Default none.
    pub power: Option<f64>,
}

impl Default for ProfileLimits {
    fn default() -> Self {
        ProfileLimits {
            mu_profile: 0.9,
            v_max: 50.0,
            ax_max: 3.0,
            ax_min: -8.0,
            gg_exponent: 2.0,
            ggv: None,
            drive_limit: None,
            power: None,
        }
    }
}

impl ProfileLimits {
    /// The lap simulation's car: `vehicle`'s mass, drag (kg/m), downforce
    /// (kg/m; with a g-g-v table, the table's own) and rolling resistance
    /// (rolling g, m/s^2), the tires' peak friction `mu_peak` on gravity `g`
    /// (m/s^2), within these limits.
    pub fn lap_car(&self, vehicle: &Vehicle, mu_peak: f64, g: f64) -> LapCar {
        let grip = match &self.ggv {
            Some((ax, ay)) => Grip::Table { ax: ax.clone(), ay: ay.clone() },
            None => Grip::Friction { mu: self.mu_profile * mu_peak, g, downforce: vehicle.downforce },
        };
        LapCar {
            mass: vehicle.m,
            grip,
            exponent: self.gg_exponent,
            drag: vehicle.drag,
            resistance: vehicle.rolling * g,
            drive: self.drive_limit.clone().unwrap_or_else(|| Table1D::constant(self.ax_max)),
            power: self.power,
            brake: -self.ax_min,
            v_max: self.v_max,
        }
    }
}

/// Sample spacing of the profile, m.
pub const PROFILE_SPACING: f64 = 0.5;

/// The profile Ux(s) (m/s against m) `car` drives along `path`.
pub fn speed_profile(path: &Path, car: &LapCar) -> Table1D {
    let n = ((path.length() / PROFILE_SPACING).ceil() as usize).max(2) + 1;
    let ds = path.length() / (n - 1) as f64;
    let s: Vec<f64> = (0..n).map(|i| i as f64 * ds).collect();
    let kappa: Vec<f64> = s.iter().map(|&x| path.at(x).kappa).collect();
    // A closed path's last sample is its first again: the lap runs over the
    // n - 1 distinct samples and the last takes the first's speed.
    let (v, samples) = if path.is_closed() {
        let lap = lap_profile(car, &s[..n - 1], &kappa[..n - 1], path.length(), true, None);
        let mut v = lap.v;
        v.push(v[0]);
        (v, s)
    } else {
        (lap_profile(car, &s, &kappa, path.length(), false, None).v, s)
    };
    Table1D::new(samples, v).expect("increasing s, finite speeds")
}
