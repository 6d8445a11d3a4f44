//! Step-response metrics of a recorded signal: steady-state value, rise time
//! (10 to 90%), peak value and time, overshoot and settling time (2%).
//!
//! Every fraction is of the change from the value before the input began
//! (ISO 7401:2011, 3.2-3.5: the response is measured from the initial
//! straight-line value, times from the reference instant, the 50% point of
//! the steer input): a signal that has moved a little by the reference
//! instant still counts that part of its rise.

/// The metrics of one signal's response to a step at `t_step`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepMetrics {
    /// The value before the input began (at the last point before it),
    /// signal unit.
    pub initial: f64,
    /// The steady-state value, taken as the value at the end of the run.
    pub steady_state: f64,
    /// Time from 10% to 90% of the change, s (linear interpolation between
    /// points); None if the response never reaches 90%.
    pub rise_time: Option<f64>,
    /// Response time (ISO 7401, 3.3): from the reference instant (the 50%
    /// point of a steer input) to the first time the response reaches 90% of
    /// the change from its initial value, s; None if it never gets there.
    pub response_time: Option<f64>,
    /// The extreme value in the direction of the change, signal unit.
    pub peak: f64,
    /// When it occurs, s.
    pub t_peak: f64,
    /// Peak response time (ISO 7401, 3.4): from the reference instant to the
    /// peak, s; None when the response has no peak beyond its steady state
    /// (no overshoot: the largest value is the last).
    pub peak_response_time: Option<f64>,
    /// How far the peak goes past the steady state, % of the change (0 when
    /// it does not).
    pub overshoot_percent: f64,
    /// Time after the reference instant from which the signal stays within
    /// 2% of the change around the steady state, s (to 1e-9 s).
    pub settling_time: f64,
}

/// The metrics of `y` (sampled at times `t`, s) for a step at `t_step` (s):
/// [`step_metrics_from`] with the input beginning at the reference instant.
pub fn step_metrics(t: &[f64], y: &[f64], t_step: f64) -> Option<StepMetrics> {
    step_metrics_from(t, y, t_step, t_step)
}

/// The metrics of `y` (sampled at times `t`, s) for an input that begins at
/// `t_input` (s), with times measured from the reference instant `t_ref` (s,
/// at or after `t_input`; ISO 7401's 50% point of the steer): fractions of
/// the change from the value before `t_input` to the value at the end. None
/// when there is no change to measure, or no point after `t_input`.
pub fn step_metrics_from(t: &[f64], y: &[f64], t_input: f64, t_ref: f64) -> Option<StepMetrics> {
    let n = t.len().min(y.len());
    let first = (0..n).find(|&k| t[k] >= t_input)?;
    let t_step = t_ref;
    let initial = if first > 0 { y[first - 1] } else { y[0] };
    let steady_state = y[n - 1];
    let change = steady_state - initial;
    let measurable = change.abs() > 1e-12 * steady_state.abs().max(initial.abs()).max(1e-300);
    if !measurable {
        return None;
    }
    // Fraction of the change reached at point k.
    let frac = |k: usize| (y[k] - initial) / change;
    let crossing = |level: f64| -> Option<f64> {
        (first..n).find(|&k| frac(k) >= level).map(|k| {
            if k == first {
                t[k]
            } else {
                let (f0, f1) = (frac(k - 1), frac(k));
                t[k - 1] + (level - f0) / (f1 - f0) * (t[k] - t[k - 1])
            }
        })
    };
    let ninety = crossing(0.9);
    let rise_time = match (crossing(0.1), ninety) {
        (Some(a), Some(b)) => Some(b - a),
        _ => None,
    };
    let response_time = ninety.map(|b| b - t_step);
    let k_peak = last_largest(first..n, frac);
    let overshoot_percent = ((frac(k_peak) - 1.0) * 100.0).max(0.0);
    let has_peak = k_peak + 1 < n && frac(k_peak) > 1.0 + 1e-9;
    let peak_response_time = has_peak.then(|| t[k_peak] - t_step);
    let outside = (first..n).rev().find(|&k| (frac(k) - 1.0).abs() > 0.02 && t[k] >= t_step);
    // A difference of two grid times, rounded to 1e-9 s so that it prints as
    // the decimal it is (0.173, not 0.17300000000000001).
    let settling_time = match outside {
        None => 0.0,
        Some(k) if k + 1 < n => t[k + 1] - t_step,
        Some(_) => t[n - 1] - t_step,
    };
    let settling_time = (settling_time * 1e9).round() / 1e9;
    Some(StepMetrics {
        initial,
        steady_state,
        rise_time,
        response_time,
        peak: y[k_peak],
        t_peak: t[k_peak],
        peak_response_time,
        overshoot_percent,
        settling_time,
    })
}

/// Whether `y` (at times `t`) has settled: over the last `window` s it stays
/// within `tol` times |`change`| of its final value. Else the largest
/// deviation there, as a fraction of |`change`|.
pub fn settled(t: &[f64], y: &[f64], change: f64, window: f64, tol: f64) -> Result<(), f64> {
    let n = t.len().min(y.len());
    let Some(&end) = t[..n].last() else { return Err(f64::INFINITY) };
    let last = y[n - 1];
    let worst = t[..n]
        .iter()
        .zip(&y[..n])
        .filter(|(x, _)| **x >= end - window)
        .map(|(_, v)| (v - last).abs())
        .fold(0.0, f64::max)
        / change.abs();
    if worst <= tol { Ok(()) } else { Err(worst) }
}

/// The last `k` in `range` (non-empty) of the largest `f(k)` in
/// [`f64::total_cmp`]'s order, as `range.max_by(|a, b| f(*a).total_cmp(&f(*b)))`
/// picks it, with `f` evaluated once per point instead of twice.
fn last_largest(mut range: std::ops::Range<usize>, f: impl Fn(usize) -> f64) -> usize {
    let Some(start) = range.next() else { return range.start };
    let (k, _) = range.fold((start, f(start)), |(k, best), j| {
        let v = f(j);
        if v.total_cmp(&best).is_ge() { (j, v) } else { (k, best) }
    });
    k
}

#[cfg(test)]
mod tests {
    use super::*;

    proptest::proptest! {
        #[test]
        fn the_peak_is_the_point_max_by_picks(
            values in proptest::collection::vec(
                proptest::prop_oneof![
                    -3.0f64..3.0,
                    proptest::strategy::Just(1.0),
                    proptest::strategy::Just(f64::NAN),
                    proptest::strategy::Just(-f64::NAN),
                    proptest::strategy::Just(0.0),
                    proptest::strategy::Just(-0.0),
                ],
                1..40,
            ),
            first in 0usize..39,
        ) {
            let first = first.min(values.len() - 1);
            let f = |k: usize| values[k];
            let want = (first..values.len()).max_by(|&a, &b| f(a).total_cmp(&f(b))).unwrap();
            proptest::prop_assert_eq!(last_largest(first..values.len(), f), want);
        }
    }

    fn sampled(f: impl Fn(f64) -> f64, t_step: f64) -> (Vec<f64>, Vec<f64>) {
        let t: Vec<f64> = (0..=200_000).map(|k| k as f64 * 1e-4).collect();
        let y = t.iter().map(|&ti| if ti < t_step { 0.0 } else { f(ti - t_step) }).collect();
        (t, y)
    }

    #[test]
    fn first_order_response() {
        // y = 2 (1 - e^{-s/tau}): rise time tau ln 9, settling time tau ln 50, no overshoot.
        let tau = 0.5;
        let (t, y) = sampled(|s| 2.0 * (1.0 - (-s / tau).exp()), 1.0);
        let m = step_metrics(&t, &y, 1.0).unwrap();
        assert!((m.rise_time.unwrap() - tau * 9f64.ln()).abs() < 2e-4, "{m:?}");
        // ISO 7401's response time: to 90% from the step, tau ln 10.
        assert!((m.response_time.unwrap() - tau * 10f64.ln()).abs() < 2e-4, "{m:?}");
        assert!((m.settling_time - tau * 50f64.ln()).abs() < 2e-4, "{m:?}");
        assert_eq!(m.overshoot_percent, 0.0);
        assert!((m.steady_state - 2.0).abs() < 1e-12);
    }

    #[test]
    fn second_order_response() {
        // Underdamped: overshoot exp(-pi zeta / sqrt(1 - zeta^2)), peak at pi / wd.
        let (zeta, wn): (f64, f64) = (0.3, 6.0);
        let wd = wn * (1.0 - zeta * zeta).sqrt();
        let f = |s: f64| {
            1.0 - (-zeta * wn * s).exp() * ((wd * s).cos() + zeta / (1.0 - zeta * zeta).sqrt() * (wd * s).sin())
        };
        let (t, y) = sampled(f, 0.5);
        let m = step_metrics(&t, &y, 0.5).unwrap();
        let expected = 100.0 * (-std::f64::consts::PI * zeta / (1.0 - zeta * zeta).sqrt()).exp();
        assert!((m.overshoot_percent - expected).abs() < 1e-3, "{} vs {expected}", m.overshoot_percent);
        assert!((m.t_peak - 0.5 - std::f64::consts::PI / wd).abs() < 2e-4, "{m:?}");
        // Settling: the last time the envelope-bounded error exceeds 2%, found by brute force.
        let last = (0..200_000).rev().map(|k| k as f64 * 1e-5).find(|&s| (f(s) - 1.0).abs() > 0.02).unwrap();
        assert!((m.settling_time - last).abs() < 2e-4, "{} vs {last}", m.settling_time);
        // Rise time by brute force too.
        let cross = |level: f64| (0..200_000).map(|k| k as f64 * 1e-5).find(|&s| f(s) >= level).unwrap();
        assert!((m.rise_time.unwrap() - (cross(0.9) - cross(0.1))).abs() < 2e-4);
    }

    #[test]
    fn times_and_fractions_count_from_the_value_before_the_input() {
        // ISO 7401: the input begins at 0.5 s, its 50% point (the reference
        // instant) is at 0.575 s; y = 2 (1 - e^{-(t - 0.5)/tau}) from 0.5 s. The
        // response time is to 90% of the whole change (from 0, not from the
        // value at 0.575 s): tau ln 10 - 0.075 s.
        let tau = 0.2;
        let (t, y) = sampled(|s| 2.0 * (1.0 - (-s / tau).exp()), 0.5);
        let m = step_metrics_from(&t, &y, 0.5, 0.575).unwrap();
        assert_eq!(m.initial, 0.0);
        assert!((m.response_time.unwrap() - (tau * 10f64.ln() - 0.075)).abs() < 1e-4, "{m:?}");
        assert_eq!((m.overshoot_percent, m.peak_response_time), (0.0, None), "no overshoot, no peak");
        // The settling time from the reference instant: tau ln 50 - 0.075 s.
        assert!((m.settling_time - (tau * 50f64.ln() - 0.075)).abs() < 2e-4, "{m:?}");
    }

    #[test]
    fn the_overshoot_and_peak_time_of_a_second_order_response_from_before_the_input() {
        // Underdamped from 0.5 s, reference instant 0.6 s: the overshoot is
        // exp(-pi zeta / sqrt(1 - zeta^2)) of the whole change, the peak at
        // pi / wd after the input began, 0.1 s less after the reference.
        let (zeta, wn): (f64, f64) = (0.4, 8.0);
        let wd = wn * (1.0 - zeta * zeta).sqrt();
        let f = |s: f64| {
            1.0 - (-zeta * wn * s).exp() * ((wd * s).cos() + zeta / (1.0 - zeta * zeta).sqrt() * (wd * s).sin())
        };
        let (t, y) = sampled(f, 0.5);
        let m = step_metrics_from(&t, &y, 0.5, 0.6).unwrap();
        let expected = 100.0 * (-std::f64::consts::PI * zeta / (1.0 - zeta * zeta).sqrt()).exp();
        assert!((m.overshoot_percent - expected).abs() < 1e-3, "{} vs {expected}", m.overshoot_percent);
        let want = std::f64::consts::PI / wd - 0.1;
        assert!((m.peak_response_time.unwrap() - want).abs() < 2e-4, "{m:?} against {want}");
        let cross = (0..200_000).map(|k| k as f64 * 1e-5).find(|&s| f(s) >= 0.9).unwrap();
        assert!((m.response_time.unwrap() - (cross - 0.1)).abs() < 2e-4, "{m:?}");
    }

    #[test]
    fn no_change_no_metrics() {
        let (t, y) = sampled(|_| 0.0, 1.0);
        assert_eq!(step_metrics(&t, &y, 1.0), None);
        assert_eq!(step_metrics(&t, &y, 100.0), None);
    }
}
