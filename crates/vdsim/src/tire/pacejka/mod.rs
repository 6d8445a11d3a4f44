//! `tmodel = "pacejka"`: Pacejka's Magic Formula 5.2 (PAC2002) for the
//! longitudinal and lateral forces, pure and combined slip, camber 0 and no
//! turn slip, with the coefficients of a `.tir` property file (read by
//! `vdsim-io`; the core only sees the numbers).
//!
//! With Fz0' = LFZO FNOMIN and dfz = (Fz - Fz0') / Fz0' (equations of
//! Pacejka, *Tire and Vehicle Dynamics*, 2nd ed., sec. 4.3.2, gamma = 0):
//!
//! ```text
//! pure longitudinal, kx = kappa + SHx:
//!   SHx = (PHX1 + PHX2 dfz) LHX            SVx = Fz (PVX1 + PVX2 dfz) LVX LMUX
//!   Cx = PCX1 LCX   mux = (PDX1 + PDX2 dfz) LMUX   Dx = mux Fz
//!   Ex = (PEX1 + PEX2 dfz + PEX3 dfz^2)(1 - PEX4 sgn kx) LEX  (<= 1)
//!   Kx = Fz (PKX1 + PKX2 dfz) exp(PKX3 dfz) LKX     Bx = Kx / (Cx Dx)
//!   Fx0 = Dx sin(Cx atan(Bx kx - Ex (Bx kx - atan(Bx kx)))) + SVx
//! pure lateral, ay = tan(alpha) + SHy (MF 6.1's alpha*):
//!   SHy = (PHY1 + PHY2 dfz) LHY            SVy = Fz (PVY1 + PVY2 dfz) LVY LMUY
//!   Cy = PCY1 LCY   muy = (PDY1 + PDY2 dfz) LMUY   Dy = muy Fz
//!   Ey = (PEY1 + PEY2 dfz)(1 - PEY3 sgn ay) LEY  (<= 1)
//!   Ky = PKY1 Fz0' sin(2 atan(Fz / (PKY2 Fz0'))) LKY     By = Ky / (Cy Dy)
//!   Fy0 = Dy sin(Cy atan(By ay - Ey (By ay - atan(By ay)))) + SVy
//! combined, alpha* = tan(alpha):
//!   Gxa = cos(Cxa atan(Bxa as - Exa (Bxa as - atan(Bxa as)))) / (the same at as = SHxa)
//!     as = alpha* + SHxa, SHxa = RHX1, Bxa = RBX1 cos(atan(RBX2 kappa)) LXAL,
//!     Cxa = RCX1, Exa = REX1 + REX2 dfz (<= 1);                 Fx = Gxa Fx0
//!   Gyk = cos(Cyk atan(Byk ks - Eyk (Byk ks - atan(Byk ks)))) / (the same at ks = SHyk)
//!     ks = kappa + SHyk, SHyk = RHY1 + RHY2 dfz, Byk = RBY1 cos(atan(RBY2 (alpha* - RBY3))) LYKA,
//!     Cyk = RCY1, Eyk = REY1 + REY2 dfz (<= 1)
//!   SVyk = muy Fz (RVY1 + RVY2 dfz) cos(atan(RVY4 alpha*)) sin(RVY5 atan(RVY6 kappa)) LVYKA
//!   Fy = Gyk Fy0 + SVyk
//! ```
//!
//! MF 6.1 and 6.2 files (`FITTYP` 61, 62) use the same equations at camber
//! 0 with PKY4 for the 2 in Ky, the inflation-pressure factors at the file's
//! dpi = (INFLPRES - NOMPRES) / NOMPRES (mux and muy times 1 + PP3 dpi +
//! PP4 dpi^2, Kx times 1 + PPX1 dpi + PPX2 dpi^2, Ky's PKY1 times
//! 1 + PPY1 dpi and PKY2 times 1 + PPY2 dpi), and the degressive
//! LMU' = 10 LMU / (1 + 9 LMU) in the vertical shifts SVx, SVy ([`Version`]).
//!
//! The `.tir` sign convention (PKY1 < 0) gives Fy = Ky alpha < 0 for a small
//! positive alpha: the handout's Fy = -Ca alpha with Ca = -Ky. At Fz <= 0 the
//! tire gives no force.

mod forces;

use super::{RelaxationLengths, Tire};
use crate::state::{Slip, TireForces};
use crate::wheel::{Axle, PerWheel, Wheel};
use std::sync::Arc;

/// The Magic Formula coefficients vdsim uses, resolved once from a property
/// file (no look-up by name in the step loop). Every field is the `.tir`
/// key of the same name in lower case; dimensionless unless said.
#[derive(Clone, Debug, Default, PartialEq)]
#[allow(missing_docs)]
pub struct MagicFormula {
    /// Nominal load FNOMIN, N.
    pub fnomin: f64,
    pub lfzo: f64,
    pub lcx: f64,
    pub lmux: f64,
    pub lex: f64,
    pub lkx: f64,
    pub lhx: f64,
    pub lvx: f64,
    pub lcy: f64,
    pub lmuy: f64,
    pub ley: f64,
    pub lky: f64,
    pub lhy: f64,
    pub lvy: f64,
    pub lxal: f64,
    pub lyka: f64,
    pub lvyka: f64,
    pub pcx1: f64,
    pub pdx1: f64,
    pub pdx2: f64,
    pub pex1: f64,
    pub pex2: f64,
    pub pex3: f64,
    pub pex4: f64,
    pub pkx1: f64,
    pub pkx2: f64,
    pub pkx3: f64,
    pub phx1: f64,
    pub phx2: f64,
    pub pvx1: f64,
    pub pvx2: f64,
    pub rbx1: f64,
    pub rbx2: f64,
    pub rcx1: f64,
    pub rex1: f64,
    pub rex2: f64,
    pub rhx1: f64,
    pub pcy1: f64,
    pub pdy1: f64,
    pub pdy2: f64,
    pub pey1: f64,
    pub pey2: f64,
    pub pey3: f64,
    pub pky1: f64,
    pub pky2: f64,
    pub phy1: f64,
    pub phy2: f64,
    pub pvy1: f64,
    pub pvy2: f64,
    pub rby1: f64,
    pub rby2: f64,
    pub rby3: f64,
    pub rcy1: f64,
    pub rey1: f64,
    pub rey2: f64,
    pub rhy1: f64,
    pub rhy2: f64,
    pub rvy1: f64,
    pub rvy2: f64,
    pub rvy4: f64,
    pub rvy5: f64,
    pub rvy6: f64,
    /// Unloaded radius R0 (`UNLOADED_RADIUS`), m; 0 when absent.
    pub unloaded_radius: f64,
    pub lsgal: f64,
    pub lsgkp: f64,
    pub pty1: f64,
    pub pty2: f64,
    pub ptx1: f64,
    pub ptx2: f64,
    pub ptx3: f64,
    /// The file's formula (`FITTYP`).
    pub version: Version,
    /// MF 6.x's exponent in Ky's load dependence (2 in MF 5.2).
    pub pky4: f64,
    pub ppx1: f64,
    pub ppx2: f64,
    pub ppx3: f64,
    pub ppx4: f64,
    pub ppy1: f64,
    pub ppy2: f64,
    pub ppy3: f64,
    pub ppy4: f64,
    /// MF 6.x's normalised inflation pressure (INFLPRES - NOMPRES) / NOMPRES
    /// (0 without both, and in MF 5.2).
    pub dpi: f64,
    /// MF 6.x's carcass stiffnesses (`LATERAL_STIFFNESS`,
    /// `LONGITUDINAL_STIFFNESS`), N/m; 0 when absent.
    pub lateral_stiffness: f64,
    pub longitudinal_stiffness: f64,
    pub pcfy1: f64,
    pub pcfy2: f64,
    pub pcfy3: f64,
    pub pcfx1: f64,
    pub pcfx2: f64,
    pub pcfx3: f64,
}

/// The coefficients' `.tir` keys and their fields, in one table: it gives
/// [`MagicFormula::KEYS`], [`MagicFormula::coefficient`] and
/// [`MagicFormula::coefficient_mut`], so reading, writing and fitting a
/// property file name each coefficient once.
macro_rules! coefficient_keys {
    ($($field:ident => $key:literal),* $(,)?) => {
        impl MagicFormula {
            /// Every coefficient's `.tir` key, in the order of the fields
            /// (MF 6.x's among them; `NOMPRES` and `INFLPRES` are read into
            /// `dpi`).
            pub const KEYS: &'static [&'static str] = &[$($key),*];

            /// The coefficient of `.tir` key `key` (upper case), if the
            /// formula has it.
            pub fn coefficient(&self, key: &str) -> Option<f64> {
                match key {
                    $($key => Some(self.$field),)*
                    _ => None,
                }
            }

            /// The coefficient of `.tir` key `key`, to change it.
            pub fn coefficient_mut(&mut self, key: &str) -> Option<&mut f64> {
                match key {
                    $($key => Some(&mut self.$field),)*
                    _ => None,
                }
            }
        }
    };
}

coefficient_keys! {
    fnomin => "FNOMIN",
    lfzo => "LFZO",
    lcx => "LCX",
    lmux => "LMUX",
    lex => "LEX",
    lkx => "LKX",
    lhx => "LHX",
    lvx => "LVX",
    lcy => "LCY",
    lmuy => "LMUY",
    ley => "LEY",
    lky => "LKY",
    lhy => "LHY",
    lvy => "LVY",
    lxal => "LXAL",
    lyka => "LYKA",
    lvyka => "LVYKA",
    pcx1 => "PCX1",
    pdx1 => "PDX1",
    pdx2 => "PDX2",
    pex1 => "PEX1",
    pex2 => "PEX2",
    pex3 => "PEX3",
    pex4 => "PEX4",
    pkx1 => "PKX1",
    pkx2 => "PKX2",
    pkx3 => "PKX3",
    phx1 => "PHX1",
    phx2 => "PHX2",
    pvx1 => "PVX1",
    pvx2 => "PVX2",
    rbx1 => "RBX1",
    rbx2 => "RBX2",
    rcx1 => "RCX1",
    rex1 => "REX1",
    rex2 => "REX2",
    rhx1 => "RHX1",
    pcy1 => "PCY1",
    pdy1 => "PDY1",
    pdy2 => "PDY2",
    pey1 => "PEY1",
    pey2 => "PEY2",
    pey3 => "PEY3",
    pky1 => "PKY1",
    pky2 => "PKY2",
    phy1 => "PHY1",
    phy2 => "PHY2",
    pvy1 => "PVY1",
    pvy2 => "PVY2",
    rby1 => "RBY1",
    rby2 => "RBY2",
    rby3 => "RBY3",
    rcy1 => "RCY1",
    rey1 => "REY1",
    rey2 => "REY2",
    rhy1 => "RHY1",
    rhy2 => "RHY2",
    rvy1 => "RVY1",
    rvy2 => "RVY2",
    rvy4 => "RVY4",
    rvy5 => "RVY5",
    rvy6 => "RVY6",
    unloaded_radius => "UNLOADED_RADIUS",
    lsgal => "LSGAL",
    lsgkp => "LSGKP",
    pty1 => "PTY1",
    pty2 => "PTY2",
    ptx1 => "PTX1",
    ptx2 => "PTX2",
    ptx3 => "PTX3",
    pky4 => "PKY4",
    ppx1 => "PPX1",
    ppx2 => "PPX2",
    ppx3 => "PPX3",
    ppx4 => "PPX4",
    ppy1 => "PPY1",
    ppy2 => "PPY2",
    ppy3 => "PPY3",
    ppy4 => "PPY4",
    lateral_stiffness => "LATERAL_STIFFNESS",
    longitudinal_stiffness => "LONGITUDINAL_STIFFNESS",
    pcfy1 => "PCFY1",
    pcfy2 => "PCFY2",
    pcfy3 => "PCFY3",
    pcfx1 => "PCFX1",
    pcfx2 => "PCFX2",
    pcfx3 => "PCFX3",
}

/// The formula a property file is for (`FITTYP`). At camber 0 and without
/// turn slip, MF 6.1 and 6.2 have the same force equations; they differ
/// from MF 5.2 by PKY4 (for the 2 of 5.2), the inflation-pressure terms
/// (PPX1..4, PPY1..4 with dpi = (INFLPRES - NOMPRES) / NOMPRES), the
/// degressive friction scaling of the vertical shifts,
/// LMU' = 10 LMU / (1 + 9 LMU), and relaxation lengths from the carcass
/// stiffnesses (sigma = |K| / Cf).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Version {
    /// `FITTYP = 6`: Magic Formula 5.2 / PAC2002.
    #[default]
    Mf52,
    /// `FITTYP = 61`: MF 6.1.
    Mf61,
    /// `FITTYP = 62`: MF 6.2.
    Mf62,
}

impl Version {
    /// The accepted `FITTYP` values, with the formula each names.
    pub const FITTYPS: [(u8, Version); 3] = [(6, Version::Mf52), (61, Version::Mf61), (62, Version::Mf62)];

    /// The formula of `FITTYP = fittyp`, if vdsim reads it.
    pub fn from_fittyp(fittyp: f64) -> Option<Self> {
        Self::FITTYPS.iter().find(|(f, _)| f64::from(*f) == fittyp).map(|&(_, v)| v)
    }

    /// Whether it is one of the MF 6.x formulas.
    pub fn is_mf6(self) -> bool {
        self != Version::Mf52
    }
}

/// A coefficient the formula needs, absent from the file, or a set that
/// gives no force.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum MagicFormulaError {
    /// A required key is missing.
    #[error("`{key}` is missing: the Magic Formula needs it ({what})")]
    Missing {
        /// The `.tir` key.
        key: &'static str,
        /// What it is.
        what: &'static str,
    },
    /// A value that makes the formula meaningless.
    #[error("`{key}` = {}: {why}", crate::display::short(*.value))]
    Invalid {
        /// The `.tir` key (or the derived quantity).
        key: &'static str,
        /// Its value.
        value: f64,
        /// Why it cannot be used.
        why: &'static str,
    },
}

/// Keys the formula cannot do without (the rest default to their neutral
/// value: scaling factors 1, shifts and load dependences 0).
const REQUIRED: [(&str, &str); 8] = [
    ("FNOMIN", "the nominal load, N"),
    ("PCX1", "the longitudinal shape factor"),
    ("PDX1", "the longitudinal friction coefficient"),
    ("PKX1", "the longitudinal slip stiffness per load"),
    ("PCY1", "the lateral shape factor"),
    ("PDY1", "the lateral friction coefficient"),
    ("PKY1", "the cornering stiffness's maximum per nominal load"),
    ("PKY2", "the load at the cornering stiffness's maximum per nominal load"),
];

/// The keys only MF 6.x reads; in MF 5.2 they take their neutral value
/// without being listed as defaulted.
pub const MF6_ONLY: [&str; 19] = [
    "PKY4",
    "PPX1",
    "PPX2",
    "PPX3",
    "PPX4",
    "PPY1",
    "PPY2",
    "PPY3",
    "PPY4",
    "NOMPRES",
    "INFLPRES",
    "LATERAL_STIFFNESS",
    "LONGITUDINAL_STIFFNESS",
    "PCFY1",
    "PCFY2",
    "PCFY3",
    "PCFX1",
    "PCFX2",
    "PCFX3",
];

impl MagicFormula {
    /// The coefficients of the formula `version` from `get` (a `.tir` key in
    /// upper case -> its value), and the optional keys that were absent and
    /// took their neutral value (1 for scaling factors `L...`, 2 for PKY4, 0
    /// otherwise; MF 6.x's keys are read only for MF 6.x). Fails on a
    /// missing required key, or a set whose peak forces at the nominal load
    /// are not positive.
    pub fn from_keys(
        get: &dyn Fn(&str) -> Option<f64>,
        version: Version,
    ) -> Result<(Self, Vec<&'static str>), MagicFormulaError> {
        for (key, what) in REQUIRED {
            if get(key).is_none() {
                return Err(MagicFormulaError::Missing { key, what });
            }
        }
        let mut mf = MagicFormula::neutral(version);
        let mut defaulted = Vec::new();
        for &key in MagicFormula::KEYS {
            if !version.is_mf6() && MF6_ONLY.contains(&key) {
                continue;
            }
            match get(key) {
                Some(value) => *mf.coefficient_mut(key).expect("a key of the table") = value,
                None => defaulted.push(key),
            }
        }
        if version.is_mf6() {
            let mut pressure = |key: &'static str| {
                get(key).unwrap_or_else(|| {
                    defaulted.push(key);
                    0.0
                })
            };
            let (nominal, inflation) = (pressure("NOMPRES"), pressure("INFLPRES"));
            mf.dpi = if nominal > 0.0 && inflation > 0.0 { (inflation - nominal) / nominal } else { 0.0 };
        }
        // Combined-slip weights default to "no reduction" when their
        // coefficients are absent (B = 0 makes G = 1).
        mf.check()?;
        Ok((mf, defaulted))
    }

    /// Every coefficient at its neutral value: scaling factors `L...` 1,
    /// PKY4 2 (MF 5.2's 2 in Ky), every other coefficient 0 (no shift, no
    /// load dependence, no combined-slip weight), for the formula `version`.
    pub fn neutral(version: Version) -> Self {
        let mut mf = MagicFormula { version, ..MagicFormula::default() };
        for &key in MagicFormula::KEYS {
            let neutral = if key == "PKY4" {
                2.0
            } else if key.starts_with('L') && !key.ends_with("_STIFFNESS") {
                1.0
            } else {
                continue;
            };
            *mf.coefficient_mut(key).expect("a key of the table") = neutral;
        }
        mf
    }

    fn check(&self) -> Result<(), MagicFormulaError> {
        let invalid = |key, value, why| Err(MagicFormulaError::Invalid { key, value, why });
        if !(self.fnomin.is_finite() && self.fnomin > 0.0) {
            return invalid("FNOMIN", self.fnomin, "must be finite and > 0 (N)");
        }
        if !(self.lfzo.is_finite() && self.lfzo > 0.0) {
            return invalid("LFZO", self.lfzo, "must be finite and > 0");
        }
        if self.pky2 == 0.0 {
            return invalid("PKY2", self.pky2, "must not be 0 (it divides the load)");
        }
        let fz0 = self.fz0();
        if self.dx(fz0, 0.0).is_nan() || self.dx(fz0, 0.0) <= 0.0 {
            return invalid("PDX1", self.pdx1, "the longitudinal peak force at the nominal load must be > 0");
        }
        if self.dy(fz0, 0.0).is_nan() || self.dy(fz0, 0.0) <= 0.0 {
            return invalid("PDY1", self.pdy1, "the lateral peak force at the nominal load must be > 0");
        }
        Ok(())
    }
}

/// The Magic Formula on every wheel, each with its coefficient set.
#[derive(Clone, Debug)]
pub struct PacejkaTire {
    /// Each wheel's coefficients.
    pub formula: PerWheel<Arc<MagicFormula>>,
}

impl Tire for PacejkaTire {
    fn name(&self) -> &str {
        "pacejka"
    }

    #[inline]
    fn forces(&self, wheel: Wheel, alpha: f64, kappa: f64, fz: f64) -> (f64, f64) {
        self.formula[wheel].forces(alpha, kappa, fz)
    }

    fn identical_on_axle(&self, axle: Axle) -> bool {
        let [l, r] = axle.wheels();
        Arc::ptr_eq(&self.formula[l], &self.formula[r]) || self.formula[l] == self.formula[r]
    }

    /// -Kya of the file at `fz` ([`MagicFormula::cornering_stiffness`]: the
    /// pure-slip formula's slope at zero slip, before its shifts; 0 off the
    /// ground, Fz <= 0, as the forces).
    fn cornering_stiffness(&self, wheel: Wheel, fz: f64) -> f64 {
        if fz > 0.0 { -self.formula[wheel].cornering_stiffness(fz) } else { 0.0 }
    }

    /// At kappa = 0 the combined-slip weight of Fy is exactly 1 and its
    /// induced shift exactly 0: Fy is the pure Fy0, and Fx (dropped by the
    /// block) is not evaluated. The same-on-axle sharing of
    /// [`crate::tire::forces_per_axle`] applies. (Measured: the lateral-only
    /// Pacejka step loop 2.2 times faster than evaluating the combined-slip
    /// formula, the step_loop bench's `pacejka` case.)
    fn all_lateral_forces(&self, slip: &Slip, fz: &PerWheel<f64>) -> TireForces {
        let mut out = TireForces::default();
        for axle in [Axle::Front, Axle::Rear] {
            let [l, r] = axle.wheels();
            let fy = |w: Wheel| if fz[w] <= 0.0 { 0.0 } else { self.formula[w].fy0(slip.alpha[w], fz[w]) };
            out.fy[l] = fy(l);
            let same = slip.alpha[l] == slip.alpha[r] && fz[l] == fz[r] && self.identical_on_axle(axle);
            out.fy[r] = if same { out.fy[l] } else { fy(r) };
        }
        out
    }

    /// The peak friction, max over the load's range near the nominal load:
    /// (PDY1 + |PDY2|) LMUY and the longitudinal one, whichever is larger
    /// (the friction guard's bound; generous, never below the peak).
    fn friction_limit(&self, wheel: Wheel) -> Option<f64> {
        let f = &self.formula[wheel];
        let pressure = |c3: f64, c4: f64| (1.0 + c3 * f.dpi + c4 * f.dpi * f.dpi).abs();
        let lateral = (f.pdy1.abs() + f.pdy2.abs()) * f.lmuy.abs() * pressure(f.ppy3, f.ppy4);
        let longitudinal = (f.pdx1.abs() + f.pdx2.abs()) * f.lmux.abs() * pressure(f.ppx3, f.ppx4);
        let induced = lateral * (f.rvy1.abs() + f.rvy2.abs());
        Some(lateral.max(longitudinal) * 1.05 + f.pvy1.abs() + f.pvy2.abs() + induced)
    }

    /// The file's relaxation lengths ([`MagicFormula::relaxation_lengths`]).
    #[inline]
    fn relaxation_lengths(&self, wheel: Wheel, fz: f64) -> RelaxationLengths {
        let (alpha, kappa) = self.formula[wheel].relaxation_lengths(fz);
        RelaxationLengths { alpha, kappa }
    }
}
