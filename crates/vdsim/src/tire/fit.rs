//! Fitting the Fiala tire to lateral-force data: the Ca, mu_peak and
//! mu_slide whose [`lateral_force`] is closest, in least squares, to given
//! (alpha, Fy) points at one load; to compare a Magic Formula tire (or a
//! measured curve) with the course's model.
//!
//! Minimises sum_i (Fy_fiala(alpha_i; Ca, mu_peak, mu_slide, Fz) - Fy_i)^2
//! by Levenberg-Marquardt (the `levenberg-marquardt` crate) over
//! p = (ln Ca, ln mu_peak, logit(mu_slide / mu_peak)), so that Ca > 0,
//! mu_peak > 0 and 0 < mu_slide < mu_peak hold everywhere it searches. The
//! Jacobian is by central differences. The start is read from the data: the
//! slope at the sample nearest alpha = 0 (Ca), the largest |Fy| / Fz
//! (mu_peak) and the mean |Fy| / Fz at the two ends (mu_slide).

use super::fiala::lateral_force;
use levenberg_marquardt::{LeastSquaresProblem, LevenbergMarquardt};
use nalgebra::{DMatrix, DVector, Dyn, Owned, U3, Vector3};

/// The Fiala parameters closest to the data at one load, and how close.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FialaFit {
    /// Load of the data, N.
    pub fz: f64,
    /// Cornering stiffness Ca, N/rad.
    pub ca: f64,
    /// Peak friction coefficient mu_peak.
    pub mu_peak: f64,
    /// Sliding friction coefficient mu_slide (< mu_peak).
    pub mu_slide: f64,
    /// Root-mean-square error of the fitted curve against the data, N.
    pub rms: f64,
    /// Largest |error| of the fitted curve against the data, N.
    pub max_error: f64,
    /// Number of residual evaluations Levenberg-Marquardt used.
    pub evaluations: usize,
}

/// Why a fit could not be made.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum FitError {
    /// Fewer than 4 points, or alpha and Fy of different lengths.
    #[error("a Fiala fit needs at least 4 points of (alpha, Fy) of equal length; got {alpha} and {fy}")]
    TooFewPoints {
        /// Number of slip angles.
        alpha: usize,
        /// Number of forces.
        fy: usize,
    },
    /// A value that is not finite, or a load that is not positive.
    #[error("a Fiala fit needs finite data and a load > 0 N: {what}")]
    BadData {
        /// Which value.
        what: String,
    },
    /// Levenberg-Marquardt stopped without a minimum.
    #[error("the Fiala fit at Fz = {fz} N did not converge: {reason}")]
    NoConvergence {
        /// Load, N.
        fz: f64,
        /// The optimiser's reason.
        reason: String,
    },
}

/// The Fiala parameters (Ca in N/rad, mu_peak, mu_slide) of the search
/// parameters p.
fn unpack(p: &Vector3<f64>) -> (f64, f64, f64) {
    let (ca, mu_peak) = (p[0].exp(), p[1].exp());
    (ca, mu_peak, mu_peak / (1.0 + (-p[2]).exp()))
}

/// The least-squares problem: residuals Fy_fiala - Fy at each point.
struct Problem<'a> {
    alpha: &'a [f64],
    fy: &'a [f64],
    fz: f64,
    p: Vector3<f64>,
}

impl Problem<'_> {
    fn residuals_at(&self, p: &Vector3<f64>) -> DVector<f64> {
        let (ca, mu_peak, mu_slide) = unpack(p);
        DVector::from_iterator(
            self.alpha.len(),
            self.alpha.iter().zip(self.fy).map(|(&a, &f)| lateral_force(ca, mu_peak, mu_slide, a, self.fz) - f),
        )
    }
}

impl LeastSquaresProblem<f64, Dyn, U3> for Problem<'_> {
    type ResidualStorage = Owned<f64, Dyn>;
    type JacobianStorage = Owned<f64, Dyn, U3>;
    type ParameterStorage = Owned<f64, U3>;

    fn set_params(&mut self, p: &Vector3<f64>) {
        self.p = *p;
    }

    fn params(&self) -> Vector3<f64> {
        self.p
    }

    fn residuals(&self) -> Option<DVector<f64>> {
        let r = self.residuals_at(&self.p);
        r.iter().all(|v| v.is_finite()).then_some(r)
    }

    fn jacobian(&self) -> Option<nalgebra::OMatrix<f64, Dyn, U3>> {
        let mut j = DMatrix::zeros(self.alpha.len(), 3);
        for k in 0..3 {
            let h = 1e-7 * (1.0 + self.p[k].abs());
            let (mut up, mut down) = (self.p, self.p);
            up[k] += h;
            down[k] -= h;
            let column = (self.residuals_at(&up) - self.residuals_at(&down)) / (2.0 * h);
            j.set_column(k, &column);
        }
        let j: nalgebra::OMatrix<f64, Dyn, U3> = j.fixed_columns::<3>(0).into_owned();
        j.iter().all(|v| v.is_finite()).then_some(j)
    }
}

/// The Fiala tire closest to the points (`alpha` in rad, `fy` in N) at
/// load `fz` (N), by least squares (see the module docs).
pub fn fit_fiala(alpha: &[f64], fy: &[f64], fz: f64) -> Result<FialaFit, FitError> {
    if alpha.len() < 4 || alpha.len() != fy.len() {
        return Err(FitError::TooFewPoints { alpha: alpha.len(), fy: fy.len() });
    }
    if !(fz.is_finite() && fz > 0.0) {
        return Err(FitError::BadData { what: format!("Fz = {}", crate::display::short(fz)) });
    }
    if let Some(i) = alpha.iter().zip(fy).position(|(a, f)| !(a.is_finite() && f.is_finite())) {
        return Err(FitError::BadData { what: format!("point {i}: alpha = {}, Fy = {}", alpha[i], fy[i]) });
    }
    let p0 = start(alpha, fy, fz);
    let (problem, report) = LevenbergMarquardt::new().with_patience(200).minimize(Problem { alpha, fy, fz, p: p0 });
    if !report.termination.was_successful() {
        return Err(FitError::NoConvergence { fz, reason: format!("{:?}", report.termination) });
    }
    let (ca, mu_peak, mu_slide) = unpack(&problem.p);
    let r = problem.residuals_at(&problem.p);
    Ok(FialaFit {
        fz,
        ca,
        mu_peak,
        mu_slide,
        rms: (r.norm_squared() / r.len() as f64).sqrt(),
        max_error: r.amax(),
        evaluations: report.number_of_evaluations,
    })
}

/// The start of the search, read from the data.
fn start(alpha: &[f64], fy: &[f64], fz: f64) -> Vector3<f64> {
    // Ca: the secant through the neighbours of the point nearest alpha = 0.
    let mut order: Vec<usize> = (0..alpha.len()).collect();
    order.sort_by(|&i, &j| alpha[i].total_cmp(&alpha[j]));
    let nearest =
        (0..order.len()).min_by(|&a, &b| alpha[order[a]].abs().total_cmp(&alpha[order[b]].abs())).unwrap_or(0);
    let (lo, hi) = (order[nearest.saturating_sub(1)], order[(nearest + 1).min(order.len() - 1)]);
    let slope = if alpha[hi] > alpha[lo] { -(fy[hi] - fy[lo]) / (alpha[hi] - alpha[lo]) } else { 0.0 };
    let peak = fy.iter().fold(0.0f64, |m, f| m.max(f.abs())) / fz;
    let ends = (fy[order[0]].abs() + fy[order[order.len() - 1]].abs()) / (2.0 * fz);
    let ca = if slope > 0.0 { slope } else { 10.0 * fz };
    let mu_peak = if peak > 0.0 { peak } else { 1.0 };
    let ratio = (ends / mu_peak).clamp(0.05, 0.98);
    Vector3::new(ca.ln(), mu_peak.ln(), (ratio / (1.0 - ratio)).ln())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn samples(ca: f64, mu_peak: f64, mu_slide: f64, fz: f64) -> (Vec<f64>, Vec<f64>) {
        let alpha: Vec<f64> = (0..401).map(|i| -0.5 + i as f64 / 400.0).collect();
        let fy = alpha.iter().map(|&a| lateral_force(ca, mu_peak, mu_slide, a, fz)).collect();
        (alpha, fy)
    }

    #[test]
    fn data_from_a_fiala_tire_give_back_its_parameters() {
        for (ca, mu_peak, mu_slide, fz) in
            [(85000.0, 1.05, 0.9, 4850.0), (180000.0, 1.2, 0.8, 4260.0), (40000.0, 0.7, 0.35, 2000.0)]
        {
            let (alpha, fy) = samples(ca, mu_peak, mu_slide, fz);
            let fit = fit_fiala(&alpha, &fy, fz).unwrap();
            let close = |got: f64, want: f64| (got - want).abs() <= 1e-8 * want;
            assert!(close(fit.ca, ca) && close(fit.mu_peak, mu_peak) && close(fit.mu_slide, mu_slide), "{fit:?}");
            assert!(fit.rms < 1e-6 && fit.max_error < 1e-5, "{fit:?}");
        }
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(64))]
        #[test]
        fn any_fiala_tire_is_recovered_from_its_curve(
            alpha_sl in 0.03f64..0.45, mu_peak in 0.3f64..1.5, ratio in 0.3f64..0.97, fz in 1000.0f64..9000.0
        ) {
            // Any tire whose sliding angle atan(3 mu_peak Fz / Ca) spans at
            // least a dozen of the curve's points (0.0025 rad apart): one
            // that slides within a sample or two has no measurable Ca.
            let ca = 3.0 * mu_peak * fz / alpha_sl.tan();
            let (alpha, fy) = samples(ca, mu_peak, ratio * mu_peak, fz);
            let fit = fit_fiala(&alpha, &fy, fz).unwrap();
            let close = |got: f64, want: f64| (got - want).abs() <= 1e-7 * want;
            proptest::prop_assert!(
                close(fit.ca, ca) && close(fit.mu_peak, mu_peak) && close(fit.mu_slide, ratio * mu_peak),
                "{:?}", fit
            );
        }
    }

    #[test]
    fn bad_data_are_refused() {
        assert!(matches!(fit_fiala(&[0.0; 3], &[0.0; 3], 1000.0), Err(FitError::TooFewPoints { .. })));
        assert!(matches!(fit_fiala(&[0.0; 5], &[0.0; 4], 1000.0), Err(FitError::TooFewPoints { .. })));
        let (alpha, mut fy) = samples(85000.0, 1.0, 0.8, 4000.0);
        assert!(matches!(fit_fiala(&alpha, &fy, 0.0), Err(FitError::BadData { .. })));
        fy[7] = f64::NAN;
        assert!(matches!(fit_fiala(&alpha, &fy, 4000.0), Err(FitError::BadData { .. })));
    }
}
