//! The four-wheel model, longitudinal dynamics with wheel spin, torques and
//! load transfer.

use proptest::prelude::*;
use vdsim::{
    ConstantTorque, Driver, History, Initial, IntegratorKind, LoadModel, PerWheel, Simulation, Simulator, StepSteer,
    StepTorque, TireModel, Vehicle, VehicleModel, Wheel,
};

fn step(deltaf: f64) -> StepSteer {
    StepSteer { delta0: 0.0, deltaf, steertime: 0.1 }
}

fn straight() -> StepSteer {
    step(0.0)
}

fn run(vehicle: Vehicle, simulation: Simulation, driver: Driver) -> History {
    let sim = Simulator::new(vehicle, simulation, driver, Initial::default()).unwrap();
    let mut h = History::new();
    sim.run(&mut h).unwrap();
    h
}

fn col<'a>(h: &'a History, name: &str) -> &'a [f64] {
    h.column(name).unwrap_or_else(|| panic!("no column {name}"))
}

fn max_abs(v: &[f64]) -> f64 {
    v.iter().fold(0.0f64, |m, x| m.max(x.abs()))
}

#[test]
fn fourwheel_with_a_vanishing_track_is_the_bicycle() {
    for tmodel in [TireModel::Linear, TireModel::Fiala] {
        let sim = Simulation { tmodel, ..Simulation::default() };
        let bike = run(Vehicle::handout(), sim.clone(), Driver::steering(step(0.05)));
        let narrow = Vehicle { d: Some([1e-9, 1e-9]), ..Vehicle::handout() };
        let four = run(narrow, Simulation { vmodel: VehicleModel::FourWheel, ..sim }, Driver::steering(step(0.05)));
        for name in ["Uy", "r", "ay", "alpha_lf", "alpha_rr", "Fy_lf", "E", "N", "psi"] {
            let (a, b) = (col(&bike, name), col(&four, name));
            let scale = max_abs(a).max(1e-12);
            let worst = a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max);
            assert!(worst <= 1e-8 * scale, "{tmodel:?} {name}: differs by {worst:e} of {scale:e}");
        }
    }
}

fn longitudinal(vmodel: VehicleModel, tmodel: TireModel, dt: f64, t_end: f64) -> Simulation {
    Simulation { vmodel, tmodel, longitudinal: true, dt, t_end, ..Simulation::default() }
}

#[test]
fn a_free_rolling_car_on_a_straight_keeps_its_speed_and_no_slip() {
    for vmodel in [VehicleModel::Bike, VehicleModel::FourWheel] {
        let h = run(
            Vehicle::handout_full(),
            longitudinal(vmodel, TireModel::Fiala, 1e-3, 3.0),
            Driver::steering(straight()),
        );
        for w in Wheel::ALL {
            assert!(max_abs(col(&h, &format!("kappa_{}", w.name()))) < 1e-12, "{vmodel:?} kappa_{}", w.name());
        }
        let ux = col(&h, "Ux");
        assert!(ux.iter().all(|u| (u - 20.0).abs() < 1e-9), "{vmodel:?}: Ux drifts to {}", ux[ux.len() - 1]);
        assert!((col(&h, "E")[ux.len() - 1] - 60.0).abs() < 1e-6, "3 s at 20 m/s heading east");
        assert_eq!(max_abs(col(&h, "N")), 0.0);
    }
}

#[test]
fn equal_torques_on_a_straight_make_no_yaw() {
    let driver = Driver::new(straight(), ConstantTorque(PerWheel::splat(150.0)));
    let h = run(Vehicle::handout_full(), longitudinal(VehicleModel::FourWheel, TireModel::Fiala, 1e-4, 2.0), driver);
    assert_eq!(max_abs(col(&h, "r")), 0.0);
    assert_eq!(max_abs(col(&h, "Uy")), 0.0);
    let ux = col(&h, "Ux");
    assert!(ux[ux.len() - 1] > 20.5, "600 N m of drive accelerates: Ux = {}", ux[ux.len() - 1]);
    // Unequal torques do yaw the four-wheel car: more on the right turns it left.
    let driver = Driver::new(straight(), ConstantTorque(PerWheel([0.0, 300.0, 0.0, 300.0])));
    let h = run(Vehicle::handout_full(), longitudinal(VehicleModel::FourWheel, TireModel::Fiala, 1e-4, 2.0), driver);
    assert!(col(&h, "r")[h.len() - 1] > 0.0);
}

fn braking(torque: f64) -> History {
    let driver =
        Driver::new(straight(), StepTorque { t0: PerWheel::splat(0.0), tf: PerWheel::splat(-torque), torquetime: 0.2 });
    run(Vehicle::handout_full(), longitudinal(VehicleModel::FourWheel, TireModel::Fiala, 1e-4, 1.5), driver)
}

#[test]
fn braking_decelerates_within_friction_and_hard_braking_locks_the_wheels() {
    let mu_g = 1.2 * 9.81;
    for torque in [300.0, 3000.0] {
        let h = braking(torque);
        let ax = col(&h, "ax");
        let hardest = ax.iter().fold(0.0f64, |m, &a| m.min(a));
        assert!(hardest >= -mu_g * (1.0 + 1e-9), "decelerates at {hardest} m/s^2, more than mu_peak g");
        assert!(hardest < -0.5, "{torque} N m brakes: {hardest}");
        let locked = Wheel::ALL.iter().any(|w| col(&h, &format!("omega_{}", w.name())).contains(&0.0));
        assert_eq!(locked, torque > 1000.0, "{torque} N m per wheel: locked = {locked}");
        assert!(col(&h, "omega_lf").iter().all(|&o| o >= 0.0), "a braked wheel never turns backwards");
    }
    // Locked wheels slide: the deceleration settles at mu_slide g.
    let h = braking(3000.0);
    let ax = col(&h, "ax");
    assert!((ax[ax.len() - 1] + 0.8 * 9.81).abs() < 0.05 * 9.81, "sliding deceleration {}", ax[ax.len() - 1]);
}

#[test]
fn mirrored_inputs_give_mirrored_runs() {
    let vehicle = Vehicle::handout_full();
    let torque = PerWheel([100.0, 200.0, 300.0, 400.0]);
    let sim =
        Simulation { loads: LoadModel::Transfer, ..longitudinal(VehicleModel::FourWheel, TireModel::Fiala, 1e-3, 2.0) };
    let left = run(vehicle.clone(), sim.clone(), Driver::new(step(0.05), ConstantTorque(torque)));
    let right = run(vehicle, sim, Driver::new(step(0.05), ConstantTorque(torque)).mirrored().unwrap());
    let close = |a: &[f64], b: &[f64], sign: f64, what: &str| {
        let scale = max_abs(a).max(1e-9);
        let worst = a.iter().zip(b).map(|(x, y)| (x - sign * y).abs()).fold(0.0, f64::max);
        assert!(worst <= 1e-9 * scale, "{what}: differs by {worst:e} of {scale:e}");
    };
    for name in ["Uy", "r", "ay", "beta", "N", "psi"] {
        close(col(&left, name), col(&right, name), -1.0, name);
    }
    for name in ["Ux", "ax", "E"] {
        close(col(&left, name), col(&right, name), 1.0, name);
    }
    for (base, sign) in [("Fz", 1.0), ("Fx", 1.0), ("omega", 1.0), ("kappa", 1.0), ("Fy", -1.0), ("alpha", -1.0)] {
        for w in Wheel::ALL {
            let (a, b) = (format!("{base}_{}", w.name()), format!("{base}_{}", w.mirror().name()));
            close(col(&left, &a), col(&right, &b), sign, &a);
        }
    }
}

#[test]
fn load_transfer_moves_load_to_the_outside_and_rear_and_lifts_wheels() {
    let sim =
        Simulation { loads: LoadModel::Transfer, ..longitudinal(VehicleModel::FourWheel, TireModel::Fiala, 1e-3, 3.0) };
    let driver = Driver::new(
        step(0.06),
        StepTorque { t0: PerWheel::splat(0.0), tf: vdsim::split_torque(2000.0, 0.0), torquetime: 1.0 },
    );
    let h = run(Vehicle::handout_full(), sim, driver);
    let k = h.len() - 1;
    // Turning left: the right wheels carry more.
    assert!(col(&h, "Fz_rf")[k] > col(&h, "Fz_lf")[k]);
    assert!(col(&h, "Fz_rr")[k] > col(&h, "Fz_lr")[k]);
    let total: Vec<f64> =
        (0..h.len()).map(|i| Wheel::ALL.iter().map(|w| col(&h, &format!("Fz_{}", w.name()))[i]).sum()).collect();
    let mg = 1737.0 * 9.81;
    assert!(total.iter().all(|t| (t - mg).abs() < 1e-9 * mg), "the loads sum to m g");
}

proptest! {
    #[test]
    fn normal_loads_sum_to_the_weight_under_any_transfer(ax in -30.0f64..30.0, ay in -30.0f64..30.0, share in 0.0f64..=1.0) {
        let vehicle = Vehicle { roll_share_front: share, ..Vehicle::handout_full() };
        let sim = Simulation { loads: LoadModel::Transfer, ..Simulation::default() };
        let fz = vdsim::loads(&sim, &vehicle, [ax, ay]);
        let mg = vehicle.m * sim.g;
        prop_assert!((fz.0.iter().sum::<f64>() - mg).abs() <= 1e-9 * mg);
        prop_assert!(fz.0.iter().all(|&f| f >= 0.0));
    }
}

#[test]
fn a_wheel_that_would_lift_gets_no_load_and_no_force() {
    let vehicle = Vehicle::handout_full();
    let sim = Simulation { loads: LoadModel::Transfer, ..Simulation::default() };
    let fz = vdsim::loads(&sim, &vehicle, [0.0, 25.0]);
    assert_eq!((fz[Wheel::Lf], fz[Wheel::Lr]), (0.0, 0.0));
    let p = vdsim::tire::TireParams { ca: 1e5, cx: 4e4, mu_peak: 1.2, mu_slide: 0.8 };
    let vehicle = Vehicle { ca: PerWheel::splat(p.ca), cx: Some(PerWheel::splat(p.cx)), ..Vehicle::handout() };
    for model in [TireModel::Fiala, TireModel::FialaCoupled] {
        assert_eq!(model.build(&vehicle, 9.81).unwrap().forces(Wheel::Lf, 0.05, 0.1, 0.0), (0.0, 0.0), "{model:?}");
    }
}

#[test]
fn dopri5_handles_the_stiff_wheel_spin() {
    let driver =
        Driver::new(straight(), StepTorque { t0: PerWheel::splat(0.0), tf: PerWheel::splat(-3000.0), torquetime: 0.2 });
    let sim = Simulation {
        integrator: IntegratorKind::Dopri5,
        ..longitudinal(VehicleModel::FourWheel, TireModel::Fiala, 1e-3, 1.5)
    };
    let adaptive = run(Vehicle::handout_full(), sim, driver);
    let fine = braking(3000.0);
    let (a, f) = (col(&adaptive, "Ux"), col(&fine, "Ux"));
    for (k, &v) in a.iter().enumerate() {
        assert!(
            (v - f[10 * k]).abs() < 2e-3 * 20.0,
            "t = {}: dopri5 Ux {v} vs Euler at 1e-4 {}",
            k as f64 * 1e-3,
            f[10 * k]
        );
    }
}

/// The model's derivatives and columns (by name) at state `values` (by name,
/// the others 0) and time `t`.
/// Values by name.
type Named = Vec<(String, f64)>;

fn evaluate(sim: &Simulator, t: f64, values: &[(&str, f64)]) -> (Named, Named) {
    use vdsim::Model;
    let names: Vec<String> = sim.states().iter().map(|q| q.name.clone()).collect();
    let x: Vec<f64> = names.iter().map(|n| values.iter().find(|(k, _)| k == n).map_or(0.0, |(_, v)| *v)).collect();
    let mut dxdt = vec![0.0; x.len()];
    let signals = sim.eval(t, &x, &sim.initial_memory(), &mut dxdt).unwrap();
    let mut row = vec![0.0; sim.columns().len()];
    sim.signal_values(&signals, &mut row);
    let columns = sim.columns().iter().map(|q| q.name.clone()).zip(row).collect();
    (names.into_iter().zip(dxdt).collect(), columns)
}

fn value(pairs: &[(String, f64)], name: &str) -> f64 {
    pairs.iter().find(|(n, _)| n == name).unwrap_or_else(|| panic!("no {name}")).1
}

#[test]
fn the_constant_speed_model_has_the_longitudinal_models_yaw_equation() {
    // The same state, Ux held at 20 m/s and each wheel rolling free
    // (kappa = 0, so Fx = 0): dUy/dt and dr/dt agree to 1e-12. Before, the
    // constant-speed model left out the steered wheels' -y_i Fx_b,i.
    let vehicle = Vehicle::handout_full();
    let driver = || Driver::steering(step(0.05));
    let constant = Simulation { vmodel: VehicleModel::FourWheel, tmodel: TireModel::Fiala, ..Simulation::default() };
    let held = Simulator::new(vehicle.clone(), constant, driver(), Initial::default()).unwrap();
    let free = Simulator::new(
        vehicle.clone(),
        longitudinal(VehicleModel::FourWheel, TireModel::Fiala, 1e-3, 3.0),
        driver(),
        Initial::default(),
    )
    .unwrap();
    let state = [("Uy", 0.4), ("r", 0.25), ("psi", 0.3), ("Ux", 20.0)];
    let (d_held, _) = evaluate(&held, 1.0, &state);
    // Each wheel's speed for kappa = 0: omega / (1 + kappa) from a first guess.
    let re = vehicle.re.unwrap();
    let guess: Vec<(String, f64)> = Wheel::ALL.iter().map(|w| (format!("omega_{}", w.name()), 20.0 / re)).collect();
    let with = |omegas: &[(String, f64)]| {
        let mut all: Vec<(&str, f64)> = state.to_vec();
        all.extend(omegas.iter().map(|(n, v)| (n.as_str(), *v)));
        evaluate(&free, 1.0, &all)
    };
    let (_, cols) = with(&guess);
    let rolling: Vec<(String, f64)> = guess
        .iter()
        .zip(Wheel::ALL)
        .map(|((n, o), w)| (n.clone(), o / (1.0 + value(&cols, &format!("kappa_{}", w.name())))))
        .collect();
    let (d_free, cols) = with(&rolling);
    for w in Wheel::ALL {
        assert!(value(&cols, &format!("Fx_{}", w.name())).abs() < 1e-6, "Fx_{} rolls free", w.name());
    }
    for name in ["Uy", "r"] {
        let (a, b) = (value(&d_held, name), value(&d_free, name));
        assert!((a - b).abs() <= 1e-9 * a.abs().max(1.0), "d{name}/dt: constant speed {a}, longitudinal {b}");
    }
}

#[test]
fn the_yaw_equation_on_a_recorded_row_is_its_stated_formula() {
    // examples/fourwheel-step.toml's row at t = 0.101 s: dr/dt =
    // sum(x_i Fy_b,i - y_i Fx_b,i) / Izz, Fx_b = Fx cos(delta) - Fy sin(delta),
    // Fy_b = Fy cos(delta) + Fx sin(delta), computed by hand from the row's
    // own columns (2.58837 rad/s^2; before, 2.63581 without the Fx_b moment).
    let vehicle = Vehicle { d: Some([1.5, 1.5]), ..Vehicle::handout() };
    let sim = Simulation { vmodel: VehicleModel::FourWheel, tmodel: TireModel::Fiala, ..Simulation::default() };
    let h = run(vehicle.clone(), sim, Driver::steering(step(2f64.to_radians())));
    let k = (0..h.len()).find(|&i| col(&h, "t")[i] >= 0.101 - 1e-12).unwrap();
    let (a, b, [df, dr]) = (vehicle.a, vehicle.b, vehicle.d.unwrap());
    let pos = [(a, df / 2.0), (a, -df / 2.0), (-b, dr / 2.0), (-b, -dr / 2.0)];
    let mut mz = 0.0;
    for (w, (x, y)) in Wheel::ALL.iter().zip(pos) {
        let (fx, fy, d) = (0.0, col(&h, &format!("Fy_{}", w.name()))[k], col(&h, &format!("delta_{}", w.name()))[k]);
        let (fxb, fyb) = (fx * d.cos() - fy * d.sin(), fy * d.cos() + fx * d.sin());
        mz += x * fyb - y * fxb;
    }
    let want = mz / vehicle.izz;
    let got = col(&h, "dr_dt")[k];
    assert!((got - want).abs() <= 1e-12 * want.abs(), "dr/dt {got}, by hand {want}");
}

#[test]
fn left_and_right_step_steers_mirror_at_constant_speed() {
    let sim = Simulation { vmodel: VehicleModel::FourWheel, tmodel: TireModel::Fiala, ..Simulation::default() };
    let vehicle = Vehicle { d: Some([1.5, 1.6]), ..Vehicle::handout() };
    let left = run(vehicle.clone(), sim.clone(), Driver::steering(step(0.06)));
    let right = run(vehicle, sim, Driver::steering(step(-0.06)));
    for name in ["Uy", "r", "ay", "dr_dt"] {
        let (a, b) = (col(&left, name), col(&right, name));
        let scale = max_abs(a);
        let worst = a.iter().zip(b).map(|(x, y)| (x + y).abs()).fold(0.0, f64::max);
        assert!(scale > 0.0 && worst <= 1e-12 * scale, "{name}: {worst:e} of {scale:e}");
    }
}

/// examples/fourwheel-step.toml: the handout car at 20 m/s with load
/// transfer (h = 0.55 m, d = 1.5 m, 60% of the roll moment at the front), a
/// 4 deg step at 0.1 s, integrated by `method`.
fn transfer_step(integrator: IntegratorKind, configure: impl FnOnce(&mut Simulation)) -> History {
    let vehicle = Vehicle { roll_share_front: 0.6, ..Vehicle::handout_full() };
    let mut sim = Simulation {
        vmodel: VehicleModel::FourWheel,
        tmodel: TireModel::Fiala,
        loads: LoadModel::Transfer,
        integrator,
        ..Simulation::default()
    };
    configure(&mut sim);
    run(vehicle, sim, Driver::steering(step(4f64.to_radians())))
}

#[test]
fn dopri5_with_load_transfer_converges_at_the_rate_its_tolerance_promises() {
    // Before, the loads lagged one internal step: Uy's error fell tenfold
    // per hundredfold of rtol. Reference: RK4 at dt = 2e-5 s.
    let reference = transfer_step(IntegratorKind::Rk4, |s| s.dt = 2e-5);
    let end = |h: &History, name: &str| col(h, name)[h.len() - 1];
    let errors: Vec<f64> = [1e-6, 1e-8, 1e-10]
        .iter()
        .map(|&rtol| {
            let h = transfer_step(IntegratorKind::Dopri5, |s| {
                s.tolerances = vdsim::Tolerances { rtol, atol: 1e-14, ..vdsim::Tolerances::default() }
            });
            (end(&h, "Uy") - end(&reference, "Uy")).abs().max((end(&h, "r") - end(&reference, "r")).abs())
        })
        .collect();
    let rate = (errors[0] / errors[2]).log10() / 4.0;
    assert!(rate >= 0.9, "{rate:.2} decades of error per decade of rtol: {errors:?}");
    assert!(errors[2] < 1e-11, "{errors:?}");
}

#[test]
fn every_rows_loads_are_the_quasi_static_transfer_of_its_own_accelerations() {
    // Fz from the row's ax and ay by the closed form (loads.md), by hand:
    // Wf = m g b / L - m ax h / L, Wr = m g - Wf, per axle a shift of
    // share m ay h / d to the right (turning left). Before, a row's loads
    // came from another step's accelerations.
    let v = Vehicle { roll_share_front: 0.6, ..Vehicle::handout_full() };
    for integrator in [IntegratorKind::Euler, IntegratorKind::Rk4, IntegratorKind::Dopri5] {
        let h = transfer_step(integrator, |_| ());
        let (m, g, [df, dr], hc) = (v.m, 9.81, v.d.unwrap(), v.h.unwrap());
        for k in 0..h.len() {
            let (ax, ay) = (col(&h, "ax")[k], col(&h, "ay")[k]);
            let wf = m * g * v.b / v.l - m * ax * hc / v.l;
            let wr = m * g - wf;
            let (sf, sr) = (0.6 * m * ay * hc / df, 0.4 * m * ay * hc / dr);
            let want = [wf / 2.0 - sf, wf / 2.0 + sf, wr / 2.0 - sr, wr / 2.0 + sr];
            for (w, want) in Wheel::ALL.iter().zip(want) {
                let got = col(&h, &format!("Fz_{}", w.name()))[k];
                assert!(
                    (got - want).abs() <= 1e-9 * want.abs(),
                    "{integrator:?} row {k} Fz_{}: {got} against {want}",
                    w.name()
                );
            }
        }
    }
}

#[test]
fn the_lagged_loads_are_the_previous_points_accelerations() {
    // "transfer_lagged": Euler's row k has the loads of row k - 1's ax, ay.
    let h = transfer_step(IntegratorKind::Euler, |s| s.loads = LoadModel::TransferLagged);
    let v = Vehicle { roll_share_front: 0.6, ..Vehicle::handout_full() };
    let k = 200;
    let (ax, ay) = (col(&h, "ax")[k - 1], col(&h, "ay")[k - 1]);
    let wf = v.m * 9.81 * v.b / v.l - v.m * ax * 0.55 / v.l;
    let want = wf / 2.0 - 0.6 * v.m * ay * 0.55 / 1.5;
    assert!((col(&h, "Fz_lf")[k] - want).abs() <= 1e-9 * want, "{} against {want}", col(&h, "Fz_lf")[k]);
}

#[test]
fn a_locked_wheel_stays_locked_only_while_brake_and_tire_would_turn_it_backwards() {
    // omega = 0 at 20 m/s: the sliding tire pulls back with Fx = -mu_slide Fz,
    // a moment Re |Fx| (about 1.2 kN m on a front wheel) that turns the wheel
    // forwards. A light brake (100 N m) cannot hold it: it spins up. A hard
    // one (3000 N m) can: domega/dt is held at 0, never negative.
    let state: Vec<(String, f64)> = [("Ux".to_string(), 20.0)]
        .into_iter()
        .chain(Wheel::ALL.iter().map(|w| (format!("omega_{}", w.name()), 0.0)))
        .collect();
    let state: Vec<(&str, f64)> = state.iter().map(|(n, v)| (n.as_str(), *v)).collect();
    for (brake, spins) in [(100.0, true), (3000.0, false)] {
        let driver = Driver::new(straight(), ConstantTorque(PerWheel::splat(-brake)));
        let sim = Simulator::new(
            Vehicle::handout_full(),
            longitudinal(VehicleModel::FourWheel, TireModel::Fiala, 1e-4, 1.0),
            driver,
            Initial::default(),
        )
        .unwrap();
        let (d, cols) = evaluate(&sim, 0.5, &state);
        for w in Wheel::ALL {
            let (domega, fx) = (value(&d, &format!("omega_{}", w.name())), value(&cols, &format!("Fx_{}", w.name())));
            let free = (-brake - 0.31 * fx) / 1.2; // Jw domega/dt = T - Re Fx, unheld
            if spins {
                assert!(free > 0.0 && domega == free, "{brake} N m, {}: {domega} (unheld {free})", w.name());
            } else {
                assert!(free < 0.0 && domega == 0.0, "{brake} N m, {}: {domega} (unheld {free})", w.name());
            }
        }
    }
}

/// The Fiala tire's pure lateral force as the handout writes it (N): with
/// tan(alpha_sl) = 3 mu_p Fz / Ca, below the sliding angle
/// -Ca tan(a) + Ca^2/(3 mu_p Fz) (2 - mu_s/mu_p) |tan(a)| tan(a)
/// - Ca^3/(9 mu_p^2 Fz^2) (1 - 2 mu_s/(3 mu_p)) tan(a)^3, else -mu_s Fz sign(a).
fn fiala_by_hand(ca: f64, mu_p: f64, mu_s: f64, alpha: f64, fz: f64) -> f64 {
    let t = alpha.tan();
    if t.abs() < 3.0 * mu_p * fz / ca {
        -ca * t + ca * ca / (3.0 * mu_p * fz) * (2.0 - mu_s / mu_p) * t.abs() * t
            - ca.powi(3) / (9.0 * mu_p * mu_p * fz * fz) * (1.0 - 2.0 * mu_s / (3.0 * mu_p)) * t.powi(3)
    } else {
        -mu_s * fz * alpha.signum()
    }
}

#[test]
fn transfer_state_is_a_hand_written_loop_with_loads_from_r_ux() {
    // The reading of ME227 Hw7's normalLoad.m: the loads from ay = r Ux and
    // ax = -r Uy of the current state. A forward-Euler loop written here
    // from the four-wheel equations (not vdsim's code), on a 4 degree step
    // steer at 20 m/s with Fiala tires, gives every row of vdsim's history.
    let v = Vehicle { roll_share_front: 0.6, ..Vehicle::handout_full() };
    let h = transfer_step(IntegratorKind::Euler, |s| s.loads = LoadModel::TransferState);
    let (g, ux, dt, hcg) = (9.81, 20.0, 1e-3, v.h.unwrap());
    let [df, dr] = v.d.unwrap();
    let pos = [(v.a, df / 2.0), (v.a, -df / 2.0), (-v.b, dr / 2.0), (-v.b, -dr / 2.0)];
    let (mut uy, mut r) = (0.0f64, 0.0f64);
    let (mut worst_r, mut worst_fz) = (0.0f64, 0.0f64);
    for k in 0..h.len() {
        let t = k as f64 * dt;
        let delta = if t >= 0.1 { 4f64.to_radians() } else { 0.0 };
        let (ax, ay) = (-r * uy, r * ux);
        let wf = v.m * g * v.b / v.l - v.m * ax * hcg / v.l;
        let wr = v.m * g - wf;
        let (sf, sr) = (0.6 * v.m * ay * hcg / df, 0.4 * v.m * ay * hcg / dr);
        let fz = [wf / 2.0 - sf, wf / 2.0 + sf, wr / 2.0 - sr, wr / 2.0 + sr];
        let (mut fy_sum, mut mz) = (0.0, 0.0);
        for (i, w) in Wheel::ALL.into_iter().enumerate() {
            let (x, y) = pos[i];
            let d = if i < 2 { delta } else { 0.0 };
            let alpha = ((uy + x * r) / (ux - y * r)).atan() - d;
            let fy = fiala_by_hand(v.ca[w], v.mu_peak[w], v.mu_slide[w], alpha, fz[i]);
            let (fxb, fyb) = (-fy * d.sin(), fy * d.cos());
            fy_sum += fyb;
            mz += x * fyb - y * fxb;
        }
        worst_r = worst_r.max((col(&h, "r")[k] - r).abs());
        worst_fz = worst_fz.max((col(&h, "Fz_lf")[k] - fz[0]).abs());
        let (duy, drdt) = (fy_sum / v.m - r * ux, mz / v.izz);
        (uy, r) = (uy + dt * duy, r + dt * drdt);
    }
    assert!(worst_r <= 1e-12 && worst_fz <= 1e-9, "r differs by {worst_r} rad/s, Fz_lf by {worst_fz} N");
    // ... which differ from the solved transfer's: the state's ay lags the
    // step's (no dUy/dt), so the loads do too.
    let solved = transfer_step(IntegratorKind::Euler, |_| {});
    let k = 110; // 10 ms after the step
    assert!((col(&solved, "Fz_lf")[k] - col(&h, "Fz_lf")[k]).abs() > 10.0);
}

#[test]
fn transfer_state_is_refused_with_longitudinal_states_naming_both_keys() {
    let sim = Simulation {
        loads: LoadModel::TransferState,
        ..longitudinal(VehicleModel::FourWheel, TireModel::Fiala, 1e-4, 1.0)
    };
    let err = Simulator::new(Vehicle::handout_full(), sim, Driver::steering(straight()), Initial::default())
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("simulation.loads") && err.contains("simulation.longitudinal") && err.contains("dUx/dt"),
        "{err}"
    );
}

#[test]
fn downforce_loads_the_axles_by_its_share_and_raises_the_grip_of_a_turn() {
    // At a held 30 m/s the loads sum to m g + D Ux^2 (D = rho ClA / 2), the
    // front axle carrying aero_front of the downforce; with Fiala tires
    // sliding in a hard turn, the grip rises with the loads.
    let (ux, downforce, share) = (30.0, 0.6, 0.4);
    let vehicle = Vehicle { downforce, aero_front: Some(share), ..Vehicle::handout_full() };
    let sim =
        Simulation { vmodel: VehicleModel::FourWheel, speed: vdsim::Speed::Constant(ux), ..Simulation::default() };
    let h = run(vehicle.clone(), sim.clone(), Driver::steering(straight()));
    let last = |name: &str| *col(&h, name).last().unwrap();
    let aero = downforce * ux * ux;
    let weight = vehicle.m * sim.g;
    let front = last("Fz_lf") + last("Fz_rf");
    let rear = last("Fz_lr") + last("Fz_rr");
    assert!((front + rear - weight - aero).abs() < 1e-9 * weight, "{front} + {rear}");
    assert!((front - weight * vehicle.b / vehicle.l - share * aero).abs() < 1e-9 * weight, "{front}");
    // Sliding (mu_slide = mu_peak: the saturated force is mu Fz) at 17 deg
    // of steer, the downforce split as the weight (aero_front absent): the
    // front axle's limit mu Fz_f L / (b m) = mu (g + D Ux^2 / m).
    let slide = Vehicle { mu_slide: vehicle.mu_peak, aero_front: None, ..vehicle.clone() };
    let sliding = |v: Vehicle| {
        let turn = Simulation { tmodel: TireModel::Fiala, t_end: 2.0, ..sim.clone() };
        let h = run(v, turn, Driver::steering(step(0.3)));
        col(&h, "ay").last().unwrap().abs()
    };
    let (with, without) = (sliding(slide.clone()), sliding(Vehicle { downforce: 0.0, ..slide.clone() }));
    // The saturated front axle sets the steady turn (m ay b / L = its force
    // across the car), and its force is mu Fz_f: ay scales as the loads,
    // by 1 + D Ux^2 / (m g).
    let want = 1.0 + aero / weight;
    assert!(
        (with / without - want).abs() < 1e-3 * want,
        "ay {with} against {without}: x{} for x{want}",
        with / without
    );
}
