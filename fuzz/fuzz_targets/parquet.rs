//! The Parquet history reader of `vdsim plot`: any bytes give a history or an
//! error, never a panic or a hang; a history that reads has statistics.
#![no_main]

use libfuzzer_sys::fuzz_target;
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    let Ok(history) = vdsim_io::parse_history_parquet(data.to_vec(), Path::new("history.parquet")) else { return };
    let _ = history.stats();
    let _ = history.tail(50);
});
