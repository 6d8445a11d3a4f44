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

use super::pacejka::{MagicFormula, Version};
use levenberg_marquardt::{LeastSquaresProblem, LevenbergMarquardt};
use nalgebra::{DMatrix, DVector, Dyn, Owned};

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

/// The sweeps of the data: runs of consecutive rows of one kind at one load
/// (a combined one also at one slip angle); a row with neither slip joins
/// the sweep it is in. Loads are grouped by [`LOAD_GAP`].
fn sweeps_of(data: &TireTestData, loads: &[f64]) -> Vec<Sweep> {
    let load_of = |fz: f64| nearest(loads, fz);
    // Whether row i can be a point of a sweep of `kind` at slip angle
    // `alpha`: a lateral sweep holds kappa at 0, a longitudinal one alpha,
    // a combined one alpha at its value.
    let joins = |kind: SweepKind, alpha: f64, i: usize| match kind {
        SweepKind::Lateral => data.kappa[i].abs() <= PURE_KAPPA,
        SweepKind::Longitudinal => data.alpha[i].abs() <= PURE_ALPHA,
        SweepKind::Combined => (data.alpha[i] - alpha).abs() <= SWEEP_ALPHA_GAP,
    };
    let mut sweeps: Vec<Sweep> = Vec::new();
    for i in 0..data.fz.len() {
        let (a, k) = (data.alpha[i], data.kappa[i]);
        let load = load_of(data.fz[i]);
        if let Some(last) = sweeps.last_mut()
            && load_of(last.fz) == load
            && joins(last.kind, last.alpha, i)
        {
            last.rows.end = i + 1;
            continue;
        }
        let kind = match (a.abs() <= PURE_ALPHA, k.abs() <= PURE_KAPPA) {
            (false, true) => SweepKind::Lateral,
            (true, false) => SweepKind::Longitudinal,
            (false, false) => SweepKind::Combined,
            // Neither slip: the kind of the next row with one.
            (true, true) => match (i + 1 < data.fz.len()).then(|| data.alpha[i + 1].abs() <= PURE_ALPHA) {
                Some(true) => SweepKind::Longitudinal,
                _ => SweepKind::Lateral,
            },
        };
        let mut sweep = Sweep {
            kind,
            fz: loads[load],
            alpha: if kind == SweepKind::Combined { a } else { 0.0 },
            rows: i..i + 1,
            rms_fx: None,
            rms_fy: None,
            peak: 0.0,
        };
        // A sweep's first row can look like another kind (a combined
        // sweep that starts at kappa = 0 reads as lateral): one row alone
        // before this sweep that this sweep can hold is its first.
        if let Some(last) = sweeps.last()
            && last.rows.len() == 1
            && load_of(data.fz[last.rows.start]) == load
            && joins(kind, sweep.alpha, last.rows.start)
        {
            sweep.rows.start = last.rows.start;
            sweeps.pop();
        }
        sweeps.push(sweep);
    }
    for s in &mut sweeps {
        let rows = s.rows.clone();
        let n = rows.len() as f64;
        s.fz = rows.clone().map(|i| data.fz[i]).sum::<f64>() / n;
        if s.kind == SweepKind::Combined {
            s.alpha = rows.clone().map(|i| data.alpha[i]).sum::<f64>() / n;
        }
        let peak =
            |col: &Option<Vec<f64>>| col.as_ref().map_or(0.0, |c| rows.clone().fold(0.0f64, |m, i| m.max(c[i].abs())));
        s.peak = match s.kind {
            SweepKind::Lateral => peak(&data.fy),
            SweepKind::Longitudinal => peak(&data.fx),
            SweepKind::Combined => peak(&data.fx).max(peak(&data.fy)),
        };
    }
    sweeps
}

/// The index of the value of `values` nearest `x`.
fn nearest(values: &[f64], x: f64) -> usize {
    (0..values.len()).min_by(|&i, &j| (values[i] - x).abs().total_cmp(&(values[j] - x).abs())).unwrap_or(0)
}

/// The loads of the test: the rows' Fz sorted and cut where one exceeds the
/// one before by more than [`LOAD_GAP`] of itself; each group's mean, N.
pub fn loads_of(fz: &[f64]) -> Vec<f64> {
    let mut sorted = fz.to_vec();
    sorted.sort_by(f64::total_cmp);
    let mut groups: Vec<(f64, usize)> = Vec::new();
    let mut previous = f64::NEG_INFINITY;
    for &f in &sorted {
        if f - previous > LOAD_GAP * f || groups.is_empty() {
            groups.push((0.0, 0));
        }
        let g = groups.last_mut().expect("pushed");
        g.0 += f;
        g.1 += 1;
        previous = f;
    }
    groups.into_iter().map(|(sum, n)| sum / n as f64).collect()
}

/// Checks the data's shape and values: equal lengths, a force column,
/// finite values, loads > 0 (the error names the 1-based row).
fn check(data: &TireTestData) -> Result<(), TireFitError> {
    let n = data.fz.len();
    let mut columns: Vec<(&'static str, &[f64])> =
        vec![("Fz", &data.fz), ("alpha", &data.alpha), ("kappa", &data.kappa)];
    if let Some(fx) = &data.fx {
        columns.push(("Fx", fx));
    }
    if let Some(fy) = &data.fy {
        columns.push(("Fy", fy));
    }
    if columns.len() == 3 {
        return Err(TireFitError::Shape("the data have no force: a tyre fit needs Fx or Fy (or both)".into()));
    }
    if let Some((name, c)) = columns.iter().find(|(_, c)| c.len() != n) {
        return Err(TireFitError::Shape(format!(
            "{name} has {} rows and Fz {n}: every column needs one value per row",
            c.len()
        )));
    }
    for i in 0..n {
        for (name, c) in &columns {
            if !c[i].is_finite() {
                return Err(TireFitError::BadValue {
                    row: i + 1,
                    column: name,
                    value: format!("{}", c[i]),
                    why: "every value must be a finite number (remove the row, or fill it)",
                });
            }
        }
        if data.fz[i] <= 0.0 {
            return Err(TireFitError::BadValue {
                row: i + 1,
                column: "Fz",
                value: crate::display::short(data.fz[i]),
                why: "the load must be > 0 N in the ISO convention (SAE data, whose load is negative: --convention sae)",
            });
        }
        if data.alpha[i].abs() >= std::f64::consts::FRAC_PI_2 {
            return Err(TireFitError::BadValue {
                row: i + 1,
                column: "alpha",
                value: crate::display::short(data.alpha[i]),
                why: "a slip angle is within +-pi/2 rad (degrees read as radians? --angles deg)",
            });
        }
        if data.kappa[i].abs() > 1.5 {
            return Err(TireFitError::BadValue {
                row: i + 1,
                column: "kappa",
                value: crate::display::short(data.kappa[i]),
                why: "a slip ratio is within +-1.5 (a percentage? divide it by 100)",
            });
        }
    }
    Ok(())
}

/// The force a stage fits at row i, N.
fn model_force(stage: Stage, mf: &MagicFormula, data: &TireTestData, i: usize) -> f64 {
    let (a, k, fz) = (data.alpha[i], data.kappa[i], data.fz[i]);
    match stage {
        Stage::Lateral => mf.fy0(a, fz),
        Stage::Longitudinal => mf.fx0(k, fz),
        Stage::CombinedFx => mf.fx(a, k, fz),
        Stage::CombinedFy => mf.fy(a, k, fz),
    }
}

/// The measured force a stage fits.
fn measured(stage: Stage, data: &TireTestData) -> Option<&[f64]> {
    match stage {
        Stage::Lateral | Stage::CombinedFy => data.fy.as_deref(),
        Stage::Longitudinal | Stage::CombinedFx => data.fx.as_deref(),
    }
}

/// The sweep kind a stage fits.
fn kind_of(stage: Stage) -> SweepKind {
    match stage {
        Stage::Lateral => SweepKind::Lateral,
        Stage::Longitudinal => SweepKind::Longitudinal,
        Stage::CombinedFx | Stage::CombinedFy => SweepKind::Combined,
    }
}

/// One stage's least-squares problem over the coefficients `keys` (indices
/// into the stage's table), searched in the bounded form x.
struct Problem<'a> {
    data: &'a TireTestData,
    /// Each residual's row and the stage whose force it is.
    entries: &'a [(usize, Stage)],
    mf: MagicFormula,
    keys: Vec<(&'static str, f64, f64)>,
    x: DVector<f64>,
}

fn sigmoid(x: f64) -> f64 {
    1.0 / (1.0 + (-x).exp())
}

impl Problem<'_> {
    /// The formula with the coefficients of x.
    fn formula_at(&self, x: &DVector<f64>) -> MagicFormula {
        let mut mf = self.mf.clone();
        for (&(key, lo, hi), &xi) in self.keys.iter().zip(x.iter()) {
            *mf.coefficient_mut(key).expect("a fitted key") = lo + (hi - lo) * sigmoid(xi);
        }
        mf
    }

    /// The weighted residuals (F_model - F) / Fz of a formula.
    fn residuals_of(&self, mf: &MagicFormula) -> DVector<f64> {
        DVector::from_iterator(
            self.entries.len(),
            self.entries.iter().map(|&(i, stage)| {
                let force = measured(stage, self.data).expect("an entry's force is measured");
                (model_force(stage, mf, self.data, i) - force[i]) / self.data.fz[i]
            }),
        )
    }

    /// The Jacobian of the residuals in the coefficients (`in_x`: in the
    /// search variables x instead, by forward differences), central
    /// differences.
    fn jacobian_at(&self, x: &DVector<f64>, in_x: bool) -> DMatrix<f64> {
        let mut j = DMatrix::zeros(self.entries.len(), self.keys.len());
        let base = self.formula_at(x);
        let base_residuals = if in_x { self.residuals_of(&base) } else { DVector::zeros(0) };
        for (c, &(key, lo, hi)) in self.keys.iter().enumerate() {
            let (mut up, mut down) = (base.clone(), base.clone());
            if in_x {
                // The search's Jacobian by forward differences (half the
                // evaluations; its accuracy, about 1e-8 relative, is plenty
                // for the steps).
                let h = 1e-8 * (1.0 + x[c].abs());
                *up.coefficient_mut(key).expect("a fitted key") = lo + (hi - lo) * sigmoid(x[c] + h);
                j.set_column(c, &((self.residuals_of(&up) - &base_residuals) / h));
                continue;
            }
            let h = {
                let p = base.coefficient(key).expect("a fitted key");
                let h = 1e-6 * (1.0 + p.abs());
                *up.coefficient_mut(key).expect("a fitted key") = p + h;
                *down.coefficient_mut(key).expect("a fitted key") = p - h;
                h
            };
            j.set_column(c, &((self.residuals_of(&up) - self.residuals_of(&down)) / (2.0 * h)));
        }
        j
    }
}

impl LeastSquaresProblem<f64, Dyn, Dyn> for Problem<'_> {
    type ResidualStorage = Owned<f64, Dyn>;
    type JacobianStorage = Owned<f64, Dyn, Dyn>;
    type ParameterStorage = Owned<f64, Dyn>;

    fn set_params(&mut self, x: &DVector<f64>) {
        self.x.copy_from(x);
    }

    fn params(&self) -> DVector<f64> {
        self.x.clone()
    }

    fn residuals(&self) -> Option<DVector<f64>> {
        let r = self.residuals_of(&self.formula_at(&self.x));
        r.iter().all(|v| v.is_finite()).then_some(r)
    }

    fn jacobian(&self) -> Option<DMatrix<f64>> {
        let j = self.jacobian_at(&self.x, true);
        j.iter().all(|v| v.is_finite()).then_some(j)
    }
}

/// The search variable of coefficient value p in [lo, hi] (a start on or
/// outside a bound is moved just inside it).
fn to_x(p: f64, lo: f64, hi: f64) -> f64 {
    let u = ((p - lo) / (hi - lo)).clamp(1e-4, 1.0 - 1e-4);
    (u / (1.0 - u)).ln()
}

/// Fits the stages the data have sweeps for, from `start` (a sample file's
/// formula, or [`estimate_start`]'s); coefficients of a stage with no data
/// keep the start's values and the stage says why. `start.fnomin` is the
/// nominal load of the result.
pub fn fit_magic_formula(data: &TireTestData, start: &MagicFormula) -> Result<TireFit, TireFitError> {
    check(data)?;
    let loads = loads_of(&data.fz);
    if loads.len() < MIN_LOADS {
        let shown: Vec<String> = loads.iter().map(|l| format!("{l:.0} N")).collect();
        return Err(TireFitError::TooFewLoads { count: loads.len(), loads: shown.join(", ") });
    }
    let mut sweeps = sweeps_of(data, &loads);
    if let Some(s) = sweeps.iter().find(|s| s.rows.len() < MIN_SWEEP_POINTS) {
        return Err(TireFitError::ShortSweep {
            kind: s.kind.name(),
            first: s.rows.start + 1,
            last: s.rows.end,
            fz: s.fz,
            points: s.rows.len(),
        });
    }
    check_convention(data, &sweeps)?;
    let mut mf = start.clone();
    // The result is MF 5.2 (what the written file says): an MF 6.x start's
    // own terms (PKY4, the pressure factors, dpi) go to their MF 5.2
    // values, or the file would not give the fitted forces.
    mf.version = Version::Mf52;
    let neutral = MagicFormula::neutral(Version::Mf52);
    for key in super::pacejka::MF6_ONLY {
        if let (Some(c), Some(n)) = (mf.coefficient_mut(key), neutral.coefficient(key)) {
            *c = n;
        }
    }
    mf.dpi = 0.0;
    // Equivalent sets folded (module docs): the even coefficients >= 0.
    for key in ["RBX2", "RBY2", "RVY4"] {
        let c = mf.coefficient_mut(key).expect("a key");
        *c = c.abs();
    }
    let rvy6_sign = if start.rvy6 > 0.0 { 1.0 } else { -1.0 };
    let mut coefficients = Vec::new();
    let mut stages: Vec<StageReport> = Vec::new();
    let mut fitted_entries: Vec<(usize, Stage)> = Vec::new();
    let mut joint_evaluations = 0;
    for stage in Stage::ALL {
        let rows: Vec<usize> =
            sweeps.iter().filter(|s| s.kind == kind_of(stage)).flat_map(|s| s.rows.clone()).collect();
        if measured(stage, data).is_none() {
            let force = if matches!(stage, Stage::Lateral | Stage::CombinedFy) { "Fy" } else { "Fx" };
            stages.push(not_fitted(stage, format!("the data have no {force}")));
            continue;
        };
        let needs_pure = matches!(stage, Stage::CombinedFx | Stage::CombinedFy);
        let pure_missing = |s: Stage| stages.iter().any(|r: &StageReport| r.stage == s && r.not_fitted.is_some());
        let reason = if rows.is_empty() {
            Some(format!("the data have no {} sweep", kind_of(stage).name()))
        } else if needs_pure && (pure_missing(Stage::Lateral) || pure_missing(Stage::Longitudinal)) {
            Some("it needs both pure-slip stages fitted first".to_string())
        } else {
            let distinct = loads_of(&rows.iter().map(|&i| data.fz[i]).collect::<Vec<_>>()).len();
            (distinct < MIN_LOADS && !needs_pure)
                .then(|| format!("its sweeps are at {distinct} load(s); the load dependences need {MIN_LOADS}"))
        };
        if let Some(reason) = reason {
            stages.push(not_fitted(stage, reason));
            continue;
        }
        let entries: Vec<(usize, Stage)> = rows.iter().map(|&i| (i, stage)).collect();
        let (fitted, evaluations, _) = fit_entries(stage.name(), data, &entries, stage.coefficients(), &mf, true)?;
        mf = fitted;
        // Its RMS is the joint fit's, set below.
        stages.push(StageReport { stage, points: rows.len(), rms: None, evaluations, not_fitted: None });
        fitted_entries.extend(entries);
    }
    if stages.iter().all(|s| s.not_fitted.is_some()) {
        let why: Vec<String> =
            stages.iter().map(|s| format!("{}: {}", s.stage.name(), s.not_fitted.as_deref().unwrap_or(""))).collect();
        return Err(TireFitError::Nothing(format!("no stage could be fitted ({})", why.join("; "))));
    }
    // Each force's fitted stages' coefficients together over all their
    // data: each stage's fit held the others' coefficients, so its errors
    // leaked into the next (the combined weights made up for the pure
    // curves'), and only a joint fit's covariance carries every
    // coefficient's uncertainty. Fx (pure longitudinal and combined Fx) and
    // Fy (pure lateral and combined Fy) share no coefficient: two joint
    // fits, exactly the one of both.
    let fitted: Vec<Stage> = stages.iter().filter(|s| s.not_fitted.is_none()).map(|s| s.stage).collect();
    for block in [[Stage::Lateral, Stage::CombinedFy], [Stage::Longitudinal, Stage::CombinedFx]] {
        let block: Vec<Stage> = block.into_iter().filter(|s| fitted.contains(s)).collect();
        if block.is_empty() {
            continue;
        }
        let entries: Vec<(usize, Stage)> = fitted_entries.iter().copied().filter(|e| block.contains(&e.1)).collect();
        let table = table_of(&block);
        // One start, the stages' result. (Tried: the combined stage fitted
        // again from three other shapes and curvatures, C, E = (1.3, 0.6),
        // (1.0, 0.6), (1.3, -0.5), and from the sample file's own; on the
        // generated data every one ended in the same minimum, in three
        // times the time.)
        let (joint, used, errors) = fit_entries("joint", data, &entries, &table, &mf, false)?;
        joint_evaluations += used;
        for key in table.iter().map(|c| c.0) {
            *mf.coefficient_mut(key).expect("a key") = joint.coefficient(key).expect("a key");
        }
        let determined = determined_coefficients(&errors);
        for ((&(key, lo, hi, _), u), determined) in table.iter().zip(errors.uncertainties).zip(determined) {
            let stage = *block.iter().find(|s| s.coefficients().iter().any(|c| c.0 == key)).expect("a stage's key");
            coefficients.push(FittedCoefficient {
                key,
                stage,
                value: joint.coefficient(key).expect("a key"),
                start: start.coefficient(key).expect("a key"),
                bounds: (lo, hi),
                determined,
                std_error: u.std_error,
                at_bound: u.at_bound,
                correlated: u.correlated,
            });
        }
    }
    if fitted.contains(&Stage::CombinedFy) && mf.rvy6 != 0.0 && (mf.rvy6 > 0.0) != (rvy6_sign > 0.0) {
        for key in ["RVY1", "RVY2", "RVY6"] {
            *mf.coefficient_mut(key).expect("a key") *= -1.0;
        }
        for c in coefficients.iter_mut().filter(|c| matches!(c.key, "RVY1" | "RVY2" | "RVY6")) {
            c.value = -c.value;
            c.correlated = c.correlated.map(|(k, r)| {
                // A flipped coefficient's correlation with an unflipped one
                // changes sign.
                let both = matches!(k, "RVY1" | "RVY2" | "RVY6");
                (k, if both { r } else { -r })
            });
        }
        for c in coefficients.iter_mut().filter(|c| {
            !matches!(c.key, "RVY1" | "RVY2" | "RVY6")
                && c.correlated.is_some_and(|(k, _)| matches!(k, "RVY1" | "RVY2" | "RVY6"))
        }) {
            c.correlated = c.correlated.map(|(k, r)| (k, -r));
        }
    }
    coefficients.sort_by_key(|c| Stage::ALL.iter().position(|s| *s == c.stage));
    for report in stages.iter_mut().filter(|s| s.not_fitted.is_none()) {
        let entries: Vec<(usize, Stage)> = fitted_entries.iter().copied().filter(|e| e.1 == report.stage).collect();
        report.rms = Some(rms_of(&mf, data, &entries));
    }
    for s in &mut sweeps {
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
    Ok(TireFit { formula: mf, coefficients, stages, sweeps, loads, joint_evaluations })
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

/// Minimises over the coefficients of `table` on the residuals `entries`:
/// the primary ones first (when `primary_first`), then all of them; the
/// formula, the evaluations used, and each coefficient's standard error
/// and whether it is at a bound.
fn fit_entries(
    name: &'static str,
    data: &TireTestData,
    entries: &[(usize, Stage)],
    table: &[(&'static str, f64, f64, bool)],
    mf: &MagicFormula,
    primary_first: bool,
) -> Result<(MagicFormula, usize, Errors), TireFitError> {
    let mut current = mf.clone();
    let mut evaluations = 0;
    let phases: &[bool] = if primary_first { &[true, false] } else { &[false] };
    let bounded = |primary_only: bool| -> Vec<(&'static str, f64, f64)> {
        table.iter().filter(|c| c.3 || !primary_only).map(|&(k, lo, hi, _)| (k, lo, hi)).collect()
    };
    let x_of = |mf: &MagicFormula, keys: &[(&'static str, f64, f64)]| {
        DVector::from_iterator(
            keys.len(),
            keys.iter().map(|&(k, lo, hi)| to_x(mf.coefficient(k).expect("a key"), lo, hi)),
        )
    };
    for &primary_only in phases {
        let keys = bounded(primary_only);
        let x = x_of(&current, &keys);
        let problem = Problem { data, entries, mf: current.clone(), keys, x };
        let (problem, report) = LevenbergMarquardt::new().with_patience(200).minimize(problem);
        evaluations += report.number_of_evaluations;
        if !report.termination.was_successful() {
            return Err(TireFitError::NoConvergence { stage: name, reason: format!("{:?}", report.termination) });
        }
        current = problem.formula_at(&problem.x);
    }
    // Standard errors in the coefficients themselves, at the solution.
    let keys = bounded(false);
    let x = x_of(&current, &keys);
    let problem = Problem { data, entries, mf: current.clone(), keys: keys.clone(), x };
    let at_bound: Vec<bool> = keys
        .iter()
        .map(|&(k, lo, hi)| {
            let p = current.coefficient(k).expect("a key");
            (p - lo) <= 1e-6 * (hi - lo) || (hi - p) <= 1e-6 * (hi - lo)
        })
        .collect();
    let r = problem.residuals_of(&current);
    let (n, k) = (entries.len(), keys.len());
    let s2 = if n > k { r.norm_squared() / (n - k) as f64 } else { f64::NAN };
    // The covariance over every coefficient, those at a bound too (the
    // Jacobian is defined there): a coefficient that leans on one at a
    // bound is then seen to (the errors of the free ones alone would be
    // conditional on the bound, and too small).
    let free: Vec<usize> = (0..k).collect();
    let j = problem.jacobian_at(&problem.x, false).select_columns(&free);
    let covariance = (j.transpose() * &j).try_inverse().filter(|c| c.iter().all(|v| v.is_finite()));
    let errors = (0..k)
        .map(|c| {
            let slot = free.iter().position(|&f| f == c);
            let std_error = slot.filter(|_| !at_bound[c]).and_then(|slot| {
                let var = covariance.as_ref()?[(slot, slot)] * s2;
                (var.is_finite() && var >= 0.0).then(|| var.sqrt())
            });
            // Its strongest correlation with another coefficient.
            let correlated = slot.zip(covariance.as_ref()).and_then(|(a, cov)| {
                (0..free.len())
                    .filter(|&b| b != a)
                    .map(|b| (keys[free[b]].0, cov[(a, b)] / (cov[(a, a)] * cov[(b, b)]).sqrt()))
                    .max_by(|x, y| x.1.abs().total_cmp(&y.1.abs()))
            });
            Uncertainty { std_error, at_bound: at_bound[c], correlated }
        })
        .collect();
    let correlation =
        covariance.map(|cov| DMatrix::from_fn(k, k, |a, b| cov[(a, b)] / (cov[(a, a)] * cov[(b, b)]).sqrt()));
    Ok((current, evaluations, Errors { uncertainties: errors, correlation }))
}

/// The coefficients' uncertainties, and their correlation matrix (None
/// where J^T J is singular).
struct Errors {
    uncertainties: Vec<Uncertainty>,
    correlation: Option<DMatrix<f64>>,
}

/// Which coefficients the data determine ([`FittedCoefficient::determined`]):
/// a standard error and no |correlation| of [`MAX_CORRELATION`] with
/// another; then, until nothing changes, none of [`CLUSTER_CORRELATION`]
/// with one that is not determined.
fn determined_coefficients(errors: &Errors) -> Vec<bool> {
    let mut determined: Vec<bool> = errors
        .uncertainties
        .iter()
        .map(|u| u.std_error.is_some() && u.correlated.is_none_or(|c| c.1.abs() < MAX_CORRELATION))
        .collect();
    let Some(r) = &errors.correlation else { return vec![false; determined.len()] };
    loop {
        let undetermined: Vec<usize> = (0..determined.len()).filter(|&c| !determined[c]).collect();
        let newly: Vec<usize> = (0..determined.len())
            .filter(|&c| determined[c] && undetermined.iter().any(|&u| r[(c, u)].abs() >= CLUSTER_CORRELATION))
            .collect();
        if newly.is_empty() {
            return determined;
        }
        for c in newly {
            determined[c] = false;
        }
    }
}

/// A fitted coefficient's standard error, whether it is at a bound, and
/// its strongest correlation with another (key, correlation).
struct Uncertainty {
    std_error: Option<f64>,
    at_bound: bool,
    correlated: Option<(&'static str, f64)>,
}

/// The RMS (N) of a stage's force against the data over its entries.
fn rms_of(mf: &MagicFormula, data: &TireTestData, entries: &[(usize, Stage)]) -> f64 {
    let sum: f64 = entries
        .iter()
        .map(|&(i, stage)| (model_force(stage, mf, data, i) - measured(stage, data).expect("measured")[i]).powi(2))
        .sum();
    (sum / entries.len() as f64).sqrt()
}

/// A start for the fit read from the data, as tyre engineers read one off
/// the curves (Pacejka sec. 4.3.2): at each load of the pure sweeps, the
/// peak D = max |F|, the slope at zero slip K (a line through the points
/// within 0.02 of zero) and the asymptote y_a (the mean |F| at the largest
/// slips); the friction's load dependence (PDY1, PDY2 or PDX1, PDX2) by a
/// line through the loads' peaks over dfz; C = 1 + (1 - (2/pi) asin(y_a /
/// D)); B = K / (C D); E from the peak's slip x_m, where C atan(B x_m - E
/// (B x_m - atan(B x_m))) = pi/2. The cornering stiffness's PKY2 starts at
/// 2 (PKY1 from K at the nominal load), the slip stiffness's PKX2 and PKX3
/// at 0, shifts at 0; the combined-slip weights start at the values common
/// to published passenger-car sets (RBX1 10, RBX2 10, RCX1 1, RBY1 7,
/// RBY2 5, RCY1 1, RVY4 10, RVY5 1.9, RVY6 -10). The longitudinal coefficients of
/// data with no longitudinal sweep start (and stay) at generic values
/// (PCX1 1.65, PDX1 1, PKX1 20), flagged as not fitted.
///
/// `fnomin` (N) is the nominal load: given, or the middle load of the test.
pub fn estimate_start(data: &TireTestData, fnomin: Option<f64>) -> Result<MagicFormula, TireFitError> {
    check(data)?;
    let loads = loads_of(&data.fz);
    let fnomin = fnomin.unwrap_or_else(|| (loads[loads.len() / 2] / 10.0).round() * 10.0);
    let sweeps = sweeps_of(data, &loads);
    let mut mf = MagicFormula::neutral(Version::Mf52);
    mf.fnomin = fnomin;
    for (key, value) in [
        ("PCX1", 1.65),
        ("PDX1", 1.0),
        ("PKX1", 20.0),
        ("PCY1", 1.3),
        ("PDY1", 1.0),
        ("PKY1", -20.0),
        ("PKY2", 2.0),
        ("RBX1", 10.0),
        ("RBX2", 10.0),
        ("RCX1", 1.0),
        ("RBY1", 7.0),
        ("RBY2", 5.0),
        ("RCY1", 1.0),
        ("RVY4", 10.0),
        ("RVY5", 1.9),
        ("RVY6", -10.0),
    ] {
        *mf.coefficient_mut(key).expect("a key") = value;
    }
    let fz0 = fnomin;
    let read = |kind: SweepKind, force: &[f64], slip: &[f64]| -> Option<Curve> {
        // Per load: (dfz, mu, K / Fz, C, x_m).
        let mut per_load: Vec<(f64, f64, f64, f64, f64, f64)> = Vec::new();
        for &load in &loads {
            let rows: Vec<usize> = sweeps
                .iter()
                .filter(|s| s.kind == kind && (s.fz - load).abs() <= LOAD_GAP * load)
                .flat_map(|s| s.rows.clone())
                .collect();
            if rows.len() < MIN_SWEEP_POINTS {
                continue;
            }
            let peak_row = *rows.iter().max_by(|&&i, &&j| force[i].abs().total_cmp(&force[j].abs()))?;
            let d = force[peak_row].abs();
            let x_m = slip[peak_row].abs();
            let (mut sxy, mut sxx) = (0.0, 0.0);
            let near: Vec<usize> = rows.iter().copied().filter(|&i| slip[i].abs() < 0.02).collect();
            for &i in &near {
                sxy += slip[i] * force[i];
                sxx += slip[i] * slip[i];
            }
            let smax = rows.iter().fold(0.0f64, |m, &i| m.max(slip[i].abs()));
            let ends: Vec<f64> =
                rows.iter().filter(|&&i| slip[i].abs() >= 0.9 * smax).map(|&i| force[i].abs()).collect();
            let ya = ends.iter().sum::<f64>() / ends.len().max(1) as f64;
            if near.len() < 2 || sxx <= 0.0 || d <= 0.0 {
                continue;
            }
            let c = 1.0 + (1.0 - std::f64::consts::FRAC_2_PI * (ya / d).min(0.999).asin());
            per_load.push(((load - fz0) / fz0, d / load, sxy / sxx, c.clamp(1.05, 2.0), x_m, load));
        }
        if per_load.is_empty() {
            return None;
        }
        // The friction's line over dfz (a single load: flat).
        let n = per_load.len() as f64;
        let (mx, my) = (per_load.iter().map(|p| p.0).sum::<f64>() / n, per_load.iter().map(|p| p.1).sum::<f64>() / n);
        let sxx: f64 = per_load.iter().map(|p| (p.0 - mx).powi(2)).sum();
        let slope = if sxx > 0.0 { per_load.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum::<f64>() / sxx } else { 0.0 };
        let nominal = per_load.iter().min_by(|a, b| a.0.abs().total_cmp(&b.0.abs())).copied()?;
        let (_, _, k, c, x_m, load) = nominal;
        let mu = my - slope * mx;
        let d = (mu + slope * nominal.0) * load;
        let b = k.abs() / (c * d);
        let bx = b * x_m;
        let e = if bx > (bx).atan() { (bx - (std::f64::consts::FRAC_PI_2 / c).tan()) / (bx - bx.atan()) } else { 0.0 };
        Some(Curve { mu, mu_slope: slope, stiffness: k, load, c, e: e.clamp(-5.0, 0.9) })
    };
    if let Some(fy) = data.fy.as_deref()
        && let Some(curve) = read(SweepKind::Lateral, fy, &data.alpha)
    {
        mf.pdy1 = curve.mu.max(0.06);
        mf.pdy2 = curve.mu_slope.clamp(-1.9, 1.9);
        mf.pcy1 = curve.c;
        mf.pey1 = curve.e;
        let shape = (2.0 * (curve.load / (mf.pky2 * fz0)).atan()).sin();
        mf.pky1 = (curve.stiffness / (fz0 * shape)).clamp(-190.0, -0.2);
    }
    if let Some(fx) = data.fx.as_deref()
        && let Some(curve) = read(SweepKind::Longitudinal, fx, &data.kappa)
    {
        mf.pdx1 = curve.mu.max(0.06);
        mf.pdx2 = curve.mu_slope.clamp(-1.9, 1.9);
        mf.pcx1 = curve.c;
        mf.pex1 = curve.e;
        mf.pkx1 = (curve.stiffness / curve.load).clamp(0.2, 190.0);
    }
    Ok(mf)
}

/// A pure-slip curve's shape read off the data at its nominal load.
struct Curve {
    /// Friction at the nominal load and its slope over dfz.
    mu: f64,
    mu_slope: f64,
    /// The slope at zero slip, N per unit slip, at `load`.
    stiffness: f64,
    load: f64,
    c: f64,
    e: f64,
}

/// A tyre test programme as a rig runs it: at each load a pure lateral
/// sweep, a pure longitudinal sweep and a longitudinal sweep at each of the
/// combined slip angles, each of `points` points evenly spaced, with
/// Gaussian noise of standard deviation `noise` times the sweep's peak
/// |force| added to every measured force (a fixed-seed xorshift generator,
/// so a programme gives the same data every time).
#[derive(Clone, Debug, PartialEq)]
pub struct TestProgramme {
    /// The loads, N.
    pub loads: Vec<f64>,
    /// Lateral sweeps from -alpha_max to alpha_max, rad.
    pub alpha_max: f64,
    /// Longitudinal sweeps from -kappa_max to kappa_max.
    pub kappa_max: f64,
    /// The slip angles of the combined sweeps, rad.
    pub combined_alphas: Vec<f64>,
    /// Points per sweep.
    pub points: usize,
    /// Noise as a fraction of each sweep's peak force.
    pub noise: f64,
    /// The generator's seed.
    pub seed: u64,
}

impl TestProgramme {
    /// Loads 0.5, 0.8, 1.1 and 1.4 times FNOMIN, alpha to 15 deg, kappa to
    /// 0.4, combined at -8, -4, -2, 2, 4 and 8 deg, 101 points a sweep,
    /// noise 0.5% of the peak.
    pub fn standard(fnomin: f64) -> Self {
        TestProgramme {
            loads: [0.5, 0.8, 1.1, 1.4].iter().map(|f| f * fnomin).collect(),
            alpha_max: 15f64.to_radians(),
            kappa_max: 0.4,
            combined_alphas: [-8.0, -4.0, -2.0, 2.0, 4.0, 8.0].iter().map(|a: &f64| a.to_radians()).collect(),
            points: 101,
            noise: 0.005,
            seed: 7,
        }
    }

    /// The programme's data from `mf`: rows sweep by sweep (ISO-W, SI).
    pub fn run(&self, mf: &MagicFormula) -> TireTestData {
        let mut state = self.seed.max(1);
        let mut gauss = move || {
            let mut uniform = || {
                state ^= state << 13;
                state ^= state >> 7;
                state ^= state << 17;
                (state >> 11) as f64 / (1u64 << 53) as f64
            };
            let (u1, u2) = (uniform().max(1e-300), uniform());
            (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
        };
        let mut data = TireTestData { fx: Some(Vec::new()), fy: Some(Vec::new()), ..TireTestData::default() };
        let span = |max: f64, i: usize| -max + 2.0 * max * i as f64 / (self.points - 1) as f64;
        for &fz in &self.loads {
            let mut sweeps: Vec<Vec<(f64, f64)>> =
                vec![(0..self.points).map(|i| (span(self.alpha_max, i), 0.0)).collect()];
            sweeps.push((0..self.points).map(|i| (0.0, span(self.kappa_max, i))).collect());
            for &a in &self.combined_alphas {
                sweeps.push((0..self.points).map(|i| (a, span(self.kappa_max, i))).collect());
            }
            for sweep in sweeps {
                let forces: Vec<(f64, f64)> = sweep.iter().map(|&(a, k)| mf.forces(a, k, fz)).collect();
                let peak = forces.iter().fold(0.0f64, |m, f| m.max(f.0.abs()).max(f.1.abs()));
                for (&(a, k), &(fx, fy)) in sweep.iter().zip(&forces) {
                    data.fz.push(fz);
                    data.alpha.push(a);
                    data.kappa.push(k);
                    let (nx, ny) = (gauss(), gauss());
                    data.fx.as_mut().expect("set").push(fx + self.noise * peak * nx);
                    data.fy.as_mut().expect("set").push(fy + self.noise * peak * ny);
                }
            }
        }
        data
    }
}
