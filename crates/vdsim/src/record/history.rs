use super::{ColumnStats, Sink};
use crate::quantity::Quantity;

/// Every recorded point of a run, stored by column: `t`, then the model's
/// columns. [`Sink::begin`] allocates every column for the whole run in one
/// block (column c occupies `[c * capacity, (c + 1) * capacity)`), so
/// recording a point is one store per column and never allocates; a run that
/// records more points than announced (an adaptive method's steps) doubles
/// the block.
#[derive(Clone, Debug, Default)]
pub struct History {
    columns: Vec<Quantity>,
    flat: Vec<f64>,
    capacity: usize,
    len: usize,
    /// [`History::stats`] once computed, with the number of points it was
    /// computed over (a point recorded since makes it stale).
    stats: std::sync::OnceLock<(usize, Vec<ColumnStats>)>,
    /// The statistics over every computed point of a run that recorded fewer
    /// ([`Sink::every_point_stats`]), with the number of points recorded then.
    every_point: Option<(usize, Vec<ColumnStats>)>,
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
        Some(History { columns, flat: data.concat(), capacity: n, len: n, ..History::default() })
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
        (self.columns, self.flat, self.capacity, self.len)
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
        &self.flat[i * self.capacity..i * self.capacity + self.len]
    }

    /// Row `k`: the values of every column at point k.
    pub fn row(&self, k: usize) -> impl Iterator<Item = f64> + '_ {
        (0..self.columns.len()).map(move |i| self.flat[i * self.capacity + k])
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
        self.flat = flat;
        self.capacity = new_capacity;
    }
}

/// Prepares a fresh block for the run: touches each 4 KB page once, so that
/// the run's first writes find their memory already there instead of
/// faulting it in inside the step loop (the recorder starts the loop's clock
/// after this). Asking Linux for transparent huge pages (`madvise`) was
/// tried and left out: on this project's machine it made repeated runs
/// slower (synchronous compaction), and a single run no faster overall.
fn prepare(flat: &mut [f64]) {
    for chunk in flat.chunks_mut(512) {
        // A volatile write per page: the compiler cannot drop it as a store
        // of the zero already there.
        // SAFETY: `chunk` is a valid, exclusive, non-empty slice.
        unsafe { std::ptr::write_volatile(chunk.as_mut_ptr(), 0.0) };
    }
}

impl Sink for History {
    fn begin(&mut self, columns: &[Quantity], points: usize) {
        self.columns = columns.to_vec();
        self.capacity = points.max(1);
        self.flat = vec![0.0; self.columns.len() * self.capacity];
        prepare(&mut self.flat);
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
        for (column, &v) in self.flat.chunks_exact_mut(cap).zip(row) {
            column[k] = v;
        }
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
    fn records_by_column_and_grows_only_past_its_capacity() {
        let mut h = History::new();
        let columns = [
            Quantity::new("t", "s", "time"),
            Quantity::new("x", "m", "position"),
            Quantity::new("v", "m/s", "velocity"),
        ];
        h.begin(&columns, 3);
        let block = h.flat.as_ptr();
        for k in 0..3 {
            h.record(&[k as f64, 2.0 * k as f64, -(k as f64)]);
        }
        assert_eq!(block, h.flat.as_ptr(), "no reallocation within the announced points");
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
}
