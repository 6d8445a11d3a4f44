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

use crate::uncertainty::ResidualIndex;
use levenberg_marquardt::{LeastSquaresProblem, LevenbergMarquardt};
use nalgebra::{DMatrix, DVector, Dyn, Owned};
use rayon::prelude::*;
use serde_json::{Map, json};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use toml::Value;
use vdsim_io::{Config, ConfigError, Override};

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

/// How a parameter maps to config keys.
#[derive(Clone, Debug, PartialEq)]
enum Target {
    /// A scalar key.
    Scalar(String),
    /// Both wheels of one axle of a per-wheel key: the key, the indices
    /// (0, 1 front; 2, 3 rear) and the other wheels' values.
    Axle { key: String, wheels: [usize; 2], base: [f64; 4] },
}

/// A parameter to fit.
#[derive(Clone, Debug, PartialEq)]
pub struct FitParam {
    /// Its name as given (`vehicle.Ca.front`).
    pub name: String,
    /// The config's value, the fit's start.
    pub start: f64,
    /// Bounds (lo, hi), if given.
    pub bounds: Option<(f64, f64)>,
    /// Positive by nature (the config refuses it at -start: a stiffness, a
    /// mass, a length): an unbounded search is p = start exp(x), which
    /// cannot leave the domain.
    pub positive: bool,
    target: Target,
}

/// The config sections whose keys a fit may vary.
pub const FITTED_SECTIONS: [&str; 3] = ["vehicle", "driver", "initial"];

/// A number of a resolved config value.
fn as_number(v: &Value) -> Option<f64> {
    v.as_float().or_else(|| v.as_integer().map(|i| i as f64))
}

/// The resolved value at the dotted `key` of `config`.
fn resolved<'a>(config: &'a Config, key: &str) -> Option<&'a Value> {
    let mut parts = key.split('.');
    let mut v = config.resolved.get(parts.next()?)?;
    for p in parts {
        v = v.as_table()?.get(p)?;
    }
    Some(v)
}

impl FitParam {
    /// Parses `KEY` or `KEY=LO:HI` against the base `config`: a scalar key,
    /// or `KEY.front` / `KEY.rear` of a per-wheel key (both wheels of the
    /// axle, starting from the left wheel's value).
    pub fn parse(spec: &str, config: &Config) -> Result<FitParam, FitError> {
        let bad = |why: String| FitError::Param { spec: spec.to_string(), why };
        let section = spec.split('.').next().unwrap_or_default().trim();
        if !FITTED_SECTIONS.contains(&section) {
            return Err(bad(format!(
                "a fit finds parameters of the car, its driver or its start, keys of [{}]; `[{section}]` sets how the run is made or what it reads, not something a drive measures",
                FITTED_SECTIONS.join("], [")
            )));
        }
        let (name, bounds) = match spec.split_once('=') {
            None => (spec.trim().to_string(), None),
            Some((name, range)) => {
                let (lo, hi) = range
                    .split_once(':')
                    .ok_or_else(|| bad(format!("bounds are LO:HI (`{}=0.5:1.5`), not `{range}`", name.trim())))?;
                let parse = |s: &str| s.trim().parse::<f64>().ok().filter(|x| x.is_finite());
                let (Some(lo), Some(hi)) = (parse(lo), parse(hi)) else {
                    return Err(bad(format!("bounds must be finite numbers, not `{range}`")));
                };
                if lo >= hi {
                    return Err(bad(format!("the lower bound {lo} must be below the upper {hi}")));
                }
                (name.trim().to_string(), Some((lo, hi)))
            }
        };
        let (target, start) = if let Some(key) = name.strip_suffix(".front").or_else(|| name.strip_suffix(".rear")) {
            let wheels = if name.ends_with(".front") { [0, 1] } else { [2, 3] };
            let v = resolved(config, key).ok_or_else(|| bad(format!("the config has no key `{key}`")))?;
            let values: Vec<f64> = v.as_array().map(|a| a.iter().filter_map(as_number).collect()).unwrap_or_default();
            let base: [f64; 4] = values.try_into().map_err(|_| {
                bad(format!("`{key}` is not a per-wheel value [lf, rf, lr, rr]; `.front` and `.rear` are for those"))
            })?;
            (Target::Axle { key: key.to_string(), wheels, base }, base[wheels[0]])
        } else {
            let v = resolved(config, &name).ok_or_else(|| bad(format!("the config has no key `{name}`")))?;
            let start = match v {
                Value::Array(a) => {
                    return Err(bad(format!(
                        "`{name}` is per wheel ({} values): fit `{name}.front` and `{name}.rear`",
                        a.len()
                    )));
                }
                other => as_number(other).ok_or_else(|| bad(format!("`{name}` is not a number")))?,
            };
            (Target::Scalar(name.clone()), start)
        };
        if let Some((lo, hi)) = bounds {
            if !(start >= lo && start <= hi) {
                return Err(bad(format!("the start value {start} lies outside the bounds {lo}:{hi}")));
            }
        }
        Ok(FitParam { name, start, bounds, positive: false, target })
    }

    /// Whether the value sits on a bound (within 1e-6 of the range), where
    /// the data do not determine it and it has no standard error.
    pub fn at_bound(&self, value: f64) -> bool {
        self.bounds.is_some_and(|(lo, hi)| (value - lo).min(hi - value) <= 1e-6 * (hi - lo))
    }

    /// The value at search coordinate `x`, and dvalue/dx.
    fn value(&self, x: f64) -> (f64, f64) {
        match self.bounds {
            Some((lo, hi)) => (lo + (hi - lo) * (1.0 + x.sin()) / 2.0, (hi - lo) * x.cos() / 2.0),
            None if self.positive => {
                let p = self.start * x.exp();
                (p, p)
            }
            None => {
                let s = self.start.abs().max(1e-3);
                (self.start + s * x, s)
            }
        }
    }

    /// The search coordinate of the start value.
    fn x_start(&self) -> f64 {
        match self.bounds {
            Some((lo, hi)) => (2.0 * (self.start - lo) / (hi - lo) - 1.0).clamp(-1.0, 1.0).asin(),
            None => 0.0,
        }
    }
}

/// The overrides that set `params` to `values`: one per scalar key, and one
/// per per-wheel key holding every axle of it that is fitted (so that
/// `Ca.front` and `Ca.rear` make one `vehicle.Ca`).
pub fn overrides_for(params: &[FitParam], values: &[f64]) -> Vec<Override> {
    let mut out: Vec<Override> = Vec::new();
    let mut arrays: Vec<(String, [f64; 4])> = Vec::new();
    for (p, &value) in params.iter().zip(values) {
        match &p.target {
            Target::Scalar(key) => {
                out.push(Override { key: key.clone(), value: Value::Float(value), text: format!("{key}={value}") })
            }
            Target::Axle { key, wheels, base } => {
                let i = match arrays.iter().position(|(k, _)| k == key) {
                    Some(i) => i,
                    None => {
                        arrays.push((key.clone(), *base));
                        arrays.len() - 1
                    }
                };
                arrays[i].1[wheels[0]] = value;
                arrays[i].1[wheels[1]] = value;
            }
        }
    }
    for (key, v) in arrays {
        let text = format!("{key}=[{}, {}, {}, {}]", v[0], v[1], v[2], v[3]);
        out.push(Override { key, value: Value::Array(v.iter().map(|&x| Value::Float(x)).collect()), text });
    }
    out
}

/// What to fit: the base config and its fixed overrides, the logs, the
/// parameters and the target channels.
#[derive(Clone, Debug)]
pub struct FitSetup {
    /// The config file (None: the built-in one).
    pub config: Option<PathBuf>,
    /// `--set` overrides applied to every run.
    pub fixed: Vec<Override>,
    /// The logs fitted on (empty: the config's own `log.file`).
    pub logs: Vec<PathBuf>,
    /// Logs only reported on (`--holdout`).
    pub holdout: Vec<PathBuf>,
    /// The parameters.
    pub params: Vec<FitParam>,
    /// The target channels (history columns the logs compare).
    pub targets: Vec<String>,
    /// Each target's weight as given (`--target ay:0.2`; 1 by default),
    /// which multiplies its 1 / RMS(measured).
    pub target_weights: Vec<f64>,
}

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

/// The override that makes a run replay `log` (`log.file` = its path).
pub fn log_override(log: &Path) -> Override {
    let path = log.display().to_string();
    Override { key: "log.file".into(), value: Value::String(path.clone()), text: format!("log.file={path}") }
}

impl FitSetup {
    /// The setup of fitting the parameters `params` (`KEY` or `KEY=LO:HI`,
    /// see [`FitParam::parse`]) of the config file `config` with `fixed`
    /// overrides to `logs` (empty: the config's own log) on `targets`, with
    /// `holdout` logs reported on. Log paths are made absolute, so that the
    /// `log.file` they set does not depend on the config's folder.
    pub fn new(
        config: &Path,
        fixed: Vec<Override>,
        params: &[String],
        targets: Vec<String>,
        logs: &[PathBuf],
        holdout: &[PathBuf],
    ) -> Result<FitSetup, FitError> {
        let base = Config::load_with(Some(config), &fixed).map_err(|source| FitError::Config {
            what: vdsim_io::config::blame(&source, &config.display().to_string(), &fixed),
            source: Box::new(source),
        })?;
        let mut params: Vec<FitParam> = params.iter().map(|p| FitParam::parse(p, &base)).collect::<Result<_, _>>()?;
        for (k, p) in params.iter().enumerate() {
            if let Some(first) = params[..k].iter().find(|q| q.name == p.name) {
                return Err(FitError::Param {
                    spec: p.name.clone(),
                    why: format!(
                        "`{}` is named twice: one parameter cannot be fitted as two (their correlation would be +1)",
                        first.name
                    ),
                });
            }
        }
        // A parameter the config refuses at minus its start is positive by
        // nature: searched on a log scale (bounds, if given, already keep it).
        for k in 0..params.len() {
            if params[k].bounds.is_none() && params[k].start > 0.0 {
                let mut values: Vec<f64> = params.iter().map(|p| p.start).collect();
                values[k] = -params[k].start;
                let probe = overrides_for(&params, &values);
                let mut all = fixed.clone();
                all.extend(probe);
                params[k].positive = Config::load_with(Some(config), &all).is_err();
            }
        }
        let mut names = Vec::new();
        let mut target_weights = Vec::new();
        for spec in &targets {
            let (name, weight) = match spec.rsplit_once(':') {
                None => (spec.trim().to_string(), 1.0),
                Some((name, w)) => {
                    let weight =
                        w.trim().parse::<f64>().ok().filter(|w| w.is_finite() && *w > 0.0).ok_or_else(|| {
                            FitError::Target {
                                target: spec.clone(),
                                why: format!(
                                    "the weight after `:` must be a number > 0 (`{}:0.2`), not `{w}`",
                                    name.trim()
                                ),
                            }
                        })?;
                    (name.trim().to_string(), weight)
                }
            };
            if names.contains(&name) {
                return Err(FitError::Target { target: spec.clone(), why: format!("`{name}` is named twice") });
            }
            names.push(name);
            target_weights.push(weight);
        }
        let absolute =
            |l: &PathBuf| std::path::absolute(l).map_err(|e| FitError::Setup(format!("{}: {e}", l.display())));
        let logs: Vec<PathBuf> = logs.iter().map(absolute).collect::<Result<_, _>>()?;
        let holdout: Vec<PathBuf> = holdout.iter().map(absolute).collect::<Result<_, _>>()?;
        let same = |a: &Path, b: &Path| match (std::fs::canonicalize(a), std::fs::canonicalize(b)) {
            (Ok(x), Ok(y)) => x == y,
            _ => a == b,
        };
        let own_log = base.log.as_ref().map(|l| l.file.clone());
        for h in &holdout {
            let trained =
                if logs.is_empty() { own_log.iter().any(|l| same(l, h)) } else { logs.iter().any(|l| same(l, h)) };
            if trained {
                return Err(FitError::Setup(format!(
                    "--holdout {}: that log is also fitted on, so holding it out would test the fit on its own data; hold out a log the fit does not see",
                    h.display()
                )));
            }
        }
        Ok(FitSetup {
            config: Some(config.to_path_buf()),
            fixed,
            logs,
            holdout,
            params,
            targets: names,
            target_weights,
        })
    }

    /// Every log of the fit in order, the fitted ones (None: the config's
    /// own) then the held-out ones, each with whether it is held out.
    pub fn every_log(&self) -> Vec<(Option<PathBuf>, bool)> {
        let fitted: Vec<(Option<PathBuf>, bool)> = if self.logs.is_empty() {
            vec![(None, false)]
        } else {
            self.logs.iter().cloned().map(|l| (Some(l), false)).collect()
        };
        fitted.into_iter().chain(self.holdout.iter().cloned().map(|l| (Some(l), true))).collect()
    }
}

/// Loads the config for `log` (or the config's own log) with `params` set.
pub fn load(setup: &FitSetup, log: Option<&Path>, params: &[Override]) -> Result<Config, FitError> {
    let mut overrides = setup.fixed.clone();
    overrides.extend(log.map(log_override));
    overrides.extend(params.iter().cloned());
    Config::load_with(setup.config.as_deref(), &overrides).map_err(|source| FitError::Config {
        what: format!(
            "the run of {}{}",
            log.map_or("the config's log".to_string(), |l| l.display().to_string()),
            if params.is_empty() {
                String::new()
            } else {
                format!(" with {}", params.iter().map(|o| o.text.as_str()).collect::<Vec<_>>().join(", "))
            }
        ),
        source: Box::new(source),
    })
}

/// One run of a log's config: its history, or why it failed.
pub fn run(config: &Config) -> Result<vdsim::History, vdsim::SimError> {
    let mut h = vdsim::History::new();
    config.simulator.run(&mut h)?;
    Ok(h)
}

/// The residual of a sample a trial run did not reach, or of every sample of
/// a trial point that cannot run at all (a config the check refuses, a run
/// that fails): far above any weighted error (about 1 per sample), so
/// Levenberg-Marquardt rejects the step and shortens it.
const PENALTY: f64 = 1e3;

/// The residuals of one log's run: for each target, each sample of
/// `counting` (fixed by the start run: inside the run's times and at speed,
/// so every run has the same residuals), w (simulated - measured); a failed
/// run (or a sample it did not reach) gives [`PENALTY`] there. With `index`,
/// where each comes from (log `log_id`).
fn log_residuals(
    config: &Config,
    history: Option<&vdsim::History>,
    counting: &[bool],
    targets: &[String],
    weights: &[f64],
    out: &mut Vec<f64>,
    mut index: Option<(usize, &mut Vec<ResidualIndex>)>,
) {
    let Some(log) = &config.log else { return };
    for (j, (target, w)) in targets.iter().zip(weights).enumerate() {
        let Some(ch) = log.drive.channels.iter().find(|c| &c.column == target) else { continue };
        let sim = history.and_then(|h| log.drive.simulated(h, target));
        for (i, (&m, &c)) in ch.values.iter().zip(counting).enumerate() {
            if !c || !m.is_finite() {
                continue;
            }
            let r = match sim.as_ref().and_then(|s| s[i]) {
                Some(s) if s.is_finite() => w * (s - m),
                _ => PENALTY,
            };
            out.push(r);
            if let Some((log_id, index)) = index.as_mut() {
                index.push(ResidualIndex { log: *log_id, target: j, sample: i });
            }
        }
    }
}

/// The least-squares problem in the search coordinates x.
struct Problem<'a> {
    setup: &'a FitSetup,
    /// Each log fitted on, its counting samples and its number of residuals.
    logs: Vec<(Option<PathBuf>, Vec<bool>, usize)>,
    weights: Vec<f64>,
    x: DVector<f64>,
    residuals: Option<DVector<f64>>,
    runs: &'a AtomicUsize,
    /// Why the last trial point that could not run failed, with its values.
    failure: &'a std::sync::Mutex<Option<String>>,
}

impl Problem<'_> {
    /// The parameters' overrides at x.
    fn overrides(&self, x: &DVector<f64>) -> Vec<Override> {
        let values: Vec<f64> = self.setup.params.iter().zip(x.iter()).map(|(p, &xi)| p.value(xi).0).collect();
        overrides_for(&self.setup.params, &values)
    }

    /// The residual vector at x: every log's, in order (logs run in
    /// parallel). A log whose config is refused or whose run fails at x
    /// gives [`PENALTY`] everywhere (a rejected step, not the fit's end),
    /// and the reason is kept for the message should the fit end there.
    fn residuals_at(&self, x: &DVector<f64>) -> Option<DVector<f64>> {
        Some(self.residuals_or_failure(x).0)
    }

    /// [`Self::residuals_at`], with the reason if a log could not run.
    fn residuals_or_failure(&self, x: &DVector<f64>) -> (DVector<f64>, Option<String>) {
        let overrides = self.overrides(x);
        let values = || overrides.iter().map(|o| o.text.as_str()).collect::<Vec<_>>().join(", ");
        let here = std::sync::Mutex::new(None);
        let parts: Vec<Vec<f64>> = self
            .logs
            .par_iter()
            .map(|(log, counting, len)| {
                let failed = |why: String| {
                    let said = format!("at {}: {why}", values());
                    *here.lock().unwrap_or_else(|e| e.into_inner()) = Some(said.clone());
                    *self.failure.lock().unwrap_or_else(|e| e.into_inner()) = Some(said);
                    vec![PENALTY; *len]
                };
                let config = match load(self.setup, log.as_deref(), &overrides) {
                    Ok(c) => c,
                    Err(e) => return failed(e.to_string()),
                };
                self.runs.fetch_add(1, Ordering::Relaxed);
                let h = match run(&config) {
                    Ok(h) => Some(h),
                    Err(e) => {
                        let _ = failed(format!("the run of {} failed: {e}", log_name(log.as_deref())));
                        None
                    }
                };
                let mut r = Vec::with_capacity(*len);
                log_residuals(&config, h.as_ref(), counting, &self.setup.targets, &self.weights, &mut r, None);
                r
            })
            .collect();
        (DVector::from_vec(parts.concat()), here.into_inner().unwrap_or_else(|e| e.into_inner()))
    }
}

impl LeastSquaresProblem<f64, Dyn, Dyn> for Problem<'_> {
    type ResidualStorage = Owned<f64, Dyn>;
    type JacobianStorage = Owned<f64, Dyn, Dyn>;
    type ParameterStorage = Owned<f64, Dyn>;

    fn set_params(&mut self, x: &DVector<f64>) {
        self.x = x.clone();
        self.residuals = self.residuals_at(x);
    }

    fn params(&self) -> DVector<f64> {
        self.x.clone()
    }

    fn residuals(&self) -> Option<DVector<f64>> {
        self.residuals.clone()
    }

    fn jacobian(&self) -> Option<DMatrix<f64>> {
        let r0 = self.residuals.as_ref()?;
        let n = self.x.len();
        // Forward differences, each column's runs in parallel.
        let columns: Vec<Option<DVector<f64>>> = (0..n)
            .into_par_iter()
            .map(|k| {
                // Forward, or backward where the forward point cannot run
                // (a parameter at the edge of what the config accepts).
                let h = 1e-6 * (1.0 + self.x[k].abs());
                for step in [h, -h] {
                    let mut moved = self.x.clone();
                    moved[k] += step;
                    let (r, failed) = self.residuals_or_failure(&moved);
                    if failed.is_none() && r.len() == r0.len() {
                        return Some((r - r0) / step);
                    }
                }
                None
            })
            .collect();
        let mut j = DMatrix::zeros(r0.len(), n);
        for (k, c) in columns.into_iter().enumerate() {
            j.set_column(k, &c?);
        }
        Some(j)
    }
}

/// A warning for each target whose RMS error over the fitted logs (pooled
/// by samples) is larger after the fit than before, by more than 1% and
/// more than 1e-3 of the measured channel's RMS (`weights` are 1 / that
/// RMS times the given weight): a change that small is no change.
fn worse_targets(setup: &FitSetup, rms: &[TargetRms], weights: &[f64]) -> Vec<String> {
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
fn log_name(log: Option<&Path>) -> String {
    log.map_or("the config's log".to_string(), |l| l.display().to_string())
}

/// A target's (name, unit, RMS error, samples) in one run.
type TargetError = (String, String, f64, usize);

/// The RMS error of each target of one log's run (NaN where the run failed).
fn rms_of(config: &Config, history: Option<&vdsim::History>, targets: &[String]) -> Vec<TargetError> {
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

/// Fits `setup` (see the module docs).
pub fn fit(setup: &FitSetup) -> Result<FitResult, FitError> {
    if setup.params.is_empty() {
        return Err(FitError::Setup("nothing to fit: give at least one --param".into()));
    }
    if setup.targets.is_empty() {
        return Err(FitError::Setup(
            "nothing to fit to: give at least one --target (a channel the log compares)".into(),
        ));
    }
    let runs = AtomicUsize::new(0);
    // The start: every log's config and run, the targets checked, the weights.
    let mut measured2 = vec![(0.0, 0usize); setup.targets.len()];
    let mut start_runs = Vec::new();
    let every = setup.every_log();
    for (log, is_holdout) in &every {
        let config = load(setup, log.as_deref(), &[])?;
        let name = log.as_ref().map_or("the config's log".to_string(), |l| l.display().to_string());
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
        let h = run(&config).map_err(|e| FitError::StartRun { log: name.clone(), why: e.to_string() })?;
        let is_holdout = *is_holdout;
        if !is_holdout {
            if let Some(replay) = &config.log {
                let h = &h;
                for e in replay.drive.errors(h) {
                    if let Some(j) = setup.targets.iter().position(|t| *t == e.column) {
                        measured2[j].0 += e.measured_rms * e.measured_rms * e.samples as f64;
                        measured2[j].1 += e.samples;
                    }
                }
            }
        }
        start_runs.push((name, is_holdout, config, h));
    }
    let weights: Vec<f64> = measured2
        .iter()
        .zip(&setup.target_weights)
        .map(|(&(s, n), &given)| {
            let rms = (s / n.max(1) as f64).sqrt();
            given * if rms > 0.0 && rms.is_finite() { 1.0 / rms } else { 1.0 }
        })
        .collect();
    let x0 = DVector::from_iterator(setup.params.len(), setup.params.iter().map(FitParam::x_start));
    // Each fitted log, its counting samples, and where its residuals come from.
    let mut index: Vec<ResidualIndex> = Vec::new();
    let mut fitted_logs: Vec<(Option<PathBuf>, Vec<bool>, usize)> = Vec::new();
    for ((_, holdout, config, h), (log, _)) in start_runs.iter().zip(&every) {
        if *holdout {
            continue;
        }
        let counting = config.log.as_ref().map_or_else(Vec::new, |l| l.drive.counting(h));
        let mut r = Vec::new();
        let log_id = fitted_logs.len();
        log_residuals(config, Some(h), &counting, &setup.targets, &weights, &mut r, Some((log_id, &mut index)));
        fitted_logs.push((log.clone(), counting, r.len()));
    }
    let failure = std::sync::Mutex::new(None);
    let mut problem = Problem {
        setup,
        logs: fitted_logs,
        weights: weights.clone(),
        x: x0.clone(),
        residuals: None,
        runs: &runs,
        failure: &failure,
    };
    problem.set_params(&x0);
    let (problem, report) = LevenbergMarquardt::new().with_patience(50).minimize(problem);
    let x = problem.x.clone();
    let n = x.len();
    let values: Vec<f64> = setup.params.iter().zip(x.iter()).map(|(p, &xi)| p.value(xi).0).collect();
    // Every log at the fitted values (the held-out ones too), run once: the
    // RMS after, and the check that the fitted point runs on every fitted
    // log (if it cannot, say where and why).
    let fitted = overrides_for(&setup.params, &values);
    let after_runs: Vec<Result<Vec<TargetError>, String>> = start_runs
        .par_iter()
        .zip(&every)
        .map(|(_, (log, _))| {
            let config = load(setup, log.as_deref(), &fitted).map_err(|e| e.to_string())?;
            let h = run(&config).map_err(|e| format!("the run of {} failed: {e}", log_name(log.as_deref())))?;
            Ok(rms_of(&config, Some(&h), &setup.targets))
        })
        .collect();
    runs.fetch_add(after_runs.len(), Ordering::Relaxed);
    let final_failure =
        after_runs.iter().zip(&every).find_map(|(r, (_, holdout))| r.as_ref().err().filter(|_| !holdout));
    if let Some(why) = final_failure {
        let at: Vec<String> = setup.params.iter().zip(&values).map(|(p, v)| format!("{} = {v}", p.name)).collect();
        let last = failure.lock().unwrap_or_else(|e| e.into_inner()).clone();
        return Err(FitError::Failed(format!(
            "the fit ended at parameters that cannot run ({}): {why}{}",
            at.join(", "),
            last.map_or(String::new(), |l| format!("; the last trial point that could not run was {l}"))
        )));
    }
    let r =
        problem.residuals.clone().ok_or_else(|| FitError::Failed("no residuals at the fitted parameters".into()))?;
    // Standard errors and correlations in the parameters' own units.
    let j_x = problem.jacobian().ok_or_else(|| {
        let last = failure.lock().unwrap_or_else(|e| e.into_inner()).clone();
        FitError::Failed(format!(
            "a parameter cannot move from the fitted values either way to find its derivative: {}",
            last.unwrap_or_else(|| "the runs failed".into())
        ))
    })?;
    let mut j = j_x.clone();
    for (k, p) in setup.params.iter().enumerate() {
        let (_, dv) = p.value(x[k]);
        if dv != 0.0 {
            let col = j.column(k) / dv;
            j.set_column(k, &col);
        }
    }
    let at_bound: Vec<bool> = setup.params.iter().zip(&values).map(|(p, &v)| p.at_bound(v)).collect();
    let jtj = j.transpose() * &j;
    let largest = (0..n).map(|k| jtj[(k, k)]).fold(0.0f64, f64::max);
    // A parameter the data do not see: a column that is (relatively) zero,
    // or J^T J singular along it. One on a bound is held there, not fitted.
    let mut determined: Vec<bool> =
        (0..n).map(|k| !at_bound[k] && jtj[(k, k)] > 1e-14 * largest && jtj[(k, k)] > 0.0).collect();
    let mut cov: Option<DMatrix<f64>> = None;
    let mut independent: Option<DMatrix<f64>> = None;
    let mut uncertainty: Option<crate::uncertainty::Uncertainty> = None;
    let idx: Vec<usize> = (0..n).filter(|&k| determined[k]).collect();
    if !idx.is_empty() {
        let sub = DMatrix::from_fn(idx.len(), idx.len(), |a, b| jtj[(idx[a], idx[b])]);
        // Scale to unit diagonal so the condition number means something.
        let d: Vec<f64> = (0..idx.len()).map(|a| sub[(a, a)].sqrt()).collect();
        let scaled = DMatrix::from_fn(idx.len(), idx.len(), |a, b| sub[(a, b)] / (d[a] * d[b]));
        let svd = scaled.clone().svd(false, false);
        let (smax, smin) = (svd.singular_values.max(), svd.singular_values.min());
        let j_sub = DMatrix::from_fn(j.nrows(), idx.len(), |i, a| j[(i, idx[a])]);
        match crate::uncertainty::covariance(&j_sub, &r, &index) {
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
                cov = Some(spread(&u.covariance));
                independent = Some(spread(&u.independent));
                uncertainty = Some(u);
            }
            _ => {
                for &k in &idx {
                    determined[k] = false;
                }
            }
        }
    }
    let std_error = |c: &Option<DMatrix<f64>>, k: usize| {
        c.as_ref().map(|c| c[(k, k)].sqrt()).filter(|v| v.is_finite() && determined[k])
    };
    let params: Vec<FittedParam> = setup
        .params
        .iter()
        .enumerate()
        .map(|(k, p)| {
            let se = std_error(&cov, k);
            // Worse than 100% of its value, or no error at all: not determined.
            let seen = determined[k] && se.is_some_and(|e| e <= values[k].abs().max(1e-12));
            FittedParam {
                name: p.name.clone(),
                start: p.start,
                value: values[k],
                std_error: se.filter(|_| seen),
                std_error_independent: std_error(&independent, k).filter(|_| seen),
                determined: seen,
                at_bound: at_bound[k],
            }
        })
        .collect();
    let correlation: Vec<Vec<Option<f64>>> = (0..n)
        .map(|a| {
            (0..n)
                .map(|b| {
                    let c = cov.as_ref()?;
                    let v = c[(a, b)] / (c[(a, a)] * c[(b, b)]).sqrt();
                    (v.is_finite() && params[a].determined && params[b].determined).then_some(v)
                })
                .collect()
        })
        .collect();
    // Before and after, every log (a held-out one that cannot run at the
    // fitted values has no after: NaN).
    let mut rms = Vec::new();
    for ((name, holdout, config, h), after) in start_runs.iter().zip(after_runs) {
        let before = rms_of(config, Some(h), &setup.targets);
        let after = after.unwrap_or_else(|_| rms_of(config, None, &setup.targets));
        for ((target, unit, b, samples), (_, _, a, _)) in before.into_iter().zip(after) {
            rms.push(TargetRms { log: name.clone(), holdout: *holdout, target, unit, before: b, after: a, samples });
        }
    }
    Ok(FitResult {
        params,
        correlation,
        warnings: worse_targets(setup, &rms, &weights),
        rms,
        uncertainty,
        weights,
        runs: runs.load(Ordering::Relaxed),
        evaluations: report.number_of_evaluations,
        termination: termination_words(&report.termination),
        converged: report.termination.was_successful(),
        overrides: fitted,
    })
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
