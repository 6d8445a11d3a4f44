//! The estimates at the optimum: each parameter's standard error (the HAC
//! sandwich of [`crate::uncertainty`], and what independent residuals would
//! give), whether the data determine it, and the correlations, all in the
//! parameters' own units.

use super::problem::Problem;
use super::{FitError, FitSetup, FittedParam, last_failure};
use crate::uncertainty::{ResidualIndex, Uncertainty};
use levenberg_marquardt::LeastSquaresProblem;
use nalgebra::{DMatrix, DVector};

/// What the fit found about its parameters.
pub(super) struct Estimates {
    pub(super) params: Vec<FittedParam>,
    pub(super) correlation: Vec<Vec<Option<f64>>>,
    pub(super) uncertainty: Option<Uncertainty>,
}

/// The covariances of the determined parameters, spread to the full size
/// (NaN rows and columns for the others).
struct Covariances {
    hac: Option<DMatrix<f64>>,
    independent: Option<DMatrix<f64>>,
    uncertainty: Option<Uncertainty>,
}

/// The estimates of `problem` at its optimum, `values` the parameters there
/// and `index` where each residual comes from.
pub(super) fn estimate(
    setup: &FitSetup,
    problem: &Problem<'_>,
    values: &[f64],
    index: &[ResidualIndex],
) -> Result<Estimates, FitError> {
    let r =
        problem.residuals.clone().ok_or_else(|| FitError::Failed("no residuals at the fitted parameters".into()))?;
    let j = jacobian_in_units(setup, problem)?;
    let at_bound: Vec<bool> = setup.params.iter().zip(values).map(|(p, &v)| p.at_bound(v)).collect();
    let jtj = j.transpose() * &j;
    let n = jtj.nrows();
    let largest = (0..n).map(|k| jtj[(k, k)]).fold(0.0f64, f64::max);
    // A parameter the data do not see: a column that is (relatively) zero,
    // or J^T J singular along it. One on a bound is held there, not fitted.
    let mut determined: Vec<bool> =
        (0..n).map(|k| !at_bound[k] && jtj[(k, k)] > 1e-14 * largest && jtj[(k, k)] > 0.0).collect();
    let cov = covariances(&j, &jtj, &r, index, &mut determined);
    let std_error = |c: &Option<DMatrix<f64>>, k: usize| {
        c.as_ref().map(|c| c[(k, k)].sqrt()).filter(|v| v.is_finite() && determined[k])
    };
    let params: Vec<FittedParam> = setup
        .params
        .iter()
        .enumerate()
        .map(|(k, p)| {
            let se = std_error(&cov.hac, k);
            // Worse than 100% of its value, or no error at all: not determined.
            let seen = determined[k] && se.is_some_and(|e| e <= values[k].abs().max(1e-12));
            FittedParam {
                name: p.name.clone(),
                start: p.start,
                value: values[k],
                std_error: se.filter(|_| seen),
                std_error_independent: std_error(&cov.independent, k).filter(|_| seen),
                determined: seen,
                at_bound: at_bound[k],
            }
        })
        .collect();
    let correlation = correlation(cov.hac.as_ref(), &params);
    Ok(Estimates { params, correlation, uncertainty: cov.uncertainty })
}

/// The Jacobian at the optimum with respect to the parameters in their own
/// units (the search's, divided by dvalue/dx).
fn jacobian_in_units(setup: &FitSetup, problem: &Problem<'_>) -> Result<DMatrix<f64>, FitError> {
    let mut j = problem.jacobian().ok_or_else(|| {
        FitError::Failed(format!(
            "a parameter cannot move from the fitted values either way to find its derivative: {}",
            last_failure(problem.failure).unwrap_or_else(|| "the runs failed".into())
        ))
    })?;
    for (k, p) in setup.params.iter().enumerate() {
        let (_, dv) = p.value(problem.x[k]);
        if dv != 0.0 {
            let col = j.column(k) / dv;
            j.set_column(k, &col);
        }
    }
    Ok(j)
}

/// The covariances of the `determined` parameters; where J^T J is singular
/// among them (condition of its unit-diagonal form beyond 1e10) or the
/// sandwich cannot be formed, none of them is determined.
fn covariances(
    j: &DMatrix<f64>,
    jtj: &DMatrix<f64>,
    r: &DVector<f64>,
    index: &[ResidualIndex],
    determined: &mut [bool],
) -> Covariances {
    let none = Covariances { hac: None, independent: None, uncertainty: None };
    let n = jtj.nrows();
    let idx: Vec<usize> = (0..n).filter(|&k| determined[k]).collect();
    if idx.is_empty() {
        return none;
    }
    let sub = DMatrix::from_fn(idx.len(), idx.len(), |a, b| jtj[(idx[a], idx[b])]);
    // Scale to unit diagonal so the condition number means something.
    let d: Vec<f64> = (0..idx.len()).map(|a| sub[(a, a)].sqrt()).collect();
    let scaled = DMatrix::from_fn(idx.len(), idx.len(), |a, b| sub[(a, b)] / (d[a] * d[b]));
    let svd = scaled.svd(false, false);
    let (smax, smin) = (svd.singular_values.max(), svd.singular_values.min());
    let j_sub = DMatrix::from_fn(j.nrows(), idx.len(), |i, a| j[(i, idx[a])]);
    match crate::uncertainty::covariance(&j_sub, r, index) {
        Some(u) if smin > 1e-10 * smax => {
            let spread = |c: &DMatrix<f64>| {
                let mut full = DMatrix::from_element(n, n, f64::NAN);
                for (a, &ka) in idx.iter().enumerate() {
                    for (b, &kb) in idx.iter().enumerate() {
                        full[(ka, kb)] = c[(a, b)];
                    }
                }
                full
            };
            Covariances {
                hac: Some(spread(&u.covariance)),
                independent: Some(spread(&u.independent)),
                uncertainty: Some(u),
            }
        }
        _ => {
            for &k in &idx {
                determined[k] = false;
            }
            none
        }
    }
}

/// The correlation matrix of `cov`, None where a parameter is not
/// determined.
fn correlation(cov: Option<&DMatrix<f64>>, params: &[FittedParam]) -> Vec<Vec<Option<f64>>> {
    let n = params.len();
    (0..n)
        .map(|a| {
            (0..n)
                .map(|b| {
                    let c = cov?;
                    let v = c[(a, b)] / (c[(a, a)] * c[(b, b)]).sqrt();
                    (v.is_finite() && params[a].determined && params[b].determined).then_some(v)
                })
                .collect()
        })
        .collect()
}
