//! [`LiveHistory`]: a run's history whose recorded rows another thread
//! reads while the run records later ones ([`SharedRows`]: the writer that
//! puts a run's rows into its files as the run goes), with the memory fast
//! paths of a long run. The core's [`History`] is plain safe code; this is
//! the recorder the CLI's runs use, and it hands its finished block to a
//! [`History`] without a copy ([`History::from_shared`]).
//!
//! The fast paths (in `block.rs`), each measured on this project's 2-core
//! VM:
//! - a fresh block not zeroed (`Values::uninit`): a value is read only once
//!   its row is recorded;
//! - the block in transparent huge pages (`advise_huge_pages`) and touched
//!   once per page before the run, by two threads for a large block
//!   (`prepare`): the standard run's whole process 44.3 ms against 47.0 ms;
//! - each column's cache line fetched 64 rows ahead of the row written
//!   (`Values::prefetch_ahead`): about 4% of the step loop.
//!
//! Together, on the 100,000-step standard run (`cargo bench -p vdsim-io
//! --bench history_output`, fastest of 6 interleaved runs): 20.2 ms into a
//! `LiveHistory` against 25.9 ms into the core's plain `History`.

mod block;

pub use block::SharedRows;

use block::{Values, prepare};
use std::ops::Range;
use std::sync::{Arc, OnceLock};
use vdsim::{ColumnStats, Gathered, History, Quantity, Sink};

/// A finished block: every value written (the recorded rows, and zeros
/// after them), and never written again. What [`History::from_shared`]
/// reads.
struct Frozen(Arc<Values>);

impl AsRef<[f64]> for Frozen {
    fn as_ref(&self) -> &[f64] {
        // SAFETY: a frozen block's values are all written (`LiveHistory::
        // finish` zeroes the unrecorded ones) and its history writes no more
        // into it (a point recorded after it goes to a new block).
        unsafe { self.0.slice(0, self.0.len()) }
    }
}

/// A run's history, by column as [`History`] keeps it, whose recorded rows
/// can be read on another thread while the run records more
/// ([`LiveHistory::shared_rows`]), with the fast paths of the module docs.
/// Once the run has finished ([`Sink::finish`]) it is a [`History`] over
/// the same block ([`LiveHistory::history`], [`LiveHistory::into_history`]).
#[derive(Debug, Default)]
pub struct LiveHistory {
    columns: Vec<Quantity>,
    /// Column c at `[c * capacity, (c + 1) * capacity)`; written only by this
    /// history, at the row `len` (see [`Values`]).
    values: Arc<Values>,
    capacity: usize,
    len: usize,
    /// Rows this history may still write into its block: `capacity`, or 0
    /// once the block is frozen.
    room: usize,
    /// Whether the run has finished: the block holds every value and is
    /// read only.
    frozen: bool,
    /// The statistics over every computed point of a run that recorded fewer.
    every_point: Option<Vec<ColumnStats>>,
    /// The history over the frozen block, made when first asked for.
    view: OnceLock<History>,
    /// What [`LiveHistory::history`] gives before the run has finished.
    empty: History,
}

impl LiveHistory {
    /// An empty history; columns are set by [`Sink::begin`].
    pub fn new() -> Self {
        Self::default()
    }

    /// Number of rows recorded.
    pub fn len(&self) -> usize {
        self.len
    }

    /// True if no row has been recorded.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Rows `rows` (clipped to the recorded ones) of every column, to be
    /// read on another thread while this history records more (or after
    /// the run's end).
    pub fn shared_rows(&self, rows: Range<usize>) -> SharedRows {
        let end = rows.end.min(self.len);
        SharedRows::new(self.values.clone(), self.capacity, self.columns.len(), rows.start.min(end)..end)
    }

    /// The whole history once the run has finished ([`Sink::finish`]), over
    /// the same block; empty before.
    pub fn history(&self) -> &History {
        if !self.frozen {
            return &self.empty;
        }
        self.view.get_or_init(|| self.shared_history(self.values.clone()))
    }

    /// The whole history (empty if the run has not finished). When no rows
    /// are lent any more, its values are moved into a history of its own
    /// (as a numpy array then takes them); else it shares the block.
    pub fn into_history(mut self) -> History {
        if !self.frozen {
            return History::default();
        }
        drop(self.view.take()); // its share of the block
        let values = std::mem::take(&mut self.values);
        match Arc::try_unwrap(values) {
            Ok(values) => {
                // SAFETY: the block is frozen: every value written.
                let flat = unsafe { values.into_vec() };
                let mut history = History::from_block(std::mem::take(&mut self.columns), flat, self.capacity, self.len)
                    .expect("a block of every column's capacity");
                if let Some(stats) = &self.every_point {
                    history.every_point_stats(stats);
                }
                history
            }
            Err(shared) => self.shared_history(shared),
        }
    }

    /// A history over the frozen `block`, with the statistics over every
    /// point if the run gave them.
    fn shared_history(&self, block: Arc<Values>) -> History {
        let block: vdsim::SharedBlock = Arc::new(Frozen(block));
        let mut history = History::from_shared(self.columns.clone(), block, self.capacity, self.len)
            .expect("a block of every column's capacity");
        if let Some(stats) = &self.every_point {
            history.every_point_stats(stats);
        }
        history
    }

    /// A new block for more rows: twice the room per column (a frozen block
    /// is copied as it is), keeping what was recorded; readers of the old
    /// block keep it, this history writes the new one.
    #[cold]
    fn make_room(&mut self) {
        let new_capacity = if self.frozen { self.capacity.max(16) } else { (2 * self.capacity).max(16) };
        let mut flat = vec![0.0; self.columns.len() * new_capacity];
        for c in 0..self.columns.len() {
            let at = c * self.capacity;
            // SAFETY: rows below `len` are recorded.
            let column = unsafe { self.values.slice(at, self.len) };
            flat[c * new_capacity..c * new_capacity + self.len].copy_from_slice(column);
        }
        self.values = Arc::new(Values::from_vec(flat));
        (self.capacity, self.room, self.frozen) = (new_capacity, new_capacity, false);
        self.view = OnceLock::new();
    }
}

impl Sink for LiveHistory {
    fn begin(&mut self, columns: &[Quantity], points: usize) {
        self.columns = columns.to_vec();
        self.capacity = points.max(1);
        self.values = Arc::new(Values::uninit(self.columns.len() * self.capacity));
        prepare(&self.values);
        (self.len, self.room, self.frozen) = (0, self.capacity, false);
        self.every_point = None;
        self.view = OnceLock::new();
    }

    #[inline]
    fn record(&mut self, row: &[f64]) {
        if self.len >= self.room {
            self.make_room();
        }
        let (k, cap) = (self.len, self.capacity);
        // Point k of column c lives at c * cap + k.
        let row = &row[..row.len().min(self.columns.len())];
        // SAFETY: row k is not recorded yet, so no shared rows cover it, and
        // the block is not frozen (k < room).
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
        if self.len >= self.room {
            self.make_room();
        }
        // SAFETY: as in `record`.
        unsafe { self.values.write_gathered(self.len, self.capacity, row) };
        self.len += 1;
    }

    fn every_point_stats(&mut self, stats: &[ColumnStats]) {
        self.every_point = Some(stats.to_vec());
        if let Some(view) = self.view.get_mut() {
            view.every_point_stats(stats);
        }
    }

    /// Freezes the block: its unrecorded rows set to zero (no reader covers
    /// them), then read only.
    fn finish(&mut self) {
        let base = self.values.ptr();
        for c in 0..self.columns.len() {
            for i in c * self.capacity + self.len..(c + 1) * self.capacity {
                // SAFETY: in bounds; an unrecorded row, which no SharedRows
                // covers and only this history writes.
                unsafe { base.add(i).write(0.0) };
            }
        }
        (self.room, self.frozen) = (0, true);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use block::HUGE_PAGE_MIN_BYTES;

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
        assert_eq!(h.history().column("x").unwrap()[349], -349.0);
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
        assert!(live.history().is_empty(), "no history before the run's end");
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

    #[test]
    fn a_history_no_one_shares_takes_the_block_itself() {
        let mut live = LiveHistory::new();
        live.begin(&columns(), 4);
        for k in 0..3 {
            live.record(&[k as f64, 2.0 * k as f64]);
        }
        live.finish();
        assert_eq!(live.history().len(), 3, "a view asked for before");
        let block = live.values.ptr() as *const f64;
        let (_, flat, capacity, len) = live.into_history().into_parts();
        assert_eq!(flat.as_ptr(), block, "moved, not copied");
        assert_eq!((flat, capacity, len), (vec![0.0, 1.0, 2.0, 0.0, 0.0, 2.0, 4.0, 0.0], 4, 3));
    }

    #[test]
    fn a_point_recorded_after_the_end_goes_to_a_new_block() {
        let mut live = LiveHistory::new();
        live.begin(&columns(), 2);
        live.record(&[0.0, 1.0]);
        live.finish();
        let lent = live.shared_rows(0..1);
        let before = live.history().clone();
        live.record(&[1.0, 2.0]);
        live.finish();
        assert_eq!(lent.column(1), &[1.0]);
        assert_eq!(before.column("x"), Some(&[1.0][..]), "the frozen block unchanged");
        assert_eq!(live.history().column("x"), Some(&[1.0, 2.0][..]));
    }
}
