//! Tire relaxation (`simulation.relaxation`): the lagged slip angle is the
//! first-order lag of the kinematic one with time constant sigma / Ux, the
//! run tends to the one without relaxation as sigma -> 0 (first order in
//! sigma), a car braked to rest keeps no force from a frozen deflection, and
//! a run that needs a relaxation length without one is refused by name.

use vdsim::integrate::Tolerances;
use vdsim::{
    Driver, History, Initial, IntegratorKind, LoadModel, ParamError, PerWheel, Simulation, Simulator, SineSteer,
    StepSteer, StepTorque, TireModel, Vehicle, VehicleModel, Wheel,
};

fn run(vehicle: Vehicle, simulation: Simulation, driver: Driver, initial: Initial) -> History {
    let sim = Simulator::new(vehicle, simulation, driver, initial).unwrap();
    let mut h = History::new();
    let stats = sim.run(&mut h);
    assert!(stats.is_ok(), "{:?}", stats.err().map(|e| e.to_string()));
    h
}

fn with_sigma(sigma: f64) -> Vehicle {
    Vehicle { sigma_alpha: Some(PerWheel::splat(sigma)), ..Vehicle::handout() }
}

fn relaxed(tmodel: TireModel, integrator: IntegratorKind, dt: f64) -> Simulation {
    Simulation { tmodel, integrator, dt, relaxation: true, ..Simulation::default() }
}

#[test]
fn a_step_steer_reaches_the_tire_with_the_time_constant_sigma_over_ux() {
    // A body a million times heavier barely moves in 25 ms, so the front
    // kinematic slip angle is a clean step of -delta; the tire's slip angle
    // is then -delta (1 - exp(-(t - t0) Ux / sigma)).
    let (sigma, ux, delta, t0) = (0.5, 20.0, 0.02, 0.1);
    let vehicle = Vehicle { m: 1737.0e6, izz: 3600.0e6, ..with_sigma(sigma) };
    let driver = Driver::steering(StepSteer { delta0: 0.0, deltaf: delta, steertime: t0 });
    let simulation = Simulation { t_end: 0.3, ..relaxed(TireModel::Linear, IntegratorKind::Rk4, 1e-4) };
    let h = run(vehicle, simulation, driver, Initial::default());
    let (t, lagged, kinematic) =
        (h.column("t").unwrap(), h.column("alpha_t_lf").unwrap(), h.column("alpha_lf").unwrap());
    let kin = h.column("alpha_kin_lf").unwrap();
    let tau = sigma / ux;
    for k in 0..h.len() {
        assert_eq!(lagged[k], kinematic[k], "above v_low the tire sees the lagged slip angle");
        if t[k] >= t0 - 1e-12 {
            assert!((kin[k] + delta).abs() < 1e-5 * delta, "the kinematic slip is a step: {} at {}", kin[k], t[k]);
            let expected = -delta * (1.0 - (-(t[k] - t0) / tau).exp());
            assert!((lagged[k] - expected).abs() < 2e-5 * delta, "t = {}: {} vs {expected}", t[k], lagged[k]);
        } else {
            assert_eq!(lagged[k], 0.0);
        }
    }
    // 63% after sigma / Ux exactly.
    let k = t.iter().position(|&tk| (tk - (t0 + tau)).abs() < 1e-9).unwrap();
    assert!((lagged[k] / -delta - (1.0 - (-1.0f64).exp())).abs() < 1e-4);
}

#[test]
fn the_lagged_slip_is_the_exponential_filter_of_the_kinematic_one() {
    // Any vehicle, Fiala tires, a 1 Hz sine: alpha_t must be the first-order
    // lag of alpha_kin with tau = sigma / Ux (bicycle: each wheel's Vx = Ux),
    // here computed by the exact filter of the recorded alpha_kin, linear
    // between samples: y1 = a y0 + (1 - a) u0 + (u1 - u0)(1 - (tau/h)(1 - a)),
    // a = exp(-h/tau).
    let (sigma, ux, h) = (0.6, 20.0, 1e-4);
    let driver = Driver::steering(SineSteer { delta0: 0.0, amplitude: 0.03, frequency: 1.0, steertime: 0.0 });
    let simulation = Simulation { t_end: 2.0, ..relaxed(TireModel::Fiala, IntegratorKind::Rk4, h) };
    let hist = run(with_sigma(sigma), simulation, driver, Initial::default());
    let tau = sigma / ux;
    let a = (-h / tau).exp();
    for wheel in ["lf", "lr"] {
        let u = hist.column(&format!("alpha_kin_{wheel}")).unwrap();
        let y = hist.column(&format!("alpha_t_{wheel}")).unwrap();
        let mut filtered = y[0];
        let mut worst = 0.0f64;
        for k in 1..u.len() {
            filtered = a * filtered + (1.0 - a) * u[k - 1] + (u[k] - u[k - 1]) * (1.0 - tau / h * (1.0 - a));
            worst = worst.max((filtered - y[k]).abs());
        }
        let peak = u.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        assert!(peak > 1e-3, "{wheel}: the sine slips the tire");
        assert!(worst < 1e-6 * peak, "{wheel}: the lag differs from the filter by {worst} rad");
    }
}

#[test]
fn as_sigma_goes_to_zero_the_run_tends_to_the_one_without_relaxation() {
    let driver = || Driver::steering(StepSteer { delta0: 0.0, deltaf: 4f64.to_radians(), steertime: 0.1 });
    let tolerances = Tolerances { rtol: 1e-9, atol: 1e-12, ..Tolerances::default() };
    let base = Simulation {
        tmodel: TireModel::Fiala,
        integrator: IntegratorKind::Dopri5,
        tolerances,
        t_end: 2.0,
        dt: 1e-3,
        ..Simulation::default()
    };
    let reference = run(Vehicle::handout(), base.clone(), driver(), Initial::default());
    let r0 = reference.column("r").unwrap();
    let error = |sigma: f64| {
        let h = run(with_sigma(sigma), Simulation { relaxation: true, ..base.clone() }, driver(), Initial::default());
        h.column("r").unwrap().iter().zip(r0).fold(0.0f64, |m, (a, b)| m.max((a - b).abs()))
    };
    let errors: Vec<f64> = [0.2, 0.02, 0.002].into_iter().map(error).collect();
    let peak = r0.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    for pair in errors.windows(2) {
        let ratio = pair[0] / pair[1];
        assert!((7.0..14.0).contains(&ratio), "first order in sigma: errors {errors:?}");
    }
    assert!(errors[2] < 2e-3 * peak, "sigma = 2 mm: {errors:?} against a peak yaw rate of {peak} rad/s");
}

#[test]
fn a_car_braked_to_rest_keeps_no_force_from_its_tires_deflection() {
    // examples/braking-lock.toml with relaxation: the lagged slip ratios are
    // near -1 when the car stops; the tires must not go on pulling.
    let simulation = Simulation {
        vmodel: VehicleModel::FourWheel,
        tmodel: TireModel::Fiala,
        longitudinal: true,
        loads: LoadModel::Transfer,
        dt: 1e-4,
        t_end: 4.0,
        relaxation: true,
        ..Simulation::default()
    };
    let vehicle = Vehicle {
        sigma_alpha: Some(PerWheel::splat(0.5)),
        sigma_kappa: Some(PerWheel::splat(0.3)),
        ..Vehicle::handout_full()
    };
    let brake = StepTorque { t0: PerWheel::splat(0.0), tf: PerWheel::splat(-3000.0), torquetime: 0.2 };
    let driver = Driver::new(StepSteer { delta0: 0.0, deltaf: 0.0, steertime: 0.1 }, brake);
    let h = run(vehicle, simulation, driver, Initial::default());
    let (ux, ax) = (h.column("Ux").unwrap(), h.column("ax").unwrap());
    let stopped: Vec<usize> = (0..h.len()).filter(|&k| ux[k] == 0.0).collect();
    assert!(stopped.len() > h.len() / 10, "the car stops");
    for &k in &stopped {
        assert!(ax[k].abs() < 1e-6, "ax = {} at rest (row {k})", ax[k]);
        for w in Wheel::ALL {
            let fx = h.column(&format!("Fx_{}", w.name())).unwrap()[k];
            assert!(fx.abs() < 1e-3, "Fx_{} = {fx} N at rest", w.name());
        }
    }
    // The deflection does not stay: after a second at rest the lagged slip
    // ratio has relaxed to the kinematic one (0 at rest), over sigma / v_low.
    let last = h.len() - 1;
    let kappa_t = h.column("kappa_t_lf").unwrap();
    let since_stop = h.column("t").unwrap()[last] - h.column("t").unwrap()[stopped[0]];
    assert!(since_stop > 1.0);
    assert!(kappa_t[last].abs() < (-since_stop / 0.3).exp() * 1.01, "kappa_t = {}", kappa_t[last]);
}

#[test]
fn a_run_starts_with_the_tires_at_their_kinematic_slips() {
    // From a steady turn: the lagged slips start where the kinematic ones are.
    let driver = Driver::steering(StepSteer { delta0: 0.03, deltaf: 0.03, steertime: 0.0 });
    let initial = Initial { uy: -0.2, r: 0.25, ..Initial::default() };
    let h = run(with_sigma(0.5), relaxed(TireModel::Fiala, IntegratorKind::Euler, 1e-3), driver, initial);
    for w in ["lf", "rf", "lr", "rr"] {
        let (t, k) = (h.column(&format!("alpha_t_{w}")).unwrap()[0], h.column(&format!("alpha_kin_{w}")).unwrap()[0]);
        assert!(k.abs() > 1e-3);
        assert_eq!(t, k, "{w}");
    }
}

#[test]
fn a_tire_without_relaxation_lengths_needs_them_from_the_vehicle() {
    let driver = || Driver::steering(StepSteer { delta0: 0.0, deltaf: 0.01, steertime: 0.0 });
    let err = Simulator::new(
        Vehicle::handout(),
        relaxed(TireModel::Fiala, IntegratorKind::Euler, 1e-3),
        driver(),
        Initial::default(),
    )
    .unwrap_err();
    assert!(matches!(err, ParamError::Missing { key: "vehicle.sigma_alpha", .. }), "{err}");
    let longitudinal = Simulation { longitudinal: true, ..relaxed(TireModel::Fiala, IntegratorKind::Euler, 1e-3) };
    let vehicle = Vehicle { sigma_alpha: Some(PerWheel::splat(0.5)), ..Vehicle::handout_full() };
    let err = Simulator::new(vehicle, longitudinal, driver(), Initial::default()).unwrap_err();
    assert!(matches!(err, ParamError::Missing { key: "vehicle.sigma_kappa", .. }), "{err}");
    let bad = Vehicle { sigma_alpha: Some(PerWheel::splat(0.0)), ..Vehicle::handout() };
    let err =
        Simulator::new(bad, relaxed(TireModel::Linear, IntegratorKind::Euler, 1e-3), driver(), Initial::default())
            .unwrap_err();
    assert!(err.to_string().contains("vehicle.sigma_alpha[lf]"), "{err}");
}

#[test]
fn the_states_and_columns_come_from_the_table() {
    let driver = Driver::steering(StepSteer { delta0: 0.0, deltaf: 0.01, steertime: 0.0 });
    let sim = Simulator::new(
        with_sigma(0.5),
        relaxed(TireModel::Linear, IntegratorKind::Euler, 1e-3),
        driver,
        Initial::default(),
    )
    .unwrap();
    let states: Vec<&str> = sim.layout().state_quantities().iter().map(|q| q.name.as_str()).collect();
    assert_eq!(states, ["Uy", "r", "E", "N", "psi", "alpha_t_lf", "alpha_t_rf", "alpha_t_lr", "alpha_t_rr"]);
    let columns: Vec<&str> = sim.layout().column_quantities().iter().map(|q| q.name.as_str()).collect();
    for name in ["alpha_lf", "alpha_kin_rr", "alpha_t_lf"] {
        assert!(columns.contains(&name), "{name} in {columns:?}");
    }
    assert_eq!(vdsim::known_quantity("alpha_t_rf").map(|q| q.unit), Some("rad"));
}
