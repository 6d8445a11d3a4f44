//! Wheel lock and release as events of the adaptive method: dopri5 at a
//! tight tolerance runs through a lock, and its lock instants agree with an
//! independent fine fixed-step solution that locates the lock by its own
//! interpolation.

use vdsim::wheel_lock::SpinMode;
use vdsim::{
    DataTorque, Driver, History, Initial, IntegratorKind, LoadModel, Memory, Model, OutputMode, PerWheel, Simulation,
    Simulator, StepSteer, StepTorque, TireModel, Tolerances, Vehicle, VehicleModel, Wheel,
};

const RE: f64 = 0.31;

/// `examples/braking-lock.toml`: straight-line braking at 20 m/s, 3000 N m
/// on every wheel from 0.2 s, load transfer; with `driver` instead of the
/// step torque when given.
fn braking(integrator: IntegratorKind, rtol: f64, atol: f64, driver: Option<Driver>) -> Simulator {
    let vehicle = Vehicle {
        ca: PerWheel([180000.0, 180000.0, 216000.0, 216000.0]),
        cx: Some(PerWheel::splat(40000.0)),
        roll_share_front: 0.6,
        ..Vehicle::handout_full()
    };
    let simulation = Simulation {
        vmodel: VehicleModel::FourWheel,
        tmodel: TireModel::Fiala,
        longitudinal: true,
        loads: LoadModel::Transfer,
        integrator,
        dt: 1e-4,
        t_end: 1.0,
        output: OutputMode::Steps,
        tolerances: Tolerances { rtol, atol, ..Tolerances::default() },
        ..Simulation::default()
    };
    let steer = StepSteer { delta0: 0.0, deltaf: 0.0, steertime: 0.1 };
    let torque = StepTorque { t0: PerWheel::splat(0.0), tf: PerWheel::splat(-3000.0), torquetime: 0.2 };
    let driver = driver.unwrap_or_else(|| Driver::new(steer, torque));
    Simulator::new(vehicle, simulation, driver, Initial::default()).unwrap()
}

/// The first recorded time at which each wheel's spin is exactly 0 (the
/// adaptive run ends a step on each lock and records it), or None.
fn lock_instants(h: &History) -> PerWheel<Option<f64>> {
    let t = h.column("t").unwrap();
    PerWheel::from_fn(|w: Wheel| {
        let omega = h.column(&format!("omega_{}", w.name())).unwrap();
        omega.iter().position(|&o| o == 0.0).map(|k| t[k])
    })
}

/// An independent solution: classical RK4 at a fixed step of `h` s, every
/// wheel held spinning (the torque balance acting whatever omega), and each
/// lock located on the cubic Hermite interpolant of the step where a spin
/// crosses 0 (by bisection to 1e-15 s), where the step is cut, the wheel set
/// to 0 and held locked. Returns the lock instants.
fn reference_lock_instants(h: f64, t_end: f64) -> PerWheel<Option<f64>> {
    let sim = braking(IntegratorKind::Rk4, 1e-6, 1e-9, None);
    let n = sim.states().len();
    let index = |name: &str| sim.states().iter().position(|q| q.name == name).unwrap();
    let omega_at = PerWheel::from_fn(|w: Wheel| index(&format!("omega_{}", w.name())));
    let mut x = vec![0.0; n];
    sim.initial_state(&mut x);
    let mut memory = Memory { spin: PerWheel::splat(SpinMode::Spinning), ..sim.initial_memory() };
    let mut locks = PerWheel::splat(None);
    let f = |t: f64, x: &[f64], memory: &Memory| {
        let mut d = vec![0.0; n];
        sim.eval(t, x, memory, &mut d).unwrap();
        d
    };
    let axpy = |x: &[f64], a: f64, k: &[f64]| x.iter().zip(k).map(|(xi, ki)| xi + a * ki).collect::<Vec<f64>>();
    let mut t = 0.0;
    while t < t_end {
        // Land on the torque step at 0.2 s; its last stage just before it.
        let step = if t < 0.2 && t + h > 0.2 - 1e-12 { 0.2 - t } else { h };
        let end = if (t + step - 0.2).abs() < 1e-12 { 0.2f64.next_down() } else { t + step };
        let k1 = f(t, &x, &memory);
        let k2 = f(t + step / 2.0, &axpy(&x, step / 2.0, &k1), &memory);
        let k3 = f(t + step / 2.0, &axpy(&x, step / 2.0, &k2), &memory);
        let k4 = f(end, &axpy(&x, step, &k3), &memory);
        let x1: Vec<f64> = (0..n).map(|i| x[i] + step / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])).collect();
        let crossing = Wheel::ALL.into_iter().find(|&w| memory.spin[w] == SpinMode::Spinning && x1[omega_at[w]] < 0.0);
        let Some(w) = crossing else {
            (t, x) = (if end < 0.2 && end.next_up() == 0.2 { 0.2 } else { t + step }, x1);
            continue;
        };
        let d1 = f(end, &x1, &memory);
        let hermite = |s: f64, i: usize| {
            let (h00, h10) = (2.0 * s.powi(3) - 3.0 * s * s + 1.0, s.powi(3) - 2.0 * s * s + s);
            let (h01, h11) = (-2.0 * s.powi(3) + 3.0 * s * s, s.powi(3) - s * s);
            h00 * x[i] + h10 * step * k1[i] + h01 * x1[i] + h11 * step * d1[i]
        };
        let (mut lo, mut hi) = (0.0, 1.0);
        while (hi - lo) * step > 1e-15 {
            let mid = 0.5 * (lo + hi);
            if hermite(mid, omega_at[w]) >= 0.0 { lo = mid } else { hi = mid }
        }
        x = (0..n).map(|i| hermite(hi, i)).collect();
        t += hi * step;
        for v in Wheel::ALL {
            if memory.spin[v] == SpinMode::Spinning && x[omega_at[v]] <= 1e-9 {
                x[omega_at[v]] = 0.0;
                memory.spin[v] = SpinMode::Locked;
                locks[v] = Some(t);
            }
        }
    }
    locks
}

#[test]
fn dopri5_at_rtol_1e_10_runs_through_the_lock_and_locks_where_an_independent_solution_does() {
    // Before events, this run stopped: "the adaptive step fell to 1.4e-12 s
    // at t = 0.2317 s", the rear wheels' lock.
    let sim = braking(IntegratorKind::Dopri5, 1e-10, 1e-12, None);
    let mut h = History::new();
    let stats = sim.run(&mut h).expect("dopri5 runs through the lock");
    // The two wheels of an axle lock at the same instant: one event each.
    assert_eq!(stats.events, 2, "each axle locks once and none releases");
    let got = lock_instants(&h);
    let want = reference_lock_instants(2e-6, 0.3);
    for w in Wheel::ALL {
        let (g, r) = (got[w].unwrap(), want[w].unwrap());
        // Within 1e-6 s, as the issue asks; measured 5e-11 s (rear) and
        // 3e-11 s (front).
        assert!((g - r).abs() <= 1e-9, "{}: dopri5 locks at {g} s, the reference at {r} s", w.name());
    }
    // The rear wheels (less load under braking) lock first, within the
    // last step before the state-rule RK4 run at dt = 1e-6 s first shows a
    // locked rear wheel (0.231723 s; that rule, read at each stage, locks
    // at the end of the step in which omega reaches 0, or one step late).
    let lr = got[Wheel::Lr].unwrap();
    assert!(lr < got[Wheel::Lf].unwrap() && lr > 0.231721 && lr <= 0.231723, "rear lock at {lr} s");
    // Once locked, a wheel stays at exactly 0: the car slides to a stop.
    for w in Wheel::ALL {
        let omega = h.column(&format!("omega_{}", w.name())).unwrap();
        let k = omega.iter().position(|&o| o == 0.0).unwrap();
        assert!(omega[k..].iter().all(|&o| o == 0.0), "{} turns again after locking", w.name());
    }
}

#[test]
fn the_lock_instant_converges_with_the_tolerance() {
    let want = reference_lock_instants(2e-6, 0.3)[Wheel::Lf].unwrap();
    // Measured: 4.1e-8, 5.9e-9 and 3.2e-11 s.
    for (rtol, atol, within) in [(1e-6, 1e-9, 1e-7), (1e-8, 1e-11, 2e-8), (1e-10, 1e-12, 1e-9)] {
        let mut h = History::new();
        braking(IntegratorKind::Dopri5, rtol, atol, None).run(&mut h).unwrap();
        let got = lock_instants(&h)[Wheel::Lf].unwrap();
        assert!((got - want).abs() <= within, "rtol {rtol}: lf locks at {got} s against {want} s");
    }
}

#[test]
fn a_brake_eased_off_releases_a_locked_wheel_where_its_torque_balance_turns_positive() {
    // 3000 N m from the start locks the wheels; from 0.5 s the brake eases
    // off linearly to 0 by 1 s. A locked wheel turns again once the tire's
    // moment Re |Fx| exceeds the brake's: a release event, located where the
    // torque balance T - Re Fx crosses 0, after which the wheel spins up.
    let brake = vec![-3000.0, -3000.0, 0.0];
    let torque = DataTorque::new(&[0.0, 0.5, 1.0], [brake.clone(), brake.clone(), brake.clone(), brake]).unwrap();
    let steer = StepSteer { delta0: 0.0, deltaf: 0.0, steertime: 0.1 };
    let sim = braking(IntegratorKind::Dopri5, 1e-10, 1e-12, Some(Driver::new(steer, torque)));
    let mut h = History::new();
    let stats = sim.run(&mut h).expect("dopri5 through lock and release");
    assert_eq!(stats.events, 4, "each axle locks once and releases once");
    let t = h.column("t").unwrap();
    for w in Wheel::ALL {
        let omega = h.column(&format!("omega_{}", w.name())).unwrap();
        let (fx, torque) =
            (h.column(&format!("Fx_{}", w.name())).unwrap(), h.column(&format!("T_{}", w.name())).unwrap());
        let locked = omega.iter().position(|&o| o == 0.0).expect("locks");
        let released = locked + omega[locked..].iter().position(|&o| o > 0.0).expect("releases") - 1;
        // The release point: the balance is 0 there (to the tolerance of the
        // location, a few N m of a 3000 N m brake), and positive after it.
        let balance = torque[released] - RE * fx[released];
        assert!(balance.abs() <= 1e-3, "{}: T - Re Fx = {balance} N m at the release, t = {}", w.name(), t[released]);
        assert!(torque[released + 1] - RE * fx[released + 1] > 0.0);
        assert!(t[released] > 0.5 && t[released] < 1.0, "{}: release at {} s", w.name(), t[released]);
    }
}
