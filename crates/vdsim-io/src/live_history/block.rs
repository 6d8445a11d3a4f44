//! The block a [`LiveHistory`](super::LiveHistory) records into, with its
//! memory fast paths (see the module above), and [`SharedRows`], the
//! recorded rows it lends to another thread.

use std::cell::UnsafeCell;
use std::mem::MaybeUninit;
use std::ops::Range;
use std::sync::Arc;

use vdsim::Gathered;

/// A block of `f64`s that one [`LiveHistory`] writes and any number of
/// [`SharedRows`] read.
///
/// The invariant that makes sharing sound: a value is written only by the
/// one history that owns the block, only at a row it has not recorded yet
/// (the row at its length), and rows are handed out as [`SharedRows`] only
/// once recorded. So no value is ever written while a [`SharedRows`] can
/// read it, and readers only read. A fresh block is not zeroed: a value is
/// read only once its row is recorded.
pub(super) struct Values {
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
    pub(super) fn uninit(n: usize) -> Self {
        let raw = Box::into_raw(Box::<[f64]>::new_uninit_slice(n)) as *mut [UnsafeCell<MaybeUninit<f64>>];
        // SAFETY: UnsafeCell<T> has the layout of T (repr(transparent)), and
        // the box is the allocation `into_raw` gave up.
        Values { cells: unsafe { Box::from_raw(raw) } }
    }

    /// The values of `v`, moved.
    pub(super) fn from_vec(v: Vec<f64>) -> Self {
        let raw = Box::into_raw(v.into_boxed_slice()) as *mut [UnsafeCell<MaybeUninit<f64>>];
        // SAFETY: UnsafeCell<MaybeUninit<f64>> has the layout of f64, and the
        // box is the allocation `into_raw` gave up.
        Values { cells: unsafe { Box::from_raw(raw) } }
    }

    /// The values as a vector, moved.
    ///
    /// # Safety
    /// Every value must be written (a frozen block).
    pub(super) unsafe fn into_vec(self) -> Vec<f64> {
        let raw = Box::into_raw(self.cells) as *mut [f64];
        // SAFETY: the layout is f64's (UnsafeCell and MaybeUninit are
        // repr(transparent)), and every value is written (the caller).
        unsafe { Box::from_raw(raw) }.into_vec()
    }

    /// Number of values.
    pub(super) fn len(&self) -> usize {
        self.cells.len()
    }

    /// The first value's address, for writes.
    pub(super) fn ptr(&self) -> *mut f64 {
        UnsafeCell::raw_get(self.cells.as_ptr()).cast()
    }

    /// Values `start..start + n`.
    ///
    /// # Safety
    /// Every value of the range must be written, and none may be written
    /// while the slice lives (the invariant above: the range is of recorded
    /// rows).
    pub(super) unsafe fn slice(&self, start: usize, n: usize) -> &[f64] {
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
    pub(super) unsafe fn write_row(&self, k: usize, stride: usize, row: &[f64]) {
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
    pub(super) unsafe fn write_gathered(&self, k: usize, stride: usize, row: &Gathered<'_>) {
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
/// history goes on recording later rows: what [`LiveHistory::shared_rows`](super::LiveHistory::shared_rows)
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
    pub(super) fn new(values: Arc<Values>, capacity: usize, width: usize, rows: Range<usize>) -> Self {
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

/// Prepares a fresh block for the run: asks Linux to back it with
/// transparent huge pages ([`advise_huge_pages`]) and touches each 4 KB page
/// once, so that the run's first writes find their memory already there
/// instead of faulting it in inside the step loop (the recorder starts the
/// loop's clock after this). A block of at least [`HUGE_PAGE_MIN_BYTES`]
/// is touched by two threads, half each: the kernel clears the fresh pages
/// on both cores (the standard run's 22 MB: its whole process 44.3 ms
/// against 47.0 ms, median of 15 interleaved runs on the 2-core VM).
pub(super) fn prepare(values: &Values) {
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
pub(super) const HUGE_PAGE_MIN_BYTES: usize = 4 << 20;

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
