//! `simulation.relaxation = true`: tire relaxation, the first-order lag
//! between a wheel's kinematic slips and the slips its tire sees.
//!
//! A tire's contact patch does not take up a new slip angle at once: its
//! carcass deflects and the deflection builds up over a rolling distance,
//! the relaxation length sigma. With the wheel's forward speed
//! Vx = Ux - y r (m/s; y the wheel's lateral position, m), each tire's slip
//! angle alpha_t (rad) and, with longitudinal states, slip ratio kappa_t
//! become states:
//!
//! ```text
//! d(alpha_t)/dt = (max(|Vx|, v_low) / sigma_alpha) (alpha - alpha_t)
//! d(kappa_t)/dt = (max(|Vx|, v_low) / sigma_kappa) (kappa - kappa_t)
//! ```
//!
//! where alpha and kappa are the kinematic slips of the `slips` block, and
//! the tire sees alpha_t and kappa_t. The lag's rate is a speed over a
//! length, never a length over a speed, so nothing divides by zero at
//! standstill.
//!
//! Low speed. Frozen at standstill, a lagged slip would keep the force it
//! had when the car stopped (a braked car's tire would go on pulling at
//! mu Fz for as long as it stands). So below `simulation.v_low` (m/s) the
//! tire sees w alpha_t + (1 - w) alpha with w = |Vx| / v_low: the kinematic
//! slip at rest (where the slips block's low-speed treatment makes it a
//! damper of the wheel's slip velocity, 0 at rest), the lagged one from
//! v_low up, continuous in between. The states keep their lag with the speed
//! held at v_low, relaxing towards the kinematic slips over sigma / v_low
//! seconds, so a car that starts again carries no stale deflection.
//!
//! The lengths are `vehicle.sigma_alpha` / `sigma_kappa` (m, per wheel)
//! where given, else the tire model's own ([`Tire::relaxation_lengths`]: a
//! `.tir` file's PTY1, PTY2 and PTX1..PTX3, which depend on the load). At
//! sigma -> 0 the lag vanishes and the run tends to the one without
//! relaxation; a step in the kinematic slip reaches the tire after about
//! sigma / Vx seconds (63% after exactly that).

use crate::control::Own;
use crate::params::{ParamError, Simulation, Vehicle};
use crate::part::Part;
use crate::quantity::Quantity;
use crate::state::{Slip, State};
use crate::tire::Tire;
use crate::wheel::{PerWheel, Wheel};

/// The relaxation lengths' sources and the wheels' positions, resolved once
/// when the simulator is built.
#[derive(Clone, Debug, PartialEq)]
pub struct Relaxation {
    /// `vehicle.sigma_alpha` (m per wheel), or None: the tire's own.
    sigma_alpha: Option<PerWheel<f64>>,
    /// `vehicle.sigma_kappa` (m per wheel), or None: the tire's own.
    sigma_kappa: Option<PerWheel<f64>>,
    /// Whether slip ratios lag too (runs with longitudinal states).
    longitudinal: bool,
    /// Each wheel's lateral position y from the CG, m (left positive).
    y: PerWheel<f64>,
    /// `simulation.v_low`, m/s.
    v_low: f64,
}

/// The rates of the lagged slips, d(alpha_t)/dt (rad/s) and d(kappa_t)/dt
/// (1/s) per wheel.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SlipRates {
    /// d(alpha_t)/dt per wheel, rad/s.
    pub alpha: PerWheel<f64>,
    /// d(kappa_t)/dt per wheel, 1/s (0 without longitudinal states).
    pub kappa: PerWheel<f64>,
}

impl Relaxation {
    /// The relaxation of a run of `vehicle` in `simulation` on `tire`, or
    /// None without `simulation.relaxation`. Fails if a wheel has neither a
    /// `vehicle.sigma_alpha` (nor, with longitudinal states, `sigma_kappa`)
    /// nor a length of its tire's own.
    pub fn new(vehicle: &Vehicle, simulation: &Simulation, tire: &dyn Tire) -> Result<Option<Self>, ParamError> {
        if !simulation.relaxation {
            return Ok(None);
        }
        // Whether the tire has its own lengths does not depend on the load;
        // ask at each wheel's share of the weight.
        let fz = vehicle.m * simulation.g / 4.0;
        let missing = |key: &'static str, what: &'static str| ParamError::Missing {
            key,
            needed_by: format!("simulation.relaxation = true with tmodel = \"{}\"", tire.name()),
            what,
        };
        for w in Wheel::ALL {
            let own = tire.relaxation_lengths(w, fz);
            if vehicle.sigma_alpha.is_none() && own.alpha.is_none() {
                return Err(missing(
                    "vehicle.sigma_alpha",
                    "each wheel's lateral relaxation length, m (or a .tir file with PTY1, PTY2 and UNLOADED_RADIUS)",
                ));
            }
            if simulation.longitudinal && vehicle.sigma_kappa.is_none() && own.kappa.is_none() {
                return Err(missing(
                    "vehicle.sigma_kappa",
                    "each wheel's longitudinal relaxation length, m (or a .tir file with PTX1 and UNLOADED_RADIUS)",
                ));
            }
        }
        Ok(Some(Relaxation {
            sigma_alpha: vehicle.sigma_alpha,
            sigma_kappa: vehicle.sigma_kappa,
            longitudinal: simulation.longitudinal,
            y: simulation.vmodel.wheel_positions(vehicle).map(|_, (_, y)| y),
            v_low: simulation.v_low,
        }))
    }

    /// `wheel`'s relaxation lengths (sigma_alpha, sigma_kappa) in m at load
    /// `fz` (N): the vehicle's where given, else `tire`'s own (sigma_kappa
    /// is 1 m, unused, without longitudinal states).
    #[inline]
    pub fn lengths(&self, tire: &dyn Tire, wheel: Wheel, fz: f64) -> (f64, f64) {
        match (self.sigma_alpha, self.sigma_kappa) {
            (Some(a), Some(k)) => (a[wheel], k[wheel]),
            (a, k) => {
                let own = tire.relaxation_lengths(wheel, fz);
                // `new` checked that every length needed exists.
                let alpha = a.map_or_else(|| own.alpha.unwrap_or(f64::NAN), |a| a[wheel]);
                let kappa =
                    k.map_or_else(|| own.kappa.unwrap_or(if self.longitudinal { f64::NAN } else { 1.0 }), |k| k[wheel]);
                (alpha, kappa)
            }
        }
    }

    /// The slips the tires see and the rates of the lagged slips `lagged`
    /// towards the kinematic slips `kinematic`, for the wheels' forward
    /// speeds in `state` and their loads `fz` (N):
    /// d(alpha_t)/dt = (max(|Vx|, v_low) / sigma_alpha) (alpha - alpha_t),
    /// likewise kappa_t; the tire sees w alpha_t + (1 - w) alpha with
    /// w = min(|Vx| / v_low, 1) (the lagged slips above v_low, the kinematic
    /// ones at rest).
    #[inline]
    pub fn relax(
        &self,
        tire: &dyn Tire,
        lagged: &Slip,
        kinematic: &Slip,
        state: &State,
        fz: &PerWheel<f64>,
    ) -> (Slip, SlipRates) {
        let mut rates = SlipRates::default();
        let mut seen = *kinematic;
        for w in Wheel::ALL {
            let vx = (state.ux - self.y[w] * state.r).abs();
            let speed = vx.max(self.v_low);
            // w = 1 from v_low up: exactly the lagged slips there.
            let blend = |lagged: f64, kinematic: f64| {
                if vx >= self.v_low { lagged } else { kinematic + vx / self.v_low * (lagged - kinematic) }
            };
            let (sigma_alpha, sigma_kappa) = self.lengths(tire, w, fz[w]);
            rates.alpha[w] = speed / sigma_alpha * (kinematic.alpha[w] - lagged.alpha[w]);
            seen.alpha[w] = blend(lagged.alpha[w], kinematic.alpha[w]);
            if self.longitudinal {
                rates.kappa[w] = speed / sigma_kappa * (kinematic.kappa[w] - lagged.kappa[w]);
                seen.kappa[w] = blend(lagged.kappa[w], kinematic.kappa[w]);
            }
        }
        (seen, rates)
    }
}

/// The output of the `relaxation` block: the slips the tires see, and the
/// lagged slips (the states). Without relaxation the block gives none, and
/// both are the kinematic slips.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Relaxed {
    /// The slips the `tireforces` block evaluates: alpha (rad), kappa.
    pub seen: Slip,
    /// The lagged slips alpha_t (rad), kappa_t.
    pub lagged: Slip,
}

impl Relaxation {
    /// The lagged slips in the part's states `x`: alpha_t per wheel, then
    /// (with longitudinal states) kappa_t per wheel; kappa_t 0 without.
    #[inline(always)]
    pub fn lagged(&self, x: &[f64]) -> Slip {
        let kappa = if self.longitudinal { PerWheel::from_fn(|w| x[4 + w.index()]) } else { PerWheel::splat(0.0) };
        Slip { alpha: PerWheel::from_fn(|w| x[w.index()]), kappa }
    }

    /// Sets the part's states `x` to the slips `slip` (a run starts with the
    /// tires at their kinematic slips).
    pub fn set_lagged(&self, slip: &Slip, x: &mut [f64]) {
        for w in Wheel::ALL {
            x[w.index()] = slip.alpha[w];
            if self.longitudinal {
                x[4 + w.index()] = slip.kappa[w];
            }
        }
    }
}

impl Part for Relaxation {
    fn name(&self) -> &str {
        "relaxation"
    }

    /// alpha_t per wheel, then with longitudinal states kappa_t per wheel;
    /// zeros at the start, until the simulator sets the kinematic slips.
    fn states(&self) -> Vec<Quantity> {
        let mut states =
            Quantity::per_wheel("alpha_t", "rad", "lagged slip angle, following alpha_kin over sigma_alpha").to_vec();
        if self.longitudinal {
            states.extend(Quantity::per_wheel(
                "kappa_t",
                "1",
                "lagged slip ratio, following kappa_kin over sigma_kappa",
            ));
        }
        states
    }
}

#[doc = include_str!("help/relaxation.md")]
#[inline(always)]
pub fn relaxation(
    relaxation: &Relaxation,
    own: Own<'_>,
    kinematic: &Slip,
    state: &State,
    fz: &PerWheel<f64>,
    tire: &dyn Tire,
) -> Relaxed {
    let lagged = relaxation.lagged(own.x);
    let (seen, rates) = relaxation.relax(tire, &lagged, kinematic, state, fz);
    for w in Wheel::ALL {
        own.dxdt[w.index()] = rates.alpha[w];
        if relaxation.longitudinal {
            own.dxdt[4 + w.index()] = rates.kappa[w];
        }
    }
    Relaxed { seen, lagged }
}
