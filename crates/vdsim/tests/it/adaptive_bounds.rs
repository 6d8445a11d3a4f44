//! Bounded work of the adaptive method (issue 12): a model too stiff for the
//! tolerances stops at the step limit, and one whose solution the error
//! control cannot follow stops at the least step, each with a message that
//! names the tolerances, instead of running for ever.

use vdsim::{
    Dopri5, Fault, History, Model, OutputMode, Quantity, SimError, TimeGrid, Tolerances, run::MAX_ADAPTIVE_STEPS,
    simulate_adaptive,
};

/// x' = f(t, x) from x(0) = x0, one state, its value the one column.
struct Scalar {
    f: fn(f64, f64) -> f64,
    x0: f64,
    states: Vec<Quantity>,
}

impl Scalar {
    fn new(f: fn(f64, f64) -> f64, x0: f64) -> Self {
        Scalar { f, x0, states: vec![Quantity::new("x", "1", "the state")] }
    }
}

impl Model for Scalar {
    type Signals = f64;
    type Memory = ();

    fn states(&self) -> &[Quantity] {
        &self.states
    }

    fn columns(&self) -> &[Quantity] {
        &self.states
    }

    fn initial_state(&self, x: &mut [f64]) {
        x[0] = self.x0;
    }

    fn eval_into(&self, t: f64, x: &[f64], _m: &(), dxdt: &mut [f64], out: &mut f64) -> Result<(), Fault> {
        dxdt[0] = (self.f)(t, x[0]);
        *out = x[0];
        Ok(())
    }

    fn signal_values(&self, signals: &f64, out: &mut [f64]) {
        out[0] = *signals;
    }
}

fn run(model: &Scalar, t_end: f64) -> Result<vdsim::RunStats, SimError> {
    run_with(model, t_end, Tolerances::default())
}

fn run_with(model: &Scalar, t_end: f64, tol: Tolerances) -> Result<vdsim::RunStats, SimError> {
    let grid = TimeGrid::new(t_end / 10.0, 10);
    let mut method = Dopri5::new(1, tol);
    simulate_adaptive(model, &mut method, &grid, OutputMode::Grid, &mut History::new())
}

#[test]
fn a_model_too_stiff_for_the_tolerances_stops_at_the_step_limit() {
    // x tracks sin(t) with lambda = -1e11 1/s: stable steps of about 3e-11 s,
    // 3e10 of them for 1 s (no transient: x(0) = sin(0)). The stiffness
    // test off, the step limit stops it.
    let tol = Tolerances { stop_when_stiff: false, ..Tolerances::default() };
    let err = run_with(&Scalar::new(|t, x| -1e11 * (x - t.sin()), 0.0), 1.0, tol).unwrap_err();
    let SimError::TooManySteps { steps, .. } = &err else { panic!("{err}") };
    assert_eq!(*steps, MAX_ADAPTIVE_STEPS);
    let text = err.to_string();
    assert!(text.contains("took 20000000 steps") && text.contains("simulation.rtol = 1e-6"), "{text}");
}

#[test]
fn a_solution_the_error_control_cannot_follow_stops_at_the_least_step() {
    // x' = 1 / (1 - t)^2 blows up at t = 1: the steps shrink below 1e-12 t_end.
    let err = run(&Scalar::new(|t, _| 1.0 / ((1.0 - t) * (1.0 - t)), 1.0), 2.0).unwrap_err();
    let text = err.to_string();
    match &err {
        SimError::StepTooSmall { t, h_min, .. } => {
            assert!((t - 1.0).abs() < 1e-3, "{text}");
            assert_eq!(*h_min, 2e-12);
            assert!(text.contains("cannot meet simulation.rtol = 1e-6, simulation.atol = 1e-9"), "{text}");
        }
        // Or the state overflows first: a clean failure all the same.
        SimError::Wayward { t, .. } => assert!((t - 1.0).abs() < 1e-3, "{text}"),
        other => panic!("{other}"),
    }
}

#[test]
fn a_stiff_model_stops_at_hairers_test_naming_its_fastest_mode() {
    // The same model with the test on (the default): dopri5's steps sit at
    // its stability limit on the real axis, h |lambda| = 3.3066 (the root
    // of |1 + z + ... + z^5/120 + z^6/600| = 1, computed apart from our
    // code), and Hairer's test (h |lambda| > 3.25 on 15 steps, tested from
    // the 1000th accepted step) stops the run at once.
    let err = run(&Scalar::new(|t, x| -1e11 * (x - t.sin()), 0.0), 1.0).unwrap_err();
    let text = err.to_string();
    let SimError::Stiff { h_lambda, fastest: Some(mode), stats, h, .. } = &err else { panic!("{text}") };
    assert!(*h_lambda > 3.25 && *h_lambda < 3.4, "{text}");
    assert!(stats.steps >= 1000 && stats.steps < 1100, "{} steps", stats.steps);
    assert!((mode.lambda.re + 1e11).abs() < 1e-6 * 1e11 && mode.lambda.im == 0.0, "{text}");
    assert!((mode.max_step * 1e11 - 3.3066).abs() < 1e-4, "{}", mode.max_step);
    assert_eq!(mode.states, ["x"]);
    assert!(h * 1e11 > 3.0, "{h}");
    assert!(text.contains("fastest mode there is -1e11 1/s (mostly x)"), "{text}");
    assert!(text.contains("simulation.stop_when_stiff = false"), "{text}");
}

#[test]
fn a_stiff_stretch_that_costs_little_runs_on() {
    // lambda = -1e5 1/s for 1 s: stiff by the test, but 3e4 steps in all,
    // fewer than the budget: the run finishes.
    let stats = run(&Scalar::new(|t, x| -1e5 * (x - t.sin()), 0.0), 1.0).unwrap();
    assert!(stats.steps > 20_000 && (stats.steps as f64) < vdsim::run::STIFF_STEP_BUDGET, "{}", stats.steps);
    // And a model that is not stiff never trips it: x' = cos t.
    let stats = run(&Scalar::new(|t, _| t.cos(), 0.0), 1e4).unwrap();
    assert!(stats.steps > 1000, "{}", stats.steps);
}
