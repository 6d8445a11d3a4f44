//! The history reader of `vdsim plot` and `compare`: any bytes give a
//! history or an error, never a panic; a history that reads has statistics.
#![no_main]

use libfuzzer_sys::fuzz_target;
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    let Ok(history) = vdsim_io::parse_history(text, Path::new("history.csv")) else { return };
    let _ = history.stats();
    let _ = history.tail(50);
    if let Some(first) = history.columns().first() {
        let _ = history.column(&first.name.clone());
    }
});
