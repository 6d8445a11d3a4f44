//! The MATLAB MAT-file reader of logs and tables: any bytes give columns or
//! an error, never a panic, a hang or an allocation past the input limit.
#![no_main]

use libfuzzer_sys::fuzz_target;
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    let Ok(columns) = vdsim_io::table_mat::parse_mat_columns(data, Path::new("log.mat")) else { return };
    assert!(!columns.is_empty());
});
