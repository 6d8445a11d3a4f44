use super::{ColumnStats, Gathered, Sink};
use crate::quantity::Quantity;
use std::sync::Arc;

/// Every recorded point of a run, stored by column: `t`, then the model's
/// columns. [`Sink::begin`] allocates every column for the whole run in one
/// block (column c occupies `[c * capacity, (c + 1) * capacity)`), so
/// recording a point is one store per column and never allocates; a run that
/// records more points than announced (an adaptive method's steps) doubles
/// the block.
///
/// Plain, safe code over one `Vec<f64>`. A recorder with its own block (a
/// writer that reads the recorded rows on another thread while the run
/// records more, as `vdsim_io::LiveHistory` does) hands its finished block
/// over without a copy ([`History::from_shared`]).
#[derive(Clone, Debug, Default)]
pub struct History {
    columns: Vec<Quantity>,
    /// The block: column c at `[c * capacity, (c + 1) * capacity)`.
    values: Block,
    capacity: usize,
    len: usize,
    /// [`History::stats`] once computed, with the number of points it was
    /// computed over (a point recorded since makes it stale).
    stats: std::sync::OnceLock<(usize, Vec<ColumnStats>)>,
    /// The statistics over every computed point of a run that recorded fewer
    /// ([`Sink::every_point_stats`]), with the number of points recorded then.
    every_point: Option<(usize, Vec<ColumnStats>)>,
}

/// A finished block of values that others may share (read only).
pub type SharedBlock = Arc<dyn AsRef<[f64]> + Send + Sync>;

/// Where a history's values are: its own vector while it records, the same
/// vector behind an `Arc` once finished (clones and writers then share it),
/// or a finished block from elsewhere (recording into either copies it
/// first, unless no one else holds it).
#[derive(Clone)]
enum Block {
    Owned(Vec<f64>),
    Finished(Arc<Vec<f64>>),
    Shared(SharedBlock),
}

impl Default for Block {
    fn default() -> Self {
        Block::Owned(Vec::new())
    }
}

impl std::fmt::Debug for Block {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Block::Owned(v) => write!(f, "Owned({} f64)", v.len()),
            Block::Finished(v) => write!(f, "Finished({} f64)", v.len()),
            Block::Shared(b) => write!(f, "Shared({} f64)", (**b).as_ref().len()),
        }
    }
}

impl Block {
    fn as_slice(&self) -> &[f64] {
        match self {
            Block::Owned(v) => v,
            Block::Finished(v) => v,
            Block::Shared(b) => (**b).as_ref(),
        }
    }

    /// The values as a vector of their own: moved where no one else holds
    /// them, else copied.
    fn into_vec(self) -> Vec<f64> {
        match self {
            Block::Owned(v) => v,
            Block::Finished(v) => Arc::try_unwrap(v).unwrap_or_else(|shared| shared.to_vec()),
            Block::Shared(b) => (*b).as_ref().to_vec(),
        }
    }

    /// The values to write into (a finished block made one's own first).
    #[inline(always)]
    fn owned(&mut self) -> &mut Vec<f64> {
        if !matches!(self, Block::Owned(_)) {
            *self = Block::Owned(std::mem::take(self).into_vec());
        }
        match self {
            Block::Owned(v) => v,
            _ => unreachable!("just made owned"),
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
        History::from_block(columns, data.concat(), n, n)
    }

    /// A history of `len` points whose values are `block` (column c at
    /// `[c * capacity, c * capacity + len)`), moved in. None if the block is
    /// too short or `len > capacity`.
    pub fn from_block(columns: Vec<Quantity>, block: Vec<f64>, capacity: usize, len: usize) -> Option<Self> {
        let fits = len <= capacity && block.len() >= columns.len() * capacity;
        fits.then(|| History { columns, values: Block::Finished(Arc::new(block)), capacity, len, ..History::default() })
    }

    /// A history of `len` points whose values are the finished `block`
    /// (column c at `[c * capacity, c * capacity + len)`), shared, not
    /// copied: how a recorder of its own hands its rows over. None if the
    /// block is too short or `len > capacity`.
    pub fn from_shared(columns: Vec<Quantity>, block: SharedBlock, capacity: usize, len: usize) -> Option<Self> {
        let fits = len <= capacity && (*block).as_ref().len() >= columns.len() * capacity;
        fits.then(|| History { columns, values: Block::Shared(block), capacity, len, ..History::default() })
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

    /// The history taken apart: the columns' descriptions, the block of
    /// values (column c at `[c * capacity, c * capacity + len)`, zeros after
    /// the recorded rows), the capacity and the number of points. For
    /// handing the values on (to numpy) as they are: no copy, unless the
    /// block is shared.
    pub fn into_parts(self) -> (Vec<Quantity>, Vec<f64>, usize, usize) {
        let flat = match self.values {
            b @ (Block::Owned(_) | Block::Finished(_)) => b.into_vec(),
            Block::Shared(b) => {
                let all = (*b).as_ref();
                let mut flat = vec![0.0; self.columns.len() * self.capacity];
                for c in 0..self.columns.len() {
                    let at = c * self.capacity;
                    flat[at..at + self.len].copy_from_slice(&all[at..at + self.len]);
                }
                flat
            }
        };
        (self.columns, flat, self.capacity, self.len)
    }

    /// The last `n` points (all of them if there are fewer).
    pub fn tail(&self, n: usize) -> History {
        let start = self.len.saturating_sub(n);
        let data = (0..self.columns.len()).map(|i| self.column_at(i)[start..].to_vec()).collect();
        History::from_columns(self.columns.clone(), data).unwrap_or_default()
    }

    /// The finished block of values (column c at `[c * capacity, c *
    /// capacity + len)`) and the capacity, to be shared without a copy (a
    /// writer's pages); None while the history records.
    pub fn shared_block(&self) -> Option<(SharedBlock, usize)> {
        match &self.values {
            Block::Owned(_) => None,
            Block::Finished(v) => Some((v.clone(), self.capacity)),
            Block::Shared(b) => Some((b.clone(), self.capacity)),
        }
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
        &self.values.as_slice()[i * self.capacity..i * self.capacity + self.len]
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
        self.values = Block::Owned(flat);
        self.capacity = new_capacity;
    }

    /// The block to record row `len` into (grown if full), the row and the
    /// capacity.
    #[inline(always)]
    fn room(&mut self) -> (&mut Vec<f64>, usize, usize) {
        if self.len == self.capacity {
            self.grow();
        }
        (self.values.owned(), self.len, self.capacity)
    }
}

impl Sink for History {
    fn begin(&mut self, columns: &[Quantity], points: usize) {
        self.columns = columns.to_vec();
        self.capacity = points.max(1);
        self.values = Block::Owned(vec![0.0; self.columns.len() * self.capacity]);
        self.len = 0;
        self.stats = Default::default();
        self.every_point = None;
    }

    #[inline]
    fn record(&mut self, row: &[f64]) {
        let width = self.columns.len();
        let (values, k, cap) = self.room();
        // Point k of column c lives at c * cap + k.
        for (c, &v) in row.iter().take(width).enumerate() {
            values[c * cap + k] = v;
        }
        self.len += 1;
    }

    /// Each value straight from the signals into its column (one pass).
    #[inline]
    fn record_gathered(&mut self, row: &Gathered<'_>, scratch: &mut [f64]) {
        if row.width() != self.columns.len() {
            // Not the row `begin` announced: as `record` does with it.
            return self.record(row.write(scratch));
        }
        let (values, k, cap) = self.room();
        values[k] = row.t();
        let mut at = cap + k;
        for v in row.columns() {
            values[at] = v;
            at += cap;
        }
        if let Some(h) = row.h() {
            values[at] = h;
        }
        self.len += 1;
    }

    fn every_point_stats(&mut self, stats: &[ColumnStats]) {
        self.every_point = Some((self.len, stats.to_vec()));
    }

    /// The block is finished: shared from now on by clones and writers.
    fn finish(&mut self) {
        if let Block::Owned(v) = &mut self.values {
            self.values = Block::Finished(Arc::new(std::mem::take(v)));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn records_by_column_and_grows_only_past_its_capacity() {
        let mut h = History::new();
        let columns = [
            Quantity::new("t", "s", "time"),
            Quantity::new("x", "m", "position"),
            Quantity::new("v", "m/s", "velocity"),
        ];
        h.begin(&columns, 3);
        let block = h.values.as_slice().as_ptr();
        for k in 0..3 {
            h.record(&[k as f64, 2.0 * k as f64, -(k as f64)]);
        }
        assert_eq!(block, h.values.as_slice().as_ptr(), "no reallocation within the announced points");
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
        let columns = vec![Quantity::new("t", "s", "time"), Quantity::new("x", "m", "position")];
        let mut h = History::new();
        h.begin(&columns, 5);
        for k in 0..3 {
            h.record(&[k as f64, 10.0 + k as f64]);
        }
        let (_, flat, capacity, len) = h.into_parts();
        assert_eq!((capacity, len), (5, 3));
        assert_eq!(flat, [0.0, 1.0, 2.0, 0.0, 0.0, 10.0, 11.0, 12.0, 0.0, 0.0]);
        // A shared block: its unrecorded rows (here 7 and 9) are not handed on.
        let block: SharedBlock = Arc::new(vec![0.0, 1.0, 2.0, 7.0, 10.0, 11.0, 12.0, 9.0]);
        let shared = History::from_shared(columns.clone(), block.clone(), 4, 3).unwrap();
        assert_eq!(shared.column("x"), Some(&[10.0, 11.0, 12.0][..]));
        let mut more = shared.clone();
        more.record(&[3.0, 13.0]);
        assert_eq!(more.column("x"), Some(&[10.0, 11.0, 12.0, 13.0][..]), "recording copies the shared block");
        assert_eq!((*block).as_ref()[7], 9.0, "and leaves it as it was");
        let (_, flat, capacity, len) = shared.into_parts();
        assert_eq!((flat, capacity, len), (vec![0.0, 1.0, 2.0, 0.0, 10.0, 11.0, 12.0, 0.0], 4, 3));
        assert!(History::from_shared(columns, block, 5, 3).is_none(), "a block too short for its capacity");
    }

    #[test]
    fn a_finished_history_shares_its_block_and_gives_it_up_whole() {
        let columns = [Quantity::new("t", "s", "time"), Quantity::new("x", "m", "position")];
        let mut h = History::new();
        h.begin(&columns, 3);
        h.record(&[0.0, 5.0]);
        assert!(h.shared_block().is_none(), "not while it records");
        h.finish();
        let (block, capacity) = h.shared_block().unwrap();
        assert_eq!(((*block).as_ref(), capacity), (&[0.0, 0.0, 0.0, 5.0, 0.0, 0.0][..], 3));
        drop(block);
        let at = h.column_at(0).as_ptr();
        let (_, flat, _, _) = h.into_parts();
        assert_eq!(flat.as_ptr(), at, "moved, not copied, once no one shares it");
    }
}
