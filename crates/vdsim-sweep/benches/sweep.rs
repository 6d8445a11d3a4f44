//! Sweep throughput: 16 runs (speed 10 to 40 m/s) of the handout's Simulation
//! #1 with Fiala tires, on one thread and on all cores.
//!
//! `cargo bench -p vdsim-sweep --bench sweep`; the ratio one/all is the
//! speed-up.

use divan::Bencher;
use vdsim_io::Override;
use vdsim_sweep::{SweepOptions, combinations, sweep};

fn cases() -> Vec<Vec<Override>> {
    combinations(&[Override::parse_list("simulation.speed=10:2:40").unwrap()])
}

fn main() {
    divan::main();
}

#[divan::bench(args = [1, 0], sample_count = 10)]
fn sixteen_runs(bencher: Bencher, threads: usize) {
    let fixed = vec![Override::parse("simulation.tmodel=fiala").unwrap()];
    let cases = cases();
    let options = SweepOptions { threads: (threads > 0).then_some(threads), ..SweepOptions::default() };
    bencher.bench_local(|| sweep(None, &fixed, &cases, options, &|| {}).unwrap());
}
