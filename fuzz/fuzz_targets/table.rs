//! The CSV table reader (steer data, speed logs): any bytes give columns or
//! an error, never a panic; columns that read become tables or an error.
#![no_main]

use libfuzzer_sys::fuzz_target;
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    let Ok(columns) = vdsim_io::parse_columns(text, Path::new("fuzz.csv"), &["t", "delta"]) else { return };
    if let [t, y] = &columns[..] {
        if let Ok(table) = vdsim::Table1D::new(t.clone(), y.clone()) {
            let (lo, hi) = table.value_range();
            let _ = (table.at(0.5), table.slope(0.5), lo, hi);
        }
    }
});
