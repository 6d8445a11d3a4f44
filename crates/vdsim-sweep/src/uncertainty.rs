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
//! where Omega is the long-run covariance of the scores sum_i J_i r_i, an
//! instant's residuals i (all targets) together. It is estimated in three
//! steps:
//!
//! 1. prewhiten the residuals, not the scores: each (log, target) series
//!    gets its AR(1), r_t = rho r_{t-1} + u_t over consecutive samples
//!    (rho capped at [`MAX_PREWHITENING`]). Then sum_t J_t r_t = sum_s Jf_s
//!    u_s exactly, with the filtered Jacobian Jf_s = J_s + rho Jf_{s+1}
//!    (back from the series' end) and u = r at its first sample: the
//!    scores g_s = sum_i Jf_i u_i of the nearly white innovations, each
//!    carrying the Jacobian of the later samples its innovation moves.
//!    (The prewhitening of Andrews and Monahan, 1992, Econometrica 60(4),
//!    "An improved heteroskedasticity and autocorrelation consistent
//!    covariance matrix estimator", applied where the correlation is. Their
//!    VAR(1) on the scores themselves, then recoloured by (I - A)^-1,
//!    assumes the scores are AR(1); a drive's are the residuals times a
//!    Jacobian that swings with the steer, and on the 40 s synthetic drive
//!    its errors were 1.5 to 2 times the estimates' spread.)
//! 2. the Newey-West (1987) estimate of g's long-run covariance, Bartlett
//!    kernel k(x) = 1 - |x| up to the bandwidth S_T, with Andrews' (1991,
//!    Econometrica 59(3), section 6) automatic bandwidth for that kernel
//!    from an AR(1) fitted to each component a of g (what the
//!    prewhitening left):
//!
//! ```text
//! S_T = 1.1447 (alpha(1) T)^(1/3),
//! alpha(1) = sum_a 4 rho_a^2 sigma_a^4 / ((1 - rho_a)^6 (1 + rho_a)^2) / sum_a sigma_a^4 / (1 - rho_a)^4
//! ```
//!
//! 3. the sandwich above.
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

/// The largest |rho| of a residual series' prewhitening AR(1): a series
/// that is nearly a random walk would make the filtered Jacobian
/// (1 / (1 - rho) times J) blow up on the estimate's noise. A drive's
/// residuals often have rho = 0.99 at 5 ms.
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
                          on the scores of each residual series' AR(1) innovations (prewhitened residuals, \
                          the Jacobian filtered alike)";

/// The HAC covariance of the least-squares parameters with Jacobian `j`
/// (m residuals by n parameters, in the parameters' units) at residuals
/// `r`, each from `index[i]`. None if J^T J is singular or there are no
/// more samples than parameters.
pub fn covariance(j: &DMatrix<f64>, r: &DVector<f64>, index: &[ResidualIndex]) -> Option<Uncertainty> {
    let (m, n) = j.shape();
    assert_eq!(index.len(), m, "one index per residual");
    let bread = (j.transpose() * j).try_inverse()?;
    let (scores, segment) = prewhitened_scores(j, r, index);
    let t = scores.len();
    if t <= n + 2 {
        return None;
    }
    let bandwidth = andrews_bandwidth(&scores, &segment, n);
    let omega = newey_west(&scores, &segment, bandwidth, n);
    // 3. The sandwich.
    let small_sample = t as f64 / (t - n) as f64;
    let covariance = &bread * omega * &bread * small_sample;
    let s2 = r.norm_squared() / (m - n).max(1) as f64;
    let independent = &bread * s2;
    let lag1_correlation = lag1(r, index);
    let effective_samples = t as f64 * (1.0 - lag1_correlation.max(0.0)) / (1.0 + lag1_correlation.max(0.0));
    Some(Uncertainty { covariance, independent, bandwidth, samples: t, lag1_correlation, effective_samples })
}

/// Step 1: each (log, target) residual series prewhitened by its AR(1), e_t =
/// rho e_{t-1} + u_t over consecutive samples. Then sum_t J_t e_t = sum_s
/// Jf_s u_s with the filtered Jacobian Jf_s = J_s + rho Jf_{s+1} (to the
/// series' end) and u_0 = e_0 at a series' first sample: the scores of the
/// nearly white innovations, each carrying the Jacobian of every later
/// sample its innovation moves. Returned per instant (every target of one
/// log's sample together), in time order within each log, with each
/// score's log.
fn prewhitened_scores(j: &DMatrix<f64>, r: &DVector<f64>, index: &[ResidualIndex]) -> (Vec<DVector<f64>>, Vec<usize>) {
    let (m, n) = j.shape();
    let mut order: Vec<usize> = (0..m).collect();
    order.sort_by_key(|&i| (index[i].log, index[i].target, index[i].sample));
    let consecutive = |p: usize, q: usize| {
        let (p, q) = (index[p], index[q]);
        p.log == q.log && p.target == q.target && q.sample == p.sample + 1
    };
    let mut filtered_scores: Vec<(usize, usize, DVector<f64>)> = Vec::with_capacity(m); // (log, sample, Jf u)
    let mut start = 0;
    while start < m {
        let mut end = start + 1;
        while end < m && consecutive(order[end - 1], order[end]) {
            end += 1;
        }
        let series = &order[start..end];
        let (mut xy, mut xx) = (0.0, 0.0);
        for w in series.windows(2) {
            xy += r[w[1]] * r[w[0]];
            xx += r[w[0]] * r[w[0]];
        }
        let rho = if xx > 0.0 { (xy / xx).clamp(-MAX_PREWHITENING, MAX_PREWHITENING) } else { 0.0 };
        let mut jf = DVector::<f64>::zeros(n);
        for (k, &i) in series.iter().enumerate().rev() {
            for c in 0..n {
                jf[c] = j[(i, c)] + rho * jf[c];
            }
            let innovation = if k == 0 { r[i] } else { r[i] - rho * r[series[k - 1]] };
            filtered_scores.push((index[i].log, index[i].sample, &jf * innovation));
        }
        start = end;
    }
    filtered_scores.sort_by_key(|s| (s.0, s.1));
    let mut scores: Vec<DVector<f64>> = Vec::new();
    let mut segment: Vec<usize> = Vec::new(); // the log of each score
    let mut last: Option<(usize, usize)> = None;
    for (log, sample, g) in filtered_scores {
        if last == Some((log, sample)) {
            *scores.last_mut().expect("pushed") += g;
        } else {
            scores.push(g);
            segment.push(log);
            last = Some((log, sample));
        }
    }
    (scores, segment)
}

/// Step 2a: Andrews' bandwidth (samples) from an AR(1) per component of the `n`
/// components of the scores (what the prewhitening left), within each log
/// (`segment`): 1.1447 (alpha t)^(1/3), at most t - 1.
fn andrews_bandwidth(scores: &[DVector<f64>], segment: &[usize], n: usize) -> f64 {
    let t = scores.len();
    let pairs = |s: usize| s >= 1 && segment[s] == segment[s - 1];
    let (mut num, mut den) = (0.0, 0.0);
    for c in 0..n {
        let g: Vec<f64> = scores.iter().map(|score| score[c]).collect();
        let (mut xy, mut xx) = (0.0, 0.0);
        for s in (1..t).filter(|&s| pairs(s)) {
            xy += g[s] * g[s - 1];
            xx += g[s - 1] * g[s - 1];
        }
        if xx <= 0.0 {
            continue;
        }
        let rho = (xy / xx).clamp(-0.97, 0.97);
        let (mut sum2, mut count) = (0.0, 0usize);
        for s in (1..t).filter(|&s| pairs(s)) {
            sum2 += (g[s] - rho * g[s - 1]).powi(2);
            count += 1;
        }
        let sigma4 = (sum2 / count.max(1) as f64).powi(2);
        num += 4.0 * rho * rho * sigma4 / ((1.0 - rho).powi(6) * (1.0 + rho).powi(2));
        den += sigma4 / (1.0 - rho).powi(4);
    }
    let alpha = if den > 0.0 { num / den } else { 0.0 };
    (1.1447 * (alpha * t as f64).cbrt()).min((t - 1) as f64)
}

/// Step 2b: the Newey-West estimate of the scores' long-run covariance with the
/// Bartlett kernel of `bandwidth`, within each log (`segment`).
fn newey_west(scores: &[DVector<f64>], segment: &[usize], bandwidth: f64, n: usize) -> DMatrix<f64> {
    let t = scores.len();
    let mut omega = DMatrix::zeros(n, n);
    for lag in 0..=bandwidth.floor() as usize {
        let weight = 1.0 - lag as f64 / (bandwidth + 1.0);
        let mut gamma = DMatrix::<f64>::zeros(n, n);
        for s in (lag..t).filter(|&s| segment[s] == segment[s - lag]) {
            gamma += &scores[s] * scores[s - lag].transpose();
        }
        if lag == 0 {
            omega += gamma;
        } else {
            omega += (&gamma + gamma.transpose()) * weight;
        }
    }
    omega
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

    /// One synthetic drive: `targets` channels (1 or 2) at 5 ms, channel 0
    /// y_t = p1 u_t + p2 v_t + e_t with u a 0.6 Hz sine (as a steer) and v
    /// its lagged response, channel 1 another pair of responses to the same
    /// steer (as r and ay); each e AR(1) with correlation `rho` and
    /// innovation sd 0.01, independent of the other; returns (J, r, index)
    /// at the least-squares estimate and its error.
    fn drive(
        samples: usize,
        targets: usize,
        rho: f64,
        rng: &mut Gauss,
    ) -> (DMatrix<f64>, DVector<f64>, Vec<ResidualIndex>, [f64; 2]) {
        let truth = [2.0, -1.0];
        let m = samples * targets;
        let j = DMatrix::from_fn(m, 2, |i, k| {
            let (sample, target) = (i / targets, i % targets);
            let w = std::f64::consts::TAU * 0.6 * sample as f64 * 0.005;
            match (target, k) {
                (0, 0) => w.sin(),
                (0, _) => (w - 0.8).sin() + 0.3 * (0.37 * w).cos(),
                (_, 0) => 0.9 * (w - 0.2).sin(),
                (_, _) => (w - 1.1).sin() + 0.2 * (0.37 * w).sin(),
            }
        });
        let mut e: Vec<f64> = (0..targets).map(|_| rng.next() * 0.01 / (1.0 - rho * rho).sqrt()).collect();
        let y = DVector::from_fn(m, |i, _| {
            let target = i % targets;
            let value = truth[0] * j[(i, 0)] + truth[1] * j[(i, 1)] + e[target];
            e[target] = rho * e[target] + 0.01 * rng.next();
            value
        });
        let jtj = j.transpose() * &j;
        let p = jtj.try_inverse().unwrap() * j.transpose() * &y;
        let r = &j * &p - y; // simulated - measured
        let index = (0..m).map(|i| ResidualIndex { log: 0, target: i % targets, sample: i / targets }).collect();
        (j, r, index, [p[0] - truth[0], p[1] - truth[1]])
    }

    /// 200 drives of `samples` samples with AR(1) noise of correlation
    /// 0.99: the HAC intervals cover the true values 90 to 99% of the time;
    /// the independent-residual ones far less.
    fn assert_coverage(samples: usize, targets: usize, seed: u64) {
        let mut rng = Gauss(seed);
        let (mut hac, mut iid) = ([0usize; 2], [0usize; 2]);
        let reps = 200;
        for _ in 0..reps {
            let (j, r, index, error) = drive(samples, targets, 0.99, &mut rng);
            let u = covariance(&j, &r, &index).unwrap();
            for k in 0..2 {
                hac[k] += usize::from(error[k].abs() <= 1.96 * u.covariance[(k, k)].sqrt());
                iid[k] += usize::from(error[k].abs() <= 1.96 * u.independent[(k, k)].sqrt());
            }
        }
        for k in 0..2 {
            let (c, c_iid) = (hac[k] as f64 / reps as f64, iid[k] as f64 / reps as f64);
            eprintln!(
                "{samples} samples, {targets} target(s), parameter {k}: HAC coverage {c}, independent-residual coverage {c_iid}"
            );
            assert!((0.90..=0.99).contains(&c), "parameter {k}: HAC coverage {c} (independent: {c_iid})");
            assert!(c_iid < 0.5, "parameter {k}: the independent-residual intervals cover {c_iid}");
        }
    }

    #[test]
    fn the_95_percent_intervals_cover_the_truth_under_ar1_noise_of_correlation_0_99() {
        // 100 s at 5 ms: about 100 effective samples each.
        assert_coverage(20_000, 1, 0x9e37_79b9_7f4a_7c15);
        assert_coverage(20_000, 2, 0x9e37_79b9_7f4a_7c15);
    }

    #[test]
    fn on_short_drives_too() {
        // 20 s at 5 ms: about 20 effective samples each, as the 40 s
        // synthetic drive at 10 ms. (On 100 noisy copies of that drive, the
        // VAR(1) prewhitening of the scores, this module's first method,
        // covered 100/100 with errors 1.5 to 2 times the estimates' spread;
        // this one covers 192/200 and 194/200.)
        assert_coverage(4_000, 1, 0x2545_f491_4f6c_dd1d);
        assert_coverage(4_000, 2, 0x2545_f491_4f6c_dd1d);
    }

    #[test]
    fn with_independent_residuals_it_is_the_textbook_covariance() {
        let mut rng = Gauss(42);
        let (j, r, index, _) = drive(20_000, 1, 0.0, &mut rng);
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
        let (j, r, index, _) = drive(20_000, 1, 0.99, &mut rng);
        let u = covariance(&j, &r, &index).unwrap();
        assert!((u.lag1_correlation - 0.99).abs() < 0.005, "{}", u.lag1_correlation);
        assert!(u.effective_samples > 50.0 && u.effective_samples < 200.0, "{}", u.effective_samples);
    }
}
