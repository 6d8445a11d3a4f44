//! [`LiveHistory`]: a run's history whose recorded rows another thread
//! reads while the run records later ones ([`SharedRows`]: the writer that
//! puts a run's rows into its files as the run goes), with the memory fast
//! paths of a long run. The core's [`History`] is plain safe code; this is
//! the recorder the CLI's runs use, and it hands its finished block to a
//! [`History`] without a copy ([`History::from_shared`]).
//!
//! The fast paths, each measured on this project's 2-core VM:
//! - a fresh block not zeroed ([`Values::uninit`]): a value is read only once
//!   its row is recorded;
//! - the block in transparent huge pages ([`advise_huge_pages`]) and touched
//!   once per page before the run, by two threads for a large block
//!   ([`prepare`]): the standard run's whole process 44.3 ms against 47.0 ms;
//! - each column's cache line fetched 64 rows ahead of the row written
//!   ([`Values::prefetch_ahead`]): about 4% of the step loop.

use std::cell::UnsafeCell;
use std::mem::MaybeUninit;
use std::ops::Range;
use std::sync::Arc;

use vdsim::{ColumnStats, Gathered, History, Quantity, Sink};

/// A block of `f64`s that one [`LiveHistory`] writes and any number of
/// [`SharedRows`] read.
///
/// The invariant that makes sharing sound: a value is written only by the
/// one history that owns the block, only at a row it has not recorded yet
/// (the row at its length), and rows are handed out as [`SharedRows`] only
/// once recorded. So no value is ever written while a [`SharedRows`] can
/// read it, and readers only read. A fresh block is not zeroed: a value is
/// read only once its row is recorded.
struct Values {
    cells: Box<[UnsafeCell<MaybeUninit<f64>>]>,
}

impl Default for Values {
    fn default() -> Self {
        Values::from_vec(Vec::new())
    }
}

impl std::fmt::Debug for Values {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Values({} f64)", self.len())
    }
}

// SAFETY: see the invariant above: the cells a reader on another thread
// reads are never written again, and the owner's writes go to other cells.
unsafe impl Sync for Values {}

impl Values {
    /// Room for `n` values, not written yet (no pass over the memory to
    /// zero it: a run in a process that ran before would otherwise clear
    /// its whole history block first).
    fn uninit(n: usize) -> Self {
        let raw = Box::into_raw(Box::<[f64]>::new_uninit_slice(n)) as *mut [UnsafeCell<MaybeUninit<f64>>];
        // SAFETY: UnsafeCell<T> has the layout of T (repr(transparent)), and
        // the box is the allocation `into_raw` gave up.
        Values { cells: unsafe { Box::from_raw(raw) } }
    }

    /// The values of `v`, moved.
    fn from_vec(v: Vec<f64>) -> Self {
        let raw = Box::into_raw(v.into_boxed_slice()) as *mut [UnsafeCell<MaybeUninit<f64>>];
        // SAFETY: UnsafeCell<MaybeUninit<f64>> has the layout of f64, and the
        // box is the allocation `into_raw` gave up.
        Values { cells: unsafe { Box::from_raw(raw) } }
    }

    /// Number of values.
    fn len(&self) -> usize {
        self.cells.len()
    }

    /// The first value's address, for writes.
    fn ptr(&self) -> *mut f64 {
        UnsafeCell::raw_get(self.cells.as_ptr()).cast()
    }

    /// Values `start..start + n`.
    ///
    /// # Safety
    /// Every value of the range must be written, and none may be written
    /// while the slice lives (the invariant above: the range is of recorded
    /// rows).
    unsafe fn slice(&self, start: usize, n: usize) -> &[f64] {
        assert!(start + n <= self.len(), "values {start}..{} of {}", start + n, self.len());
        // SAFETY: in bounds (checked); not written meanwhile (the caller).
        unsafe { std::slice::from_raw_parts(self.ptr().add(start), n) }
    }

    /// Writes `row[c]` at `c * stride + k` for every c: one row of a block
    /// of columns `stride` values apart.
    ///
    /// # Safety
    /// No [`SharedRows`] may cover these cells (the invariant above), and
    /// only the owning history writes.
    #[inline(always)]
    unsafe fn write_row(&self, k: usize, stride: usize, row: &[f64]) {
        assert!(row.is_empty() || (row.len() - 1) * stride + k < self.len(), "a row past the block");
        // The address once: a store through it could, for all the compiler
        // knows, change the pointer it was read from.
        let base = self.ptr();
        for (c, &v) in row.iter().enumerate() {
            // SAFETY: in bounds (checked above); no reader of these cells
            // (the caller).
            unsafe { base.add(c * stride + k).write(v) };
        }
        self.prefetch_ahead(base, k, stride, row.len());
    }

    /// Writes the values of `row` ([`Gathered::write`]'s row) at
    /// `c * stride + k` for every column c, each taken straight from where
    /// the row names it.
    ///
    /// # Safety
    /// As [`Values::write_row`].
    #[inline(always)]
    unsafe fn write_gathered(&self, k: usize, stride: usize, row: &Gathered<'_>) {
        let width = row.width();
        assert!((width - 1) * stride + k < self.len(), "a row past the block");
        let base = self.ptr();
        // SAFETY (all three): in bounds (checked above); no reader of these
        // cells (the caller).
        unsafe { base.add(k).write(row.t()) };
        let mut at = base.wrapping_add(stride + k);
        for v in row.columns() {
            unsafe { at.write(v) };
            at = at.wrapping_add(stride);
        }
        if let Some(h) = row.h() {
            unsafe { at.write(h) };
        }
        self.prefetch_ahead(base, k, stride, width);
    }

    /// Once per cache line of each column (eight rows), the line
    /// PREFETCH_AHEAD rows on is fetched: a row's stores go to as many
    /// streams as there are columns, more than the hardware prefetcher
    /// follows, and a store that misses the cache holds up every store
    /// after it. (About 4% of the step loop bench.)
    #[inline(always)]
    fn prefetch_ahead(&self, base: *mut f64, k: usize, stride: usize, width: usize) {
        #[cfg(target_arch = "x86_64")]
        if k % 8 == 0 {
            for c in 0..width {
                let p = base.wrapping_add(c * stride + k + PREFETCH_AHEAD) as *const i8;
                // SAFETY: a prefetch never faults, whatever the address.
                unsafe { std::arch::x86_64::_mm_prefetch::<{ std::arch::x86_64::_MM_HINT_T0 }>(p) };
            }
        }
        #[cfg(not(target_arch = "x86_64"))]
        let _ = (base, k, stride, width);
    }
}

/// How many rows ahead of the one it writes [`Values::write_row`] fetches
/// each column's cache line.
const PREFETCH_AHEAD: usize = 64;

/// Rows `rows()` of a history's columns, readable on any thread while the
/// history goes on recording later rows: what [`LiveHistory::shared_rows`]
/// hands out. The rows stay readable (and their memory alive) as long as
/// the `SharedRows` lives, whatever the history does meanwhile (it may grow
/// into a new block or be dropped).
#[derive(Clone)]
pub struct SharedRows {
    values: Arc<Values>,
    capacity: usize,
    width: usize,
    rows: Range<usize>,
}

impl SharedRows {
    /// Rows `rows` of a block of `width` columns of `capacity` rows each;
    /// every row in `rows` recorded.
    fn new(values: Arc<Values>, capacity: usize, width: usize, rows: Range<usize>) -> Self {
        assert!(rows.end <= capacity && width * capacity <= values.len());
        SharedRows { values, capacity, width, rows }
    }

    /// The rows, as row numbers of the history.
    pub fn rows(&self) -> Range<usize> {
        self.rows.clone()
    }

    /// Number of rows.
    pub fn len(&self) -> usize {
        self.rows.len()
    }

    /// True if there are no rows.
    pub fn is_empty(&self) -> bool {
        self.rows.is_empty()
    }

    /// Number of columns (`t` first, as in the history).
    pub fn width(&self) -> usize {
        self.width
    }

    /// Column `c`'s values at these rows.
    pub fn column(&self, c: usize) -> &[f64] {
        assert!(c < self.width, "column {c} of {}", self.width);
        // SAFETY: the rows were recorded before this was made, and a history
        // never writes a recorded row again (the invariant of `Values`).
        unsafe { self.values.slice(c * self.capacity + self.rows.start, self.rows.len()) }
    }

    /// Every column's values at these rows.
    pub fn columns(&self) -> Vec<&[f64]> {
        (0..self.width).map(|c| self.column(c)).collect()
    }

    /// Takes in `next` if it continues these rows in the same block
    /// (returns whether it did): consecutive hand-outs of one history join
    /// into one run of rows.
    pub fn join(&mut self, next: &SharedRows) -> bool {
        let same = Arc::ptr_eq(&self.values, &next.values) && next.rows.start == self.rows.end;
        if same {
            self.rows.end = next.rows.end;
        }
        same
    }
}

impl std::fmt::Debug for SharedRows {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SharedRows").field("rows", &self.rows).field("width", &self.width).finish()
    }
}

/// A finished block: every value written (the recorded rows, and zeros
/// after them), and never written again. What [`History::from_shared`]
/// reads.
struct Frozen(Arc<Values>);

impl AsRef<[f64]> for Frozen {
    fn as_ref(&self) -> &[f64] {
        // SAFETY: a frozen block's values are all written (`LiveHistory::
        // freeze` zeroes the unrecorded ones) and its history writes no more
        // into it (it records into a new block from then on).
        unsafe { self.0.slice(0, self.0.len()) }
    }
}

/// A run's history, by column as [`History`] keeps it, whose recorded rows
/// can be read on another thread while the run records more
/// ([`LiveHistory::shared_rows`]), with the fast paths of the module docs.
/// Once the run has finished ([`Sink::finish`]) it is a [`History`]
/// ([`LiveHistory::history`]) over the same block.
#[derive(Debug, Default)]
pub struct LiveHistory {
    columns: Vec<Quantity>,
    /// Column c at `[c * capacity, (c + 1) * capacity)`; written only by this
    /// history, at the row `len` (see [`Values`]).
    values: Arc<Values>,
    capacity: usize,
    len: usize,
    /// The statistics over every computed point of a run that recorded
    /// fewer, until the history is finished.
    every_point: Option<Vec<ColumnStats>>,
    /// The history, once finished.
    finished: Option<History>,
    /// Every row of the finished block, which [`LiveHistory::shared_rows`]
    /// still lends (a writer takes the last rows after the run's end).
    finished_rows: Option<SharedRows>,
}

impl LiveHistory {
    /// An empty history; columns are set by [`Sink::begin`].
    pub fn new() -> Self {
        Self::default()
    }

    /// Number of rows recorded.
    pub fn len(&self) -> usize {
        self.finished.as_ref().map_or(self.len, History::len)
    }

    /// True if no row has been recorded.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Rows `rows` (clipped to the recorded ones) of every column, to be
    /// read on another thread while this history records more.
    pub fn shared_rows(&self, rows: Range<usize>) -> SharedRows {
        if let Some(all) = &self.finished_rows {
            let end = rows.end.min(all.rows.end);
            return SharedRows::new(all.values.clone(), all.capacity, all.width, rows.start.min(end)..end);
        }
        let end = rows.end.min(self.len);
        SharedRows::new(self.values.clone(), self.capacity, self.columns.len(), rows.start.min(end)..end)
    }

    /// The whole history, once the run has finished.
    pub fn history(&self) -> Option<&History> {
        self.finished.as_ref()
    }

    /// The whole history (empty if the run never finished).
    pub fn into_history(self) -> History {
        self.finished.unwrap_or_default()
    }

    /// Doubles the room per column, keeping what was recorded (readers of
    /// the old block keep it; this history writes the new one).
    #[cold]
    fn grow(&mut self) {
        let new_capacity = (2 * self.capacity).max(16);
        let mut flat = vec![0.0; self.columns.len() * new_capacity];
        for c in 0..self.columns.len() {
            let at = c * self.capacity;
            // SAFETY: rows below `len` are recorded.
            let column = unsafe { self.values.slice(at, self.len) };
            flat[c * new_capacity..c * new_capacity + self.len].copy_from_slice(column);
        }
        self.values = Arc::new(Values::from_vec(flat));
        self.capacity = new_capacity;
    }

    /// Makes the block a [`History`]: its unrecorded rows set to zero (no
    /// reader covers them), then shared, never to be written again (its
    /// rows are still lent); a point recorded after it starts a new block.
    fn freeze(&mut self) {
        let base = self.values.ptr();
        for c in 0..self.columns.len() {
            for i in c * self.capacity + self.len..(c + 1) * self.capacity {
                // SAFETY: in bounds; an unrecorded row, which no SharedRows
                // covers and only this history writes.
                unsafe { base.add(i).write(0.0) };
            }
        }
        self.finished_rows = Some(self.shared_rows(0..self.len));
        let block: vdsim::SharedBlock = Arc::new(Frozen(std::mem::take(&mut self.values)));
        let mut history = History::from_shared(self.columns.clone(), block, self.capacity, self.len)
            .expect("a block of every column's capacity");
        if let Some(stats) = self.every_point.take() {
            history.every_point_stats(&stats);
        }
        self.finished = Some(history);
        (self.capacity, self.len) = (0, 0);
    }
}

impl Sink for LiveHistory {
    fn begin(&mut self, columns: &[Quantity], points: usize) {
        self.columns = columns.to_vec();
        self.capacity = points.max(1);
        self.values = Arc::new(Values::uninit(self.columns.len() * self.capacity));
        prepare(&self.values);
        self.len = 0;
        self.every_point = None;
        self.finished = None;
        self.finished_rows = None;
    }

    #[inline]
    fn record(&mut self, row: &[f64]) {
        if self.len == self.capacity {
            self.grow();
        }
        let (k, cap) = (self.len, self.capacity);
        // Point k of column c lives at c * cap + k.
        let row = &row[..row.len().min(self.columns.len())];
        // SAFETY: row k is not recorded yet, so no shared rows cover it.
        unsafe { self.values.write_row(k, cap, row) };
        self.len += 1;
    }

    /// Each value straight from the signals into its column (one pass).
    #[inline]
    fn record_gathered(&mut self, row: &Gathered<'_>, scratch: &mut [f64]) {
        if row.width() != self.columns.len() {
            // Not the row `begin` announced: as `record` does with it.
            return self.record(row.write(scratch));
        }
        if self.len == self.capacity {
            self.grow();
        }
        // SAFETY: row k is not recorded yet, so no shared rows cover it.
        unsafe { self.values.write_gathered(self.len, self.capacity, row) };
        self.len += 1;
    }

    fn every_point_stats(&mut self, stats: &[ColumnStats]) {
        match &mut self.finished {
            Some(history) => history.every_point_stats(stats),
            None => self.every_point = Some(stats.to_vec()),
        }
    }

    fn finish(&mut self) {
        if !self.columns.is_empty() {
            self.freeze();
        }
    }
}

/// Prepares a fresh block for the run: asks Linux to back it with
/// transparent huge pages ([`advise_huge_pages`]) and touches each 4 KB page
/// once, so that the run's first writes find their memory already there
/// instead of faulting it in inside the step loop (the recorder starts the
/// loop's clock after this). A block of at least [`HUGE_PAGE_MIN_BYTES`]
/// is touched by two threads, half each: the kernel clears the fresh pages
/// on both cores (the standard run's 22 MB: its whole process 44.3 ms
/// against 47.0 ms, median of 15 interleaved runs on the 2-core VM).
fn prepare(values: &Values) {
    advise_huge_pages(values.ptr(), values.len() * 8);
    let touch = |range: Range<usize>| {
        for i in range.step_by(512) {
            // A volatile write per page: the compiler cannot drop it as a
            // store of the zero already there.
            // SAFETY: in bounds; a fresh block no one else has seen (the
            // two halves are touched by two threads, each its own pages).
            unsafe { std::ptr::write_volatile(values.ptr().add(i), 0.0) };
        }
    };
    let n = values.len();
    if n * 8 < HUGE_PAGE_MIN_BYTES {
        return touch(0..n);
    }
    let half = (n / 2).next_multiple_of(512);
    std::thread::scope(|s| {
        // Without a second thread (the system has none to give), this one
        // touches both halves.
        let helper = std::thread::Builder::new().spawn_scoped(s, || touch(half..n));
        touch(0..half);
        if helper.is_err() {
            touch(half..n);
        }
    });
}

/// Blocks smaller than this (bytes) are left in ordinary pages.
const HUGE_PAGE_MIN_BYTES: usize = 4 << 20;

/// `madvise(MADV_HUGEPAGE)` on the 2 MB-aligned part of the `bytes` bytes
/// from `ptr` (Linux; a request the kernel may decline, and nothing
/// elsewhere). Measured on this project's 2-core VM, a 22 MB block (the
/// standard run's history) is faulted in in about 2 ms in huge pages
/// against about 14 ms in 4 KB pages, and released in 0.1 ms against 2 ms;
/// the step loop's stores into 28 columns also miss the TLB less.
fn advise_huge_pages(ptr: *mut f64, bytes: usize) {
    if bytes < HUGE_PAGE_MIN_BYTES {
        return;
    }
    #[cfg(target_os = "linux")]
    {
        const HUGE: usize = 2 << 20;
        let start = ptr as usize;
        let (first, end) = (start.next_multiple_of(HUGE), (start + bytes) / HUGE * HUGE);
        if end > first {
            // SAFETY: [first, end) lies inside the allocation, and
            // MADV_HUGEPAGE changes no contents (only how pages are backed).
            unsafe { libc::madvise(first as *mut libc::c_void, end - first, libc::MADV_HUGEPAGE) };
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn columns() -> [Quantity; 2] {
        [Quantity::new("t", "s", "time"), Quantity::new("x", "m", "position")]
    }

    #[test]
    fn a_block_touched_by_two_threads_records_every_value() {
        // 3 columns of 200,000 points: 4.8 MB, past HUGE_PAGE_MIN_BYTES.
        let n = 200_000;
        let columns = [Quantity::new("t", "s", "time"), Quantity::new("x", "m", ""), Quantity::new("v", "m/s", "")];
        let mut h = LiveHistory::new();
        h.begin(&columns, n);
        assert!(columns.len() * n * 8 >= HUGE_PAGE_MIN_BYTES);
        for k in 0..n {
            h.record(&[k as f64, -(k as f64), 0.5 * k as f64]);
        }
        h.finish();
        let h = h.into_history();
        let x = h.column("x").unwrap();
        assert!((0..n).all(|k| x[k] == -(k as f64) && h.column_at(2)[k] == 0.5 * k as f64));
    }

    #[test]
    fn shared_rows_read_on_another_thread_while_recording_goes_on_and_grows() {
        let mut h = LiveHistory::new();
        h.begin(&columns(), 100); // grows twice below
        let (tx, rx) = std::sync::mpsc::channel::<SharedRows>();
        let reader = std::thread::spawn(move || {
            let mut seen = Vec::new();
            for rows in rx {
                assert_eq!(rows.width(), 2);
                for (k, (&t, &x)) in rows.rows().zip(rows.column(0).iter().zip(rows.column(1))) {
                    assert_eq!((t, x), (k as f64, -(k as f64)), "row {k}");
                }
                seen.push(rows.rows());
            }
            seen
        });
        let mut handed = 0;
        for k in 0..350 {
            h.record(&[k as f64, -(k as f64)]);
            if (k + 1) % 64 == 0 {
                tx.send(h.shared_rows(handed..k + 1)).unwrap();
                handed = k + 1;
            }
        }
        tx.send(h.shared_rows(handed..1000)).unwrap(); // clipped to the recorded rows
        drop(tx);
        let seen = reader.join().unwrap();
        assert_eq!(seen.first(), Some(&(0..64)));
        assert_eq!(seen.last(), Some(&(320..350)));
        assert_eq!(seen.iter().map(|r| r.len()).sum::<usize>(), 350, "every row once");
        let mut a = h.shared_rows(0..10);
        assert!(a.join(&h.shared_rows(10..20)), "consecutive rows of one block join");
        assert_eq!(a.rows(), 0..20);
        assert!(!a.join(&h.shared_rows(30..40)), "a gap does not");
        h.finish();
        assert_eq!(h.history().map(|h| h.column("x").unwrap()[349]), Some(-349.0));
        assert_eq!(h.shared_rows(340..400).column(1)[9], -349.0, "rows lent after the end");
    }

    #[test]
    fn a_finished_history_is_the_history_recorded_and_outlives_its_lent_rows() {
        let mut live = LiveHistory::new();
        let mut plain = History::new();
        live.begin(&columns(), 5);
        plain.begin(&columns(), 5);
        let slots = vdsim::Slots::new(vec![1], 2).unwrap();
        let mut scratch = [0.0; 2];
        for k in 0..3 {
            let values = [-1.0, 10.0 + k as f64];
            live.record_gathered(&Gathered::new(k as f64, &values, &slots, None), &mut scratch);
            plain.record(&[k as f64, 10.0 + k as f64]);
        }
        let lent = live.shared_rows(0..3);
        live.every_point_stats(&[vdsim::ColumnStats::of(&[0.0], &[7.0])]);
        live.finish();
        let history = live.into_history();
        assert_eq!(history.column("x"), plain.column("x"));
        assert_eq!(history.stats().unwrap()[0].1.max, 7.0, "the statistics over every point");
        let (_, flat, capacity, len) = history.into_parts();
        assert_eq!((capacity, len), (5, 3));
        assert_eq!(flat, [0.0, 1.0, 2.0, 0.0, 0.0, 10.0, 11.0, 12.0, 0.0, 0.0], "zeros after the recorded rows");
        assert_eq!(lent.column(1), &[10.0, 11.0, 12.0], "the lent rows outlive the history");
    }
}
