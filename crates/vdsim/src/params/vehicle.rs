use super::{ParamError, finite, positive};
use crate::wheel::{Axle, PerWheel, Wheel};

/// The handout's `vehicle` structure: mass, inertia, geometry and tire
/// parameters. Per-wheel values are `[lf, rf, lr, rr]`.
#[derive(Clone, Debug, PartialEq)]
pub struct Vehicle {
    /// `m`: vehicle mass, kg.
    pub m: f64,
    /// `Ca`: cornering stiffness of each wheel, N/rad (the tire's `-dFy/dalpha` at zero slip).
    pub ca: PerWheel<f64>,
    /// `Cx`: longitudinal slip stiffness of each wheel, N per unit slip
    /// ratio. Needed only with slip ratios (`simulation.longitudinal`): a
    /// lateral run's slip ratios are 0, and so is its Fx.
    pub cx: Option<PerWheel<f64>>,
    /// `Izz`: yaw moment of inertia about the CG, kg m^2.
    pub izz: f64,
    /// `L`: wheelbase, m; must equal `a + b`.
    pub l: f64,
    /// `a`: CG to front axle, m.
    pub a: f64,
    /// `b`: CG to rear axle, m.
    pub b: f64,
    /// `mu_peak`: peak tire-road friction coefficient of each wheel, dimensionless.
    pub mu_peak: PerWheel<f64>,
    /// `mu_slide`: sliding friction coefficient of each wheel, dimensionless, `<= mu_peak`.
    pub mu_slide: PerWheel<f64>,
    /// `d`: track widths `[front, rear]`, m. Needed by `fourwheel` and by load
    /// transfer.
    pub d: Option<[f64; 2]>,
    /// `Re`: effective rolling radius, m. Needed by `longitudinal`.
    pub re: Option<f64>,
    /// `Jw`: spin inertia of each wheel, kg m^2. Needed by `longitudinal`.
    pub jw: Option<PerWheel<f64>>,
    /// `drag`: aerodynamic drag coefficient Cd A rho / 2, kg/m: F = drag Ux |Ux|.
    /// Default 0.
    pub drag: f64,
    /// `rolling`: rolling-resistance coefficient, dimensionless: F = rolling m g.
    /// Default 0.
    pub rolling: f64,
    /// Downforce coefficient Cl A rho / 2 (from `ClA` and `rho_air`), kg/m:
    /// F_z,aero = downforce Ux^2 on the axles. Default 0.
    pub downforce: f64,
    /// `aero_front`: the front axle's share of the downforce, in [0, 1]
    /// (None: b / L, the static weight's share, so the balance is kept).
    pub aero_front: Option<f64>,
    /// `h`: CG height, m. Needed by load transfer.
    pub h: Option<f64>,
    /// `roll_share_front`: front share of the roll stiffness, 0..1. Default 0.5.
    pub roll_share_front: f64,
    /// `width`: overall body width, m. Needed by the ISO 3888 courses.
    pub width: Option<f64>,
    /// `length`: overall body length, m (for cone checks; default L + 1.5 m).
    pub length: Option<f64>,
    /// `front_overhang`: front bumper ahead of the front axle, m (for cone
    /// checks; default: the body centred on the CG).
    pub front_overhang: Option<f64>,
    /// `steering_ratio`: handwheel angle over road-wheel angle (the standard
    /// tests speak of handwheel angles). No default: needed where used.
    pub steering_ratio: Option<f64>,
    /// `tir` (or `tir_front`, `tir_rear`): each wheel's Magic Formula
    /// coefficients from a `.tir` property file. Needed by `tmodel =
    /// "pacejka"`.
    pub magic_formula: Option<PerWheel<std::sync::Arc<crate::tire::pacejka::MagicFormula>>>,
    /// `sigma_alpha`: each wheel's lateral relaxation length, m: the rolling
    /// distance over which its slip angle follows the kinematic one
    /// (`simulation.relaxation`). Default: the tire model's own (a `.tir`
    /// file's PTY1, PTY2), else needed by relaxation.
    pub sigma_alpha: Option<PerWheel<f64>>,
    /// `sigma_kappa`: each wheel's longitudinal relaxation length, m, the
    /// same for the slip ratio (relaxation with longitudinal states).
    /// Default: the tire model's own (a `.tir` file's PTX1..PTX3), else
    /// needed by relaxation with longitudinal states.
    pub sigma_kappa: Option<PerWheel<f64>>,
    /// The sprung body's roll parameters (`K_phi`, `h_rc`, `m_s`), needed by
    /// `simulation.body = "roll_static"`.
    pub roll: super::RollParams,
    /// The Fiala tires' load sensitivity (`Ca_load`, `mu_load`), read by
    /// `tmodel = "fiala"` ([`crate::tire::fiala_load`]).
    pub load_sensitivity: crate::tire::fiala_load::LoadSensitivity,
    /// The suspension's springs, bars, dampers and tires (`K_s`, `K_arb`,
    /// `C_s`, `K_t`), from which the body's stiffness and damping derive
    /// where not given ([`super::SpringParams`]).
    pub springs: super::SpringParams,
}

impl Vehicle {
    /// `steering_ratio`, or the error that names it as needed by `needed_by`.
    pub fn steering_ratio_for(&self, needed_by: &str) -> Result<f64, ParamError> {
        self.steering_ratio.ok_or_else(|| ParamError::Missing {
            key: "vehicle.steering_ratio",
            needed_by: needed_by.to_string(),
            what: "handwheel over road-wheel angle (the standard gives handwheel angles)",
        })
    }

    /// Checks the parameters only some models use, where given: d, Re, Jw,
    /// h, width, length (finite and > 0), front_overhang (finite).
    fn validate_optional(&self) -> Result<(), ParamError> {
        if let Some([df, dr]) = self.d {
            positive("vehicle.d[front]", df, "finite and > 0 (m)")?;
            positive("vehicle.d[rear]", dr, "finite and > 0 (m)")?;
        }
        if let Some(re) = self.re {
            positive("vehicle.Re", re, "finite and > 0 (m)")?;
        }
        if let Some(jw) = self.jw {
            for w in Wheel::ALL {
                positive(&format!("vehicle.Jw[{}]", w.name()), jw[w], "finite and > 0 (kg m^2)")?;
            }
        }
        for (key, sigma) in [("sigma_alpha", self.sigma_alpha), ("sigma_kappa", self.sigma_kappa)] {
            if let Some(sigma) = sigma {
                for w in Wheel::ALL {
                    positive(&format!("vehicle.{key}[{}]", w.name()), sigma[w], "finite and > 0 (m)")?;
                }
            }
        }
        if let Some(h) = self.h {
            positive("vehicle.h", h, "finite and > 0 (m)")?;
        }
        for (key, v) in [("vehicle.width", self.width), ("vehicle.length", self.length)] {
            if let Some(v) = v {
                positive(key, v, "finite and > 0 (m)")?;
            }
        }
        if let Some(r) = self.steering_ratio {
            positive("vehicle.steering_ratio", r, "finite and > 0 (handwheel over road-wheel angle)")?;
        }
        if let Some(f) = self.front_overhang {
            finite("vehicle.front_overhang", f, "finite (m)")?;
        }
        self.roll.validate(self.m)?;
        self.springs.validate()?;
        self.load_sensitivity.validate()
    }

    /// One of two ways to give a quantity: `given` (key `key`) or derived
    /// from the springs (`derived`, key `from`); both is an error.
    fn one_of<T>(
        given: Option<T>,
        key: &'static str,
        derived: Option<T>,
        from: &'static str,
    ) -> Result<Option<T>, ParamError> {
        match (given, derived) {
            (Some(_), Some(_)) => Err(ParamError::Incompatible {
                keys: [key, from],
                why: format!("give `{key}` or the springs it derives from (`{from}`), not both"),
            }),
            (given, derived) => Ok(given.or(derived)),
        }
    }

    /// Each axle's roll stiffness `[front, rear]`, N m/rad: `K_phi`, or
    /// from the springs, bars and tires over the tracks `d`
    /// ([`super::SpringParams::roll_stiffness`]).
    pub fn roll_stiffness(&self) -> Result<Option<[f64; 2]>, ParamError> {
        let derived = self.d.and_then(|d| self.springs.roll_stiffness(d));
        Self::one_of(self.roll.k_phi, "vehicle.K_phi", derived, "vehicle.K_s")
    }

    /// Each axle's roll damping, N m s/rad: `C_phi`, or from the dampers.
    pub fn roll_damping(&self) -> Result<Option<[f64; 2]>, ParamError> {
        let derived = self.d.and_then(|d| self.springs.roll_damping(d));
        Self::one_of(self.roll.c_phi, "vehicle.C_phi", derived, "vehicle.C_s")
    }

    /// The pitch stiffness, N m/rad: `K_theta`, or from the springs.
    pub fn pitch_stiffness(&self) -> Result<Option<f64>, ParamError> {
        let derived = self.springs.pitch_stiffness(self.a, self.b);
        Self::one_of(self.roll.k_theta, "vehicle.K_theta", derived, "vehicle.K_s")
    }

    /// The pitch damping, N m s/rad: `C_theta`, or from the dampers.
    pub fn pitch_damping(&self) -> Result<Option<f64>, ParamError> {
        let derived = self.springs.pitch_damping(self.a, self.b);
        Self::one_of(self.roll.c_theta, "vehicle.C_theta", derived, "vehicle.C_s")
    }

    /// The downforce on each wheel at forward speed `ux` (m/s), N: downforce
    /// Ux^2, the front axle's share `aero_front` (or b / L) split over its
    /// two wheels, the rest over the rear's.
    #[inline]
    pub fn downforce_at(&self, ux: f64) -> PerWheel<f64> {
        let total = self.downforce * ux * ux;
        let front = self.aero_front.unwrap_or(self.b / self.l);
        PerWheel::from_fn(|w| match w.axle() {
            Axle::Front => 0.5 * front * total,
            Axle::Rear => 0.5 * (1.0 - front) * total,
        })
    }

    /// The handout's summary parameter set (its Simulation #1 vehicle):
    /// m = 1737 kg, Ca = [180000, 180000, 216000, 216000] N/rad,
    /// Cx = 40000 N per unit slip, Izz = 3600 kg m^2, L = 2.709 m, a = 1.168 m,
    /// b = 1.541 m, mu_peak = 1.2, mu_slide = 0.8.
    pub fn handout() -> Self {
        Vehicle {
            m: 1737.0,
            ca: PerWheel([180000.0, 180000.0, 216000.0, 216000.0]),
            cx: Some(PerWheel::splat(40000.0)),
            izz: 3600.0,
            l: 2.709,
            a: 1.168,
            b: 1.541,
            mu_peak: PerWheel::splat(1.2),
            mu_slide: PerWheel::splat(0.8),
            d: None,
            re: None,
            jw: None,
            drag: 0.0,
            downforce: 0.0,
            aero_front: None,
            rolling: 0.0,
            h: None,
            roll_share_front: 0.5,
            width: None,
            length: None,
            front_overhang: None,
            steering_ratio: None,
            magic_formula: None,
            sigma_alpha: None,
            sigma_kappa: None,
            roll: super::RollParams::default(),
            load_sensitivity: Default::default(),
            springs: Default::default(),
        }
    }

    /// The handout's vehicle with the parameters of the four-wheel,
    /// longitudinal and load-transfer models filled in with typical mid-size
    /// sedan values: d = 1.5 m front and rear, Re = 0.31 m, Jw = 1.2 kg m^2,
    /// h = 0.55 m, no drag or rolling resistance.
    pub fn handout_full() -> Self {
        Vehicle {
            d: Some([1.5, 1.5]),
            re: Some(0.31),
            jw: Some(PerWheel::splat(1.2)),
            h: Some(0.55),
            ..Vehicle::handout()
        }
    }

    /// Checks every value: m, Izz, L, a, b, Ca, Cx, mu_peak, mu_slide finite and
    /// positive; `|a + b - L| <= 1e-6 L`; `mu_slide <= mu_peak` on every wheel.
    pub fn validate(&self) -> Result<(), ParamError> {
        positive("vehicle.m", self.m, "finite and > 0 (kg)")?;
        positive("vehicle.Izz", self.izz, "finite and > 0 (kg m^2)")?;
        positive("vehicle.L", self.l, "finite and > 0 (m)")?;
        positive("vehicle.a", self.a, "finite and > 0 (m)")?;
        positive("vehicle.b", self.b, "finite and > 0 (m)")?;
        for w in Wheel::ALL {
            let key = |k: &str| format!("vehicle.{k}[{}]", w.name());
            positive(&key("Ca"), self.ca[w], "finite and > 0 (N/rad)")?;
            if let Some(cx) = &self.cx {
                positive(&key("Cx"), cx[w], "finite and > 0 (N per unit slip)")?;
            }
            positive(&key("mu_peak"), self.mu_peak[w], "finite and > 0")?;
            finite(&key("mu_slide"), self.mu_slide[w], "finite and >= 0")?;
            if self.mu_slide[w] < 0.0 {
                return Err(ParamError::OutOfRange {
                    key: key("mu_slide"),
                    value: self.mu_slide[w],
                    requirement: "finite and >= 0",
                });
            }
            if self.mu_slide[w] > self.mu_peak[w] {
                return Err(ParamError::Friction {
                    wheel: w.name(),
                    mu_peak: self.mu_peak[w],
                    mu_slide: self.mu_slide[w],
                });
            }
        }
        self.validate_optional()?;
        if let Some(share) = self.aero_front.filter(|s| !(0.0..=1.0).contains(s)) {
            return Err(ParamError::OutOfRange {
                key: "vehicle.aero_front".into(),
                value: share,
                requirement: "in [0, 1]",
            });
        }
        for (key, v) in
            [("vehicle.drag", self.drag), ("vehicle.rolling", self.rolling), ("vehicle.ClA", self.downforce)]
        {
            if !(v.is_finite() && v >= 0.0) {
                return Err(ParamError::OutOfRange { key: key.into(), value: v, requirement: "finite and >= 0" });
            }
        }
        if !(0.0..=1.0).contains(&self.roll_share_front) {
            return Err(ParamError::OutOfRange {
                key: "vehicle.roll_share_front".into(),
                value: self.roll_share_front,
                requirement: "between 0 and 1",
            });
        }
        let sum = self.a + self.b;
        if (sum - self.l).abs() > 1e-6 * self.l {
            return Err(ParamError::Wheelbase { a: self.a, b: self.b, sum, l: self.l });
        }
        Ok(())
    }
}
