//! Fitting a config's parameters to measured drives: `vdsim fit`.
//!
//! The problem: parameters p (any scalar config key; `KEY.front` /
//! `KEY.rear` for both wheels of an axle of a per-wheel key) and logs
//! (each a run of the config with `log.file` set to it, see
//! [`vdsim_io::config::LogReplay`]). The residuals are, for every log, every
//! target channel j (a history column the log's `compare` maps) and every
//! sample that counts (inside the run, at least `log.min_speed`):
//!
//! ```text
//! r = w_j (simulated_j(t_i; p) - measured_j(t_i)),   w_j = 1 / RMS(measured_j)
//! ```
//!
//! so that channels of different units count alike. Levenberg-Marquardt
//! (the `levenberg-marquardt` crate) minimises sum r^2; the Jacobian is by
//! forward differences, its columns' runs in parallel (rayon). A bounded
//! parameter `lo:hi` is searched as x with p = lo + (hi - lo)(1 + sin x)/2,
//! so the search never leaves the bounds; an unbounded one as
//! p = p0 + s x, s = max(|p0|, 1e-3).
//!
//! w_j may be scaled by the user (`--target ay:0.2`). A parameter positive
//! by nature (the config refuses it at minus its start) is searched as
//! p = p0 exp(x) when unbounded. A trial point that cannot run (a config
//! the check refuses, a run that fails) gives large residuals, so the step
//! is rejected, not the fit ended; a fit that ends at such a point says
//! the values and the reason.
//!
//! At the optimum, the covariance is the HAC sandwich of
//! [`crate::uncertainty`] (the residuals of a drive are strongly
//! correlated in time; s^2 (J^T J)^-1, which assumes they are not, is
//! reported beside it), with J in the parameters' own units: the standard
//! errors are the square roots of its diagonal, the correlation its
//! normalised form. A parameter the data cannot see (its column of J nearly
//! zero, or J^T J singular along it) or that ended on a bound is reported
//! as not determined, with no standard error.

mod estimate;
mod param;
mod problem;
mod report;
mod setup;

pub use param::{FITTED_SECTIONS, FitParam, overrides_for};
pub use report::{FitResult, FittedParam, TargetRms, fit_json, termination_words};
pub use setup::{FitSetup, load, log_override, run};

use crate::uncertainty::ResidualIndex;
use levenberg_marquardt::{LeastSquaresProblem, LevenbergMarquardt};
use nalgebra::DVector;
use problem::{FittedLog, Problem, log_residuals};
use rayon::prelude::*;
use report::{TargetError, log_name, rms_of, worse_targets};
use std::path::PathBuf;
use std::sync::atomic::{AtomicUsize, Ordering};
use vdsim_io::ConfigError;

/// A fit that cannot be set up or did not converge.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum FitError {
    /// A `--param` that names no usable key, or bad bounds.
    #[error("`--param {spec}`: {why}")]
    Param {
        /// The parameter as given.
        spec: String,
        /// What is wrong, and what is allowed.
        why: String,
    },
    /// A `--target` the logs do not compare.
    #[error("`--target {target}`: {why}")]
    Target {
        /// The target as given.
        target: String,
        /// What is wrong.
        why: String,
    },
    /// A config (with a log or parameter value) that cannot be used.
    #[error("{what}: {source}")]
    Config {
        /// Which run: the log and the parameter values.
        what: String,
        /// Why.
        #[source]
        source: Box<ConfigError>,
    },
    /// A run the fit needs failed at the start values.
    #[error("the run of {log} at the start values failed: {why}")]
    StartRun {
        /// The log.
        log: String,
        /// The run's error.
        why: String,
    },
    /// Nothing to fit, or no log to fit to.
    #[error("{0}")]
    Setup(String),
    /// The runs at the fitted parameters failed.
    #[error("{0}")]
    Failed(String),
}

/// One log's run at the start values: its name, whether it is held out,
/// its config and its history.
struct StartRun {
    name: String,
    holdout: bool,
    config: vdsim_io::Config,
    history: vdsim::History,
}

/// Fits `setup` (see the module docs): the start runs and the weights, the
/// search, every log at the fitted values, then the estimates.
pub fn fit(setup: &FitSetup) -> Result<FitResult, FitError> {
    check_setup(setup)?;
    let runs = AtomicUsize::new(0);
    let every = setup.every_log();
    let start = start_runs(setup, &every, &runs)?;
    let weights = target_weights(setup, &start);
    let (logs, index) = fitted_logs(setup, &start, &every, &weights);
    let x0 = DVector::from_iterator(setup.params.len(), setup.params.iter().map(FitParam::x_start));
    let failure = std::sync::Mutex::new(None);
    let mut problem = Problem {
        setup,
        logs,
        weights: weights.clone(),
        x: x0.clone(),
        residuals: None,
        runs: &runs,
        failure: &failure,
    };
    problem.set_params(&x0);
    let (problem, report) = LevenbergMarquardt::new().with_patience(50).minimize(problem);
    let values: Vec<f64> = setup.params.iter().zip(problem.x.iter()).map(|(p, &xi)| p.value(xi).0).collect();
    let fitted = overrides_for(&setup.params, &values);
    let after = after_runs(setup, &every, &fitted, &runs);
    if let Some(why) = after.iter().zip(&every).find_map(|(r, (_, holdout))| r.as_ref().err().filter(|_| !holdout)) {
        let at: Vec<String> = setup.params.iter().zip(&values).map(|(p, v)| format!("{} = {v}", p.name)).collect();
        return Err(FitError::Failed(format!(
            "the fit ended at parameters that cannot run ({}): {why}{}",
            at.join(", "),
            last_failure(&failure)
                .map_or(String::new(), |l| format!("; the last trial point that could not run was {l}"))
        )));
    }
    let found = estimate::estimate(setup, &problem, &values, &index)?;
    let rms = before_and_after(setup, &start, after);
    Ok(FitResult {
        params: found.params,
        correlation: found.correlation,
        warnings: worse_targets(setup, &rms, &weights),
        rms,
        uncertainty: found.uncertainty,
        weights,
        runs: runs.load(Ordering::Relaxed),
        evaluations: report.number_of_evaluations,
        termination: termination_words(&report.termination),
        converged: report.termination.was_successful(),
        overrides: fitted,
    })
}

/// Why the last trial point that could not run failed, if one did.
fn last_failure(failure: &std::sync::Mutex<Option<String>>) -> Option<String> {
    failure.lock().unwrap_or_else(|e| e.into_inner()).clone()
}

/// Something to fit, and something to fit it to.
fn check_setup(setup: &FitSetup) -> Result<(), FitError> {
    if setup.params.is_empty() {
        return Err(FitError::Setup("nothing to fit: give at least one --param".into()));
    }
    if setup.targets.is_empty() {
        return Err(FitError::Setup(
            "nothing to fit to: give at least one --target (a channel the log compares)".into(),
        ));
    }
    Ok(())
}

/// Every log's config and run at the start values, each target checked
/// against what the log compares.
fn start_runs(
    setup: &FitSetup,
    every: &[(Option<PathBuf>, bool)],
    runs: &AtomicUsize,
) -> Result<Vec<StartRun>, FitError> {
    let mut start = Vec::new();
    for (log, holdout) in every {
        let config = load(setup, log.as_deref(), &[])?;
        let name = log_name(log.as_deref());
        let Some(replay) = &config.log else {
            return Err(FitError::Setup(format!(
                "{name}: the config has no [log] section (file, its columns and `compare`): a fit needs one"
            )));
        };
        for t in &setup.targets {
            if !replay.drive.channels.iter().any(|c| &c.column == t) {
                let known: Vec<&str> = replay.drive.channels.iter().map(|c| c.column.as_str()).collect();
                return Err(FitError::Target {
                    target: t.clone(),
                    why: format!(
                        "[log] compare has no `{t}` (it compares {}); add `{t} = \"COLUMN\"` to log.compare",
                        if known.is_empty() { "nothing".to_string() } else { known.join(", ") }
                    ),
                });
            }
        }
        runs.fetch_add(1, Ordering::Relaxed);
        let history = run(&config).map_err(|e| FitError::StartRun { log: name.clone(), why: e.to_string() })?;
        start.push(StartRun { name, holdout: *holdout, config, history });
    }
    Ok(start)
}

/// Each target's weight: its given weight over the RMS of its measured
/// channel, pooled by samples over the fitted logs (1 where that is 0).
fn target_weights(setup: &FitSetup, start: &[StartRun]) -> Vec<f64> {
    let mut measured2 = vec![(0.0, 0usize); setup.targets.len()];
    for s in start.iter().filter(|s| !s.holdout) {
        let Some(replay) = &s.config.log else { continue };
        for e in replay.drive.errors(&s.history) {
            if let Some(j) = setup.targets.iter().position(|t| *t == e.column) {
                measured2[j].0 += e.measured_rms * e.measured_rms * e.samples as f64;
                measured2[j].1 += e.samples;
            }
        }
    }
    measured2
        .iter()
        .zip(&setup.target_weights)
        .map(|(&(s, n), &given)| {
            let rms = (s / n.max(1) as f64).sqrt();
            given * if rms > 0.0 && rms.is_finite() { 1.0 / rms } else { 1.0 }
        })
        .collect()
}

/// Each fitted log, its counting samples (fixed by its start run) and its
/// number of residuals; and where every residual comes from.
fn fitted_logs(
    setup: &FitSetup,
    start: &[StartRun],
    every: &[(Option<PathBuf>, bool)],
    weights: &[f64],
) -> (Vec<FittedLog>, Vec<ResidualIndex>) {
    let mut index: Vec<ResidualIndex> = Vec::new();
    let mut logs: Vec<FittedLog> = Vec::new();
    for (s, (log, _)) in start.iter().zip(every).filter(|(s, _)| !s.holdout) {
        let counting = s.config.log.as_ref().map_or_else(Vec::new, |l| l.drive.counting(&s.history));
        let mut r = Vec::new();
        let log_id = logs.len();
        log_residuals(
            &s.config,
            Some(&s.history),
            &counting,
            &setup.targets,
            weights,
            &mut r,
            Some((log_id, &mut index)),
        );
        logs.push((log.clone(), counting, r.len()));
    }
    (logs, index)
}

/// Every log at the fitted values (the held-out ones too), run once, in
/// parallel: each target's error, or why the log cannot run there.
fn after_runs(
    setup: &FitSetup,
    every: &[(Option<PathBuf>, bool)],
    fitted: &[vdsim_io::Override],
    runs: &AtomicUsize,
) -> Vec<Result<Vec<TargetError>, String>> {
    let after: Vec<Result<Vec<TargetError>, String>> = every
        .par_iter()
        .map(|(log, _)| {
            let config = load(setup, log.as_deref(), fitted).map_err(|e| e.to_string())?;
            let h = run(&config).map_err(|e| format!("the run of {} failed: {e}", log_name(log.as_deref())))?;
            Ok(rms_of(&config, Some(&h), &setup.targets))
        })
        .collect();
    runs.fetch_add(after.len(), Ordering::Relaxed);
    after
}

/// Before and after, every log (a held-out one that cannot run at the
/// fitted values has no after: NaN).
fn before_and_after(
    setup: &FitSetup,
    start: &[StartRun],
    after: Vec<Result<Vec<TargetError>, String>>,
) -> Vec<TargetRms> {
    let mut rms = Vec::new();
    for (s, after) in start.iter().zip(after) {
        let before = rms_of(&s.config, Some(&s.history), &setup.targets);
        let after = after.unwrap_or_else(|_| rms_of(&s.config, None, &setup.targets));
        for ((target, unit, b, samples), (_, _, a, _)) in before.into_iter().zip(after) {
            let log = s.name.clone();
            rms.push(TargetRms { log, holdout: s.holdout, target, unit, before: b, after: a, samples });
        }
    }
    rms
}
