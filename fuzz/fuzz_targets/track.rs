//! The track reader and the racing line: any bytes give a track or an
//! error, never a panic; a small track that reads gives a shortest line or
//! an error (too narrow, a solver's complaint), never a panic.
#![no_main]

use libfuzzer_sys::fuzz_target;
use std::path::Path;
use vdsim::Table1D;
use vdsim_analysis::lap::{Grip, LapCar};
use vdsim_analysis::raceline::{Method, RacelineSettings, optimise};

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    let Ok(track) = vdsim_io::track_csv::parse_track(text, Path::new("fuzz.csv"), true) else { return };
    if track.length() > 2000.0 {
        return;
    }
    let car = LapCar {
        mass: 1000.0,
        grip: Grip::Friction { mu: 1.0, g: 9.81, downforce: 0.0 },
        exponent: 2.0,
        drag: 0.0,
        resistance: 0.0,
        drive: Table1D::constant(5.0),
        power: None,
        brake: 10.0,
        v_max: 50.0,
    };
    let _ = optimise(&track, &car, Method::Shortest, &RacelineSettings::for_width(0.5));
});
