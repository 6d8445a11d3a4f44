//! Warnings from the linear stability checks (runs with `--allow-unstable`).

use vdsim::display::short;
use vdsim_analysis::stability::StabilityCheck;

/// The warning for a step outside the stability region, if it is (runs with
/// `--allow-unstable`).
pub fn warning(check: &StabilityCheck) -> Option<String> {
    if check.is_within_margin() {
        return None;
    }
    let eig: Vec<String> = check.linearization.eigenvalues.iter().map(|c| vdsim::display::complex(*c)).collect();
    let max = check.max_stable_dt.unwrap_or(f64::NAN);
    Some(format!(
        "warning: simulation.dt = {} s is outside {}'s stability region at t = {} s: the linearised model's eigenvalues are [{}] 1/s, and the largest stable dt is {:.4e} s (set by {}). Use dt <= {:.4e} s, or integrator = \"dopri5\" (--allow-unstable: run anyway).",
        short(check.dt),
        check.method.name(),
        short(check.linearization.t),
        eig.join(", "),
        max,
        check.limiting.map_or("-".into(), vdsim::display::complex),
        max
    ))
}
