//! Each integrator on the bicycle model with Fiala tires, a 3 s step steer,
//! full history: time per run (divan), and before that a table of steps,
//! evaluations and the error against a tight reference (RK4 at dt = 1e-5).
//!
//! `cargo bench -p vdsim --bench integrators`

use divan::{Bencher, black_box};
use vdsim::{
    Driver, History, Initial, IntegratorKind, OutputMode, RunStats, Simulation, Simulator, StepSteer, TireModel,
    Tolerances, Vehicle,
};

/// (label, method, dt, output, rtol)
const CASES: [(&str, IntegratorKind, f64, OutputMode, f64); 6] = [
    ("euler_dt1e-4", IntegratorKind::Euler, 1e-4, OutputMode::Grid, 0.0),
    ("euler_dt1e-3", IntegratorKind::Euler, 1e-3, OutputMode::Grid, 0.0),
    ("heun_dt1e-3", IntegratorKind::Heun, 1e-3, OutputMode::Grid, 0.0),
    ("rk4_dt1e-3", IntegratorKind::Rk4, 1e-3, OutputMode::Grid, 0.0),
    ("dopri5_rtol1e-8_grid1e-3", IntegratorKind::Dopri5, 1e-3, OutputMode::Grid, 1e-8),
    ("dopri5_rtol1e-8_steps", IntegratorKind::Dopri5, 1e-3, OutputMode::Steps, 1e-8),
];

fn simulator(method: IntegratorKind, dt: f64, output: OutputMode, rtol: f64) -> Simulator {
    let simulation = Simulation {
        tmodel: TireModel::Fiala,
        integrator: method,
        dt,
        t_end: 3.0,
        output,
        tolerances: Tolerances { rtol: if rtol > 0.0 { rtol } else { 1e-6 }, atol: 1e-12, ..Tolerances::default() },
        ..Simulation::default()
    };
    // A 4 deg step: the front tires work near their peak.
    let driver = Driver::steering(StepSteer { delta0: 0.0, deltaf: 0.0698, steertime: 0.1 });
    Simulator::new(Vehicle::handout(), simulation, driver, Initial::default()).expect("valid parameters")
}

fn run(sim: &Simulator) -> (History, RunStats) {
    let mut h = History::new();
    let stats = sim.run(&mut h).expect("finite run");
    (h, stats)
}

/// Largest relative error of Uy and r over the points of `h` on the 1 ms grid.
fn error(h: &History, reference: &History) -> f64 {
    let (t, rt) = (h.column("t").unwrap(), reference.column("t").unwrap());
    let mut worst: f64 = 0.0;
    for name in ["Uy", "r"] {
        let (v, rv) = (h.column(name).unwrap(), reference.column(name).unwrap());
        let scale = rv.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        for (k, &tk) in t.iter().enumerate() {
            let j = (tk / 1e-5).round() as usize;
            if (rt[j] - tk).abs() < 1e-9 && ((tk * 1e3).round() - tk * 1e3).abs() < 1e-6 {
                worst = worst.max((v[k] - rv[j]).abs() / scale);
            }
        }
    }
    worst
}

fn main() {
    let (reference, _) = run(&simulator(IntegratorKind::Rk4, 1e-5, OutputMode::Grid, 0.0));
    println!(
        "{:<26} {:>9} {:>9} {:>12} {:>9} {:>12}",
        "case", "steps", "rejected", "evaluations", "rows", "max rel err"
    );
    for (label, method, dt, output, rtol) in CASES {
        let (h, s) = run(&simulator(method, dt, output, rtol));
        println!(
            "{label:<26} {:>9} {:>9} {:>12} {:>9} {:>12.3e}",
            s.steps,
            s.rejected,
            s.evaluations,
            h.len(),
            error(&h, &reference)
        );
    }
    divan::main();
}

#[divan::bench(args = CASES.map(|c| c.0), sample_count = 20)]
fn method(bencher: Bencher, label: &str) {
    let (_, m, dt, out, rtol) = CASES.iter().copied().find(|c| c.0 == label).unwrap();
    let sim = simulator(m, dt, out, rtol);
    bencher.bench_local(|| black_box(run(black_box(&sim))));
}
