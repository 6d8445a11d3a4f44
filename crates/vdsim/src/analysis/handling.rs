//! The handling diagram: steer angle against lateral acceleration in a slow
//! steer ramp, and the understeer gradient fitted on its linear part.
//!
//! In steady cornering the steer angle is delta = L/R + K ay/g, with the path
//! radius R = Ux/r. So delta - L r/Ux = K ay/g: K is the slope of the handling
//! diagram's excess steer against ay/g.

use crate::History;

/// What a handling-diagram run shows.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HandlingFit {
    /// Understeer gradient fitted on the linear part, rad per g.
    pub understeer_gradient: f64,
    /// Largest |ay| reached, m/s^2.
    pub peak_ay: f64,
    /// Points used in the fit.
    pub points: usize,
}

/// Fits K as the least-squares slope of (delta_f - L r/Ux) against ay/g, over
/// the points after `t_from` (s) whose |ay| is at most `linear_share` of the
/// peak |ay| (the linear part). The fit has an intercept, so the constant lag
/// of a ramp behind steady state does not bias the slope. Needs the columns
/// t, delta_lf, r, Ux and ay; None if they are missing or fewer than two
/// points qualify.
pub fn fit_understeer(
    history: &History,
    wheelbase: f64,
    g: f64,
    t_from: f64,
    linear_share: f64,
) -> Option<HandlingFit> {
    let (t, delta, r, ux, ay) = (
        history.column("t")?,
        history.column("delta_lf")?,
        history.column("r")?,
        history.column("Ux")?,
        history.column("ay")?,
    );
    let peak_ay = ay.iter().fold(0.0f64, |m, a| m.max(a.abs()));
    let samples: Vec<(f64, f64)> = (0..t.len())
        .filter(|&k| t[k] >= t_from && ay[k].abs() <= linear_share * peak_ay && ay[k] != 0.0)
        .map(|k| (ay[k] / g, delta[k] - wheelbase * r[k] / ux[k]))
        .collect();
    let n = samples.len() as f64;
    if samples.len() < 2 {
        return None;
    }
    let (mx, my) = (samples.iter().map(|s| s.0).sum::<f64>() / n, samples.iter().map(|s| s.1).sum::<f64>() / n);
    let sxy: f64 = samples.iter().map(|(x, y)| (x - mx) * (y - my)).sum();
    let sxx: f64 = samples.iter().map(|(x, _)| (x - mx) * (x - mx)).sum();
    (sxx > 0.0).then(|| HandlingFit { understeer_gradient: sxy / sxx, peak_ay, points: samples.len() })
}
