//! SIGINT and SIGTERM: the temporary files being written are removed (and
//! an output folder this run created, if nothing is in it yet), then the
//! process exits with 128 + the signal's number (130, 143), as shells expect.

use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// Output folders this run created.
static CREATED: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

/// Records that this run created the folder `dir`.
pub fn created_folder(dir: &Path) {
    CREATED.lock().unwrap_or_else(|e| e.into_inner()).push(dir.to_path_buf());
}

/// What a signal leaves: no temporary files, and no empty folder this run made.
fn clean_up() {
    vdsim_io::atomic_file::remove_pending();
    for dir in CREATED.lock().unwrap_or_else(|e| e.into_inner()).iter().rev() {
        let _ = std::fs::remove_dir(dir); // only if empty
    }
}

/// Starts the thread that waits for SIGINT and SIGTERM. Without it (or if it
/// cannot start) the signals keep their default action.
pub fn install() {
    #[cfg(unix)]
    {
        use signal_hook::consts::{SIGINT, SIGTERM};
        let Ok(mut signals) = signal_hook::iterator::Signals::new([SIGINT, SIGTERM]) else { return };
        let _ = std::thread::Builder::new().name("signals".into()).spawn(move || {
            if let Some(signal) = signals.forever().next() {
                clean_up();
                std::process::exit(128 + signal);
            }
        });
    }
}
