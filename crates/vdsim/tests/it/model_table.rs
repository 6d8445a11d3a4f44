//! The model's table of states and columns, controllers with states of their
//! own, and a simulator shared between threads.

use vdsim::{
    ControlInput, Driver, History, Initial, Law, LoadModel, Memory, Model, Own, Part, PerWheel, Quantity, Simulation,
    Simulator, StepSteer, Vehicle, front_wheels,
};

fn assert_send_sync<T: Send + Sync>() {}

#[test]
fn a_simulator_is_shared_between_threads_with_identical_results() {
    assert_send_sync::<Simulator>();
    let driver = Driver::steering(StepSteer { delta0: 0.0, deltaf: 0.05, steertime: 0.1 });
    let simulation = Simulation { loads: LoadModel::Transfer, ..Simulation::default() };
    let sim = Simulator::new(Vehicle::handout_full(), simulation, driver, Initial::default()).unwrap();
    let run = || {
        let mut h = History::new();
        sim.run(&mut h).unwrap();
        h.column("r").unwrap().to_vec()
    };
    let here = run();
    let there: Vec<Vec<f64>> = std::thread::scope(|s| {
        let handles: Vec<_> = (0..3).map(|_| s.spawn(run)).collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    for r in there {
        assert_eq!(r, here);
    }
}

#[test]
fn eval_is_a_pure_function_of_time_state_and_memory() {
    let driver = Driver::steering(StepSteer { delta0: 0.0, deltaf: 0.05, steertime: 0.0 });
    // The loads solved with the forces: no memory at all.
    let simulation = Simulation { loads: LoadModel::Transfer, ..Simulation::default() };
    let sim = Simulator::new(Vehicle::handout_full(), simulation, driver.clone(), Initial::default()).unwrap();
    let x = [0.3, 0.2, 1.0, 2.0, 0.1];
    let (mut d1, mut d2) = ([0.0; 5], [0.0; 5]);
    let a = sim.eval(0.5, &x, &Memory { accel: [0.0, 3.0], s: 0.0, spin: Default::default() }, &mut d1).unwrap();
    let b = sim.eval(0.5, &x, &Memory { accel: [0.0, -7.0], s: 0.0, spin: Default::default() }, &mut d2).unwrap();
    assert_eq!((a, d1), (b, d2));
    assert!(!sim.has_memory());
    // The lagged loads read the last point's accelerations from the memory.
    let simulation = Simulation { loads: LoadModel::TransferLagged, ..Simulation::default() };
    let sim = Simulator::new(Vehicle::handout_full(), simulation, driver, Initial::default()).unwrap();
    let x = [0.3, 0.2, 1.0, 2.0, 0.1];
    let (mut d1, mut d2) = ([0.0; 5], [0.0; 5]);
    let a = sim.eval(0.5, &x, &Memory { accel: [0.0, 3.0], s: 0.0, spin: Default::default() }, &mut d1).unwrap();
    let _ = sim.eval(0.5, &x, &Memory { accel: [0.0, -7.0], s: 0.0, spin: Default::default() }, &mut [0.0; 5]).unwrap();
    let b = sim.eval(0.5, &x, &Memory { accel: [0.0, 3.0], s: 0.0, spin: Default::default() }, &mut d2).unwrap();
    assert_eq!((a, d1), (b, d2));
    // The memory matters: lateral acceleration moves load to the right wheels.
    let c = sim.eval(0.5, &x, &Memory { accel: [0.0, -7.0], s: 0.0, spin: Default::default() }, &mut d2).unwrap();
    assert!(c.fz[vdsim::Wheel::Lf] > a.fz[vdsim::Wheel::Lf]);
}

/// A first-order lag on the steer: tau d(delta_c)/dt = delta_cmd - delta_c,
/// with the lag's input recorded.
#[derive(Debug)]
struct LaggedStep {
    tau: f64,
    delta: f64,
}

impl Part for LaggedStep {
    fn name(&self) -> &str {
        "lagged_step"
    }

    fn states(&self) -> Vec<Quantity> {
        vec![Quantity::new("delta_c", "rad", "lagged steer command")]
    }

    fn signals(&self) -> Vec<Quantity> {
        vec![Quantity::new("delta_cmd", "rad", "steer command before the lag")]
    }
}

impl Law for LaggedStep {
    fn output(&self, _input: &ControlInput<'_>, own: Own<'_>) -> PerWheel<f64> {
        own.dxdt[0] = (self.delta - own.x[0]) / self.tau;
        own.signals[0] = self.delta;
        front_wheels(own.x[0])
    }
}

#[test]
fn a_controller_state_is_integrated_and_recorded_in_the_table() {
    let (tau, delta) = (0.2, 0.02);
    let simulation = Simulation { integrator: vdsim::IntegratorKind::Rk4, ..Simulation::default() };
    let sim =
        Simulator::new(Vehicle::handout(), simulation, Driver::steering(LaggedStep { tau, delta }), Initial::default())
            .unwrap();
    let layout = sim.layout();
    assert_eq!(layout.states().last().unwrap().part, "lagged_step");
    let names: Vec<&str> = sim.columns().iter().map(|q| q.name.as_str()).collect();
    assert_eq!(&names[names.len() - 2..], ["delta_c", "delta_cmd"]);
    let mut h = History::new();
    sim.run(&mut h).unwrap();
    let (t, dc, lf) = (h.column("t").unwrap(), h.column("delta_c").unwrap(), h.column("delta_lf").unwrap());
    for k in (0..t.len()).step_by(250) {
        // The closed form of the lag from 0: delta (1 - exp(-t/tau)).
        let exact = delta * (1.0 - (-t[k] / tau).exp());
        assert!((dc[k] - exact).abs() < 1e-9, "t = {}: {} vs {exact}", t[k], dc[k]);
        assert_eq!(lf[k], dc[k]);
    }
    assert!(h.column("delta_cmd").unwrap().iter().all(|&v| v == delta));
    // The trace shows the controller's own values after its block.
    let rows: Vec<(f64, Vec<f64>)> =
        (0..3).map(|k| (t[k], sim.states().iter().map(|q| h.column(&q.name).unwrap()[k]).collect())).collect();
    let signals = sim.replay(&rows).pop().unwrap().unwrap();
    let trace = sim.layout().trace(&signals);
    let lines: Vec<&str> = trace.lines().collect();
    let steering = lines.iter().position(|l| l.trim_start().starts_with("steering")).unwrap();
    assert!(
        lines[steering + 1].contains("own: delta_c = ") && lines[steering + 1].contains("delta_cmd = 0.02 rad"),
        "{trace}"
    );
}

#[test]
fn a_controller_column_may_not_repeat_a_name() {
    #[derive(Debug)]
    struct Clash;
    impl Part for Clash {
        fn name(&self) -> &str {
            "clash"
        }
        fn signals(&self) -> Vec<Quantity> {
            vec![Quantity::new("r", "rad/s", "a second r")]
        }
    }
    impl Law for Clash {
        fn output(&self, _: &ControlInput<'_>, _: Own<'_>) -> PerWheel<f64> {
            PerWheel::splat(0.0)
        }
    }
    let err = Simulator::new(Vehicle::handout(), Simulation::default(), Driver::steering(Clash), Initial::default())
        .unwrap_err();
    assert!(err.to_string().contains("`r` repeats a column name"), "{err}");
}

#[test]
fn every_column_a_run_records_is_known_by_name_with_its_unit() {
    // The history readers name a file's columns by `known_quantity`: every
    // part's catalogue line must list what it records, with the unit the
    // run's table gives it. A run with every part that has columns: a
    // rate-limited lanekeeping law behind the steering actuator, the speed
    // controller, wheel spin, lagged slips, moving loads, a path and a
    // steering ratio; and the plain lateral run.
    use std::sync::Arc;
    use vdsim::steering::SteerLag;
    use vdsim::{Drive, Feedforward, Lanekeeping, Path, SpeedControl, TireModel};
    let lanekeeping = Lanekeeping::new(0.05, 10.0, Feedforward::Fiala).with_limits(Some(0.5), Some(1.0));
    let steer: Arc<dyn Law> = Arc::new(SteerLag::new(Arc::new(lanekeeping), 0.05));
    let torque: Arc<dyn Law> = Arc::new(SpeedControl { k_speed: 1.0, drive: Drive::Rear, brake_front: 0.5 });
    let every = Driver { steer, torque, ..Driver::steering(StepSteer { delta0: 0.0, deltaf: 0.0, steertime: 0.0 }) };
    let vehicle = Vehicle {
        steering_ratio: Some(15.0),
        sigma_alpha: Some(PerWheel([0.5; 4])),
        sigma_kappa: Some(PerWheel([0.3; 4])),
        ..Vehicle::handout_full()
    };
    let simulation = Simulation {
        longitudinal: true,
        relaxation: true,
        loads: LoadModel::Transfer,
        tmodel: TireModel::Fiala,
        path: Some(Arc::new(Path::circle(100.0).unwrap())),
        ..Simulation::default()
    };
    let plain = Driver::steering(StepSteer { delta0: 0.0, deltaf: 0.01, steertime: 0.1 });
    for sim in [
        Simulator::new(vehicle, simulation, every, Initial::default()).unwrap(),
        Simulator::new(Vehicle::handout(), Simulation::default(), plain, Initial::default()).unwrap(),
    ] {
        for column in sim.layout().columns() {
            let q = &column.quantity;
            let known = vdsim::known_quantity(&q.name);
            assert_eq!(
                known.as_ref().map(|k| &k.unit),
                Some(&q.unit),
                "column {} [{}]: known as {known:?}",
                q.name,
                q.unit
            );
        }
    }
    assert_eq!(vdsim::known_quantity("t").map(|q| q.unit), Some("s"));
    assert_eq!(vdsim::known_quantity("no_such_column"), None);
}
