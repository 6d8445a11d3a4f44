//! Reading input files defensively: only regular files, at most
//! [`MAX_INPUT_BYTES`], and text that is not UTF-8 reported with its line and
//! byte. A FIFO, a device (`/dev/zero`) or a directory is refused before it is
//! opened, so nothing blocks or grows without bound.

use std::io::Read;
use std::path::{Path, PathBuf};
use thiserror::Error;

/// The largest input file (config, table, history, path) vdsim reads: 256 MiB.
pub const MAX_INPUT_BYTES: u64 = 256 << 20;

/// An input file that cannot be read.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum InputError {
    /// The file cannot be found, opened or read.
    #[error("cannot read {}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// Why.
        #[source]
        source: std::io::Error,
    },
    /// Not a regular file.
    #[error("{} is {kind}, not a regular file; vdsim reads only regular files", path.display())]
    NotRegular {
        /// The file.
        path: PathBuf,
        /// What it is (`a directory`, `a FIFO`, ...).
        kind: &'static str,
    },
    /// Larger than [`MAX_INPUT_BYTES`].
    #[error("{} is larger than {} MiB, the most an input file may be", path.display(), MAX_INPUT_BYTES >> 20)]
    TooLarge {
        /// The file.
        path: PathBuf,
    },
    /// Text that is not UTF-8.
    #[error("{} line {line}, byte {byte}: not valid UTF-8 text", path.display())]
    NotUtf8 {
        /// The file.
        path: PathBuf,
        /// 1-based line of the first invalid byte.
        line: usize,
        /// 1-based byte of it within its line.
        byte: usize,
    },
}

/// What `path` is, if it is not a regular file.
fn not_regular(file_type: std::fs::FileType) -> Option<&'static str> {
    if file_type.is_file() {
        return None;
    }
    if file_type.is_dir() {
        return Some("a directory");
    }
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        if file_type.is_fifo() {
            return Some("a FIFO");
        }
        if file_type.is_char_device() || file_type.is_block_device() {
            return Some("a device");
        }
        if file_type.is_socket() {
            return Some("a socket");
        }
    }
    Some("not a regular file")
}

/// The bytes of the regular file `path`, at most [`MAX_INPUT_BYTES`] of them.
pub fn read_bytes(path: &Path) -> Result<Vec<u8>, InputError> {
    let io = |source| InputError::Io { path: path.to_path_buf(), source };
    // Checked before opening: opening a FIFO blocks until a writer comes.
    let meta = std::fs::metadata(path).map_err(io)?;
    if let Some(kind) = not_regular(meta.file_type()) {
        return Err(InputError::NotRegular { path: path.to_path_buf(), kind });
    }
    if meta.len() > MAX_INPUT_BYTES {
        return Err(InputError::TooLarge { path: path.to_path_buf() });
    }
    let file = std::fs::File::open(path).map_err(io)?;
    let mut bytes = Vec::with_capacity(meta.len() as usize);
    // A file that grows while it is read stops at the limit all the same.
    file.take(MAX_INPUT_BYTES + 1).read_to_end(&mut bytes).map_err(io)?;
    if bytes.len() as u64 > MAX_INPUT_BYTES {
        return Err(InputError::TooLarge { path: path.to_path_buf() });
    }
    Ok(bytes)
}

/// `f()`, or None if it panics: for a third-party reader that panics on
/// malformed data (a malformed file is bad input, not a crash). Its panic
/// message is kept off the terminal.
pub(crate) fn without_reader_panics<T>(f: impl FnOnce() -> T) -> Option<T> {
    let hook = std::panic::take_hook();
    std::panic::set_hook(Box::new(|_| {}));
    let result = std::panic::catch_unwind(std::panic::AssertUnwindSafe(f));
    std::panic::set_hook(hook);
    result.ok()
}

/// The text of the regular file `path` ([`read_bytes`]), which must be UTF-8.
pub fn read_text(path: &Path) -> Result<String, InputError> {
    String::from_utf8(read_bytes(path)?).map_err(|e| {
        let bytes = e.as_bytes();
        let bad = e.utf8_error().valid_up_to();
        let line = bytes[..bad].iter().filter(|&&b| b == b'\n').count() + 1;
        let line_start = bytes[..bad].iter().rposition(|&b| b == b'\n').map_or(0, |i| i + 1);
        InputError::NotUtf8 { path: path.to_path_buf(), line, byte: bad - line_start + 1 }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn invalid_utf8_is_reported_with_its_line_and_byte() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("bad.csv");
        std::fs::write(&path, b"t,delta\n0,0\n1,\xff2\n").unwrap();
        let err = read_text(&path).unwrap_err().to_string();
        assert!(err.ends_with("bad.csv line 3, byte 3: not valid UTF-8 text"), "{err}");
    }

    #[test]
    fn directories_devices_and_fifos_are_refused_without_blocking() {
        let dir = tempfile::tempdir().unwrap();
        let err = read_bytes(dir.path()).unwrap_err().to_string();
        assert!(err.contains("is a directory, not a regular file"), "{err}");
        #[cfg(unix)]
        {
            let err = read_bytes(Path::new("/dev/zero")).unwrap_err().to_string();
            assert!(err.contains("is a device, not a regular file"), "{err}");
            let fifo = dir.path().join("fifo");
            let made = std::process::Command::new("mkfifo").arg(&fifo).status().map(|s| s.success());
            if made.is_ok_and(|ok| ok) {
                let err = read_bytes(&fifo).unwrap_err().to_string();
                assert!(err.contains("is a FIFO, not a regular file"), "{err}");
            }
        }
    }

    #[test]
    fn a_file_larger_than_the_limit_is_refused_before_it_is_read() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("big.csv");
        let file = std::fs::File::create(&path).unwrap();
        file.set_len(MAX_INPUT_BYTES + 1).unwrap(); // sparse: no disk used
        let err = read_bytes(&path).unwrap_err().to_string();
        assert!(err.contains("is larger than 256 MiB"), "{err}");
    }
}
