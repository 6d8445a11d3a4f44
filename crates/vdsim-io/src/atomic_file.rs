//! Writing a file all at once: to a temporary name beside it, then renamed, so
//! a reader never sees a partial file and a failure leaves none behind.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// A file that cannot be written.
#[derive(Debug, thiserror::Error)]
#[error("cannot write {}: {source}", path.display())]
pub struct WriteError {
    /// The file.
    pub path: PathBuf,
    /// Why.
    #[source]
    pub source: std::io::Error,
}

/// The temporary files and folders this process is writing now: what
/// [`remove_pending`] removes when the process is told to stop.
static PENDING: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

/// The temporary name of `path` for this process: `<path>.tmp<PID>`.
pub fn temporary_name(path: &Path) -> PathBuf {
    let mut name = path.as_os_str().to_owned();
    name.push(format!(".tmp{}", std::process::id()));
    PathBuf::from(name)
}

/// Registers `tmp` (a file or folder being written) for [`remove_pending`]
/// until the returned guard is dropped.
pub fn pending(tmp: &Path) -> PendingGuard {
    PENDING.lock().unwrap_or_else(|e| e.into_inner()).push(tmp.to_path_buf());
    PendingGuard(tmp.to_path_buf())
}

/// Keeps a temporary path registered while it lives.
#[derive(Debug)]
pub struct PendingGuard(PathBuf);

impl Drop for PendingGuard {
    fn drop(&mut self) {
        let mut list = PENDING.lock().unwrap_or_else(|e| e.into_inner());
        if let Some(i) = list.iter().position(|p| *p == self.0) {
            list.swap_remove(i);
        }
    }
}

/// Removes every temporary file and folder this process is writing (for a
/// signal handler: the process is about to exit).
pub fn remove_pending() {
    let list = PENDING.lock().unwrap_or_else(|e| e.into_inner());
    for p in list.iter() {
        if p.is_dir() {
            let _ = std::fs::remove_dir_all(p);
        } else {
            let _ = std::fs::remove_file(p);
        }
    }
}

/// Whether process `pid` is alive (on Linux, where `/proc` tells; elsewhere
/// always true, so nothing is taken for stale).
fn alive(pid: u32) -> bool {
    if cfg!(target_os = "linux") && Path::new("/proc/self").exists() {
        Path::new("/proc").join(pid.to_string()).exists()
    } else {
        true
    }
}

/// Removes from `dir` the temporary files and folders (`NAME.tmp<PID>`, and
/// the figures' `.NAME.tmp<PID>` folders) that processes no longer alive
/// left behind, killed before they could clean up (SIGKILL). Returns how
/// many were removed.
pub fn remove_stale_temporaries(dir: &Path) -> usize {
    let Ok(entries) = std::fs::read_dir(dir) else { return 0 };
    let mut removed = 0;
    for entry in entries.flatten() {
        let name = entry.file_name().to_string_lossy().into_owned();
        let Some((_, pid)) = name.rsplit_once(".tmp") else { continue };
        let Ok(pid) = pid.parse::<u32>() else { continue };
        if pid == std::process::id() || alive(pid) {
            continue;
        }
        let path = entry.path();
        let gone = if path.is_dir() { std::fs::remove_dir_all(&path) } else { std::fs::remove_file(&path) };
        removed += usize::from(gone.is_ok());
    }
    removed
}

/// Moves the finished file `tmp` to `path`, removing the file there first.
///
/// Renaming over an existing file would be one step, but ext4 then forces
/// the new file's blocks to be allocated at once (its `auto_da_alloc`
/// safeguard): on this project's machine renaming a new 22 MB history over
/// the last run's took 38 ms, against 0.04 ms into a free name after an
/// unlink of a millisecond or so. In between no file is under the name; never
/// a partial one.
pub fn replace(tmp: &Path, path: &Path) -> std::io::Result<()> {
    match std::fs::remove_file(path) {
        Err(e) if e.kind() != std::io::ErrorKind::NotFound => return Err(e),
        _ => {}
    }
    std::fs::rename(tmp, path)
}

/// Writes `path` by calling `fill` on a buffered writer to `<path>.tmp<PID>`,
/// then renaming it into place. On any error the temporary file is removed;
/// while it is written, a signal handler can remove it ([`remove_pending`]).
///
/// The file is not forced to disk (no `fsync`), as compilers and data tools
/// do not force theirs: a process that fails or is killed still never leaves
/// a partial file under the final name, and only a crash of the whole
/// system within the kernel's write-back delay could; the files are results
/// a rerun reproduces. Forcing a standard run's 22 MB history to disk took
/// longer than the run itself.
pub fn write_atomic(path: &Path, fill: impl FnOnce(&mut dyn Write) -> std::io::Result<()>) -> Result<(), WriteError> {
    write_atomic_file(path, |w| fill(w))
}

/// [`write_atomic`] with the writer as it is, a `BufWriter<File>` (`Send`,
/// for writers that need to own or move it, such as Parquet's).
pub fn write_atomic_file(
    path: &Path,
    fill: impl FnOnce(&mut BufWriter<File>) -> std::io::Result<()>,
) -> Result<(), WriteError> {
    let tmp = temporary_name(path);
    let _registered = pending(&tmp);
    let result = (|| {
        let mut w = BufWriter::new(File::create(&tmp)?);
        fill(&mut w)?;
        drop(w.into_inner().map_err(|e| e.into_error())?);
        replace(&tmp, path)
    })();
    result.map_err(|source| {
        let _ = std::fs::remove_file(&tmp);
        WriteError { path: path.to_path_buf(), source }
    })
}
