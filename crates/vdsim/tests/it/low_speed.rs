//! Standstill and low speed (issue 12): a car braked to rest stays at rest,
//! a launch from rest and a replayed log that starts at 0 m/s stay within
//! the tires' friction limit, and the lateral model refuses a constant speed
//! it is not defined at. Each of these failed before the low-speed
//! treatment of the slip angles (`simulation.v_low`).

use vdsim::{
    ConstantTorque, DataSteer, Driver, History, Initial, IntegratorKind, LoadModel, ParamError, PerWheel, Simulation,
    Simulator, Speed, StepSteer, StepTorque, Table1D, TireModel, Vehicle, VehicleModel, Wheel,
};

const G: f64 = 9.81;

fn straight() -> Driver {
    Driver::steering(StepSteer { delta0: 0.0, deltaf: 0.0, steertime: 0.0 })
}

fn run(vehicle: Vehicle, simulation: Simulation, driver: Driver, initial: Initial) -> History {
    let sim = Simulator::new(vehicle, simulation, driver, initial).unwrap();
    let mut h = History::new();
    let stats = sim.run(&mut h);
    assert!(stats.is_ok(), "{:?}", stats.err().map(|e| e.to_string()));
    h
}

fn max_abs(h: &History, name: &str, rows: &[usize]) -> f64 {
    let c = h.column(name).unwrap();
    rows.iter().fold(0.0f64, |m, &k| m.max(c[k].abs()))
}

/// `examples/braking-lock.toml`: four-wheel, Fiala, load transfer, 3000 N m
/// of brake torque on every wheel from 0.2 s; the car stops near 2.7 s.
fn braking(integrator: IntegratorKind, dt: f64, t_end: f64) -> History {
    let simulation = Simulation {
        vmodel: VehicleModel::FourWheel,
        tmodel: TireModel::Fiala,
        longitudinal: true,
        loads: LoadModel::Transfer,
        dt,
        t_end,
        integrator,
        ..Simulation::default()
    };
    let brake = StepTorque { t0: PerWheel::splat(0.0), tf: PerWheel::splat(-3000.0), torquetime: 0.2 };
    let driver = Driver::new(StepSteer { delta0: 0.0, deltaf: 0.0, steertime: 0.1 }, brake);
    run(Vehicle::handout_full(), simulation, driver, Initial::default())
}

#[test]
fn a_car_braked_to_rest_stays_at_rest_with_every_integrator() {
    // Before: with dopri5, Ux ~ 1e-18 after the stop, slip angles of +-2.4 rad,
    // 3.9 kN of side force and ay = 8.2 m/s^2 with zero steer.
    for (method, dt) in [(IntegratorKind::Euler, 1e-4), (IntegratorKind::Rk4, 1e-4), (IntegratorKind::Dopri5, 1e-3)] {
        let h = braking(method, dt, 5.0);
        let ux = h.column("Ux").unwrap();
        let stopped: Vec<usize> = (0..h.len()).filter(|&k| ux[k] < 0.01).collect();
        assert!(stopped.len() > h.len() / 3, "{method:?}: the car stops");
        assert!(ux.iter().all(|&u| u >= 0.0), "{method:?}: never backwards");
        assert!(max_abs(&h, "ay", &stopped) < 1e-3, "{method:?}: ay {}", max_abs(&h, "ay", &stopped));
        for w in Wheel::ALL {
            let (alpha, fy) = (format!("alpha_{}", w.name()), format!("Fy_{}", w.name()));
            assert!(max_abs(&h, &alpha, &stopped) < 1e-3, "{method:?}: {alpha} {}", max_abs(&h, &alpha, &stopped));
            assert!(max_abs(&h, &fy, &stopped) < 1.0, "{method:?}: {fy} {}", max_abs(&h, &fy, &stopped));
        }
        assert!(max_abs(&h, "beta", &stopped) < 1e-3, "{method:?}: sideslip at rest");
    }
}

#[test]
fn at_rest_the_velocities_are_zero_not_denormal() {
    // Before: Ux = 1.95e-167 and kappa = -3.9e-167 at rest, every later step
    // on numbers near the denormal range.
    let h = braking(IntegratorKind::Euler, 1e-4, 6.0);
    let last = h.len() - 1;
    for name in ["Ux", "kappa_lf", "kappa_rr", "omega_lf", "Uy", "r"] {
        assert_eq!(h.column(name).unwrap()[last], 0.0, "{name} at rest");
    }
    let ux = h.column("Ux").unwrap();
    assert!(ux.iter().all(|&u| u == 0.0 || u >= vdsim::layout::REST), "no tiny speeds left");
}

#[test]
fn a_launch_from_rest_stays_within_the_friction_limit() {
    // Rear-wheel drive, 800 N m from standstill, a 3 deg steer.
    let simulation = Simulation {
        vmodel: VehicleModel::FourWheel,
        tmodel: TireModel::Fiala,
        longitudinal: true,
        loads: LoadModel::Transfer,
        dt: 2e-4,
        t_end: 4.0,
        ..Simulation::default()
    };
    let torque = ConstantTorque(PerWheel([0.0, 0.0, 400.0, 400.0]));
    let driver = Driver::new(StepSteer { delta0: 0.0, deltaf: 3f64.to_radians(), steertime: 0.1 }, torque);
    let initial = Initial { ux: Some(0.0), omega: Some(PerWheel::splat(0.0)), ..Initial::default() };
    let h = run(Vehicle::handout_full(), simulation, driver, initial);
    let all: Vec<usize> = (0..h.len()).collect();
    let limit = 1.2 * G;
    assert!(max_abs(&h, "ax", &all) < limit, "ax {}", max_abs(&h, "ax", &all));
    assert!(max_abs(&h, "ay", &all) < limit, "ay {}", max_abs(&h, "ay", &all));
    assert!(*h.column("Ux").unwrap().last().unwrap() > 1.0, "it moves");
    // Slow and steered: the path curvature r/Ux is the kinematic L-bicycle's,
    // delta/L, within 10%, once moving.
    let (r, ux) = (h.column("r").unwrap(), h.column("Ux").unwrap());
    let k = h.len() - 1;
    let curvature = r[k] / ux[k];
    let kinematic = 3f64.to_radians() / Vehicle::handout().l;
    assert!((curvature / kinematic - 1.0).abs() < 0.1, "curvature {curvature} against {kinematic}");
}

/// A log that starts at standstill: Ux from 0 to 20 m/s in 10 s, a 2 deg
/// sine steer at 0.5 Hz throughout (bicycle, Ux the input).
fn replay_from_rest(tmodel: TireModel) -> History {
    let t: Vec<f64> = (0..=100).map(|k| 0.1 * k as f64).collect();
    let ux: Vec<f64> = t.iter().map(|&t| 2.0 * t).collect();
    let delta: Vec<f64> = t.iter().map(|&t| 2f64.to_radians() * (std::f64::consts::PI * t).sin()).collect();
    let simulation = Simulation {
        tmodel,
        speed: Speed::Table(Table1D::new(t.clone(), ux).unwrap()),
        dt: 1e-3,
        t_end: 10.0,
        ..Simulation::default()
    };
    let driver = Driver::steering(DataSteer { table: Table1D::new(t, delta).unwrap() });
    run(Vehicle::handout(), simulation, driver, Initial::default())
}

#[test]
fn a_replayed_log_that_starts_at_standstill_is_sane() {
    // Before: 390 m/s^2 of lateral acceleration from a log starting at 0.02 m/s.
    for tmodel in [TireModel::Linear, TireModel::Fiala] {
        let h = replay_from_rest(tmodel);
        let (ux, ay) = (h.column("Ux").unwrap(), h.column("ay").unwrap());
        let v = Vehicle::handout();
        let (delta_max, delta_rate_max, ax) = (2f64.to_radians(), 2f64.to_radians() * std::f64::consts::PI, 2.0);
        for k in 0..h.len() {
            // The kinematic bicycle (no side slip at either axle) has
            // ay = Ux^2 delta / L + (b / L) d(Ux delta)/dt: never more than
            // twice its bound, and within the friction limit.
            let kinematic = (ux[k] * ux[k] * delta_max + v.b * (ax * delta_max + ux[k] * delta_rate_max)) / v.l;
            assert!(ay[k].abs() < 2.0 * kinematic + 0.01, "{tmodel:?}: ay {} at Ux {}", ay[k], ux[k]);
            assert!(ay[k].abs() < 1.2 * G);
        }
    }
}

#[test]
fn the_lateral_model_refuses_a_constant_speed_below_v_low() {
    // Before: 0.1 m/s with Euler ran and reported ay = 561 m/s^2.
    let simulation = Simulation { speed: Speed::Constant(0.1), ..Simulation::default() };
    let err = Simulator::new(Vehicle::handout(), simulation, straight(), Initial::default()).unwrap_err();
    assert!(matches!(err, ParamError::BelowMinimumSpeed { .. }), "{err}");
    let text = err.to_string();
    assert!(text.contains("`simulation.speed` = 0.1 m/s") && text.contains("`simulation.v_low` = 1 m/s"), "{text}");
    // With longitudinal states the speed is only the initial Ux: allowed.
    let simulation = Simulation { speed: Speed::Constant(0.1), longitudinal: true, ..Simulation::default() };
    assert!(Simulator::new(Vehicle::handout_full(), simulation, straight(), Initial::default()).is_ok());
}

#[test]
fn a_backwards_initial_speed_is_refused() {
    // Before: initial.Ux = -20 was accepted and the car ran backwards.
    let simulation = Simulation { longitudinal: true, ..Simulation::default() };
    let initial = Initial { ux: Some(-20.0), ..Initial::default() };
    let err = Simulator::new(Vehicle::handout_full(), simulation, straight(), initial).unwrap_err();
    assert!(err.to_string().contains("`initial.Ux` = -20: must be finite and >= 0"), "{err}");
}

#[test]
fn a_run_from_standstill_without_torque_stays_put() {
    // Before: initial.Ux = 0 exited 1 with an empty history (beta = 0/0).
    let simulation = Simulation { longitudinal: true, vmodel: VehicleModel::Bike, ..Simulation::default() };
    let driver = Driver::steering(StepSteer { delta0: 0.0, deltaf: 0.1, steertime: 0.1 });
    let initial = Initial { ux: Some(0.0), ..Initial::default() };
    let h = run(Vehicle::handout_full(), simulation, driver, initial);
    let all: Vec<usize> = (0..h.len()).collect();
    for name in ["Ux", "Uy", "r", "ay", "beta", "alpha_lf", "alpha_lr", "Fy_lf"] {
        assert_eq!(max_abs(&h, name, &all), 0.0, "{name}: a car at rest with its wheels steered does not move");
    }
}
