//! [`CsvHelper`]: CSV rows formatted on two threads and written in order.
//!
//! Shortest round-trip digits for millions of numbers are the slowest part
//! of writing `history.csv` (about 45 ns a number on this project's
//! machine). The history writer splits each chunk of rows into pieces and
//! formats them, and a helper thread takes pieces too; the pieces are
//! written in their order. The helper runs at Linux's lowest priority
//! (`SCHED_IDLE`: only on a core nothing else wants), so while the run
//! computes it does not take the step loop's core; once the run ends and
//! the main thread waits for the files, it formats on the freed core.

use crate::history_csv::{format_row_major, format_rows};
use crate::live_history::SharedRows;
use std::io::Write;
use std::ops::Range;
use std::sync::{Arc, Condvar, Mutex, MutexGuard};
use std::thread::JoinHandle;

/// Rows per piece: small enough that the writer rarely waits long for the
/// helper's piece, large enough that handing it over costs nothing.
const PIECE_ROWS: usize = 2048;

/// Rows that can be formatted as CSV lines, in any order of pieces.
pub(crate) trait RowSource: Send + Sync {
    /// Number of rows.
    fn rows(&self) -> usize;
    /// Appends the CSV lines of rows `rows` to `out`.
    fn format(&self, rows: Range<usize>, out: &mut Vec<u8>);
}

impl RowSource for SharedRows {
    fn rows(&self) -> usize {
        self.len()
    }

    fn format(&self, rows: Range<usize>, out: &mut Vec<u8>) {
        format_rows(&self.columns(), rows, out);
    }
}

/// A row-major block of rows: `width` values per row.
pub(crate) struct RowMajor {
    pub(crate) values: Vec<f64>,
    pub(crate) width: usize,
}

impl RowSource for RowMajor {
    fn rows(&self) -> usize {
        self.values.len().checked_div(self.width).unwrap_or(0)
    }

    fn format(&self, rows: Range<usize>, out: &mut Vec<u8>) {
        format_row_major(&self.values, self.width, rows, out);
    }
}

/// The job both threads work on: the pieces of one source.
#[derive(Default)]
struct Job {
    /// Counts jobs, so that a piece finished after its job was given up
    /// is dropped.
    id: u64,
    source: Option<Arc<dyn RowSource>>,
    pieces: Vec<Range<usize>>,
    /// The next piece nobody has taken.
    next: usize,
    /// Formatted pieces not written yet.
    done: Vec<Option<Vec<u8>>>,
    /// Emptied buffers, for reuse.
    free: Vec<Vec<u8>>,
    closed: bool,
}

/// A piece taken to format: its number, its rows, their source and a
/// buffer to format into.
struct Piece {
    i: usize,
    rows: Range<usize>,
    source: Arc<dyn RowSource>,
    buffer: Vec<u8>,
}

impl Piece {
    /// Formats the piece; returns its number and buffer, the source let go
    /// (so that the writer may take a block back once all pieces are in).
    fn format(self) -> (usize, Vec<u8>) {
        let Piece { i, rows, source, mut buffer } = self;
        source.format(rows, &mut buffer);
        (i, buffer)
    }
}

impl Job {
    /// Takes the next piece nobody has taken.
    fn take(&mut self) -> Option<Piece> {
        let source = self.source.clone()?;
        let i = self.next;
        let rows = self.pieces.get(i)?.clone();
        self.next += 1;
        Some(Piece { i, rows, source, buffer: self.free.pop().unwrap_or_default() })
    }
}

struct State {
    job: Mutex<Job>,
    /// Signalled when a job comes, a piece is done or the helper should end.
    wake: Condvar,
}

impl State {
    fn lock(&self) -> MutexGuard<'_, Job> {
        self.job.lock().unwrap_or_else(|e| e.into_inner())
    }
}

/// The helper thread and what it shares with the writer (see the module
/// docs).
pub(crate) struct CsvHelper {
    state: Arc<State>,
    thread: Option<JoinHandle<()>>,
}

impl CsvHelper {
    /// Starts the helper thread.
    pub(crate) fn new() -> Self {
        let state = Arc::new(State { job: Mutex::new(Job::default()), wake: Condvar::new() });
        let shared = state.clone();
        let thread = std::thread::Builder::new().name("vdsim-csv-helper".into()).spawn(move || {
            lowest_priority();
            help(&shared);
        });
        CsvHelper { state, thread: thread.ok() }
    }

    /// Writes every row of `source` to `w` as CSV lines, in order: this
    /// thread formats pieces from the first on, the helper takes pieces as
    /// it gets a core, and each piece is written as soon as those before it
    /// are.
    pub(crate) fn write(&self, source: Arc<dyn RowSource>, w: &mut dyn Write) -> std::io::Result<()> {
        let n = source.rows();
        let pieces: Vec<Range<usize>> =
            (0..n.div_ceil(PIECE_ROWS)).map(|p| p * PIECE_ROWS..((p + 1) * PIECE_ROWS).min(n)).collect();
        let count = pieces.len();
        let mut job = self.state.lock();
        job.id += 1;
        job.done = vec![None; count];
        job.pieces = pieces;
        job.next = 0;
        job.source = Some(source);
        self.state.wake.notify_all();
        let mut written = 0;
        let result = loop {
            if let Some(mut buffer) = job.done.get_mut(written).and_then(Option::take) {
                drop(job);
                let wrote = w.write_all(&buffer);
                buffer.clear();
                job = self.state.lock();
                job.free.push(buffer);
                if let Err(e) = wrote {
                    break Err(e);
                }
                written += 1;
                continue;
            }
            if written == count {
                break Ok(());
            }
            if let Some(piece) = job.take() {
                drop(job);
                let (i, buffer) = piece.format();
                job = self.state.lock();
                job.done[i] = Some(buffer);
                continue;
            }
            // Every piece is taken and the next to write is the helper's.
            job = self.state.wake.wait(job).unwrap_or_else(|e| e.into_inner());
        };
        job.source = None;
        job.pieces.clear();
        job.done.clear();
        result
    }
}

/// The helper's loop: takes pieces of the current job, formats them, hands
/// them back; ends when closed.
fn help(state: &State) {
    let mut job = state.lock();
    loop {
        if job.closed {
            return;
        }
        match job.take() {
            Some(piece) => {
                let id = job.id;
                drop(job);
                let (i, buffer) = piece.format();
                job = state.lock();
                if job.id == id && i < job.done.len() {
                    job.done[i] = Some(buffer);
                    state.wake.notify_all();
                }
            }
            None => job = state.wake.wait(job).unwrap_or_else(|e| e.into_inner()),
        }
    }
}

/// Puts the calling thread at the lowest scheduling priority, where the
/// system allows it (Linux `SCHED_IDLE`; elsewhere nothing changes).
fn lowest_priority() {
    #[cfg(target_os = "linux")]
    {
        let param = libc::sched_param { sched_priority: 0 };
        // SAFETY: `param` is a valid sched_param; pid 0 is this thread.
        let _ = unsafe { libc::sched_setscheduler(0, libc::SCHED_IDLE, &param) };
    }
}

impl Drop for CsvHelper {
    fn drop(&mut self) {
        self.state.lock().closed = true;
        self.state.wake.notify_all();
        if let Some(thread) = self.thread.take() {
            let _ = thread.join();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pieces_come_out_in_order_whoever_formats_them() {
        let width = 3;
        let n = 5 * PIECE_ROWS + 123;
        let values: Vec<f64> = (0..n * width).map(|i| i as f64 * 0.1 - 7.0).collect();
        let mut expected = Vec::new();
        format_row_major(&values, width, 0..n, &mut expected);
        let helper = CsvHelper::new();
        let source: Arc<dyn RowSource> = Arc::new(RowMajor { values, width });
        for _ in 0..20 {
            let mut out = Vec::new();
            helper.write(source.clone(), &mut out).unwrap();
            assert_eq!(out, expected);
        }
        let mut empty = Vec::new();
        helper.write(Arc::new(RowMajor { values: Vec::new(), width }), &mut empty).unwrap();
        assert!(empty.is_empty());
    }

    #[test]
    fn a_write_error_ends_the_job_and_the_next_one_is_whole() {
        struct Failing;
        impl Write for Failing {
            fn write(&mut self, _: &[u8]) -> std::io::Result<usize> {
                Err(std::io::Error::other("disk full"))
            }
            fn flush(&mut self) -> std::io::Result<()> {
                Ok(())
            }
        }
        let helper = CsvHelper::new();
        let rows = |n: usize| -> Arc<dyn RowSource> {
            Arc::new(RowMajor { values: (0..n).map(|i| i as f64).collect(), width: 1 })
        };
        assert!(helper.write(rows(4 * PIECE_ROWS), &mut Failing).is_err());
        let mut out = Vec::new();
        helper.write(rows(3 * PIECE_ROWS), &mut out).unwrap();
        assert_eq!(String::from_utf8(out).unwrap().lines().count(), 3 * PIECE_ROWS);
    }
}
