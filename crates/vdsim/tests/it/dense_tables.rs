//! dopri5 with a dense table (a logged signal, a knot every millisecond):
//! the steps go over the knots where the error control wants longer steps,
//! and the result is that of the smooth signal the table samples.

use vdsim::{
    DataSteer, Driver, History, Initial, IntegratorKind, Simulation, Simulator, SineSteer, Table1D, TireModel,
    Tolerances, Vehicle,
};

const AMPLITUDE: f64 = 0.03; // rad
const FREQUENCY: f64 = 0.5; // Hz

fn run(driver: Driver) -> (History, vdsim::RunStats) {
    let simulation = Simulation {
        tmodel: TireModel::Fiala,
        integrator: IntegratorKind::Dopri5,
        tolerances: Tolerances { rtol: 1e-8, atol: 1e-11, ..Tolerances::default() },
        dt: 0.01,
        t_end: 5.0,
        ..Simulation::default()
    };
    let sim = Simulator::new(Vehicle::handout(), simulation, driver, Initial::default()).unwrap();
    let mut h = History::new();
    let stats = sim.run(&mut h).unwrap();
    (h, stats)
}

#[test]
fn a_dense_table_is_stepped_over_as_the_smooth_signal_it_samples() {
    let t: Vec<f64> = (0..=5000).map(|k| k as f64 / 1000.0).collect();
    let delta: Vec<f64> = t.iter().map(|&t| AMPLITUDE * (std::f64::consts::TAU * FREQUENCY * t).sin()).collect();
    let (table, table_stats) = run(Driver::steering(DataSteer { table: Table1D::new(t, delta).unwrap() }));
    let sine = SineSteer { delta0: 0.0, amplitude: AMPLITUDE, frequency: FREQUENCY, steertime: 0.0 };
    let (smooth, smooth_stats) = run(Driver::steering(sine));
    // Before: one step (at least) per knot, 5000 of them.
    assert!(table_stats.steps < 1000, "{} steps for 5000 knots", table_stats.steps);
    assert!(table_stats.steps < 3 * smooth_stats.steps, "{} against {}", table_stats.steps, smooth_stats.steps);
    // The table's linear interpolation errs by at most h^2/8 max|delta''| =
    // 3.7e-8 rad; the yaw rates agree to far better than the tolerances'
    // scale of the response (0.1 rad/s).
    let (a, b) = (table.column("r").unwrap(), smooth.column("r").unwrap());
    let worst = a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max);
    assert!(worst < 1e-6, "r differs by {worst} rad/s");
}

#[test]
fn a_sparse_table_and_a_step_are_landed_on_exactly() {
    // Three knots far apart: every one is a step's end (the kinks stay exact).
    let table = Table1D::new(vec![0.0, 1.2345, 2.5, 5.0], vec![0.0, 0.03, 0.03, 0.0]).unwrap();
    let simulation = Simulation {
        integrator: IntegratorKind::Dopri5,
        output: vdsim::OutputMode::Steps,
        t_end: 5.0,
        ..Simulation::default()
    };
    let sim = Simulator::new(Vehicle::handout(), simulation, Driver::steering(DataSteer { table }), Initial::default())
        .unwrap();
    let mut h = History::new();
    sim.run(&mut h).unwrap();
    let t = h.column("t").unwrap();
    for knot in [1.2345, 2.5] {
        assert!(t.contains(&knot), "no step ends at the knot {knot}");
    }
}
