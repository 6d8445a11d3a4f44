//! Fitting Magic Formula 5.2 coefficients to tyre test data, in the stages
//! tyre engineers fit them (Pacejka, *Tire and Vehicle Dynamics*, 2nd ed.,
//! sec. 4.3.2 for the equations, [`super::pacejka`]; the staging as in the
//! usual MF-Tool / MFeval practice):
//!
//! 1. **pure lateral** (rows with kappa = 0): PCY1, PDY1, PDY2, PEY1, PEY2,
//!    PEY3, PKY1, PKY2, PHY1, PHY2, PVY1, PVY2 on Fy0(alpha, Fz);
//! 2. **pure longitudinal** (rows with alpha = 0): PCX1, PDX1, PDX2, PEX1,
//!    PEX2, PEX3, PKX1, PKX2, PKX3, PHX1, PHX2, PVX1, PVX2 on Fx0(kappa, Fz);
//! 3. **combined** (rows with both slips), the pure coefficients held: RBX1,
//!    RBX2, RCX1, REX1, REX2, RHX1 on Fx = Gxa Fx0; RBY1, RBY2, RBY3, RCY1,
//!    REY1, REY2, RHY1, RHY2, RVY1, RVY2, RVY4, RVY5, RVY6 on
//!    Fy = Gyk Fy0 + SVyk;
//! 4. **joint**: each force's fitted coefficients together over all its
//!    rows (Fx: pure longitudinal and combined Fx; Fy: pure lateral and
//!    combined Fy; the two share no coefficient), since each stage held the
//!    others' and its errors leaked into the next.
//!
//! Each fit minimises sum_i ((F_model,i - F_i) / Fz_i)^2 (the error as a
//! friction coefficient, so that every load weighs alike) by
//! Levenberg-Marquardt (the `levenberg-marquardt` crate), a stage first over
//! its primary coefficients (shape, peak, curvature, stiffness), then over
//! all of them. Each coefficient p has bounds [lo, hi] and is searched as
//! p = lo + (hi - lo) / (1 + exp(-x)), so no trial leaves them; the
//! search's Jacobian is by forward differences.
//!
//! Standard errors: the least-squares covariance s^2 (J^T J)^-1 of the
//! joint fit, s^2 = RSS / (n - k), J the Jacobian (central differences) of
//! the weighted residuals in the coefficients themselves at the solution (a
//! tyre test's points are independent measurements, unlike a drive's
//! samples: see `vdsim_sweep::uncertainty` for those). A coefficient within
//! 1e-6 of its range of a bound is `at_bound` and has none (it stays in the
//! covariance, so the errors of those that lean on it are not conditional
//! on it). [`FittedCoefficient::determined`] says which the data fix.
//!
//! Equivalent coefficient sets are folded to one: Bxa = RBX1 cos(atan(RBX2
//! kappa)), Byk's RBY2 and the cos(atan(RVY4 alpha*)) of SVyk are even in
//! RBX2, RBY2 and RVY4 (searched >= 0), and SVyk's (RVY1, RVY2, RVY6) and
//! their negatives give the same force (RVY6 is given the start's sign).
//!
//! Data are in the `.tir`'s ISO-W convention (Fz > 0 up, Fy = Ky alpha with
//! Ky < 0), SI units, rad.

mod problem;
mod programme;
mod stages;
mod start;
mod sweeps;

pub use programme::TestProgramme;
pub use start::estimate_start;
pub use sweeps::loads_of;

use super::pacejka::{MagicFormula, Version};
use problem::rms_of;
use stages::{fit_jointly, fit_stages, fold_rvy_sign};
use sweeps::{check, sweeps_of};

/// Tyre test data: one row per measured point, ISO-W convention, SI units.
/// `fx` or `fy` may be absent (a test that measured only one force).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TireTestData {
    /// Normal load Fz, N (> 0).
    pub fz: Vec<f64>,
    /// Slip angle alpha, rad.
    pub alpha: Vec<f64>,
    /// Slip ratio kappa (0 where the test had none).
    pub kappa: Vec<f64>,
    /// Longitudinal force Fx, N.
    pub fx: Option<Vec<f64>>,
    /// Lateral force Fy, N.
    pub fy: Option<Vec<f64>>,
}

/// A slip angle this small (rad, 0.2 deg) counts as none: the row is of a
/// pure longitudinal sweep.
pub const PURE_ALPHA: f64 = 0.0035;
/// A slip ratio this small counts as none: the row is of a pure lateral
/// sweep.
pub const PURE_KAPPA: f64 = 0.005;
/// Loads closer than this fraction belong to one load of the test.
pub const LOAD_GAP: f64 = 0.05;
/// A coefficient this correlated with another (|r|) is not determined on
/// its own.
pub const MAX_CORRELATION: f64 = 0.99;
/// A coefficient this correlated (|r|) with one that is not determined is
/// not determined either.
pub const CLUSTER_CORRELATION: f64 = 0.95;
/// The fewest points a sweep may have.
pub const MIN_SWEEP_POINTS: usize = 10;
/// The fewest loads the load dependences (PDY2, PEY2, PKY2, PEX3, ...) need.
pub const MIN_LOADS: usize = 3;
/// Combined sweeps whose slip angles differ by more than this (rad, 0.5
/// deg) are different sweeps.
const SWEEP_ALPHA_GAP: f64 = 0.0087;

/// What a sweep varies.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum SweepKind {
    /// alpha at kappa = 0.
    Lateral,
    /// kappa at alpha = 0.
    Longitudinal,
    /// kappa at a slip angle alpha != 0 (or alpha at kappa != 0).
    Combined,
}

impl SweepKind {
    /// "pure lateral", "pure longitudinal" or "combined".
    pub fn name(self) -> &'static str {
        match self {
            SweepKind::Lateral => "pure lateral",
            SweepKind::Longitudinal => "pure longitudinal",
            SweepKind::Combined => "combined",
        }
    }
}

/// A run of consecutive rows at one load of one kind (a combined one at one
/// slip angle).
#[derive(Clone, Debug, PartialEq)]
pub struct Sweep {
    /// What it varies.
    pub kind: SweepKind,
    /// Its mean load, N.
    pub fz: f64,
    /// Its mean slip angle, rad (0 for the pure sweeps).
    pub alpha: f64,
    /// Its first row (0-based) and one past its last.
    pub rows: std::ops::Range<usize>,
    /// RMS of the fitted Fx against the data, N (None without Fx data or in
    /// a pure lateral sweep).
    pub rms_fx: Option<f64>,
    /// RMS of the fitted Fy against the data, N (None without Fy data or in
    /// a pure longitudinal sweep).
    pub rms_fy: Option<f64>,
    /// The largest |force| the sweep measured (Fy in pure lateral, Fx in
    /// pure longitudinal, the larger in combined), N.
    pub peak: f64,
}

/// One fitted coefficient.
#[derive(Clone, Debug, PartialEq)]
pub struct FittedCoefficient {
    /// Its `.tir` key.
    pub key: &'static str,
    /// The stage that fitted it.
    pub stage: Stage,
    /// The fitted value.
    pub value: f64,
    /// Its start.
    pub start: f64,
    /// Its bounds.
    pub bounds: (f64, f64),
    /// Its standard error (None at a bound or where the data do not
    /// determine it).
    pub std_error: Option<f64>,
    /// Whether it ended on a bound.
    pub at_bound: bool,
    /// The coefficient it is most correlated with, and the correlation.
    pub correlated: Option<(&'static str, f64)>,
    /// Whether the data determine it on its own: a standard error, and no
    /// correlation with another coefficient of [`MAX_CORRELATION`] or more
    /// (then the data fix a combination of the two, the curve, and the
    /// linearised error says little about either: two sets of Gxa's RBX1,
    /// RCX1 and REX1 far apart give the same forces within the noise), nor
    /// one of [`CLUSTER_CORRELATION`] or more with a coefficient that is not
    /// determined (the valley of such a group is curved, and the errors of
    /// all its members are too small).
    pub determined: bool,
}

/// A stage of the fit.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Stage {
    /// Pure lateral: Fy0.
    Lateral,
    /// Pure longitudinal: Fx0.
    Longitudinal,
    /// Combined slip: Gxa of Fx.
    CombinedFx,
    /// Combined slip: Gyk and SVyk of Fy.
    CombinedFy,
}

impl Stage {
    /// Every stage, in the order they are fitted.
    pub const ALL: [Stage; 4] = [Stage::Lateral, Stage::Longitudinal, Stage::CombinedFx, Stage::CombinedFy];

    /// Its name in tire_fit.json and messages.
    pub fn name(self) -> &'static str {
        match self {
            Stage::Lateral => "pure lateral",
            Stage::Longitudinal => "pure longitudinal",
            Stage::CombinedFx => "combined Fx",
            Stage::CombinedFy => "combined Fy",
        }
    }

    /// The coefficients it fits: (key, lower bound, upper bound, primary).
    fn coefficients(self) -> &'static [(&'static str, f64, f64, bool)] {
        match self {
            Stage::Lateral => &[
                ("PCY1", 0.5, 3.0, true),
                ("PDY1", 0.05, 5.0, true),
                ("PDY2", -2.0, 2.0, false),
                ("PEY1", -10.0, 1.0, true),
                ("PEY2", -10.0, 10.0, false),
                ("PEY3", -20.0, 20.0, false),
                ("PKY1", -200.0, -0.1, true),
                ("PKY2", 0.05, 20.0, true),
                ("PHY1", -0.1, 0.1, false),
                ("PHY2", -0.1, 0.1, false),
                ("PVY1", -0.5, 0.5, false),
                ("PVY2", -0.5, 0.5, false),
            ],
            Stage::Longitudinal => &[
                ("PCX1", 0.5, 3.0, true),
                ("PDX1", 0.05, 5.0, true),
                ("PDX2", -2.0, 2.0, false),
                ("PEX1", -10.0, 1.0, true),
                ("PEX2", -10.0, 10.0, false),
                ("PEX3", -10.0, 10.0, false),
                ("PKX1", 0.1, 200.0, true),
                ("PKX2", -50.0, 50.0, false),
                ("PKX3", -5.0, 5.0, false),
                ("PHX1", -0.1, 0.1, false),
                ("PHX2", -0.1, 0.1, false),
                ("PVX1", -0.5, 0.5, false),
                ("PVX2", -0.5, 0.5, false),
            ],
            Stage::CombinedFx => &[
                ("RBX1", 0.0, 100.0, true),
                ("RBX2", 0.0, 100.0, false),
                ("RCX1", 0.1, 3.0, true),
                ("REX1", -10.0, 1.0, false),
                ("REX2", -10.0, 10.0, false),
                ("RHX1", -0.5, 0.5, false),
            ],
            Stage::CombinedFy => &[
                ("RBY1", 0.0, 100.0, true),
                ("RBY2", 0.0, 100.0, false),
                ("RBY3", -1.0, 1.0, false),
                ("RCY1", 0.1, 3.0, true),
                ("REY1", -10.0, 1.0, false),
                ("REY2", -10.0, 10.0, false),
                ("RHY1", -0.5, 0.5, false),
                ("RHY2", -0.5, 0.5, false),
                ("RVY1", -1.0, 1.0, true),
                ("RVY2", -1.0, 1.0, false),
                ("RVY4", 0.0, 100.0, false),
                ("RVY5", 0.0, 10.0, false),
                ("RVY6", -100.0, 100.0, false),
            ],
        }
    }

    /// The `.tir` keys of the coefficients it fits.
    pub fn keys(self) -> Vec<&'static str> {
        self.coefficients().iter().map(|c| c.0).collect()
    }
}

/// How one stage went.
#[derive(Clone, Debug, PartialEq)]
pub struct StageReport {
    /// Which.
    pub stage: Stage,
    /// Rows it fitted (0 when it was not fitted).
    pub points: usize,
    /// RMS of its force against the data over its rows, N (None when not
    /// fitted).
    pub rms: Option<f64>,
    /// Residual evaluations Levenberg-Marquardt used.
    pub evaluations: usize,
    /// Why it was not fitted (None when it was).
    pub not_fitted: Option<String>,
}

/// The result of [`fit_magic_formula`].
#[derive(Clone, Debug, PartialEq)]
pub struct TireFit {
    /// The fitted formula (unfitted coefficients as the start had them).
    pub formula: MagicFormula,
    /// The coefficients fitted, stage by stage.
    pub coefficients: Vec<FittedCoefficient>,
    /// Each stage.
    pub stages: Vec<StageReport>,
    /// The sweeps of the data, with the fit's errors over each.
    pub sweeps: Vec<Sweep>,
    /// The loads of the data (each the mean of its rows), N.
    pub loads: Vec<f64>,
    /// Residual evaluations of the joint fit of every fitted stage's
    /// coefficients (after the stages').
    pub joint_evaluations: usize,
}

/// Data that cannot be fitted, or a fit that failed.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum TireFitError {
    /// Columns of different lengths, or no force column.
    #[error("{0}")]
    Shape(String),
    /// A value that is not finite, or a load that is not positive.
    #[error("row {row}: {column} = {value}: {why}")]
    BadValue {
        /// The row (1-based, as a spreadsheet counts the data rows).
        row: usize,
        /// The column's role (Fz, alpha, kappa, Fx, Fy).
        column: &'static str,
        /// Its value.
        value: String,
        /// What is wrong.
        why: &'static str,
    },
    /// Too few loads for the load dependences.
    #[error(
        "the data have {count} load(s) ({loads}): the load dependences (PDY2, PEY2, PKY2, PDX2, PEX3, PKX2, ...) need sweeps at {MIN_LOADS} loads at least (rows whose Fz differ by more than {}%)",
        LOAD_GAP * 100.0
    )]
    TooFewLoads {
        /// How many.
        count: usize,
        /// Their values, N.
        loads: String,
    },
    /// A sweep with too few points.
    #[error(
        "rows {first} to {last} ({kind} sweep at Fz = {fz:.0} N) have {points} point(s): a sweep needs {MIN_SWEEP_POINTS} at least"
    )]
    ShortSweep {
        /// What it varies.
        kind: &'static str,
        /// Its first and last rows (1-based).
        first: usize,
        /// See `first`.
        last: usize,
        /// Its load, N.
        fz: f64,
        /// Its points.
        points: usize,
    },
    /// No sweep a stage can fit at all.
    #[error("{0}")]
    Nothing(String),
    /// The data's force rises with its slip where a tyre's falls (or the
    /// other way): the wrong convention, most likely.
    #[error("{0}")]
    Convention(String),
    /// Levenberg-Marquardt stopped without a minimum.
    #[error("the {stage} stage did not converge: {reason}")]
    NoConvergence {
        /// The stage's name.
        stage: &'static str,
        /// Why, in words.
        reason: String,
    },
}

/// Fits the stages the data have sweeps for, from `start` (a sample file's
/// formula, or [`estimate_start`]'s); coefficients of a stage with no data
/// keep the start's values and the stage says why. `start.fnomin` is the
/// nominal load of the result.
pub fn fit_magic_formula(data: &TireTestData, start: &MagicFormula) -> Result<TireFit, TireFitError> {
    check(data)?;
    let (loads, mut sweeps) = checked_sweeps(data)?;
    check_convention(data, &sweeps)?;
    let (mf, mut stages, fitted_entries) = fit_stages(data, &sweeps, mf52_start(start))?;
    let fitted: Vec<Stage> = stages.iter().filter(|s| s.not_fitted.is_none()).map(|s| s.stage).collect();
    let (mut mf, mut coefficients, joint_evaluations) = fit_jointly(data, start, &fitted, &fitted_entries, mf)?;
    if fitted.contains(&Stage::CombinedFy) {
        fold_rvy_sign(&mut mf, &mut coefficients, start.rvy6 > 0.0);
    }
    coefficients.sort_by_key(|c| Stage::ALL.iter().position(|s| *s == c.stage));
    for report in stages.iter_mut().filter(|s| s.not_fitted.is_none()) {
        let entries: Vec<(usize, Stage)> = fitted_entries.iter().copied().filter(|e| e.1 == report.stage).collect();
        report.rms = Some(rms_of(&mf, data, &entries));
    }
    sweep_errors(&mf, data, &mut sweeps);
    Ok(TireFit { formula: mf, coefficients, stages, sweeps, loads, joint_evaluations })
}

/// The data's loads and sweeps: at least [`MIN_LOADS`] loads, each sweep at
/// least [`MIN_SWEEP_POINTS`] points.
fn checked_sweeps(data: &TireTestData) -> Result<(Vec<f64>, Vec<Sweep>), TireFitError> {
    let loads = loads_of(&data.fz);
    if loads.len() < MIN_LOADS {
        let shown: Vec<String> = loads.iter().map(|l| format!("{l:.0} N")).collect();
        return Err(TireFitError::TooFewLoads { count: loads.len(), loads: shown.join(", ") });
    }
    let sweeps = sweeps_of(data, &loads);
    if let Some(s) = sweeps.iter().find(|s| s.rows.len() < MIN_SWEEP_POINTS) {
        return Err(TireFitError::ShortSweep {
            kind: s.kind.name(),
            first: s.rows.start + 1,
            last: s.rows.end,
            fz: s.fz,
            points: s.rows.len(),
        });
    }
    Ok((loads, sweeps))
}

/// The fit's start as MF 5.2 (what the written file says): an MF 6.x
/// start's own terms (PKY4, the pressure factors, dpi) at their MF 5.2
/// values, or the file would not give the fitted forces; and the
/// equivalent sets folded (module docs): the even coefficients >= 0.
fn mf52_start(start: &MagicFormula) -> MagicFormula {
    let mut mf = start.clone();
    mf.version = Version::Mf52;
    let neutral = MagicFormula::neutral(Version::Mf52);
    for key in super::pacejka::MF6_ONLY {
        if let (Some(c), Some(n)) = (mf.coefficient_mut(key), neutral.coefficient(key)) {
            *c = n;
        }
    }
    mf.dpi = 0.0;
    for key in ["RBX2", "RBY2", "RVY4"] {
        let c = mf.coefficient_mut(key).expect("a key");
        *c = c.abs();
    }
    mf
}

/// Each sweep's RMS error of Fx and Fy (those its kind has) under `mf`.
fn sweep_errors(mf: &MagicFormula, data: &TireTestData, sweeps: &mut [Sweep]) {
    for s in sweeps {
        let rms = |col: &Option<Vec<f64>>, which: usize| {
            col.as_ref().map(|c| {
                let sum: f64 = s
                    .rows
                    .clone()
                    .map(|i| {
                        let f = mf.forces(data.alpha[i], data.kappa[i], data.fz[i]);
                        (if which == 0 { f.0 } else { f.1 } - c[i]).powi(2)
                    })
                    .sum();
                (sum / s.rows.len() as f64).sqrt()
            })
        };
        s.rms_fx = if s.kind == SweepKind::Lateral { None } else { rms(&data.fx, 0) };
        s.rms_fy = if s.kind == SweepKind::Longitudinal { None } else { rms(&data.fy, 1) };
    }
}

/// A stage that was not fitted, and why.
fn not_fitted(stage: Stage, why: String) -> StageReport {
    StageReport { stage, points: 0, rms: None, evaluations: 0, not_fitted: Some(why) }
}

/// The data's cornering stiffness must be negative (ISO: Fy = Ky alpha,
/// Ky < 0) and its slip stiffness positive; else the message says what the
/// data show and what to do.
fn check_convention(data: &TireTestData, sweeps: &[Sweep]) -> Result<(), TireFitError> {
    let slope = |kind: SweepKind, force: &[f64], slip: &[f64]| {
        let (mut sxy, mut sxx) = (0.0, 0.0);
        for s in sweeps.iter().filter(|s| s.kind == kind) {
            for i in s.rows.clone().filter(|&i| slip[i].abs() < 0.02) {
                sxy += slip[i] * force[i] / data.fz[i];
                sxx += slip[i] * slip[i];
            }
        }
        (sxx > 0.0).then(|| sxy / sxx)
    };
    if let Some(k) = data.fy.as_deref().and_then(|fy| slope(SweepKind::Lateral, fy, &data.alpha))
        && k > 0.0
    {
        return Err(TireFitError::Convention(format!(
            "the lateral force rises with the slip angle (dFy/dalpha = {:.3} Fz per rad near 0): in the ISO convention of a .tir file (PKY1 < 0) it falls; SAE data (--convention sae) or a slip angle of the other sign?",
            k
        )));
    }
    if let Some(k) = data.fx.as_deref().and_then(|fx| slope(SweepKind::Longitudinal, fx, &data.kappa))
        && k < 0.0
    {
        return Err(TireFitError::Convention(format!(
            "the longitudinal force falls with the slip ratio (dFx/dkappa = {:.3} Fz near 0): a driving slip (kappa > 0) pushes the tyre forward (Fx > 0) in both ISO and SAE; a slip ratio of the other sign?",
            k
        )));
    }
    Ok(())
}

/// The coefficients of `stages` (key, lower bound, upper bound, primary).
fn table_of(stages: &[Stage]) -> Vec<(&'static str, f64, f64, bool)> {
    stages.iter().flat_map(|s| s.coefficients().iter().copied()).collect()
}
