//! The whole run's output against its step loop, in one run: the standard
//! case (bike, Fiala, Euler, dt = 1e-4, 10 s, 100,001 points, 27 columns)
//! simulated (`step_loop`), then its history written as CSV (`csv`) or
//! Parquet (`parquet`) into memory, and its summary statistics (`stats`).
//!
//! `run_to_csv` and `run_to_parquet` are the run as `vdsim run --plot none`
//! makes it: the history written to its file in a temporary folder while
//! the run goes (a writer thread reading the recorded rows in place), the
//! file renamed into place at the end.
//!
//! `step_loop_live` is the run into `LiveHistory` (the memory fast paths).
//!
//! `cargo bench -p vdsim-io --bench history_output`; the figures of merit
//! are run_to_csv/step_loop and run_to_parquet/step_loop (the whole run
//! with its file against the run alone), and csv/step_loop and
//! parquet/step_loop (the writing alone, into memory).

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

/// The same run into [`vdsim_io::LiveHistory`], the recorder with the memory
/// fast paths (huge pages, prefault, prefetch) that `vdsim run` and Python
/// use: step_loop_live/step_loop is their gain over the core's plain
/// `History`.
#[divan::bench(sample_count = 20)]
fn step_loop_live(bencher: Bencher) {
    let sim = simulator();
    bencher.bench_local(|| {
        let mut h = vdsim_io::LiveHistory::new();
        sim.run(&mut h).expect("finite run");
        black_box(h.into_history())
    });
}

/// The run with its history written to `format` while it goes, into `dir`.
fn run_to_files(sim: &Simulator, dir: &std::path::Path, format: vdsim_io::OutputFormat) -> History {
    let mut stream = vdsim_io::HistoryStream::keeping_whole(dir, format);
    sim.run(&mut stream).expect("finite run");
    stream.commit().expect("written")
}

#[divan::bench(sample_count = 20)]
fn run_to_csv(bencher: Bencher) {
    let (sim, dir) = (simulator(), tempfile::tempdir().expect("a temporary folder"));
    bencher.bench_local(|| black_box(run_to_files(&sim, dir.path(), vdsim_io::OutputFormat::Csv)));
}

#[divan::bench(sample_count = 20)]
fn run_to_parquet(bencher: Bencher) {
    let (sim, dir) = (simulator(), tempfile::tempdir().expect("a temporary folder"));
    bencher.bench_local(|| black_box(run_to_files(&sim, dir.path(), vdsim_io::OutputFormat::Parquet)));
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
