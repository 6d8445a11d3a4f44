//! Physics checks of the bicycle model: closed forms, convergence order,
//! symmetry.

use vdsim::{Driver, History, Initial, Simulation, Simulator, SineSteer, StepSteer, TireModel, Vehicle, Wheel};

const DELTA: f64 = 2.0 * std::f64::consts::PI / 180.0; // rad, the handout's 2 deg

fn step(deltaf: f64) -> Driver {
    Driver::steering(StepSteer { delta0: 0.0, deltaf, steertime: 0.1 })
}

fn run(vehicle: Vehicle, simulation: Simulation, driver: Driver) -> History {
    let sim = Simulator::new(vehicle, simulation, driver, Initial::default()).unwrap();
    let mut h = History::new();
    sim.run(&mut h).unwrap();
    h
}

fn last(h: &History, name: &str) -> f64 {
    *h.column(name).unwrap().last().unwrap()
}

/// r_ss = Ux delta / (L + K Ux^2 / g), K = Wf/Caf - Wr/Car.
fn closed_form_r_ss(v: &Vehicle, ux: f64, g: f64, delta: f64) -> f64 {
    let wf = v.m * g * v.b / v.l;
    let wr = v.m * g * v.a / v.l;
    let caf = v.ca[Wheel::Lf] + v.ca[Wheel::Rf];
    let car = v.ca[Wheel::Lr] + v.ca[Wheel::Rr];
    let k = wf / caf - wr / car;
    ux * delta / (v.l + k * ux * ux / g)
}

#[test]
fn euler_reaches_the_closed_form_steady_state_yaw_rate() {
    let v = Vehicle::handout();
    let expected = closed_form_r_ss(&v, 20.0, 9.81, DELTA);
    // The full model (atan slips, cos(delta) projection), Euler at dt = 1e-4.
    let sim = Simulation { dt: 1e-4, t_end: 5.0, ..Simulation::default() };
    let h = run(v.clone(), sim.clone(), step(DELTA));
    let r = last(&h, "r");
    assert!(((r - expected) / expected).abs() < 1e-3, "r = {r}, closed form {expected}");
    // The small-angle model is exactly the linear system: its Euler fixed point
    // is the closed form itself.
    let h = run(v, Simulation { small_angle: true, ..sim }, step(DELTA));
    let r = last(&h, "r");
    assert!(((r - expected) / expected).abs() < 1e-9, "r = {r}, closed form {expected}");
}

#[test]
fn lateral_acceleration_is_r_times_ux_in_steady_state() {
    let h = run(Vehicle::handout(), Simulation { t_end: 5.0, ..Simulation::default() }, step(DELTA));
    let (ay, r) = (last(&h, "ay"), last(&h, "r"));
    assert!((ay - r * 20.0).abs() < 1e-6 * ay.abs(), "ay {ay}, r Ux {}", r * 20.0);
    assert!(last(&h, "dr_dt").abs() < 1e-6);
}

fn sine() -> Driver {
    Driver::steering(SineSteer { delta0: 0.0, amplitude: 0.05, frequency: 1.0, steertime: 0.0 })
}

/// Uy and r at t = 1 s with Euler at step `dt`, Fiala tires and a sine steer.
fn at_one_second(dt: f64) -> (f64, f64) {
    let sim = Simulation { tmodel: TireModel::Fiala, dt, t_end: 1.0, ..Simulation::default() };
    let h = run(Vehicle::handout(), sim, sine());
    (last(&h, "Uy"), last(&h, "r"))
}

#[test]
fn euler_is_first_order() {
    let (uy_ref, r_ref) = at_one_second(1e-6);
    let err = |dt: f64| {
        let (uy, r) = at_one_second(dt);
        ((uy - uy_ref).abs(), (r - r_ref).abs())
    };
    let mut prev = err(4e-3);
    for dt in [2e-3, 1e-3, 5e-4] {
        let e = err(dt);
        for (name, a, b) in [("Uy", prev.0, e.0), ("r", prev.1, e.1)] {
            let ratio = a / b;
            assert!((1.8..2.2).contains(&ratio), "{name}: error ratio {ratio} at dt {dt}");
        }
        prev = e;
    }
}

#[test]
fn mirrored_steer_gives_a_mirrored_response() {
    for tmodel in [TireModel::Linear, TireModel::Fiala] {
        let sim = Simulation { tmodel, ..Simulation::default() };
        let left = run(Vehicle::handout(), sim.clone(), step(4.0 * DELTA));
        let driver = step(4.0 * DELTA);
        let right = run(Vehicle::handout(), sim, driver.mirrored().unwrap());
        for name in ["Uy", "r", "ay", "beta", "delta_lf", "alpha_lf", "alpha_lr", "Fy_lf", "Fy_rr"] {
            let (a, b) = (left.column(name).unwrap(), right.column(name).unwrap());
            for (k, (x, y)) in a.iter().zip(b).enumerate() {
                assert_eq!(*x, -*y, "{name} row {k} with {tmodel:?}");
            }
        }
        for name in ["Fz_lf", "Fz_lr"] {
            assert_eq!(left.column(name), right.column(name));
        }
    }
}

#[test]
fn fiala_saturates_where_linear_does_not() {
    // A 6 deg step at 20 m/s asks for more than the friction can give.
    let big = step(3.0 * DELTA);
    let lin = run(Vehicle::handout(), Simulation::default(), big.clone());
    let fia = run(Vehicle::handout(), Simulation { tmodel: TireModel::Fiala, ..Simulation::default() }, big);
    let mu_g = 1.2 * 9.81;
    let ay_lin = last(&lin, "ay");
    assert!(ay_lin > mu_g, "linear ay {ay_lin} should exceed mu g");
    let peak_fia = fia.column("ay").unwrap().iter().fold(0.0f64, |m, v| m.max(v.abs()));
    assert!(peak_fia <= mu_g * 1.0001, "Fiala ay {peak_fia} exceeds mu_peak g");
}

#[test]
fn rows_hold_the_state_and_the_values_computed_from_it() {
    let h = run(Vehicle::handout(), Simulation::default(), step(DELTA));
    assert_eq!(h.len(), 3001);
    let names: Vec<_> = h.columns().iter().map(|q| q.name.as_str()).collect();
    assert_eq!(
        names.join(","),
        "t,Uy,r,delta_lf,delta_rf,delta_lr,delta_rr,alpha_lf,alpha_rf,alpha_lr,alpha_rr,\
         Fz_lf,Fz_rf,Fz_lr,Fz_rr,Fy_lf,Fy_rf,Fy_lr,Fy_rr,dUy_dt,dr_dt,Ux,ay,beta,E,N,psi"
    );
    let (uy, duy) = (h.column("Uy").unwrap(), h.column("dUy_dt").unwrap());
    let (r, dr) = (h.column("r").unwrap(), h.column("dr_dt").unwrap());
    for k in 0..h.len() - 1 {
        assert_eq!(uy[k + 1], uy[k] + 1e-3 * duy[k], "Euler update of Uy at row {k}");
        assert_eq!(r[k + 1], r[k] + 1e-3 * dr[k], "Euler update of r at row {k}");
    }
    // The step happens at t = 0.1 s: row 100 is the first with deltaf.
    let delta = h.column("delta_lf").unwrap();
    assert_eq!((delta[99], delta[100]), (0.0, DELTA));
    assert_eq!(h.column("delta_lr").unwrap().iter().copied().fold(0.0, f64::max), 0.0);
    assert_eq!(*h.column("t").unwrap().last().unwrap(), 3.0);
}

/// A tire that gives more side force than its stated peak in pure side
/// slip (as a tire with a mistake would): the physics guard's bound.
#[derive(Debug)]
struct Overreaching;

impl vdsim::Tire for Overreaching {
    fn name(&self) -> &str {
        "overreaching"
    }

    fn forces(&self, _wheel: vdsim::Wheel, alpha: f64, _kappa: f64, fz: f64) -> (f64, f64) {
        (0.0, -fz * (10.0 * alpha).tanh())
    }

    fn friction_limit(&self, _wheel: vdsim::Wheel) -> Option<f64> {
        Some(1.0)
    }

    fn lateral_peak(&self, _wheel: vdsim::Wheel) -> Option<f64> {
        Some(0.6)
    }
}

#[test]
fn without_slip_ratios_the_guard_bounds_ay_by_the_tires_lateral_peak() {
    // Before, the bound was sum mu_peak Fz (1.2 g for the handout's Fiala
    // tire, whose real lateral peak is 0.864 g): nothing between the two
    // was caught. A tire that gives up to 1.0 Fz while its lateral peak is
    // 0.6: a hard step fails as soon as |ay| passes 0.6 g (and the margin).
    let driver = vdsim::Driver::steering(vdsim::StepSteer { delta0: 0.0, deltaf: 0.1, steertime: 0.1 });
    let sim = vdsim::Simulator::new(
        vdsim::Vehicle::handout(),
        vdsim::Simulation::default(),
        driver,
        vdsim::Initial::default(),
    )
    .unwrap()
    .with_tire(std::sync::Arc::new(Overreaching))
    .unwrap();
    let err = sim.run(&mut vdsim::History::new()).unwrap_err();
    let text = err.to_string();
    assert!(text.contains("ay (beyond the tires' friction limit)"), "{text}");
    let limit = 1.02 * 0.6 * 9.81 + 0.05;
    assert!(text.contains(&vdsim::display::short(limit)), "{text} (limit {limit})");
}
