//! `steer_mode = "lanekeeping"`: lookahead lanekeeping with a steady-state
//! feedforward (Kapania and Gerdes, 2015, "Design of a feedback-feedforward
//! steering controller for accurate path tracking and stability at the
//! limits of handling", Vehicle System Dynamics 53(12)).
//!
//! ```text
//! delta    = delta_FFW + delta_FB                            (rad, both front wheels)
//! delta_FB = -k_LK e_LA,  e_LA = e + x_LA sin(dpsi + beta_FFW)   (m)
//! ```
//!
//! with the path coordinates e (m, positive left of the path) and dpsi
//! (rad). The feedforward is the steady-state steer and sideslip for the
//! path's curvature K at the current speed Ux: each axle carries its share of
//! m Ux^2 K (Fyf = m Ux^2 K b/L, Fyr = m Ux^2 K a/L), the slip angles that give
//! those forces come from the tire model, and delta_FFW = L K + alpha_r -
//! alpha_f, beta_FFW = alpha_r + b K. `feedforward`:
//! - `"fiala"` (default): the slip angles from inverting the run's own tire
//!   model at the static loads (so it works for any tire; "fiala" after the
//!   paper's tire);
//! - `"linear"`: from the linear tire, alpha = -Fy/Ca per axle, which is
//!   delta_FFW = (L + K_ug Ux^2/g) K;
//! - `"kinematic"`: delta_FFW = L K, beta_FFW = b K;
//! - `"none"`: both 0.
//!
//! Optional limits: |delta| <= `delta_max`; with `delta_rate_max` the
//! wheels follow the command through a rate-limited servo,
//! d(delta)/dt = clamp((delta_cmd - delta)/0.02 s, +-delta_rate_max), its
//! angle a state `delta_servo`.

use super::front_wheels;
use crate::control::{ControlInput, Law, Own};
use crate::params::{ParamError, positive};
use crate::part::{Capability, Need, Part};
use crate::quantity::Quantity;
use crate::tire::Tire;
use crate::wheel::{PerWheel, Wheel};
use std::sync::{Arc, OnceLock};

use crate::key::Fallback::{None as Absent, Value};
use crate::key::Key;
use crate::key::Kind::*;

const WITH: &[(&str, &str)] = &[("steer_mode", "lanekeeping")];

/// `steer_mode = "lanekeeping"`'s keys.
#[rustfmt::skip]
pub const KEYS: [Key; 5] = [
    Key::new("driver", "k_LK", Number, "rad/m", Value("0.0538"), "finite and > 0", "lookahead gain: steer per metre of projected error").with(WITH),
    Key::new("driver", "x_LA", Number, "m", Value("14.2"), "finite, >= 0", "lookahead distance").with(WITH),
    Key::new("driver", "feedforward", Choice(&["none", "kinematic", "linear", "fiala"]), "", Value("\"fiala\""), "", "the steer for the path's curvature").with(WITH),
    Key::new("driver", "delta_max", Angle, "rad", Absent, "finite and > 0", "largest road-wheel steer (absent: no bound)").with(WITH),
    Key::new("driver", "delta_rate_max", Angle, "rad/s", Absent, "finite and > 0", "largest steer rate (absent: no bound)").with(WITH),
];

/// Time constant of the rate-limited steering servo, s.
pub const SERVO_TIME_CONSTANT: f64 = 0.02;

/// The steady-state feedforward of [`Lanekeeping`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Feedforward {
    /// `"none"`: no feedforward.
    None,
    /// `"kinematic"`: delta = L K, beta = b K.
    Kinematic,
    /// `"linear"`: slip angles alpha = -Fy / Ca from each axle's cornering
    /// stiffness, the run's tire's at the static loads.
    Linear,
    /// `"fiala"`: slip angles from the run's own tire model.
    Fiala,
}

impl Feedforward {
    /// Accepted names for `driver.feedforward`.
    pub const CHOICES: [(&'static str, Feedforward); 4] = [
        ("none", Feedforward::None),
        ("kinematic", Feedforward::Kinematic),
        ("linear", Feedforward::Linear),
        ("fiala", Feedforward::Fiala),
    ];

    /// The canonical name.
    pub fn name(self) -> &'static str {
        Feedforward::CHOICES.iter().find(|(_, f)| *f == self).map_or("", |(n, _)| n)
    }
}

/// One axle's tire curve inverted on its rising branch: |alpha| (rad) at
/// uniformly spaced |Fy| (N, one wheel) from 0 to the peak, at the axle's
/// static load; looked up in O(1).
#[derive(Clone, Debug, PartialEq)]
struct InverseCurve {
    /// Force step, N.
    df: f64,
    /// |alpha| at i df, rad.
    alpha: Vec<f64>,
}

impl InverseCurve {
    /// Points of the uniform force table.
    const POINTS: usize = 1024;

    /// `wheel`'s curve at load `fz` (N): sampled every 0.25 mrad up to its
    /// peak (or 0.6 rad), then resampled at uniform force.
    fn new(tire: &dyn Tire, wheel: Wheel, fz: f64) -> Self {
        let (mut force, mut alpha) = (vec![0.0], vec![0.0]);
        for i in 1..=2400 {
            let a = i as f64 * 2.5e-4;
            let f = -tire.forces(wheel, a, 0.0, fz).1;
            if f.is_nan() || f <= force[force.len() - 1] {
                break;
            }
            force.push(f);
            alpha.push(a);
        }
        let peak = force[force.len() - 1];
        let df = peak / (Self::POINTS - 1) as f64;
        let mut j = 0;
        let uniform = (0..Self::POINTS)
            .map(|k| {
                let f = (k as f64 * df).min(peak);
                while j + 2 < force.len() && force[j + 1] < f {
                    j += 1;
                }
                let (f0, f1) = (force[j], force[(j + 1).min(force.len() - 1)]);
                let w = if f1 > f0 { ((f - f0) / (f1 - f0)).clamp(0.0, 1.0) } else { 0.0 };
                alpha[j] + w * (alpha[(j + 1).min(alpha.len() - 1)] - alpha[j])
            })
            .collect();
        InverseCurve { df, alpha: uniform }
    }

    /// The slip angle (rad) that gives the lateral force `fy` (N; the sign
    /// convention Fy = -Ca alpha), at most the peak's.
    #[inline]
    fn alpha_for(&self, fy: f64) -> f64 {
        if self.df.is_nan() || self.df <= 0.0 {
            return 0.0;
        }
        let x = fy.abs() / self.df;
        let i = (x as usize).min(Self::POINTS - 2);
        let u = (x - i as f64).min(1.0);
        let a = self.alpha[i] + u * (self.alpha[i + 1] - self.alpha[i]);
        -a * fy.signum()
    }
}

/// Lookahead lanekeeping with feedforward (see the module).
#[derive(Debug)]
pub struct Lanekeeping {
    /// `k_LK`: lookahead gain, rad/m. Default 0.0538.
    pub k_lk: f64,
    /// `x_LA`: lookahead distance, m. Default 14.2.
    pub x_la: f64,
    /// `feedforward`. Default `Fiala`.
    pub feedforward: Feedforward,
    /// `delta_max`: steer angle limit, rad. Default none.
    pub delta_max: Option<f64>,
    /// `delta_rate_max`: steer rate limit, rad/s. Default none.
    pub delta_rate_max: Option<f64>,
    /// The tire curves inverted, made at the first evaluation.
    inverse: OnceLock<[InverseCurve; 2]>,
    /// Each axle's cornering stiffness at the static loads (N/rad), asked
    /// of the tire at the first evaluation.
    stiffness: OnceLock<[f64; 2]>,
}

/// Every column lanekeeping may record (with a rate limit, the servo's
/// state too): its catalogue line.
pub fn columns() -> Vec<Quantity> {
    let widest =
        Lanekeeping::new(Lanekeeping::K_LK, Lanekeeping::X_LA, Feedforward::Fiala).with_limits(None, Some(1.0));
    crate::part::own_columns(&widest)
}

impl Lanekeeping {
    /// Default lookahead gain, rad/m.
    pub const K_LK: f64 = 0.0538;
    /// Default lookahead distance, m.
    pub const X_LA: f64 = 14.2;

    /// The law with gain `k_lk` (rad/m), lookahead `x_la` (m) and
    /// `feedforward`, without limits.
    pub fn new(k_lk: f64, x_la: f64, feedforward: Feedforward) -> Self {
        Lanekeeping {
            k_lk,
            x_la,
            feedforward,
            delta_max: None,
            delta_rate_max: None,
            inverse: OnceLock::new(),
            stiffness: OnceLock::new(),
        }
    }

    /// The same law with the steer limits `delta_max` (rad) and
    /// `delta_rate_max` (rad/s).
    pub fn with_limits(mut self, delta_max: Option<f64>, delta_rate_max: Option<f64>) -> Self {
        self.delta_max = delta_max;
        self.delta_rate_max = delta_rate_max;
        self
    }

    /// (delta_FFW, beta_FFW), rad, at speed `ux` (m/s) and curvature `kappa`
    /// (1/m).
    pub fn feedforward(&self, input: &ControlInput<'_>, ux: f64, kappa: f64) -> (f64, f64) {
        let v = input.vehicle;
        let (l, a, b) = (v.l, v.a, v.b);
        let fy_total = v.m * ux * ux * kappa; // N
        let (fyf, fyr) = (fy_total * b / l, fy_total * a / l);
        let (alpha_f, alpha_r) = match self.feedforward {
            Feedforward::None => return (0.0, 0.0),
            Feedforward::Kinematic => (0.0, 0.0),
            Feedforward::Linear => {
                // Each axle's cornering stiffness, the tire's own at the
                // static loads (a Magic Formula's Kya, not vehicle.Ca).
                let [caf, car] = *self.stiffness.get_or_init(|| {
                    let g = input.simulation.g;
                    let (fzf, fzr) = (v.m * g * b / (2.0 * l), v.m * g * a / (2.0 * l));
                    let ca = |w: Wheel, fz: f64| input.tire.cornering_stiffness(w, fz);
                    [ca(Wheel::Lf, fzf) + ca(Wheel::Rf, fzf), ca(Wheel::Lr, fzr) + ca(Wheel::Rr, fzr)]
                });
                (-fyf / caf, -fyr / car)
            }
            Feedforward::Fiala => {
                let inv = self.inverse.get_or_init(|| {
                    let g = input.simulation.g;
                    let (fzf, fzr) = (v.m * g * b / (2.0 * l), v.m * g * a / (2.0 * l));
                    [InverseCurve::new(input.tire, Wheel::Lf, fzf), InverseCurve::new(input.tire, Wheel::Lr, fzr)]
                });
                (inv[0].alpha_for(fyf / 2.0), inv[1].alpha_for(fyr / 2.0))
            }
        };
        (l * kappa + alpha_r - alpha_f, alpha_r + b * kappa)
    }
}

impl Part for Lanekeeping {
    fn name(&self) -> &str {
        "lanekeeping"
    }

    fn states(&self) -> Vec<Quantity> {
        match self.delta_rate_max {
            Some(_) => vec![Quantity::new("delta_servo", "rad", "steer angle of the rate-limited servo")],
            None => Vec::new(),
        }
    }

    fn signals(&self) -> Vec<Quantity> {
        vec![
            Quantity::new("delta_FFW", "rad", "lanekeeping feedforward steer"),
            Quantity::new("delta_FB", "rad", "lanekeeping feedback steer, -k_LK e_LA"),
            Quantity::new("e_LA", "m", "lookahead error, e + x_LA sin(dpsi + beta_FFW)"),
        ]
    }

    fn validate(&self) -> Result<(), ParamError> {
        if !(self.k_lk.is_finite() && self.k_lk >= 0.0) {
            return Err(ParamError::OutOfRange {
                key: "driver.k_LK".into(),
                value: self.k_lk,
                requirement: "finite and >= 0 (rad/m)",
            });
        }
        if !(self.x_la.is_finite() && self.x_la >= 0.0) {
            return Err(ParamError::OutOfRange {
                key: "driver.x_LA".into(),
                value: self.x_la,
                requirement: "finite and >= 0 (m)",
            });
        }
        if let Some(d) = self.delta_max {
            positive("driver.delta_max", d, "finite and > 0 (rad)")?;
        }
        if let Some(r) = self.delta_rate_max {
            positive("driver.delta_rate_max", r, "finite and > 0 (rad/s)")?;
        }
        Ok(())
    }

    fn needs(&self) -> Vec<Need> {
        vec![Need::Give(Capability::Path, "the path to follow (shape or file)")]
    }
}

impl Law for Lanekeeping {
    fn output(&self, input: &ControlInput<'_>, own: Own<'_>) -> PerWheel<f64> {
        let Some(p) = input.path else { return front_wheels(0.0) };
        let (delta_ffw, beta_ffw) = self.feedforward(input, input.state.ux, p.kappa);
        let e_la = p.e + self.x_la * (p.dpsi + beta_ffw).sin();
        let delta_fb = -self.k_lk * e_la;
        let mut delta = delta_ffw + delta_fb;
        if let Some(max) = self.delta_max {
            delta = delta.clamp(-max, max);
        }
        own.signals[0] = delta_ffw;
        own.signals[1] = delta_fb;
        own.signals[2] = e_la;
        if let Some(rate) = self.delta_rate_max {
            let servo = own.x[0];
            own.dxdt[0] = ((delta - servo) / SERVO_TIME_CONSTANT).clamp(-rate, rate);
            delta = servo;
        }
        front_wheels(delta)
    }

    fn mirrored(&self) -> Option<Arc<dyn Law>> {
        let same = Lanekeeping::new(self.k_lk, self.x_la, self.feedforward);
        Some(Arc::new(same.with_limits(self.delta_max, self.delta_rate_max)))
    }
}
