//! SIGINT and SIGTERM: the temporary files being written are removed (and
//! an output folder this run created, if nothing is in it yet), then the
//! process exits with 128 + the signal's number (130, 143), as shells expect.

use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// Set once a signal came: the process is exiting with 128 + its number.
static SIGNALLED: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);

/// Whether a signal came. A failure after it (a temporary file the clean-up
/// removed under a writer) is the signal's doing, not the run's: the
/// process then waits for the signal thread's exit, so its code is 130 or
/// 143, never 1.
pub fn signalled() -> bool {
    SIGNALLED.load(std::sync::atomic::Ordering::SeqCst)
}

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
                SIGNALLED.store(true, std::sync::atomic::Ordering::SeqCst);
                clean_up();
                std::process::exit(128 + signal);
            }
        });
    }
}
