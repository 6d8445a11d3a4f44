//! The whole run's output against its step loop, in one run: the standard
//! case (bike, Fiala, Euler, dt = 1e-4, 10 s, 100,001 points, 27 columns)
//! simulated (`step_loop`), then its history written as CSV (`csv`) or
//! Parquet (`parquet`) into memory, and its summary statistics (`stats`).
//!
//! `cargo bench -p vdsim-io --bench history_output`; the figures of merit
//! are csv/step_loop and parquet/step_loop (the file system's share of a
//! real run comes on top).

use divan::{Bencher, black_box};
use vdsim::{Driver, History, Initial, Simulation, Simulator, StepSteer, TireModel, Vehicle};

fn simulator() -> Simulator {
    let simulation = Simulation { tmodel: TireModel::Fiala, dt: 1e-4, t_end: 10.0, ..Simulation::default() };
    let driver = Driver::steering(StepSteer { delta0: 0.0, deltaf: 4f64.to_radians(), steertime: 0.1 });
    Simulator::new(Vehicle::handout(), simulation, driver, Initial::default()).expect("valid parameters")
}

fn history() -> History {
    let mut h = History::new();
    simulator().run(&mut h).expect("finite run");
    h
}

fn main() {
    divan::main();
}

#[divan::bench(sample_count = 20)]
fn step_loop(bencher: Bencher) {
    let sim = simulator();
    bencher.bench_local(|| {
        let mut h = History::new();
        sim.run(&mut h).expect("finite run");
        black_box(h)
    });
}

#[divan::bench(sample_count = 20)]
fn csv(bencher: Bencher) {
    let h = history();
    bencher.bench_local(|| {
        let mut out = Vec::with_capacity(50 << 20);
        vdsim_io::write_history_to(black_box(&h), &mut out).expect("in memory");
        black_box(out)
    });
}

#[divan::bench(sample_count = 20)]
fn parquet(bencher: Bencher) {
    let h = history();
    bencher.bench_local(|| {
        let mut out = Vec::with_capacity(24 << 20);
        vdsim_io::write_history_parquet_to(black_box(&h), &mut out).expect("in memory");
        black_box(out)
    });
}

#[divan::bench(sample_count = 20)]
fn stats(bencher: Bencher) {
    let h = history();
    let t = h.column_at(0);
    // Column by column, as History::stats computes them once per run.
    bencher.bench_local(|| {
        let stats: Vec<vdsim::ColumnStats> =
            (1..h.columns().len()).map(|i| vdsim::ColumnStats::of(t, black_box(h.column_at(i)))).collect();
        black_box(stats)
    });
}
