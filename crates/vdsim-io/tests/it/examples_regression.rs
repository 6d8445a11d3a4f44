//! Behaviour kept: every example, with every integrator that it accepts, gives
//! the same history as when the reference was recorded, to 1e-9 relative,
//! column for column.
//!
//! The references in `tests/examples_regression/` were written by the `vdsim`
//! binary before the model's redesign (issue 9): `NAME-METHOD.csv` holds about
//! 40 rows of `examples/NAME.toml` run with `simulation.integrator = METHOD`
//! (every n-th row and the last, with the row's index first) and, on its last
//! line, the history's row count. `builtin-euler` is the built-in config;
//! `*-steps` record every accepted step of dopri5 (`output = "steps"`).
//! Column names and order must match exactly. The `braking-lock-*`
//! references were recorded again with the low-speed treatment of issue 12
//! (`simulation.v_low`): they differed from the old ones only in the rows
//! where Ux < 1 m/s, where the old ones held the defect (slip angles of
//! +-2.4 rad and 3.9 kN of side force on a car at rest, with dopri5).
//! `data-steer-dopri5` was recorded again when dopri5 began to step over the
//! knots of dense tables (issue 17: its steer table has a knot every 20 ms,
//! closer than the steps the error control wants): it moved by at most 3e-5
//! of each state's largest value (2e-4 of dUy/dt's), the difference between
//! stopping at every kink of the interpolated table and treating it as the
//! smooth signal it samples.
//!
//! Issue 29: `loads = "transfer"` now solves the loads with the forces of
//! the same evaluation; the one-step lag it had is `"transfer_lagged"`.
//! The references of the longitudinal examples with load transfer, recorded
//! with the lag, are `NAME-lagged-METHOD` and run with it: unchanged, bit
//! for bit within the 1e-9. `NAME-METHOD` for them, and `fourwheel-step-*`
//! (whose constant-speed yaw equation also gained the steered wheels'
//! -y Fx_b moment), were recorded again. Against the lagged references the
//! solved loads moved the histories by at most (of each column's largest
//! value, over the four methods): accel-out-of-corner 0.38 of Fy_lf's (at
//! the row of the steer step, where the lagged loads were still the static
//! ones), 3.4e-4 of Uy's, 2.7e-4 of r's; braking-lock 2.0e-3 (kappa_lr,
//! dopri5), 2.3e-5 of Ux's; fourwheel-step 0.21 of Uy's, 0.026 of r's, most
//! of it the yaw equation (r at 3 s 0.3679 to 0.3599 rad/s with Euler).
//! Then dopri5 began to locate each wheel's lock as an event (a step ends
//! at the instant omega reaches 0 and the method restarts there, where it
//! used to shrink its steps onto the jump in domega/dt): the four dopri5
//! references of braking-lock were recorded again. They moved by at most
//! 3e-5 of Fx_lr's largest value (`braking-lock-dopri5`) and 1.5e-3 of
//! Fz_lr's (`-lagged-dopri5`, whose lagged loads follow the steps), and
//! `braking-lock-steps` takes 70 steps where it took 123.

use std::path::{Path, PathBuf};
use vdsim::History;
use vdsim_io::{Config, Override};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// The config and `--set` overrides of reference `name`; `NAME-lagged-...`
/// is NAME with `simulation.loads = "transfer_lagged"`.
fn case(name: &str) -> (Option<PathBuf>, Vec<String>) {
    if let Some((stem, rest)) = name.split_once("-lagged-") {
        let (path, mut sets) = case(&format!("{stem}-{rest}"));
        sets.push("simulation.loads=transfer_lagged".into());
        return (path, sets);
    }
    let examples = root().join("examples");
    match name {
        "builtin-euler" => (None, Vec::new()),
        "hw1-dopri5-steps" => (Some(examples.join("hw1-dopri5.toml")), vec!["simulation.output=steps".into()]),
        "braking-lock-steps" => (
            Some(examples.join("braking-lock.toml")),
            vec!["simulation.integrator=dopri5".into(), "simulation.output=steps".into()],
        ),
        _ => {
            let (stem, method) = name.rsplit_once('-').expect("NAME-METHOD");
            (Some(examples.join(format!("{stem}.toml"))), vec![format!("simulation.integrator={method}")])
        }
    }
}

struct Reference {
    header: Vec<String>,
    rows: Vec<(usize, Vec<f64>)>,
    count: usize,
}

fn read_reference(path: &Path) -> Reference {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header: Vec<String> = lines.next().unwrap().split(',').skip(1).map(String::from).collect();
    let (mut rows, mut count) = (Vec::new(), 0);
    for line in lines {
        if let Some(n) = line.strip_prefix("# rows ") {
            count = n.trim().parse().unwrap();
            continue;
        }
        let mut fields = line.split(',');
        let k: usize = fields.next().unwrap().parse().unwrap();
        rows.push((k, fields.map(|v| v.parse::<f64>().unwrap()).collect()));
    }
    Reference { header, rows, count }
}

fn run(name: &str) -> History {
    let (path, sets) = case(name);
    let overrides: Vec<Override> = sets.iter().map(|s| Override::parse(s).unwrap()).collect();
    let config = Config::load_with(path.as_deref(), &overrides).unwrap_or_else(|e| panic!("{name}: {e}"));
    let mut history = History::new();
    config.simulator.run(&mut history).unwrap_or_else(|e| panic!("{name}: {e}"));
    history
}

/// Differences beyond 1e-9 of each column's largest magnitude (over the
/// reference rows), as messages.
fn compare(name: &str, reference: &Reference, history: &History) -> Vec<String> {
    let mut problems = Vec::new();
    let names: Vec<&str> = history.columns().iter().map(|q| q.name.as_str()).collect();
    if names != reference.header {
        return vec![format!("{name}: columns {names:?}, reference {:?}", reference.header)];
    }
    if history.len() != reference.count {
        problems.push(format!("{name}: {} rows, reference {}", history.len(), reference.count));
    }
    for (j, column) in reference.header.iter().enumerate() {
        let scale = reference.rows.iter().fold(0.0f64, |m, (_, r)| m.max(r[j].abs()));
        let tol = 1e-9 * scale.max(1e-300);
        let values = history.column_at(j);
        for (k, row) in &reference.rows {
            let Some(&got) = values.get(*k) else { continue };
            if (got - row[j]).abs() > tol {
                problems.push(format!("{name}: {column} at row {k}: {got} against {}", row[j]));
                break;
            }
        }
    }
    problems
}

#[test]
fn every_example_keeps_its_history_with_every_integrator() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/examples_regression");
    let mut names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .filter_map(|e| e.ok()?.file_name().to_str()?.strip_suffix(".csv").map(String::from))
        .collect();
    names.sort();
    assert!(names.len() >= 40, "{} references", names.len());
    let mut problems = Vec::new();
    for name in &names {
        let reference = read_reference(&dir.join(format!("{name}.csv")));
        problems.extend(compare(name, &reference, &run(name)));
    }
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}

#[test]
fn forward_euler_at_a_millisecond_runs_every_example_without_a_false_alarm() {
    // The stability and friction guards (issue 12) must not stop a run that
    // is fine: Euler at dt = 1e-3 s on every example (those that name the
    // adaptive method's tolerances keep their own integrator).
    let examples = root().join("examples");
    let mut names: Vec<PathBuf> = std::fs::read_dir(&examples)
        .unwrap()
        .filter_map(|e| Some(e.ok()?.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    names.sort();
    assert!(names.len() >= 10);
    for path in names {
        let text = std::fs::read_to_string(&path).unwrap();
        let adaptive_keys = text.lines().any(|l| l.trim_start().starts_with("rtol"));
        let mut sets = vec!["simulation.dt=0.001".to_string()];
        if !adaptive_keys {
            sets.push("simulation.integrator=euler".into());
        }
        let overrides: Vec<Override> = sets.iter().map(|s| Override::parse(s).unwrap()).collect();
        let config = Config::load_with(Some(&path), &overrides).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let mut history = History::new();
        let run = vdsim_analysis::stability::run_checked(&config.simulator, &mut history, false);
        assert!(run.error.is_none(), "{}: {}", path.display(), run.error.unwrap());
        assert!(run.checks.iter().all(|c| c.is_within_margin()), "{}", path.display());
    }
}
