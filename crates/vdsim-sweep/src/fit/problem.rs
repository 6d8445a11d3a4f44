//! The least-squares problem Levenberg-Marquardt solves: the weighted
//! residuals of every fitted log's run at a point of the search
//! coordinates, and their Jacobian by forward differences.

use super::report::log_name;
use super::{FitSetup, load, overrides_for, run};
use crate::uncertainty::ResidualIndex;
use levenberg_marquardt::LeastSquaresProblem;
use nalgebra::{DMatrix, DVector, Dyn, Owned};
use rayon::prelude::*;
use std::path::PathBuf;
use std::sync::atomic::{AtomicUsize, Ordering};
use vdsim_io::{Config, Override};

/// The residual of a sample a trial run did not reach, or of every sample of
/// a trial point that cannot run at all (a config the check refuses, a run
/// that fails): far above any weighted error (about 1 per sample), so
/// Levenberg-Marquardt rejects the step and shortens it.
pub(super) const PENALTY: f64 = 1e3;

/// The residuals of one log's run: for each target, each sample of
/// `counting` (fixed by the start run: inside the run's times and at speed,
/// so every run has the same residuals), w (simulated - measured); a failed
/// run (or a sample it did not reach) gives [`PENALTY`] there. With `index`,
/// where each comes from (log `log_id`).
pub(super) fn log_residuals(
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

/// A log fitted on: its file (None: the config's own), which of its samples
/// count (fixed by the start run) and its number of residuals.
pub(super) type FittedLog = (Option<PathBuf>, Vec<bool>, usize);

/// The least-squares problem in the search coordinates x.
pub(super) struct Problem<'a> {
    pub(super) setup: &'a FitSetup,
    /// Each log fitted on, its counting samples and its number of residuals.
    pub(super) logs: Vec<FittedLog>,
    pub(super) weights: Vec<f64>,
    pub(super) x: DVector<f64>,
    pub(super) residuals: Option<DVector<f64>>,
    pub(super) runs: &'a AtomicUsize,
    /// Why the last trial point that could not run failed, with its values.
    pub(super) failure: &'a std::sync::Mutex<Option<String>>,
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
