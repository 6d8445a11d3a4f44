//! One least-squares fit of a set of coefficients to a set of rows: the
//! model's force, the problem Levenberg-Marquardt solves (bounded by a
//! logistic map), its standard errors and which coefficients the data fix.

use super::*;
use levenberg_marquardt::{LeastSquaresProblem, LevenbergMarquardt};
use nalgebra::{DMatrix, DVector, Dyn, Owned};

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
pub(super) fn measured(stage: Stage, data: &TireTestData) -> Option<&[f64]> {
    match stage {
        Stage::Lateral | Stage::CombinedFy => data.fy.as_deref(),
        Stage::Longitudinal | Stage::CombinedFx => data.fx.as_deref(),
    }
}

/// The sweep kind a stage fits.
pub(super) fn kind_of(stage: Stage) -> SweepKind {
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

/// Minimises over the coefficients of `table` on the residuals `entries`:
/// the primary ones first (when `primary_first`), then all of them; the
/// formula, the evaluations used, and each coefficient's standard error
/// and whether it is at a bound.
pub(super) fn fit_entries(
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
    let errors = errors_at(data, entries, &current, &bounded(false));
    Ok((current, evaluations, errors))
}

/// Standard errors in the coefficients `keys` themselves, at the solution
/// `current`, over `entries` of `data`: s^2 (J^T J)^-1 over every
/// coefficient, those at a bound too (the Jacobian is defined there), so
/// that a coefficient that leans on one at a bound is seen to (the errors of
/// the free ones alone would be conditional on the bound, and too small);
/// one at a bound has none. Each one's strongest correlation, and the
/// correlation matrix.
fn errors_at(
    data: &TireTestData,
    entries: &[(usize, Stage)],
    current: &MagicFormula,
    keys: &[(&'static str, f64, f64)],
) -> Errors {
    let keys = keys.to_vec();
    let x = DVector::from_iterator(
        keys.len(),
        keys.iter().map(|&(k, lo, hi)| to_x(current.coefficient(k).expect("a key"), lo, hi)),
    );
    let problem = Problem { data, entries, mf: current.clone(), keys: keys.clone(), x };
    let at_bound: Vec<bool> = keys
        .iter()
        .map(|&(k, lo, hi)| {
            let p = current.coefficient(k).expect("a key");
            (p - lo) <= 1e-6 * (hi - lo) || (hi - p) <= 1e-6 * (hi - lo)
        })
        .collect();
    let r = problem.residuals_of(current);
    let (n, k) = (entries.len(), keys.len());
    let s2 = if n > k { r.norm_squared() / (n - k) as f64 } else { f64::NAN };
    let free: Vec<usize> = (0..k).collect();
    let j = problem.jacobian_at(&problem.x, false).select_columns(&free);
    let covariance = (j.transpose() * &j).try_inverse().filter(|c| c.iter().all(|v| v.is_finite()));
    let uncertainties = (0..k)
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
    Errors { uncertainties, correlation }
}

/// The coefficients' uncertainties, and their correlation matrix (None
/// where J^T J is singular).
pub(super) struct Errors {
    pub(super) uncertainties: Vec<Uncertainty>,
    correlation: Option<DMatrix<f64>>,
}

/// Which coefficients the data determine ([`FittedCoefficient::determined`]):
/// a standard error and no |correlation| of [`MAX_CORRELATION`] with
/// another; then, until nothing changes, none of [`CLUSTER_CORRELATION`]
/// with one that is not determined.
pub(super) fn determined_coefficients(errors: &Errors) -> Vec<bool> {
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
pub(super) struct Uncertainty {
    pub(super) std_error: Option<f64>,
    pub(super) at_bound: bool,
    pub(super) correlated: Option<(&'static str, f64)>,
}

/// The RMS (N) of a stage's force against the data over its entries.
pub(super) fn rms_of(mf: &MagicFormula, data: &TireTestData, entries: &[(usize, Stage)]) -> f64 {
    let sum: f64 = entries
        .iter()
        .map(|&(i, stage)| (model_force(stage, mf, data, i) - measured(stage, data).expect("measured")[i]).powi(2))
        .sum();
    (sum / entries.len() as f64).sqrt()
}
