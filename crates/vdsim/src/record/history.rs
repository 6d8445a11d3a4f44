use super::shared::{SharedRows, Values};
use super::{ColumnStats, Gathered, Sink};
use crate::quantity::Quantity;
use std::sync::Arc;

/// Every recorded point of a run, stored by column: `t`, then the model's
/// columns. [`Sink::begin`] allocates every column for the whole run in one
/// block (column c occupies `[c * capacity, (c + 1) * capacity)`), so
/// recording a point is one store per column and never allocates; a run that
/// records more points than announced (an adaptive method's steps) doubles
/// the block. Recorded rows can be read on another thread while the run
/// records more ([`History::shared_rows`]).
#[derive(Debug, Default)]
pub struct History {
    columns: Vec<Quantity>,
    /// The block: column c at `[c * capacity, (c + 1) * capacity)`; written
    /// only by this history, at the row `len` (see [`Values`]).
    values: Arc<Values>,
    capacity: usize,
    len: usize,
    /// [`History::stats`] once computed, with the number of points it was
    /// computed over (a point recorded since makes it stale).
    stats: std::sync::OnceLock<(usize, Vec<ColumnStats>)>,
    /// The statistics over every computed point of a run that recorded fewer
    /// ([`Sink::every_point_stats`]), with the number of points recorded then.
    every_point: Option<(usize, Vec<ColumnStats>)>,
}

impl Clone for History {
    /// A history with its own copy of the values (a clone never writes into
    /// the block this one writes).
    fn clone(&self) -> Self {
        let mut flat = vec![0.0; self.columns.len() * self.capacity];
        for i in 0..self.columns.len() {
            flat[i * self.capacity..i * self.capacity + self.len].copy_from_slice(self.column_at(i));
        }
        History {
            columns: self.columns.clone(),
            values: Arc::new(Values::from_vec(flat)),
            capacity: self.capacity,
            len: self.len,
            stats: self.stats.clone(),
            every_point: self.every_point.clone(),
        }
    }
}

impl History {
    /// An empty history; columns are set by [`Sink::begin`].
    pub fn new() -> Self {
        Self::default()
    }

    /// A history from whole columns (e.g. read back from `history.csv`). The
    /// first column should be `t`. Returns `None` if the lengths differ.
    pub fn from_columns(columns: Vec<Quantity>, data: Vec<Vec<f64>>) -> Option<Self> {
        let n = data.first().map_or(0, Vec::len);
        if columns.len() != data.len() || data.iter().any(|c| c.len() != n) {
            return None;
        }
        Some(History {
            columns,
            values: Arc::new(Values::from_vec(data.concat())),
            capacity: n,
            len: n,
            ..History::default()
        })
    }

    /// A history of only the columns named in `names` (in this history's order;
    /// unknown names are ignored).
    pub fn select(&self, names: &[&str]) -> History {
        let (columns, data) = (0..self.columns.len())
            .filter(|&i| names.contains(&self.columns[i].name.as_str()))
            .map(|i| (self.columns[i].clone(), self.column_at(i).to_vec()))
            .unzip();
        History::from_columns(columns, data).unwrap_or_default()
    }

    /// The history taken apart without copying: the columns' descriptions,
    /// the block of values (column c at `[c * capacity, c * capacity + len)`),
    /// the capacity and the number of points. For handing the values on
    /// (to numpy) as they are.
    pub fn into_parts(self) -> (Vec<Quantity>, Vec<f64>, usize, usize) {
        let flat = match Arc::try_unwrap(self.values) {
            Ok(values) => values.into_vec(self.capacity, self.len),
            // Rows still shared: a copy (the readers keep theirs).
            Err(shared) => {
                let mut flat = vec![0.0; shared.len()];
                for c in 0..self.columns.len() {
                    let at = c * self.capacity;
                    // SAFETY: rows below `len` are recorded.
                    flat[at..at + self.len].copy_from_slice(unsafe { shared.slice(at, self.len) });
                }
                flat
            }
        };
        (self.columns, flat, self.capacity, self.len)
    }

    /// Rows `rows` (clipped to the recorded ones) of every column, to be
    /// read on another thread while this history records more: a writer
    /// puts a run's rows into its files as the run goes.
    pub fn shared_rows(&self, rows: std::ops::Range<usize>) -> SharedRows {
        let end = rows.end.min(self.len);
        SharedRows::new(self.values.clone(), self.capacity, self.columns.len(), rows.start.min(end)..end)
    }

    /// The last `n` points (all of them if there are fewer).
    pub fn tail(&self, n: usize) -> History {
        let start = self.len.saturating_sub(n);
        let data = (0..self.columns.len()).map(|i| self.column_at(i)[start..].to_vec()).collect();
        History::from_columns(self.columns.clone(), data).unwrap_or_default()
    }

    /// Column descriptions: `t` (s), then the model's columns.
    pub fn columns(&self) -> &[Quantity] {
        &self.columns
    }

    /// Number of recorded points (rows).
    pub fn len(&self) -> usize {
        self.len
    }

    /// True if no point has been recorded.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// The values of column `name`, if there is such a column.
    pub fn column(&self, name: &str) -> Option<&[f64]> {
        self.columns.iter().position(|q| q.name == name).map(|i| self.column_at(i))
    }

    /// The values of column number `i` (0 is `t`).
    pub fn column_at(&self, i: usize) -> &[f64] {
        assert!(i < self.columns.len(), "column {i} of {}", self.columns.len());
        // SAFETY: recorded rows are not written again; `&self` excludes this
        // history's own writes while the slice lives.
        unsafe { self.values.slice(i * self.capacity, self.len) }
    }

    /// Row `k`: the values of every column at point k.
    pub fn row(&self, k: usize) -> impl Iterator<Item = f64> + '_ {
        (0..self.columns.len()).map(move |i| self.column_at(i)[k])
    }

    /// Min, max, final value and the times of min and max of every column but
    /// `t`, in column order; `None` for an empty history. Computed once (the
    /// summary, the printed table and the key figures all ask for them) and
    /// kept until another point is recorded. For a run that recorded every
    /// N-th point, the statistics over every point it computed.
    pub fn stats(&self) -> Option<Vec<(&Quantity, ColumnStats)>> {
        if self.len == 0 || self.columns.is_empty() {
            return None;
        }
        if let Some((len, every)) = &self.every_point {
            if *len == self.len && every.len() + 1 == self.columns.len() {
                return Some(self.columns.iter().skip(1).zip(every.iter().copied()).collect());
            }
        }
        let compute = || -> Vec<ColumnStats> {
            let t = self.column_at(0);
            (1..self.columns.len()).map(|i| ColumnStats::of(t, self.column_at(i))).collect()
        };
        let cached = self.stats.get_or_init(|| (self.len, compute()));
        let stats = if cached.0 == self.len { cached.1.clone() } else { compute() };
        Some(self.columns.iter().skip(1).zip(stats).collect())
    }

    /// Doubles the room per column, keeping what was recorded.
    #[cold]
    fn grow(&mut self) {
        let new_capacity = (2 * self.capacity).max(16);
        let mut flat = vec![0.0; self.columns.len() * new_capacity];
        for i in 0..self.columns.len() {
            flat[i * new_capacity..i * new_capacity + self.len].copy_from_slice(self.column_at(i));
        }
        // Readers of the old block keep it; this history writes the new one.
        self.values = Arc::new(Values::from_vec(flat));
        self.capacity = new_capacity;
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
    let touch = |range: std::ops::Range<usize>| {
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
/// from `ptr` (Linux; a
/// request the kernel may decline, and nothing elsewhere). Measured on this
/// project's 2-core VM, a 22 MB block (the standard run's history) is faulted
/// in in about 2 ms in huge pages against about 14 ms in 4 KB pages, and
/// released in 0.1 ms against 2 ms; the step loop's stores into 28 columns
/// also miss the TLB less.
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

impl Sink for History {
    fn begin(&mut self, columns: &[Quantity], points: usize) {
        self.columns = columns.to_vec();
        self.capacity = points.max(1);
        self.values = Arc::new(Values::uninit(self.columns.len() * self.capacity));
        prepare(&self.values);
        self.len = 0;
        self.stats = Default::default();
        self.every_point = None;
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
        self.every_point = Some((self.len, stats.to_vec()));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_block_touched_by_two_threads_records_every_value() {
        // 3 columns of 200,000 points: 4.8 MB, past HUGE_PAGE_MIN_BYTES.
        let n = 200_000;
        let columns = [Quantity::new("t", "s", "time"), Quantity::new("x", "m", ""), Quantity::new("v", "m/s", "")];
        let mut h = History::new();
        h.begin(&columns, n);
        assert!(columns.len() * n * 8 >= HUGE_PAGE_MIN_BYTES);
        for k in 0..n {
            h.record(&[k as f64, -(k as f64), 0.5 * k as f64]);
        }
        let x = h.column("x").unwrap();
        assert!((0..n).all(|k| x[k] == -(k as f64) && h.column_at(2)[k] == 0.5 * k as f64));
    }

    #[test]
    fn records_by_column_and_grows_only_past_its_capacity() {
        let mut h = History::new();
        let columns = [
            Quantity::new("t", "s", "time"),
            Quantity::new("x", "m", "position"),
            Quantity::new("v", "m/s", "velocity"),
        ];
        h.begin(&columns, 3);
        let block = h.values.ptr();
        for k in 0..3 {
            h.record(&[k as f64, 2.0 * k as f64, -(k as f64)]);
        }
        assert_eq!(block, h.values.ptr(), "no reallocation within the announced points");
        assert_eq!(h.column("x"), Some(&[0.0, 2.0, 4.0][..]));
        assert_eq!(h.row(1).collect::<Vec<_>>(), vec![1.0, 2.0, -1.0]);
        let stats = h.stats().unwrap();
        assert_eq!(stats[1].1.min, -2.0);
        assert_eq!(stats[1].1.t_min, 2.0);
        h.record(&[3.0, 6.0, -3.0]);
        assert_eq!(h.stats().unwrap()[1].1.min, -3.0, "a point recorded after the statistics counts");
        assert_eq!(h.column("v"), Some(&[0.0, -1.0, -2.0, -3.0][..]));
        assert_eq!(h.tail(2).column("t"), Some(&[2.0, 3.0][..]));
        assert_eq!(h.select(&["t", "v"]).columns().len(), 2);
    }

    #[test]
    fn a_gathered_row_is_recorded_as_its_written_row_also_past_the_capacity() {
        let columns = [
            Quantity::new("t", "s", "time"),
            Quantity::new("x", "m", "position"),
            Quantity::new("v", "m/s", "velocity"),
            Quantity::new("h", "s", "step"),
        ];
        let slots = crate::Slots::new(vec![2, 0], 3).unwrap();
        let (mut gathered, mut plain) = (History::new(), History::new());
        gathered.begin(&columns, 2);
        plain.begin(&columns, 2);
        let mut scratch = [0.0; 4];
        for k in 0..5 {
            let values = [k as f64, -1.0, 10.0 * k as f64];
            let row = Gathered::new(0.1 * k as f64, &values, &slots, Some(1e-3));
            gathered.record_gathered(&row, &mut scratch);
            plain.record(&[0.1 * k as f64, 10.0 * k as f64, k as f64, 1e-3]);
        }
        assert_eq!(gathered.len(), 5);
        for i in 0..columns.len() {
            assert_eq!(gathered.column_at(i), plain.column_at(i), "column {i}");
        }
        // A row wider than `begin` announced goes the way of `record` (cut).
        let wide = crate::Slots::new(vec![2, 0, 1], 3).unwrap();
        let row = Gathered::new(9.0, &[1.0, 2.0, 3.0], &wide, Some(1e-3));
        let mut scratch = [0.0; 5];
        gathered.record_gathered(&row, &mut scratch);
        plain.record(&[9.0, 3.0, 1.0, 2.0, 1e-3]);
        assert_eq!(gathered.len(), 6);
        for i in 0..columns.len() {
            assert_eq!(gathered.column_at(i), plain.column_at(i), "column {i}");
        }
    }

    #[test]
    fn shared_rows_read_on_another_thread_while_recording_goes_on_and_grows() {
        let columns = [Quantity::new("t", "s", "time"), Quantity::new("x", "m", "position")];
        let mut h = History::new();
        h.begin(&columns, 100); // grows twice below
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
        assert_eq!(h.column("x").unwrap()[349], -349.0);
        let mut a = h.shared_rows(0..10);
        assert!(a.join(&h.shared_rows(10..20)), "consecutive rows of one block join");
        assert_eq!(a.rows(), 0..20);
        assert!(!a.join(&h.shared_rows(30..40)), "a gap does not");
    }

    #[test]
    fn a_clone_writes_its_own_block() {
        let columns = [Quantity::new("t", "s", "time")];
        let mut h = History::new();
        h.begin(&columns, 4);
        h.record(&[1.0]);
        let mut c = h.clone();
        c.record(&[2.0]);
        h.record(&[3.0]);
        assert_eq!((h.column("t").unwrap(), c.column("t").unwrap()), (&[1.0, 3.0][..], &[1.0, 2.0][..]));
    }

    #[test]
    fn into_parts_gives_the_recorded_rows_and_zeros_after_them() {
        let columns = [Quantity::new("t", "s", "time"), Quantity::new("x", "m", "position")];
        for shared in [false, true] {
            let mut h = History::new();
            h.begin(&columns, 5);
            for k in 0..3 {
                h.record(&[k as f64, 10.0 + k as f64]);
            }
            let lent = shared.then(|| h.shared_rows(0..3));
            let (_, flat, capacity, len) = h.into_parts();
            assert_eq!((capacity, len), (5, 3));
            assert_eq!(flat, [0.0, 1.0, 2.0, 0.0, 0.0, 10.0, 11.0, 12.0, 0.0, 0.0], "shared: {shared}");
            if let Some(rows) = lent {
                assert_eq!(rows.column(1), &[10.0, 11.0, 12.0], "the lent rows outlive the history");
            }
        }
    }
}
