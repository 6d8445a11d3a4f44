//! Standard errors of a least-squares fit to logged drives, whose residuals
//! are correlated in time.
//!
//! The textbook covariance s^2 (J^T J)^-1 assumes independent residuals. A
//! drive's are not: the model's error at one sample is nearly its error at
//! the next (a lag-1 correlation of 0.99 is usual at 5 ms), so the data hold
//! far fewer independent samples than rows, and that formula is too small
//! by the square root of the ratio (5 to 30 times on measured drives).
//!
//! This module gives the sandwich (heteroscedasticity-and-autocorrelation
//! consistent, HAC) covariance instead,
//!
//! ```text
//! Cov = (J^T J)^-1 Omega (J^T J)^-1 * T / (T - n),
//! ```
//!
//! where Omega is the long-run covariance of the scores g_t = sum_i J_i r_i
//! over the residuals i of sample t (all targets of one instant together),
//! estimated as Andrews and Monahan (1992, Econometrica 60(4), "An improved
//! heteroskedasticity and autocorrelation consistent covariance matrix
//! estimator") recommend for persistent series:
//!
//! 1. prewhiten: fit g_t = A g_{t-1} + u_t by least squares (within each
//!    log; A's singular values capped at [`MAX_PREWHITENING`]);
//! 2. the Newey-West (1987) estimate of u's long-run covariance, Bartlett
//!    kernel k(x) = 1 - |x| up to the bandwidth S_T, with Andrews' (1991,
//!    Econometrica 59(3), section 6) automatic bandwidth for that kernel
//!    (below), from an AR(1) fitted to each component a of u;
//! 3. recolour: Omega = (I - A)^-1 Omega_u (I - A)^-T.
//!
//! ```text
//! S_T = 1.1447 (alpha(1) T)^(1/3),
//! alpha(1) = sum_a 4 rho_a^2 sigma_a^4 / ((1 - rho_a)^6 (1 + rho_a)^2) / sum_a sigma_a^4 / (1 - rho_a)^4
//! ```
//!
//! The effective number of samples is T (1 - rho) / (1 + rho), rho the
//! residuals' lag-1 autocorrelation (pooled over logs and targets): the
//! number of independent samples an AR(1) series of T samples is worth.

use nalgebra::{DMatrix, DVector};

/// Where one residual comes from: its log, its target, its sample.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ResidualIndex {
    /// The log (0, 1, ...).
    pub log: usize,
    /// The target channel.
    pub target: usize,
    /// The sample (row of the log); consecutive samples are adjacent in time.
    pub sample: usize,
}

/// The largest singular value of the prewhitening matrix A: a persistent
/// score (A near the identity) would make (I - A)^-1 blow up on the
/// estimate's noise. Andrews and Monahan cap it at 0.97 for series of a few
/// hundred samples; a drive has tens of thousands, and its scores' lag-1
/// correlation is often 0.99, which a cap of 0.97 would cut to a third of
/// its long-run variance.
pub const MAX_PREWHITENING: f64 = 0.999;

/// What [`covariance`] found.
#[derive(Clone, Debug)]
pub struct Uncertainty {
    /// The HAC covariance of the parameters (their units squared).
    pub covariance: DMatrix<f64>,
    /// The covariance if the residuals were independent, s^2 (J^T J)^-1,
    /// for comparison.
    pub independent: DMatrix<f64>,
    /// The bandwidth S_T of the Bartlett kernel, in samples.
    pub bandwidth: f64,
    /// Time samples (scores): instants with at least one residual.
    pub samples: usize,
    /// The residuals' lag-1 autocorrelation.
    pub lag1_correlation: f64,
    /// T (1 - rho) / (1 + rho).
    pub effective_samples: f64,
}

/// The method, as `fit.json` names it.
pub const METHOD: &str = "HAC sandwich: Newey-West (Bartlett kernel) with Andrews' automatic bandwidth, \
                          after VAR(1) prewhitening (Andrews and Monahan 1992)";

/// The HAC covariance of the least-squares parameters with Jacobian `j`
/// (m residuals by n parameters, in the parameters' units) at residuals
/// `r`, each from `index[i]`. None if J^T J is singular or there are no
/// more samples than parameters.
pub fn covariance(j: &DMatrix<f64>, r: &DVector<f64>, index: &[ResidualIndex]) -> Option<Uncertainty> {
    let (m, n) = j.shape();
    assert_eq!(index.len(), m, "one index per residual");
    let bread = (j.transpose() * j).try_inverse()?;
    // The scores, one per (log, sample), in time order within each log.
    let mut order: Vec<usize> = (0..m).collect();
    order.sort_by_key(|&i| (index[i].log, index[i].sample));
    let mut scores: Vec<DVector<f64>> = Vec::new();
    let mut starts: Vec<bool> = Vec::new(); // whether a score starts a log
    let mut segment: Vec<usize> = Vec::new(); // the log of each score
    let mut last: Option<(usize, usize)> = None;
    for &i in &order {
        let key = (index[i].log, index[i].sample);
        if last != Some(key) {
            starts.push(last.is_none_or(|(l, _)| l != key.0));
            segment.push(key.0);
            scores.push(DVector::zeros(n));
            last = Some(key);
        }
        let g = scores.last_mut().expect("pushed");
        for k in 0..n {
            g[k] += j[(i, k)] * r[i];
        }
    }
    let t = scores.len();
    if t <= n + 2 {
        return None;
    }
    // 1. VAR(1) prewhitening, over the pairs inside each log.
    let pairs: Vec<usize> = (1..t).filter(|&s| !starts[s]).collect();
    let mut sxx = DMatrix::zeros(n, n);
    let mut sxy = DMatrix::zeros(n, n);
    for &s in &pairs {
        sxx += &scores[s - 1] * scores[s - 1].transpose();
        sxy += &scores[s] * scores[s - 1].transpose();
    }
    let a = match sxx.try_inverse() {
        Some(inv) => cap_singular_values(sxy * inv, MAX_PREWHITENING),
        None => DMatrix::zeros(n, n),
    };
    let u: Vec<Option<DVector<f64>>> = (0..t).map(|s| (!starts[s]).then(|| &scores[s] - &a * &scores[s - 1])).collect();
    // 2. Andrews' bandwidth from an AR(1) per component of u.
    let (mut num, mut den) = (0.0, 0.0);
    for c in 0..n {
        let (mut xy, mut xx) = (0.0, 0.0);
        for s in 1..t {
            if let (Some(now), Some(before)) = (&u[s], &u[s - 1]) {
                xy += now[c] * before[c];
                xx += before[c] * before[c];
            }
        }
        if xx <= 0.0 {
            continue;
        }
        let rho = (xy / xx).clamp(-0.97, 0.97);
        let mut sum2 = 0.0;
        let mut count = 0usize;
        for s in 1..t {
            if let (Some(now), Some(before)) = (&u[s], &u[s - 1]) {
                sum2 += (now[c] - rho * before[c]).powi(2);
                count += 1;
            }
        }
        let sigma4 = (sum2 / count.max(1) as f64).powi(2);
        num += 4.0 * rho * rho * sigma4 / ((1.0 - rho).powi(6) * (1.0 + rho).powi(2));
        den += sigma4 / (1.0 - rho).powi(4);
    }
    let alpha = if den > 0.0 { num / den } else { 0.0 };
    let bandwidth = (1.1447 * (alpha * t as f64).cbrt()).min((t - 1) as f64);
    // The Bartlett-weighted autocovariances of u, within each log.
    let mut omega_u = DMatrix::zeros(n, n);
    let lags = bandwidth.floor() as usize;
    for lag in 0..=lags {
        let weight = 1.0 - lag as f64 / (bandwidth + 1.0);
        let mut gamma = DMatrix::<f64>::zeros(n, n);
        for s in lag..t {
            // Both ends inside one log.
            if segment[s] != segment[s - lag] {
                continue;
            }
            if let (Some(now), Some(before)) = (&u[s], &u[s - lag]) {
                for a in 0..n {
                    for b in 0..n {
                        gamma[(a, b)] += now[a] * before[b];
                    }
                }
            }
        }
        if lag == 0 {
            omega_u += gamma;
        } else {
            omega_u += (&gamma + gamma.transpose()) * weight;
        }
    }
    // 3. Recolour, and the sandwich.
    let recolour = (DMatrix::identity(n, n) - &a).try_inverse()?;
    let omega = &recolour * omega_u * recolour.transpose();
    let small_sample = t as f64 / (t - n) as f64;
    let covariance = &bread * omega * &bread * small_sample;
    let s2 = r.norm_squared() / (m - n).max(1) as f64;
    let independent = &bread * s2;
    let lag1_correlation = lag1(r, index);
    let effective_samples = t as f64 * (1.0 - lag1_correlation.max(0.0)) / (1.0 + lag1_correlation.max(0.0));
    Some(Uncertainty { covariance, independent, bandwidth, samples: t, lag1_correlation, effective_samples })
}

/// `a` with its singular values at most `cap`.
fn cap_singular_values(a: DMatrix<f64>, cap: f64) -> DMatrix<f64> {
    let svd = a.clone().svd(true, true);
    if svd.singular_values.max() <= cap {
        return a;
    }
    let (Some(u), Some(v_t)) = (svd.u, svd.v_t) else { return a };
    let capped = DMatrix::from_diagonal(&svd.singular_values.map(|s| s.min(cap)));
    u * capped * v_t
}

/// The lag-1 autocorrelation of the residuals, pooled over every (log,
/// target) series: sum r_i r_{i-1} / sum r_i^2 over consecutive samples.
fn lag1(r: &DVector<f64>, index: &[ResidualIndex]) -> f64 {
    let mut order: Vec<usize> = (0..r.len()).collect();
    order.sort_by_key(|&i| (index[i].log, index[i].target, index[i].sample));
    let (mut xy, mut xx) = (0.0, 0.0);
    for w in order.windows(2) {
        let (p, q) = (index[w[0]], index[w[1]]);
        if p.log == q.log && p.target == q.target && q.sample == p.sample + 1 {
            xy += r[w[1]] * r[w[0]];
        }
    }
    for i in 0..r.len() {
        xx += r[i] * r[i];
    }
    if xx > 0.0 { xy / xx } else { 0.0 }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A fixed-seed generator of standard normal numbers.
    struct Gauss(u64);

    impl Gauss {
        fn uniform(&mut self) -> f64 {
            self.0 ^= self.0 << 13;
            self.0 ^= self.0 >> 7;
            self.0 ^= self.0 << 17;
            (self.0 >> 11) as f64 / (1u64 << 53) as f64
        }
        fn next(&mut self) -> f64 {
            let (u1, u2) = (self.uniform().max(1e-300), self.uniform());
            (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
        }
    }

    /// One synthetic drive: y_t = p1 u_t + p2 v_t + e_t at 5 ms, u a 0.6 Hz
    /// sine (as a steer), v its lagged response, e AR(1) with correlation
    /// `rho` and innovation sd 0.01; returns (J, r, index) at the
    /// least-squares estimate and the estimate.
    fn drive(samples: usize, rho: f64, rng: &mut Gauss) -> (DMatrix<f64>, DVector<f64>, Vec<ResidualIndex>, [f64; 2]) {
        let truth = [2.0, -1.0];
        let mut e = rng.next() * 0.01 / (1.0 - rho * rho).sqrt();
        let j = DMatrix::from_fn(samples, 2, |i, k| {
            let t = i as f64 * 0.005;
            let w = std::f64::consts::TAU * 0.6 * t;
            if k == 0 { w.sin() } else { (w - 0.8).sin() + 0.3 * (0.37 * w).cos() }
        });
        let y = DVector::from_fn(samples, |i, _| {
            let value = truth[0] * j[(i, 0)] + truth[1] * j[(i, 1)] + e;
            e = rho * e + 0.01 * rng.next();
            value
        });
        let jtj = j.transpose() * &j;
        let p = jtj.try_inverse().unwrap() * j.transpose() * &y;
        let r = &j * &p - y; // simulated - measured
        let index = (0..samples).map(|sample| ResidualIndex { log: 0, target: 0, sample }).collect();
        (j, r, index, [p[0] - truth[0], p[1] - truth[1]])
    }

    #[test]
    fn the_95_percent_intervals_cover_the_truth_under_ar1_noise_of_correlation_0_99() {
        // 200 drives of 20,000 samples (100 s at 5 ms; about 100 effective
        // samples each). The HAC intervals cover the true values 90 to 99%
        // of the time; the independent-residual ones far less.
        let mut rng = Gauss(0x9e37_79b9_7f4a_7c15);
        let (mut hac, mut iid) = ([0usize; 2], [0usize; 2]);
        let reps = 200;
        for _ in 0..reps {
            let (j, r, index, error) = drive(20_000, 0.99, &mut rng);
            let u = covariance(&j, &r, &index).unwrap();
            for k in 0..2 {
                hac[k] += usize::from(error[k].abs() <= 1.96 * u.covariance[(k, k)].sqrt());
                iid[k] += usize::from(error[k].abs() <= 1.96 * u.independent[(k, k)].sqrt());
            }
        }
        for k in 0..2 {
            let (c, c_iid) = (hac[k] as f64 / reps as f64, iid[k] as f64 / reps as f64);
            eprintln!("parameter {k}: HAC coverage {c}, independent-residual coverage {c_iid}");
            assert!((0.90..=0.99).contains(&c), "parameter {k}: HAC coverage {c} (independent: {c_iid})");
            assert!(c_iid < 0.5, "parameter {k}: the independent-residual intervals cover {c_iid}");
        }
    }

    #[test]
    fn with_independent_residuals_it_is_the_textbook_covariance() {
        let mut rng = Gauss(42);
        let (j, r, index, _) = drive(20_000, 0.0, &mut rng);
        let u = covariance(&j, &r, &index).unwrap();
        for k in 0..2 {
            let ratio = u.covariance[(k, k)] / u.independent[(k, k)];
            assert!((0.8..1.25).contains(&ratio), "parameter {k}: HAC / independent variance {ratio}");
        }
        assert!(u.lag1_correlation.abs() < 0.03 && (u.effective_samples - 20_000.0).abs() < 1500.0);
    }

    #[test]
    fn the_effective_samples_of_ar1_residuals_follow_their_correlation() {
        let mut rng = Gauss(7);
        let (j, r, index, _) = drive(20_000, 0.99, &mut rng);
        let u = covariance(&j, &r, &index).unwrap();
        assert!((u.lag1_correlation - 0.99).abs() < 0.005, "{}", u.lag1_correlation);
        assert!(u.effective_samples > 50.0 && u.effective_samples < 200.0, "{}", u.effective_samples);
    }
}
