//! What a fit is set up with: the base config, the logs, the parameters and
//! the targets; and one log's config and run.

use super::{FitError, FitParam, overrides_for};
use std::path::{Path, PathBuf};
use toml::Value;
use vdsim_io::{Config, Override};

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
        let params = parse_params(params, &base, config, &fixed)?;
        let (targets, target_weights) = parse_targets(&targets)?;
        let absolute =
            |l: &PathBuf| std::path::absolute(l).map_err(|e| FitError::Setup(format!("{}: {e}", l.display())));
        let logs: Vec<PathBuf> = logs.iter().map(absolute).collect::<Result<_, _>>()?;
        let holdout: Vec<PathBuf> = holdout.iter().map(absolute).collect::<Result<_, _>>()?;
        check_holdout(&base, &logs, &holdout)?;
        Ok(FitSetup { config: Some(config.to_path_buf()), fixed, logs, holdout, params, targets, target_weights })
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

/// The parameters `specs` of the `base` config (file `config` with `fixed`
/// overrides), each named once; one the config refuses at minus its start
/// is positive by nature, searched on a log scale (bounds, if given,
/// already keep it).
fn parse_params(specs: &[String], base: &Config, config: &Path, fixed: &[Override]) -> Result<Vec<FitParam>, FitError> {
    let mut params: Vec<FitParam> = specs.iter().map(|p| FitParam::parse(p, base)).collect::<Result<_, _>>()?;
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
    for k in 0..params.len() {
        if params[k].bounds.is_none() && params[k].start > 0.0 {
            let mut values: Vec<f64> = params.iter().map(|p| p.start).collect();
            values[k] = -params[k].start;
            let mut all = fixed.to_vec();
            all.extend(overrides_for(&params, &values));
            params[k].positive = Config::load_with(Some(config), &all).is_err();
        }
    }
    Ok(params)
}

/// The targets `NAME` or `NAME:WEIGHT` (weight > 0, 1 by default), each
/// named once: their names and weights.
fn parse_targets(specs: &[String]) -> Result<(Vec<String>, Vec<f64>), FitError> {
    let mut names = Vec::new();
    let mut weights = Vec::new();
    for spec in specs {
        let (name, weight) = match spec.rsplit_once(':') {
            None => (spec.trim().to_string(), 1.0),
            Some((name, w)) => {
                let weight = w.trim().parse::<f64>().ok().filter(|w| w.is_finite() && *w > 0.0).ok_or_else(|| {
                    FitError::Target {
                        target: spec.clone(),
                        why: format!("the weight after `:` must be a number > 0 (`{}:0.2`), not `{w}`", name.trim()),
                    }
                })?;
                (name.trim().to_string(), weight)
            }
        };
        if names.contains(&name) {
            return Err(FitError::Target { target: spec.clone(), why: format!("`{name}` is named twice") });
        }
        names.push(name);
        weights.push(weight);
    }
    Ok((names, weights))
}

/// No held-out log is also fitted on (`logs`, or the `base` config's own
/// log when there are none).
fn check_holdout(base: &Config, logs: &[PathBuf], holdout: &[PathBuf]) -> Result<(), FitError> {
    let same = |a: &Path, b: &Path| match (std::fs::canonicalize(a), std::fs::canonicalize(b)) {
        (Ok(x), Ok(y)) => x == y,
        _ => a == b,
    };
    let own_log = base.log.as_ref().map(|l| l.file.clone());
    for h in holdout {
        let trained =
            if logs.is_empty() { own_log.iter().any(|l| same(l, h)) } else { logs.iter().any(|l| same(l, h)) };
        if trained {
            return Err(FitError::Setup(format!(
                "--holdout {}: that log is also fitted on, so holding it out would test the fit on its own data; hold out a log the fit does not see",
                h.display()
            )));
        }
    }
    Ok(())
}
