//! The MATLAB parameter-script reader (`vdsim convert`): any bytes give
//! fields or an error naming a line, never a panic, and the TOML written
//! from the fields is TOML.
#![no_main]

use libfuzzer_sys::fuzz_target;
use vdsim_io::matlab_params::MatlabParams;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    match MatlabParams::parse(text, "fuzz.m") {
        Ok(params) => {
            let toml = params.to_toml("fuzz.m");
            assert!(toml.parse::<toml::Table>().is_ok(), "{toml}");
        }
        Err(e) => assert!(e.line >= 1 && e.line <= text.lines().count().max(1)),
    }
});
