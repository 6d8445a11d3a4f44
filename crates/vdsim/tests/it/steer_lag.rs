//! `driver.steer_lag`: the first-order steering actuator, against its
//! closed form, its limit and its wrapped law.

use std::sync::Arc;
use vdsim::steering::SteerLag;
use vdsim::{Driver, History, Initial, IntegratorKind, Law, Simulation, Simulator, StepSteer, Vehicle};

const DELTAF: f64 = 0.03;
const STEERTIME: f64 = 0.1;

fn step() -> Arc<dyn Law> {
    Arc::new(StepSteer { delta0: 0.0, deltaf: DELTAF, steertime: STEERTIME })
}

fn run(tau: Option<f64>, integrator: IntegratorKind, dt: f64) -> History {
    let steer = match tau {
        Some(tau) => Arc::new(SteerLag::new(step(), tau)) as Arc<dyn Law>,
        None => step(),
    };
    let driver = Driver { steer, ..Driver::steering(StepSteer { delta0: 0.0, deltaf: 0.0, steertime: 0.0 }) };
    let simulation = Simulation { integrator, dt, t_end: 1.0, ..Simulation::default() };
    let sim = Simulator::new(Vehicle::handout(), simulation, driver, Initial::default()).unwrap();
    let mut h = History::new();
    sim.run(&mut h).unwrap();
    h
}

/// The largest error of delta_lf against delta_f (1 - exp(-(t - t_s)/tau)).
fn closed_form_error(h: &History, tau: f64) -> f64 {
    let (t, lf) = (h.column("t").unwrap(), h.column("delta_lf").unwrap());
    let exact = |t: f64| if t <= STEERTIME { 0.0 } else { DELTAF * (1.0 - (-(t - STEERTIME) / tau).exp()) };
    t.iter().zip(lf).map(|(&t, &d)| (d - exact(t)).abs()).fold(0.0, f64::max)
}

#[test]
fn the_road_wheels_follow_the_command_by_the_first_order_closed_form_at_the_methods_order() {
    let tau = 0.05;
    let coarse = closed_form_error(&run(Some(tau), IntegratorKind::Rk4, 2e-3), tau);
    let fine = closed_form_error(&run(Some(tau), IntegratorKind::Rk4, 1e-3), tau);
    assert!(fine < 1e-7 * DELTAF, "error {fine} rad");
    let order = (coarse / fine).log2();
    assert!((3.7..4.3).contains(&order), "RK4's order 4 expected, measured {order} ({coarse} -> {fine})");
    // The command is recorded beside the angle, and the rear wheels stay straight.
    let h = run(Some(tau), IntegratorKind::Rk4, 1e-3);
    let cmd = h.column("delta_cmd_lf").unwrap();
    assert_eq!(cmd.last().copied(), Some(DELTAF));
    assert!(h.column("delta_rr").unwrap().iter().all(|&d| d == 0.0));
    assert_eq!(h.column("delta_act_lf").unwrap(), h.column("delta_lf").unwrap());
}

#[test]
fn a_vanishing_lag_tends_to_the_run_without_it() {
    // The yaw rate's largest gap over the transient, against the run without
    // the lag: first order in tau (the lag delays the response by about tau).
    let r = |h: &History| h.column("r").unwrap().to_vec();
    let direct = r(&run(None, IntegratorKind::Rk4, 1e-4));
    let gap = |tau: f64| {
        let lagged = r(&run(Some(tau), IntegratorKind::Rk4, 1e-4));
        lagged.iter().zip(&direct).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max)
    };
    let (long, short) = (gap(1e-2), gap(1e-3));
    let peak = direct.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    assert!(long > 1e-3 * peak, "a 10 ms lag changes the response: gap {long} of {peak} rad/s");
    let ratio = long / short;
    assert!((7.0..13.0).contains(&ratio), "a lag ten times shorter, a gap {ratio} times smaller ({long}, {short})");
}

#[test]
fn the_wrapped_law_is_still_found_mirrored_and_checked() {
    let driver = Driver {
        steer: Arc::new(SteerLag::new(step(), 0.05)),
        ..Driver::steering(StepSteer { delta0: 0.0, deltaf: 0.0, steertime: 0.0 })
    };
    assert_eq!(driver.steer_as::<StepSteer>().map(|s| s.deltaf), Some(DELTAF));
    assert_eq!(driver.steer.name(), "step");
    let mirrored = driver.steer.mirrored().unwrap();
    assert_eq!(Driver { steer: mirrored, ..driver.clone() }.steer_as::<StepSteer>().map(|s| s.deltaf), Some(-DELTAF));
    let bad = Driver { steer: Arc::new(SteerLag::new(step(), -1.0)), ..driver };
    let err = Simulator::new(Vehicle::handout(), Simulation::default(), bad, Initial::default()).unwrap_err();
    assert!(err.to_string().contains("driver.steer_lag"), "{err}");
}
