//! The `.tir` property-file reader: any bytes give a file or an error, never
//! a panic; a Magic Formula that builds gives forces (finite or not) for any
//! slips and loads without a panic.
#![no_main]

use libfuzzer_sys::fuzz_target;
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    let Ok(file) = vdsim_io::tir::parse_tir(text, Path::new("fuzz.tir")) else { return };
    let Ok((formula, _)) = file.magic_formula() else { return };
    for (alpha, kappa, fz) in [(0.0, 0.0, 4000.0), (0.1, 0.05, 2000.0), (-1.5, -1.0, 9000.0), (0.3, 0.0, 0.0)] {
        let _ = formula.forces(alpha, kappa, fz);
    }
});
