//! Parameter sweeps: a configuration run once for every combination of the
//! values of some of its keys, the runs spread over all cores (rayon), each
//! reduced to its key figures and step-response metrics; and fits of a
//! config's parameters to measured drives ([`fit`]), whose runs go in
//! parallel the same way.

#![warn(missing_docs)]

pub mod fit;
pub mod uncertainty;

use std::path::Path;
use vdsim::History;
use vdsim_io::{Config, LiveHistory, Override};

/// The most runs one sweep (or comparison) may have: a million.
pub const MAX_RUNS: usize = 1_000_000;

/// How many combinations `lists` give (the product of their lengths), or an
/// error naming the sizes if that is more than [`MAX_RUNS`]; checked before
/// any combination is built.
pub fn count_combinations(lists: &[Vec<Override>]) -> Result<usize, String> {
    let mut n: usize = 1;
    for list in lists {
        n = n.checked_mul(list.len()).filter(|&n| n <= MAX_RUNS).ok_or_else(|| {
            let sizes: Vec<String> = lists.iter().map(|l| l.len().to_string()).collect();
            format!(
                "the --vary lists ({} values) give more than {MAX_RUNS} combinations; vary fewer values at once",
                sizes.join(" x ")
            )
        })?;
    }
    Ok(n)
}

/// Every combination of one value from each list, the last list varying
/// fastest (check their number with [`count_combinations`] first).
pub fn combinations(lists: &[Vec<Override>]) -> Vec<Vec<Override>> {
    lists.iter().fold(vec![Vec::new()], |acc, list| {
        acc.iter()
            .flat_map(|prefix| {
                list.iter().map(move |o| {
                    let mut v = prefix.clone();
                    v.push(o.clone());
                    v
                })
            })
            .collect()
    })
}

pub use vdsim_analysis::key_figures::Metrics;

/// One run of a sweep.
#[derive(Clone, Debug)]
pub struct RunResult {
    /// The overrides of this run, in the order of the varied keys.
    pub case: Vec<Override>,
    /// The run's figures (up to the failure, for a run that stopped early).
    pub metrics: Option<Metrics>,
    /// Why the run failed (bad configuration, or it went wayward), if it did.
    pub error: Option<String>,
    /// The history, if asked for.
    pub history: Option<History>,
}

/// Loads the config at `base` (None: the built-in) with `fixed` and then
/// `case` overrides, runs it, and keeps its figures (and history if
/// `keep_history`). Never panics on bad input: the error is in the result.
/// The run is behind the stability guard ([`vdsim_analysis::stability::run_checked`])
/// unless `allow_unstable`.
pub fn run_case(
    base: Option<&Path>,
    fixed: &[Override],
    case: &[Override],
    keep_history: bool,
    allow_unstable: bool,
) -> RunResult {
    match load_case(base, fixed, case) {
        Ok(config) => run_loaded(&config, case, keep_history, allow_unstable),
        Err(e) => RunResult { case: case.to_vec(), metrics: None, error: Some(e.to_string()), history: None },
    }
}

/// Runs the loaded `config` of `case` behind the guard (unless
/// `allow_unstable`) and keeps its figures (and history if `keep_history`).
fn run_loaded(config: &Config, case: &[Override], keep_history: bool, allow_unstable: bool) -> RunResult {
    let mut live = vdsim_io::LiveHistory::new();
    let run =
        vdsim_analysis::stability::run_checked_into(&config.simulator, &mut live, allow_unstable, LiveHistory::history);
    let (history, error) = (live.into_history(), run.error.map(|e| e.to_string()));
    let metrics = Some(Metrics::of(&history, config.simulator.driver()));
    RunResult { case: case.to_vec(), metrics, error, history: keep_history.then_some(history) }
}

/// The config at `base` (None: the built-in) with `fixed` and then `case`
/// overrides, checked.
pub fn load_case(base: Option<&Path>, fixed: &[Override], case: &[Override]) -> Result<Config, vdsim_io::ConfigError> {
    let mut overrides = fixed.to_vec();
    overrides.extend(case.iter().cloned());
    Config::load_with(base, &overrides)
}

/// A case whose config is bad input.
#[derive(Debug)]
pub struct BadCase {
    /// Its index in the cases.
    pub index: usize,
    /// Its overrides.
    pub case: Vec<Override>,
    /// What is wrong.
    pub error: vdsim_io::ConfigError,
}

fn pool(threads: Option<usize>) -> Result<rayon::ThreadPool, rayon::ThreadPoolBuildError> {
    let mut builder = rayon::ThreadPoolBuilder::new();
    if let Some(n) = threads {
        builder = builder.num_threads(n);
    }
    builder.build()
}

/// Checks every case's config (in parallel) before anything runs: the first
/// bad one (in case order), if any.
pub fn check_cases(
    base: Option<&Path>,
    fixed: &[Override],
    cases: &[Vec<Override>],
    threads: Option<usize>,
) -> Result<Option<BadCase>, rayon::ThreadPoolBuildError> {
    Ok(pool(threads)?.install(|| first_bad(&|case| load_case(base, fixed, case), cases)))
}

/// The first case (in case order) whose config `load` refuses, loading them
/// in parallel on the current pool.
fn first_bad(load: &LoadCase<'_>, cases: &[Vec<Override>]) -> Option<BadCase> {
    use rayon::prelude::*;
    cases
        .par_iter()
        .enumerate()
        .find_map_first(|(index, case)| load(case).err().map(|error| BadCase { index, case: case.clone(), error }))
}

/// A case's config from its overrides.
type LoadCase<'a> = dyn Fn(&[Override]) -> Result<Config, vdsim_io::ConfigError> + Sync + 'a;

/// Runs the config `load` gives for each case, in parallel: first every
/// case is loaded (checked), and the first bad one (in case order) is
/// returned without running anything; then each runs behind the stability
/// guard and is reduced to its figures. For callers that hold the config as
/// text (the Python bindings, a remote worker).
pub fn sweep_with(
    load: &LoadCase<'_>,
    cases: &[Vec<Override>],
    options: SweepOptions,
) -> Result<Result<Vec<RunResult>, Box<BadCase>>, rayon::ThreadPoolBuildError> {
    use rayon::prelude::*;
    Ok(pool(options.threads)?.install(|| {
        if let Some(bad) = first_bad(load, cases) {
            return Err(Box::new(bad));
        }
        Ok(cases
            .par_iter()
            .map(|case| match load(case) {
                Ok(config) => run_loaded(&config, case, options.keep_histories, options.allow_unstable),
                Err(e) => RunResult { case: case.clone(), metrics: None, error: Some(e.to_string()), history: None },
            })
            .collect())
    }))
}

/// How a sweep runs.
#[derive(Clone, Copy, Debug, Default)]
pub struct SweepOptions {
    /// Keep each run's history.
    pub keep_histories: bool,
    /// Worker threads (None: all cores).
    pub threads: Option<usize>,
    /// Run where the step is outside the stability region.
    pub allow_unstable: bool,
}

/// Runs every case, in parallel, calling `done` after each run; results in
/// the order of `cases`.
pub fn sweep(
    base: Option<&Path>,
    fixed: &[Override],
    cases: &[Vec<Override>],
    options: SweepOptions,
    done: &(dyn Fn() + Sync),
) -> Result<Vec<RunResult>, rayon::ThreadPoolBuildError> {
    use rayon::prelude::*;
    Ok(pool(options.threads)?.install(|| {
        cases
            .par_iter()
            .map(|case| {
                let r = run_case(base, fixed, case, options.keep_histories, options.allow_unstable);
                done();
                r
            })
            .collect()
    }))
}

const STEP_FIELDS: [&str; 6] = ["steady_state", "rise_time", "peak", "t_peak", "overshoot_percent", "settling_time"];

/// `sweep.csv`: one row per run, the varied values under their keys, then
/// `status`, `error`, `warnings` (the signals that had not settled),
/// `steady_r`, `peak_r`, `peak_ay`, `final_Uy` and for r, Uy and ay the
/// step-response metrics (`r_rise_time`, ...). Figures a run does not have
/// (or that need a steady state it did not reach) are empty, not zero.
pub fn csv_text(keys: &[String], results: &[RunResult]) -> String {
    let quote = |s: &str| {
        if s.contains([',', '"', '\n']) { format!("\"{}\"", s.replace('"', "\"\"")) } else { s.to_string() }
    };
    let num = |v: Option<f64>| v.map_or(String::new(), |x| format!("{x:?}"));
    let mut header: Vec<String> = keys.to_vec();
    header.extend(["status", "error", "warnings", "steady_r", "peak_r", "peak_ay", "final_Uy"].map(String::from));
    for signal in ["r", "Uy", "ay"] {
        header.extend(STEP_FIELDS.iter().map(|f| format!("{signal}_{f}")));
    }
    let mut out = header.iter().map(|h| quote(h)).collect::<Vec<_>>().join(",");
    out.push('\n');
    for r in results {
        let mut cells: Vec<String> = r.case.iter().map(|o| quote(&o.value_text())).collect();
        cells.push(if r.error.is_some() { "failed" } else { "ok" }.into());
        cells.push(quote(r.error.as_deref().unwrap_or("")));
        let m = r.metrics.as_ref();
        let unsettled: Vec<&str> = m.map_or(Vec::new(), |m| m.unsettled.iter().map(|(_, w)| w.as_str()).collect());
        cells.push(quote(&unsettled.join("; ")));
        cells.extend([
            num(m.and_then(|m| m.steady_r)),
            num(m.and_then(|m| m.peak_r)),
            num(m.and_then(|m| m.peak_ay)),
            num(m.and_then(|m| m.final_uy)),
        ]);
        for signal in ["r", "Uy", "ay"] {
            let s = m.and_then(|m| m.step.iter().find(|(n, _)| *n == signal).map(|(_, s)| *s));
            // A signal that has not settled: only its peak is a result.
            let ok = m.is_some_and(|m| m.settled(signal));
            let steady = |v: Option<f64>| if ok { v } else { None };
            let fields = s.map(|s| {
                [
                    steady(Some(s.steady_state)),
                    steady(s.rise_time),
                    Some(s.peak),
                    Some(s.t_peak),
                    steady(Some(s.overshoot_percent)),
                    steady(Some(s.settling_time)),
                ]
            });
            for i in 0..STEP_FIELDS.len() {
                cells.push(num(fields.and_then(|f| f[i])));
            }
        }
        out.push_str(&cells.join(","));
        out.push('\n');
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn vary(text: &str) -> Vec<Override> {
        Override::parse_list(text).unwrap()
    }

    #[test]
    fn the_sweeps_rows_equal_the_same_runs_made_one_by_one() {
        let cases = combinations(&[vary("simulation.speed=10:10:30"), vary("driver.deltaf_deg=1,3")]);
        assert_eq!(cases.len(), 6);
        let options = SweepOptions { keep_histories: true, threads: Some(2), allow_unstable: false };
        let results = sweep(None, &[], &cases, options, &|| {}).unwrap();
        for (case, r) in cases.iter().zip(&results) {
            let alone = run_case(None, &[], case, true, false);
            assert_eq!(r.metrics, alone.metrics);
            assert_eq!(r.history.as_ref().unwrap().column("r"), alone.history.as_ref().unwrap().column("r"));
        }
        let csv = csv_text(&["simulation.speed".into(), "driver.deltaf_deg".into()], &results);
        let lines: Vec<&str> = csv.lines().collect();
        assert_eq!(lines.len(), 7);
        assert!(lines[0].starts_with(
            "simulation.speed,driver.deltaf_deg,status,error,warnings,steady_r,peak_r,peak_ay,final_Uy,r_steady_state"
        ));
        assert!(lines[1].starts_with("10.0,1,ok,,"), "{}", lines[1]);
    }

    #[test]
    fn a_failing_run_records_its_error_and_the_rest_go_on() {
        let cases = combinations(&[vary("vehicle.m=1737,-5"), vary("simulation.dt=0.001,0.1")]);
        let results = sweep(None, &[], &cases, SweepOptions::default(), &|| {}).unwrap();
        assert!(results[0].error.is_none());
        assert!(results[1].error.as_deref().unwrap().contains("the integration is unstable at t = 0 s"));
        assert!(results[2].error.as_deref().unwrap().contains("`vehicle.m` = -5"));
        let csv = csv_text(&["vehicle.m".into(), "simulation.dt".into()], &results);
        assert!(csv.lines().nth(3).unwrap().starts_with("-5,0.001,failed,`vehicle.m` = -5"), "{csv}");
        let bad = check_cases(None, &[], &cases, None).unwrap().unwrap();
        assert_eq!(bad.index, 2, "the first bad config, in case order");
        let unstable_allowed = SweepOptions { allow_unstable: true, ..SweepOptions::default() };
        let results = sweep(None, &[], &cases[1..2], unstable_allowed, &|| {}).unwrap();
        assert!(results[0].error.is_none(), "{:?}", results[0].error);
    }

    #[test]
    fn the_number_of_combinations_is_checked_before_any_is_built() {
        let big = vary("driver.deltaf_deg=0:1:100000");
        assert_eq!(count_combinations(std::slice::from_ref(&big)), Ok(100_001));
        let err = count_combinations(&[big.clone(), big]).unwrap_err();
        assert!(err.contains("100001 x 100001") && err.contains("more than 1000000"), "{err}");
    }

    #[test]
    fn every_combination_of_the_varied_values() {
        let lists = vec![vary("simulation.tmodel=linear,fiala"), vary("driver.deltaf_deg=1,2,4")];
        let combos = combinations(&lists);
        assert_eq!(combos.len(), 6);
        assert_eq!(
            combos[5].iter().map(|o| o.text.as_str()).collect::<Vec<_>>(),
            ["simulation.tmodel=fiala", "driver.deltaf_deg=4"]
        );
    }

    #[test]
    fn no_step_no_step_metrics() {
        let r = run_case(None, &[], &vary("driver.deltaf=0"), false, false);
        assert!(r.metrics.unwrap().step.is_empty());
    }
}
