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
    let grid = TimeGrid::new(t_end / 10.0, 10);
    let mut method = Dopri5::new(1, Tolerances::default());
    simulate_adaptive(model, &mut method, &grid, OutputMode::Grid, &mut History::new())
}

#[test]
fn a_model_too_stiff_for_the_tolerances_stops_at_the_step_limit() {
    // x tracks sin(t) with lambda = -1e11 1/s: stable steps of about 3e-11 s,
    // 3e10 of them for 1 s (no transient: x(0) = sin(0)).
    let err = run(&Scalar::new(|t, x| -1e11 * (x - t.sin()), 0.0), 1.0).unwrap_err();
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
