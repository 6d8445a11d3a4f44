//! What a fit found and how it is said: the fitted parameters, each log's
//! error before and after, the warnings, and fit.json.

use super::FitSetup;
use serde_json::{Map, json};
use std::path::Path;
use vdsim_io::{Config, Override};

/// One log's error on one target, before and after.
#[derive(Clone, Debug, PartialEq)]
pub struct TargetRms {
    /// The log file.
    pub log: String,
    /// Whether it was held out of the fit.
    pub holdout: bool,
    /// The target (history column).
    pub target: String,
    /// Its unit.
    pub unit: String,
    /// RMS error at the start values, the unit.
    pub before: f64,
    /// RMS error at the fitted values, the unit.
    pub after: f64,
    /// Samples compared.
    pub samples: usize,
}

/// A fitted parameter.
#[derive(Clone, Debug, PartialEq)]
pub struct FittedParam {
    /// Its name (`vehicle.Ca.front`).
    pub name: String,
    /// The start value.
    pub start: f64,
    /// The fitted value.
    pub value: f64,
    /// Its standard error, in its unit; None where the data do not
    /// determine it.
    pub std_error: Option<f64>,
    /// What the standard error would be if the residuals were independent
    /// (the textbook s^2 (J^T J)^-1), for comparison.
    pub std_error_independent: Option<f64>,
    /// Whether the data determine it (see the module docs).
    pub determined: bool,
    /// Whether it ended on one of its bounds (then not determined, and no
    /// standard error).
    pub at_bound: bool,
}

/// What a fit found.
#[derive(Clone, Debug)]
pub struct FitResult {
    /// The parameters, in the order given.
    pub params: Vec<FittedParam>,
    /// Their correlation matrix (None entries where a parameter is not
    /// determined).
    pub correlation: Vec<Vec<Option<f64>>>,
    /// Every log's RMS error per target, before and after.
    pub rms: Vec<TargetRms>,
    /// How the standard errors were found (None where no parameter is
    /// determined).
    pub uncertainty: Option<crate::uncertainty::Uncertainty>,
    /// What the user should know: a target the fit made worse over the
    /// fitted logs (the others' weights outweighed it).
    pub warnings: Vec<String>,
    /// The weights 1 / RMS(measured) of the targets, in their order.
    pub weights: Vec<f64>,
    /// Runs made (each log at each parameter vector tried).
    pub runs: usize,
    /// Levenberg-Marquardt's evaluations of the residuals.
    pub evaluations: usize,
    /// Why the optimiser stopped.
    pub termination: String,
    /// Whether that counts as converged.
    pub converged: bool,
    /// The fitted configs' overrides (for the figures and a replay).
    pub overrides: Vec<Override>,
}

/// A warning for each target whose RMS error over the fitted logs (pooled
/// by samples) is larger after the fit than before, by more than 1% and
/// more than 1e-3 of the measured channel's RMS (`weights` are 1 / that
/// RMS times the given weight): a change that small is no change.
pub(super) fn worse_targets(setup: &FitSetup, rms: &[TargetRms], weights: &[f64]) -> Vec<String> {
    let mut out = Vec::new();
    for ((target, weight), w) in setup.targets.iter().zip(&setup.target_weights).zip(weights) {
        let measured_rms = weight / w;
        let (mut before, mut after, mut samples) = (0.0, 0.0, 0usize);
        let mut unit = "";
        for r in rms.iter().filter(|r| !r.holdout && &r.target == target) {
            before += r.before * r.before * r.samples as f64;
            after += r.after * r.after * r.samples as f64;
            samples += r.samples;
            unit = &r.unit;
        }
        if samples == 0 {
            continue;
        }
        let (before, after) = ((before / samples as f64).sqrt(), (after / samples as f64).sqrt());
        if after > 1.01 * before && after - before > 1e-3 * measured_rms {
            out.push(format!(
                "the fit made `{target}` worse over the fitted logs: RMS {before:.6} {unit} before, {after:.6} {unit} after (the other targets outweigh it; weigh it more with --target {target}:W, W > {weight})"
            ));
        }
    }
    out
}

/// A log's name in messages: its path, or the config's own log.
pub(super) fn log_name(log: Option<&Path>) -> String {
    log.map_or("the config's log".to_string(), |l| l.display().to_string())
}

/// A target's (name, unit, RMS error, samples) in one run.
pub(super) type TargetError = (String, String, f64, usize);

/// The RMS error of each target of one log's run (NaN where the run failed).
pub(super) fn rms_of(config: &Config, history: Option<&vdsim::History>, targets: &[String]) -> Vec<TargetError> {
    let Some(log) = &config.log else { return Vec::new() };
    let errors = history.map(|h| log.drive.errors(h)).unwrap_or_default();
    targets
        .iter()
        .map(|t| {
            let unit = history
                .and_then(|h| h.columns().iter().find(|q| &q.name == t).map(|q| q.unit.to_string()))
                .unwrap_or_default();
            match errors.iter().find(|e| &e.column == t) {
                Some(e) => (t.clone(), unit, e.rms, e.samples),
                None => (t.clone(), unit, f64::NAN, 0),
            }
        })
        .collect()
}

/// fit.json: `params` (by name: start, value, std_error (HAC),
/// std_error_independent (what independent residuals would give),
/// determined, at_bound), `correlation` (in the order of params), `rms`
/// (per log and target: before, after, unit, samples, holdout), `weights`
/// (each target's, 1 / RMS(measured) times its given weight),
/// `target_weights` (as given), `uncertainty` (method, samples,
/// effective_samples, residual_lag1_correlation, bandwidth_samples),
/// `warnings`, `runs`, `seconds`, `termination`, `converged`.
pub fn fit_json(setup: &FitSetup, result: &FitResult, seconds: f64) -> serde_json::Value {
    let mut params = Map::new();
    for p in &result.params {
        params.insert(
            p.name.clone(),
            json!({ "start": p.start, "value": p.value, "std_error": p.std_error,
                    "std_error_independent": p.std_error_independent,
                    "determined": p.determined, "at_bound": p.at_bound }),
        );
    }
    let rms: Vec<serde_json::Value> = result
        .rms
        .iter()
        .map(|r| {
            json!({ "log": r.log, "holdout": r.holdout, "target": r.target, "unit": r.unit,
                    "before": r.before, "after": r.after, "samples": r.samples })
        })
        .collect();
    let weights: Map<String, serde_json::Value> =
        setup.targets.iter().zip(&result.weights).map(|(t, w)| (t.clone(), json!(w))).collect();
    let target_weights: Map<String, serde_json::Value> =
        setup.targets.iter().zip(&setup.target_weights).map(|(t, w)| (t.clone(), json!(w))).collect();
    let uncertainty = result.uncertainty.as_ref().map(|u| {
        json!({
            "method": crate::uncertainty::METHOD,
            "samples": u.samples,
            "effective_samples": u.effective_samples,
            "residual_lag1_correlation": u.lag1_correlation,
            "bandwidth_samples": u.bandwidth,
        })
    });
    json!({
        "params": params,
        "param_order": result.params.iter().map(|p| p.name.clone()).collect::<Vec<_>>(),
        "correlation": result.correlation,
        "rms": rms,
        "weights": weights,
        "target_weights": target_weights,
        "uncertainty": uncertainty,
        "warnings": result.warnings,
        "runs": result.runs,
        "evaluations": result.evaluations,
        "seconds": seconds,
        "termination": result.termination,
        "converged": result.converged,
        "config": setup.config.as_ref().map(|c| c.display().to_string()),
    })
}

/// Why Levenberg-Marquardt stopped, in words (not the solver's Debug form).
pub fn termination_words(reason: &levenberg_marquardt::TerminationReason) -> String {
    use levenberg_marquardt::TerminationReason as R;
    match reason {
        R::Converged { ftol: true, xtol: true } => {
            "converged: both the weighted error and the parameters stopped changing".into()
        }
        R::Converged { ftol: true, .. } => "converged: the weighted error stopped changing".into(),
        R::Converged { .. } => "converged: the parameters stopped changing".into(),
        R::ResidualsZero => "converged: the model reproduces the targets exactly".into(),
        R::Orthogonal => "converged: no parameter change lowers the error further (the gradient vanishes)".into(),
        R::LostPatience => "stopped: the most runs the fit may make were made before it converged".into(),
        R::NoParameters => "nothing to fit: no parameters".into(),
        R::NoResiduals => {
            "nothing to fit: no samples of the targets to compare (check min_speed and the columns)".into()
        }
        R::NoImprovementPossible(what) => format!("stopped: {what} cannot improve at machine precision"),
        R::Numerical(what) => format!("stopped: {what} turned non-finite"),
        R::User(what) => format!("stopped: {what}"),
        R::WrongDimensions(what) => format!("stopped: {what} had the wrong size"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_solvers_stops_are_said_in_words() {
        use levenberg_marquardt::TerminationReason as R;
        for reason in [R::Converged { ftol: true, xtol: false }, R::NoResiduals, R::LostPatience, R::Orthogonal] {
            let words = termination_words(&reason);
            assert!(!words.contains('{') && !words.contains("NoResiduals") && words.contains(' '), "{words}");
        }
    }
}
