//! `simulation.body = "roll_static"`: the sprung body's quasi-static roll,
//! the course's version (ME227 Hw7, `normalLoad.m`), and each axle's
//! lateral load transfer from it. Used by the `loads` block in place of the
//! rigid split by `vehicle.roll_share_front`.
//!
//! The sprung mass m_s (its CG above the car's, at height h_s) rolls about
//! the roll axis through the front and rear roll centres (heights h_f, h_r).
//! Under the sprung CG the axis is at h_ra = h_f + (h_r - h_f) a / L, so
//! the roll arm is h' = h_s - h_ra. The roll moment m_s ay h' and gravity's
//! m_s g h' sin(phi) (small angles: phi) balance the axles' roll stiffness:
//!
//! ```text
//! phi = m_s ay h' / (K_phi_f + K_phi_r - m_s g h')
//! ```
//!
//! (Gillespie, *Fundamentals of Vehicle Dynamics*, sec. 8, "Suspension roll";
//! Milliken and Milliken, *Race Car Vehicle Dynamics*, ch. 18). Each axle
//! carries, over its track t, the moment of its springs, of the share of
//! the sprung mass's lateral force that acts at its roll centre, and of its
//! unsprung mass's lateral force at the wheel centre (height Re):
//!
//! ```text
//! dFz_f = (K_phi_f phi + m_s ay (b/L) h_f + m_uf ay Re) / t_f
//! dFz_r = (K_phi_r phi + m_s ay (a/L) h_r + m_ur ay Re) / t_r
//! ```
//!
//! with the unsprung mass m_u = m - m_s split as the static weight (m_uf =
//! m_u b/L, m_ur = m_u a/L) and h_s from m h = m_s h_s + m_u Re. Summed,
//! dFz_f t_f + dFz_r t_r = m ay h + m_s g h' phi: the rigid car's moment
//! plus that of the sprung CG moved sideways by the roll.

use crate::key::Fallback::None as Absent;
use crate::key::Key;
use crate::key::Kind::{Number, Pair};
use crate::params::{BodyModel, ParamError, Simulation, Vehicle};
use crate::quantity::Quantity;
use crate::state::BodyRoll;

/// The body's keys in `[vehicle]`.
#[rustfmt::skip]
pub const KEYS: [Key; 3] = [
    Key::new("vehicle", "K_phi", Pair, "N m/rad", Absent, "finite and > 0", "roll stiffness of each axle's suspension [front, rear]; needed by body = \"roll_static\""),
    Key::new("vehicle", "h_rc", Pair, "m", Absent, "finite and >= 0", "roll-centre height of each axle [front, rear]; needed by body = \"roll_static\""),
    Key::new("vehicle", "m_s", Number, "kg", Absent, "finite, > 0, <= m", "sprung mass (absent: m); the rest is unsprung, at the wheel centres (Re)"),
];

/// The columns the body records (`simulation.body = "roll_static"`).
pub fn columns() -> Vec<Quantity> {
    vec![
        Quantity::new("phi", "rad", "roll angle of the sprung body, positive right side down (outward in a left turn)"),
        Quantity::new("dFz_f", "N", "front axle's lateral load transfer: the right wheel's load above half the axle's"),
        Quantity::new("dFz_r", "N", "rear axle's lateral load transfer: the right wheel's load above half the axle's"),
    ]
}

/// The quantities of the roll model fixed by the vehicle: the sprung mass,
/// the roll arm h' (m), each axle's roll stiffness, roll-centre height,
/// unsprung mass and track, and the unsprung masses' height (Re).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RollGeometry {
    /// Sprung mass m_s, kg.
    pub m_s: f64,
    /// Roll arm h' = h_s - h_ra, m: the sprung CG above the roll axis.
    pub arm: f64,
    /// Roll stiffness `[front, rear]`, N m/rad.
    pub k_phi: [f64; 2],
    /// Roll-centre heights `[front, rear]`, m.
    pub h_rc: [f64; 2],
    /// Unsprung masses `[front, rear]`, kg.
    pub m_u: [f64; 2],
    /// Height of the unsprung masses (the wheel centres), m.
    pub h_u: f64,
    /// Tracks `[front, rear]`, m.
    pub track: [f64; 2],
    /// Static shares of the sprung weight `[b/L, a/L]`.
    pub share: [f64; 2],
}

impl RollGeometry {
    /// The geometry of `vehicle` (its roll keys, h, d, and Re if some mass
    /// is unsprung), gravity `g`; an error names a missing key, and refuses
    /// a body whose springs cannot hold it (K_phi_f + K_phi_r <= m_s g h').
    pub fn of(vehicle: &Vehicle, g: f64) -> Result<Self, ParamError> {
        let by = "simulation.body = \"roll_static\"";
        let missing = |key: &'static str, what: &'static str| ParamError::Missing { key, needed_by: by.into(), what };
        let k_phi = vehicle
            .roll
            .k_phi
            .ok_or_else(|| missing("vehicle.K_phi", "each axle's roll stiffness [front, rear], N m/rad"))?;
        let h_rc = vehicle
            .roll
            .h_rc
            .ok_or_else(|| missing("vehicle.h_rc", "each axle's roll-centre height [front, rear], m"))?;
        let h = vehicle.h.ok_or_else(|| missing("vehicle.h", "the CG height, m"))?;
        let track = vehicle.d.ok_or_else(|| missing("vehicle.d", "track widths [front, rear], m"))?;
        let m_s = vehicle.roll.m_s.unwrap_or(vehicle.m);
        let unsprung = vehicle.m - m_s;
        let h_u = if unsprung > 0.0 {
            vehicle.re.ok_or_else(|| {
                missing("vehicle.Re", "the wheel centres' height (the unsprung mass m - m_s is there), m")
            })?
        } else {
            0.0
        };
        let l = vehicle.a + vehicle.b;
        let share = [vehicle.b / l, vehicle.a / l];
        let h_s = (vehicle.m * h - unsprung * h_u) / m_s;
        let arm = h_s - (h_rc[0] + (h_rc[1] - h_rc[0]) * vehicle.a / l);
        let geometry = RollGeometry { m_s, arm, k_phi, h_rc, m_u: share.map(|s| unsprung * s), h_u, track, share };
        let margin = k_phi[0] + k_phi[1] - m_s * g * arm;
        if margin.is_nan() || margin <= 0.0 {
            return Err(ParamError::OutOfRange {
                key: "vehicle.K_phi".into(),
                value: k_phi[0] + k_phi[1],
                requirement: "front + rear above m_s g h' (the sprung weight times its height above the roll axis): softer, the body falls over",
            });
        }
        Ok(geometry)
    }

    /// The roll angle and each axle's transfer at lateral acceleration `ay`
    /// (m/s^2), gravity `g` (the module's equations).
    #[inline]
    pub fn at(&self, ay: f64, g: f64) -> BodyRoll {
        let phi = self.m_s * ay * self.arm / (self.k_phi[0] + self.k_phi[1] - self.m_s * g * self.arm);
        let axle = |i: usize| {
            (self.k_phi[i] * phi + self.m_s * ay * self.share[i] * self.h_rc[i] + self.m_u[i] * ay * self.h_u)
                / self.track[i]
        };
        BodyRoll { phi, transfer: [axle(0), axle(1)] }
    }
}

/// The body's roll at lateral acceleration `ay` (m/s^2) for a run of
/// `vehicle` in `simulation`: the roll model's ([`RollGeometry::at`]) with
/// `body = "roll_static"`; none (zeros) for a rigid body. A vehicle the
/// model refuses gives NaN (the simulator checks it before a run).
#[inline]
pub fn body_roll(simulation: &Simulation, vehicle: &Vehicle, ay: f64) -> BodyRoll {
    match simulation.body {
        BodyModel::Rigid => BodyRoll::default(),
        BodyModel::RollStatic => match RollGeometry::of(vehicle, simulation.g) {
            Ok(geometry) => geometry.at(ay, simulation.g),
            Err(_) => BodyRoll { phi: f64::NAN, transfer: [f64::NAN; 2] },
        },
    }
}
