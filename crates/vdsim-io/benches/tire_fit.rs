//! The Magic Formula fit against the one evaluation of the data it repeats:
//! `examples/tire-test.csv`'s programme (3,232 rows from the sample `.tir`,
//! `TestProgramme::standard`) fitted from a start read off the data
//! (`fit`), against the combined-slip forces of every row evaluated once
//! (`evaluate`, 3,232 `MagicFormula::forces` calls).
//!
//! `cargo bench -p vdsim-io --bench tire_fit`; the figure of merit is
//! fit/evaluate, the number of whole-data evaluations the fit costs, and
//! the forces per second both give (rows / time).

use divan::{Bencher, black_box};
use vdsim::tire::magic_formula_fit::{TestProgramme, TireTestData, estimate_start, fit_magic_formula};
use vdsim::tire::pacejka::MagicFormula;

fn sample() -> MagicFormula {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/tires/sedan-245-40R18.tir");
    vdsim_io::tir::read_tir(std::path::Path::new(path)).and_then(|t| t.magic_formula()).expect("the sample").0
}

fn data() -> (MagicFormula, TireTestData) {
    let mf = sample();
    let data = TestProgramme::standard(mf.fnomin).run(&mf);
    (mf, data)
}

fn main() {
    divan::main();
}

#[divan::bench(sample_count = 200)]
fn evaluate(bencher: Bencher) {
    let (mf, data) = data();
    bencher.counter(divan::counter::ItemsCount::new(data.fz.len())).bench_local(|| {
        let mut sum = 0.0;
        for i in 0..data.fz.len() {
            let (fx, fy) = mf.forces(data.alpha[i], data.kappa[i], data.fz[i]);
            sum += fx + fy;
        }
        black_box(sum)
    });
}

#[divan::bench(sample_count = 5)]
fn fit(bencher: Bencher) {
    let (_, data) = data();
    bencher.counter(divan::counter::ItemsCount::new(data.fz.len())).bench_local(|| {
        let start = estimate_start(&data, None).expect("a start");
        black_box(fit_magic_formula(&data, &start).expect("a fit"))
    });
}
