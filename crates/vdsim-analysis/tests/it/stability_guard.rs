//! Blow-ups caught (issue 12): the stability guard of fixed-step runs and the
//! physics guard of saturating tires.

use std::sync::Arc;
use vdsim::{
    Driver, History, Initial, IntegratorKind, SimError, Simulation, Simulator, StepSteer, Tire, TireModel, Vehicle,
    Wheel,
};
use vdsim_analysis::stability::run_checked;

fn simulator(tmodel: TireModel, integrator: IntegratorKind, dt: f64) -> Simulator {
    let simulation = Simulation { tmodel, integrator, dt, ..Simulation::default() };
    // The built-in default's 2 deg step at 0.1 s (Fiala: 8 deg, into the nonlinear range).
    let deltaf = if tmodel == TireModel::Linear { 2f64 } else { 8f64 }.to_radians();
    let driver = Driver::steering(StepSteer { delta0: 0.0, deltaf, steertime: 0.1 });
    Simulator::new(Vehicle::handout(), simulation, driver, Initial::default()).unwrap()
}

/// The yaw rate at every time of `coarse` that `fine` also has.
fn max_r_error(coarse: &History, fine: &History, fine_dt: f64) -> f64 {
    let (tc, rc) = (coarse.column("t").unwrap(), coarse.column("r").unwrap());
    let rf = fine.column("r").unwrap();
    let mut err = 0.0f64;
    for (t, r) in tc.iter().zip(rc) {
        let k = (t / fine_dt).round() as usize;
        if k < rf.len() && (k as f64 * fine_dt - t).abs() < 1e-9 {
            err = err.max((r - rf[k]).abs());
        }
    }
    err
}

#[test]
fn every_step_size_either_converges_at_the_methods_order_or_fails_as_unstable() {
    // dt from 1e-4 to 0.2 s on the default (and with Fiala tires): each run
    // either matches the dt = 1e-4 run to within ten times the error that the
    // method's order predicts from dt = 1e-3, or fails with the instability
    // message. Before the guard, dt = 0.1 s exited 0 with ay = 350 m/s^2.
    let dts = [1e-3, 2e-3, 5e-3, 0.01, 0.02, 0.03, 0.05, 0.07, 0.08, 0.09, 0.1, 0.12, 0.15, 0.2];
    for tmodel in [TireModel::Linear, TireModel::Fiala] {
        for method in [IntegratorKind::Euler, IntegratorKind::Heun, IntegratorKind::Rk4] {
            let mut fine = History::new();
            assert!(run_checked(&simulator(tmodel, method, 1e-4), &mut fine, false).error.is_none());
            let order = method.order() as i32;
            let mut constant = None;
            let mut failed = 0;
            for dt in dts {
                let mut h = History::new();
                let run = run_checked(&simulator(tmodel, method, dt), &mut h, false);
                match run.error {
                    None => {
                        let err = max_r_error(&h, &fine, 1e-4);
                        let c = *constant.get_or_insert(err / dt.powi(order));
                        assert!(
                            err <= 10.0 * c * dt.powi(order),
                            "{tmodel:?} {method:?} dt = {dt}: error {err:.3e}, the order predicts {:.3e}",
                            c * dt.powi(order)
                        );
                    }
                    Some(e @ SimError::Unstable { .. }) => {
                        let text = e.to_string();
                        assert!(text.contains("the integration is unstable"), "{text}");
                        assert!(text.contains(&format!("simulation.dt = {dt} s")), "{text}");
                        failed += 1;
                    }
                    Some(e) => panic!("{tmodel:?} {method:?} dt = {dt}: {e}"),
                }
            }
            assert!(failed >= 2, "{tmodel:?} {method:?}: dt = 0.15 and 0.2 s are far outside every region");
        }
    }
}

#[test]
fn the_default_at_dt_0_1_fails_before_it_starts_and_names_the_largest_stable_step() {
    let sim = simulator(TireModel::Linear, IntegratorKind::Euler, 0.1);
    let mut h = History::new();
    let run = run_checked(&sim, &mut h, false);
    let Some(SimError::Unstable { t, dt, max_stable_dt, .. }) = run.error else { panic!("{:?}", run.error) };
    assert_eq!((t, dt), (0.0, 0.1));
    assert!((max_stable_dt - 0.08365).abs() < 1e-4, "{max_stable_dt}");
    assert!(h.is_empty(), "nothing ran");
    // Allowed, it runs (into a poor result) and the checks say so.
    let mut h = History::new();
    let run = run_checked(&sim, &mut h, true);
    assert!(run.error.is_none());
    assert!(!run.checks[0].is_stable());
    assert_eq!(h.len(), 31);
}

#[test]
fn the_adaptive_method_is_never_stopped_by_the_guard() {
    let sim = simulator(TireModel::Fiala, IntegratorKind::Dopri5, 0.1);
    let run = run_checked(&sim, &mut History::new(), false);
    assert!(run.error.is_none() && run.checks.is_empty());
}

/// A tire that claims a friction limit it does not keep: linear forces, mu 0.3.
#[derive(Debug)]
struct Liar;

impl Tire for Liar {
    fn name(&self) -> &str {
        "liar"
    }
    fn forces(&self, _wheel: Wheel, alpha: f64, _kappa: f64, _fz: f64) -> (f64, f64) {
        (0.0, -100_000.0 * alpha)
    }
    fn friction_limit(&self, _wheel: Wheel) -> Option<f64> {
        Some(0.3)
    }
}

#[test]
fn accelerations_beyond_the_tires_friction_limit_fail_the_run() {
    let sim = simulator(TireModel::Linear, IntegratorKind::Euler, 1e-3).with_tire(Arc::new(Liar)).unwrap();
    let err = sim.run(&mut History::new()).unwrap_err();
    let text = err.to_string();
    assert!(text.contains("ay (beyond the tires' friction limit)"), "{text}");
    assert!(text.contains("produced by block `derivs`"), "{text}");
    // 0.3 g with the 2% and 0.05 m/s^2 margin.
    assert!(text.contains(&format!("is beyond {}", vdsim::display::short(1.02 * 0.3 * 9.81 + 0.05))), "{text}");
}
