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

/// Opens `tmp` to write the new content of `path`, in place of an earlier
/// run's file there, which leaves the name `path` now (nothing is under it
/// until [`replace`] moves `tmp` there).
///
/// If `path` is a regular file with one name that no other process has
/// open, it is renamed to `tmp` and written over from its start: its pages
/// are in memory already, and writing over them took half as long as writing
/// new ones on this project's VM (22 MB: 5 ms against 9.5 ms), nor is the
/// old file's memory released first. The writer then cuts the file to what
/// it wrote ([`File::set_len`]). Otherwise (another name, another process
/// reading it, or not Linux) `path` is removed, so that a reader keeps the
/// old file whole, and `tmp` is created.
pub fn reuse_or_create(path: &Path, tmp: &Path) -> std::io::Result<File> {
    if let Some(file) = take_over(path, tmp) {
        return Ok(file);
    }
    match std::fs::remove_file(path) {
        Err(e) if e.kind() != std::io::ErrorKind::NotFound => return Err(e),
        _ => {}
    }
    File::create(tmp)
}

/// `path` renamed to `tmp` and opened for writing, if it is a regular file
/// with one name that no other process has open: Linux grants a write lease
/// only on a file no one else has open (or mapped). The lease is held while
/// the file is renamed, then let go, and taken once more to be sure that no
/// one opened the file meanwhile. Were it broken (someone opening the file),
/// the kernel's notice is SIGURG, which a process ignores unless it asks for
/// it, not the default SIGIO, which would end it.
#[cfg(target_os = "linux")]
fn take_over(path: &Path, tmp: &Path) -> Option<File> {
    use std::os::fd::AsRawFd;
    use std::os::unix::fs::MetadataExt;
    let meta = std::fs::symlink_metadata(path).ok()?;
    if !meta.file_type().is_file() || meta.nlink() != 1 {
        return None;
    }
    // fcntl's F_SETSIG (<fcntl.h>, 10 on every Linux architecture; the libc
    // crate does not name it for glibc).
    const F_SETSIG: libc::c_int = 10;
    let file = std::fs::OpenOptions::new().write(true).open(path).ok()?;
    let fd = file.as_raw_fd();
    // SAFETY: fcntl on a descriptor this function owns, with integer
    // arguments only.
    let lease = || unsafe { libc::fcntl(fd, libc::F_SETLEASE, libc::F_WRLCK) == 0 };
    // SAFETY: as above.
    let unlock = || unsafe { libc::fcntl(fd, libc::F_SETLEASE, libc::F_UNLCK) };
    // SAFETY: as above.
    if unsafe { libc::fcntl(fd, F_SETSIG, libc::SIGURG) } != 0 || !lease() {
        return None;
    }
    let renamed = std::fs::rename(path, tmp).is_ok();
    unlock();
    if !renamed {
        return None;
    }
    // One who opened the file while the lease was held (waiting for it) has
    // it open now: the file is then left to them, its temporary name
    // removed, and a new file made.
    if !lease() {
        drop(file);
        let _ = std::fs::remove_file(tmp);
        return None;
    }
    unlock();
    Some(file)
}

#[cfg(not(target_os = "linux"))]
fn take_over(_path: &Path, _tmp: &Path) -> Option<File> {
    None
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

#[cfg(test)]
mod tests {
    use super::*;
    use std::io::{Read, Seek};

    /// Writes `text` through [`reuse_or_create`] as a history writer does:
    /// over the file, cut to the end, renamed into place.
    fn rewrite(path: &Path, text: &str) {
        let tmp = temporary_name(path);
        let mut f = reuse_or_create(path, &tmp).unwrap();
        assert!(!path.exists(), "the name is free while the file is written");
        f.write_all(text.as_bytes()).unwrap();
        let end = f.stream_position().unwrap();
        f.set_len(end).unwrap();
        drop(f);
        replace(&tmp, path).unwrap();
    }

    #[cfg(target_os = "linux")]
    fn inode(path: &Path) -> u64 {
        std::os::unix::fs::MetadataExt::ino(&std::fs::metadata(path).unwrap())
    }

    #[test]
    fn an_earlier_file_no_one_else_has_is_written_over_and_cut() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("history.csv");
        rewrite(&path, "a long first run\n");
        #[cfg(target_os = "linux")]
        let first = inode(&path);
        rewrite(&path, "short\n");
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "short\n");
        // (Unless leases are switched off: then a new file, as elsewhere.)
        #[cfg(target_os = "linux")]
        if std::fs::read_to_string("/proc/sys/fs/leases-enable").is_ok_and(|v| v.trim() != "0") {
            assert_eq!(inode(&path), first, "the same file, written over");
        }
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1, "no temporary left");
    }

    #[test]
    fn a_file_open_elsewhere_or_with_another_name_keeps_its_content() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("history.csv");
        rewrite(&path, "old run\n");
        // A reader that has the old file open reads it whole.
        let mut reader = File::open(&path).unwrap();
        rewrite(&path, "new run, longer\n");
        let mut seen = String::new();
        reader.read_to_string(&mut seen).unwrap();
        assert_eq!(seen, "old run\n");
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "new run, longer\n");
        drop(reader);
        // A second name of the old file keeps the old content.
        let other = dir.path().join("kept.csv");
        std::fs::hard_link(&path, &other).unwrap();
        rewrite(&path, "third\n");
        assert_eq!(std::fs::read_to_string(&other).unwrap(), "new run, longer\n");
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "third\n");
    }

    #[cfg(unix)]
    #[test]
    fn a_symbolic_link_is_replaced_not_followed() {
        let dir = tempfile::tempdir().unwrap();
        let target = dir.path().join("elsewhere.csv");
        std::fs::write(&target, "not ours\n").unwrap();
        let path = dir.path().join("history.csv");
        std::os::unix::fs::symlink(&target, &path).unwrap();
        rewrite(&path, "ours\n");
        assert_eq!(std::fs::read_to_string(&target).unwrap(), "not ours\n");
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "ours\n");
        assert!(!std::fs::symlink_metadata(&path).unwrap().file_type().is_symlink());
    }
}
