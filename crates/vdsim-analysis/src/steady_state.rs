//! Steady-state identification from a measured drive, as ISO 4138's
//! constant-radius method does: find the log's steady segments (speed and
//! yaw rate nearly constant), and regress on them.
//!
//! On each steady segment the bicycle model in steady state gives
//!
//! ```text
//! delta - L r / Ux = K ay / g + c        (rad; K the understeer gradient, rad per g)
//! ```
//!
//! fitted by least squares over the segments' means (c takes up a steer
//! offset of the log). The 95% confidence interval of K is
//! t_{0.975, n-2} times its standard error. Where the log measures the
//! sideslip beta (rad) too, each axle's slip angle is known,
//! alpha_f = atan(tan(beta) + a r/Ux) - delta and alpha_r = atan(tan(beta) - b r/Ux),
//! and so is its force, Fy_f = m ay b / L, Fy_r = m ay a / L (N): each
//! wheel's cornering stiffness is then the slope of -Fy/2 against alpha
//! through the origin (N/rad).

/// A steady segment of a log: the means over it.
#[derive(Clone, Debug, PartialEq)]
pub struct SteadySegment {
    /// First and last time, s.
    pub t: (f64, f64),
    /// Samples in it.
    pub samples: usize,
    /// Mean forward speed, m/s.
    pub ux: f64,
    /// Mean yaw rate, rad/s.
    pub r: f64,
    /// Mean road-wheel steer angle, rad.
    pub delta: f64,
    /// Mean lateral acceleration, m/s^2.
    pub ay: f64,
    /// Mean sideslip, rad (if measured).
    pub beta: Option<f64>,
}

/// What makes a stretch of log steady.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Steadiness {
    /// Shortest steady stretch, s. Default 1.
    pub min_duration: f64,
    /// Largest spread (max - min) of Ux over it, m/s. Default 0.3.
    pub ux_spread: f64,
    /// Largest spread of r over it: this share of |r| plus `r_floor`.
    /// Default 0.03.
    pub r_share: f64,
    /// See `r_share`, rad/s. Default 0.005.
    pub r_floor: f64,
    /// Least |ay| of a segment that counts (a turn, not straight driving),
    /// m/s^2. Default 0.3.
    pub min_ay: f64,
    /// Least speed, m/s. Default 5.
    pub min_speed: f64,
}

impl Default for Steadiness {
    fn default() -> Self {
        Steadiness { min_duration: 1.0, ux_spread: 0.3, r_share: 0.03, r_floor: 0.005, min_ay: 0.3, min_speed: 5.0 }
    }
}

/// The measured channels steady segments are found in, each at the times `t`.
#[derive(Clone, Copy, Debug)]
pub struct SteadyInput<'a> {
    /// Times, s, increasing.
    pub t: &'a [f64],
    /// Forward speed, m/s.
    pub ux: &'a [f64],
    /// Yaw rate, rad/s.
    pub r: &'a [f64],
    /// Road-wheel steer angle, rad.
    pub delta: &'a [f64],
    /// Lateral acceleration, m/s^2.
    pub ay: &'a [f64],
    /// Sideslip, rad, if measured.
    pub beta: Option<&'a [f64]>,
}

/// The steady segments of a log: the longest stretches (at least
/// `min_duration`) over which Ux and r stay within their spreads, at speed
/// and turning; each as its means over its middle half (its start may
/// still be settling, its end already leaving). Stretches are grown
/// greedily from their first sample.
pub fn steady_segments(input: &SteadyInput, rules: &Steadiness) -> Vec<SteadySegment> {
    let n = [input.t.len(), input.ux.len(), input.r.len(), input.delta.len(), input.ay.len()]
        .into_iter()
        .min()
        .unwrap_or(0);
    let mut out = Vec::new();
    let mut i = 0;
    while i < n {
        let (mut ux_lo, mut ux_hi, mut r_lo, mut r_hi) = (input.ux[i], input.ux[i], input.r[i], input.r[i]);
        let mut j = i;
        while j + 1 < n {
            let (u, r) = (input.ux[j + 1], input.r[j + 1]);
            let (ul, uh, rl, rh) = (ux_lo.min(u), ux_hi.max(u), r_lo.min(r), r_hi.max(r));
            let r_mean = 0.5 * (rl + rh);
            if uh - ul > rules.ux_spread || rh - rl > rules.r_share * r_mean.abs() + rules.r_floor {
                break;
            }
            (ux_lo, ux_hi, r_lo, r_hi) = (ul, uh, rl, rh);
            j += 1;
        }
        if input.t[j] - input.t[i] >= rules.min_duration {
            // The means over the stretch's middle half: its start may still
            // be settling and its end already leaving, within the spreads.
            let (from, to) = (i + (j - i) / 4, j - (j - i) / 4);
            let count = (to - from + 1) as f64;
            let mean = |v: &[f64]| v[from..=to].iter().sum::<f64>() / count;
            let s = SteadySegment {
                t: (input.t[i], input.t[j]),
                samples: j - i + 1,
                ux: mean(input.ux),
                r: mean(input.r),
                delta: mean(input.delta),
                ay: mean(input.ay),
                beta: input.beta.filter(|b| b.len() >= n).map(mean),
            };
            if s.ux >= rules.min_speed && s.ay.abs() >= rules.min_ay {
                out.push(s);
            }
            i = j + 1;
        } else {
            i += 1;
        }
    }
    out
}

/// A least-squares estimate with its 95% confidence half-width.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Estimate {
    /// The value.
    pub value: f64,
    /// Its standard error.
    pub std_error: f64,
    /// Half-width of its 95% confidence interval (t distribution).
    pub ci95: f64,
}

/// What the steady segments give.
#[derive(Clone, Debug, PartialEq)]
pub struct SteadyFit {
    /// The understeer gradient K, rad per g.
    pub understeer_gradient: Estimate,
    /// The intercept c, rad (a steer offset).
    pub intercept: f64,
    /// Each front and rear wheel's cornering stiffness, N/rad, where the log
    /// measures beta.
    pub cornering_stiffness: Option<(Estimate, Estimate)>,
    /// The segments used.
    pub segments: Vec<SteadySegment>,
}

/// t_{0.975, dof}: the Student t quantile of a two-sided 95% interval.
fn t975(dof: usize) -> f64 {
    const TABLE: [f64; 30] = [
        12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228, 2.201, 2.179, 2.160, 2.145, 2.131,
        2.120, 2.110, 2.101, 2.093, 2.086, 2.080, 2.074, 2.069, 2.064, 2.060, 2.056, 2.052, 2.048, 2.045, 2.042,
    ];
    match dof {
        0 => f64::INFINITY,
        d if d <= 30 => TABLE[d - 1],
        d => 1.96 + 2.4 / d as f64,
    }
}

/// The regressions of the module docs over `segments`, for a vehicle of mass
/// `m` (kg), axle distances `a`, `b` (m), wheelbase `l` = a + b (m) and
/// gravity `g` (m/s^2); None with fewer than three segments or no spread in
/// ay.
pub fn fit_steady(segments: Vec<SteadySegment>, m: f64, a: f64, b: f64, g: f64) -> Option<SteadyFit> {
    let l = a + b;
    let n = segments.len();
    if n < 3 {
        return None;
    }
    let x: Vec<f64> = segments.iter().map(|s| s.ay / g).collect();
    let y: Vec<f64> = segments.iter().map(|s| s.delta - l * s.r / s.ux).collect();
    let (mx, my) = (x.iter().sum::<f64>() / n as f64, y.iter().sum::<f64>() / n as f64);
    let sxx: f64 = x.iter().map(|v| (v - mx).powi(2)).sum();
    if sxx <= 0.0 {
        return None;
    }
    let sxy: f64 = x.iter().zip(&y).map(|(a, b)| (a - mx) * (b - my)).sum();
    let k = sxy / sxx;
    let c = my - k * mx;
    let sse: f64 = x.iter().zip(&y).map(|(a, b)| (b - c - k * a).powi(2)).sum();
    let se = (sse / (n - 2) as f64 / sxx).sqrt();
    let understeer_gradient = Estimate { value: k, std_error: se, ci95: t975(n - 2) * se };
    // Through the origin: C = sum(F alpha) / sum(alpha^2), per wheel.
    let through_origin = |pairs: &[(f64, f64)]| -> Estimate {
        let saa: f64 = pairs.iter().map(|p| p.0 * p.0).sum();
        let c = pairs.iter().map(|p| p.0 * p.1).sum::<f64>() / saa;
        let sse: f64 = pairs.iter().map(|p| (p.1 - c * p.0).powi(2)).sum();
        let se = (sse / (pairs.len() - 1) as f64 / saa).sqrt();
        Estimate { value: c, std_error: se, ci95: t975(pairs.len() - 1) * se }
    };
    let cornering_stiffness = segments.iter().map(|s| s.beta).collect::<Option<Vec<f64>>>().map(|betas| {
        let (mut front, mut rear) = (Vec::new(), Vec::new());
        for (s, beta) in segments.iter().zip(betas) {
            let alpha_f = (beta.tan() + a * s.r / s.ux).atan() - s.delta;
            let alpha_r = (beta.tan() - b * s.r / s.ux).atan();
            // Per wheel: half the axle's force, against -alpha (Fy = -C alpha).
            front.push((-alpha_f, m * s.ay * b / l / 2.0));
            rear.push((-alpha_r, m * s.ay * a / l / 2.0));
        }
        (through_origin(&front), through_origin(&rear))
    });
    Some(SteadyFit { understeer_gradient, intercept: c, cornering_stiffness, segments })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn plateaus_are_found_and_the_gradient_is_the_regression_line() {
        // Five plateaus of 2 s (steer held) joined by 1 s ramps, at 20 m/s,
        // sampled at 10 ms; on each, r = 0.05 k rad/s and delta follows
        // delta = L r / Ux + K ay / g + c exactly.
        let (l, g, k_true, c_true) = (2.7, 9.81, 0.01, 0.002);
        let (mut t, mut ux, mut r, mut delta, mut ay) = (vec![], vec![], vec![], vec![], vec![]);
        let mut time = 0.0;
        for level in 1..=5 {
            for (duration, ramp) in [(1.0, true), (2.0, false)] {
                let steps = (duration / 0.01f64).round() as usize;
                for s in 0..steps {
                    let frac = if ramp { s as f64 / steps as f64 } else { 1.0 };
                    let rr = 0.05 * (level as f64 - 1.0 + frac);
                    t.push(time);
                    ux.push(20.0);
                    r.push(rr);
                    ay.push(rr * 20.0);
                    delta.push(l * rr / 20.0 + k_true * rr * 20.0 / g + c_true);
                    time += 0.01;
                }
            }
        }
        let input = SteadyInput { t: &t, ux: &ux, r: &r, delta: &delta, ay: &ay, beta: None };
        let segments = steady_segments(&input, &Steadiness::default());
        assert_eq!(segments.len(), 5, "{segments:?}");
        assert!(segments.iter().all(|s| s.t.1 - s.t.0 >= 1.9));
        let fit = fit_steady(segments, 1500.0, 1.2, 1.5, g).unwrap();
        assert!((fit.understeer_gradient.value - k_true).abs() < 1e-12, "{fit:?}");
        assert!((fit.intercept - c_true).abs() < 1e-12);
        assert!(fit.understeer_gradient.ci95 < 1e-9);
        assert!(fit.cornering_stiffness.is_none());
        assert!(fit_steady(Vec::new(), 1500.0, 1.2, 1.5, g).is_none());
    }

    #[test]
    fn student_t_quantiles() {
        assert_eq!(t975(1), 12.706);
        assert_eq!(t975(30), 2.042);
        assert!((t975(1000) - 1.9624).abs() < 1e-3);
    }
}
