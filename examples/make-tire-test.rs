//! Makes `examples/tire-test.csv`: the sweeps a tyre test rig runs
//! (`vdsim::tire::magic_formula_fit::TestProgramme::standard`: pure lateral,
//! pure longitudinal and combined sweeps at 0.5, 0.8, 1.1 and 1.4 times
//! FNOMIN) on the Magic Formula of `examples/tires/sedan-245-40R18.tir`,
//! with Gaussian noise of 0.5% of each sweep's peak force from a fixed
//! seed, in the ISO convention with slip angles in degrees (as test data
//! come). `vdsim tire fit examples/tire-test.csv --angles deg --columns Fz=FZ,alpha=SA,kappa=SL,Fx=FX,Fy=FY --out fitted.tir`
//! fits it back.
//!
//! Run from the repository's root:
//! `cargo run --release -p vdsim-io --example make-tire-test`.

use std::fmt::Write;
use std::path::Path;
use vdsim::tire::magic_formula_fit::TestProgramme;

fn main() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let tir = root.join("examples/tires/sedan-245-40R18.tir");
    let (mf, _) = vdsim_io::tir::read_tir(&tir).and_then(|t| t.magic_formula()).expect("the sample tire");
    let data = TestProgramme::standard(mf.fnomin).run(&mf);
    let (fx, fy) = (data.fx.as_ref().expect("Fx"), data.fy.as_ref().expect("Fy"));
    let mut text = String::from("FZ,SA,SL,FX,FY\n");
    for i in 0..data.fz.len() {
        // Slip angles in degrees to 1e-6, forces to 0.01 N: as a rig logs.
        writeln!(
            text,
            "{},{:.6},{:.6},{:.2},{:.2}",
            data.fz[i],
            data.alpha[i].to_degrees(),
            data.kappa[i],
            fx[i],
            fy[i]
        )
        .expect("a String");
    }
    let out = root.join("examples/tire-test.csv");
    std::fs::write(&out, text).expect("examples/ is writable");
    println!("wrote {} ({} rows)", out.display(), data.fz.len());
}
