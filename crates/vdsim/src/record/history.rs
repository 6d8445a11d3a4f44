use super::{ColumnStats, Sink};
use crate::quantity::Quantity;

/// Every recorded point of a run, stored by column: `t`, then the states, then
/// the signals. [`Sink::begin`] allocates each column for the whole run, so
/// recording never allocates.
#[derive(Clone, Debug, Default)]
pub struct History {
    columns: Vec<Quantity>,
    data: Vec<Vec<f64>>,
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
        (columns.len() == data.len() && data.iter().all(|c| c.len() == n)).then_some(History { columns, data })
    }

    /// A history of only the columns named in `names` (in this history's order;
    /// unknown names are ignored).
    pub fn select(&self, names: &[&str]) -> History {
        let (columns, data) = self
            .columns
            .iter()
            .zip(&self.data)
            .filter(|(q, _)| names.contains(&q.name.as_str()))
            .map(|(q, d)| (q.clone(), d.clone()))
            .unzip();
        History { columns, data }
    }

    /// The last `n` points (all of them if there are fewer).
    pub fn tail(&self, n: usize) -> History {
        let start = self.len().saturating_sub(n);
        History { columns: self.columns.clone(), data: self.data.iter().map(|c| c[start..].to_vec()).collect() }
    }

    /// Column descriptions: `t` (s), the states, the signals.
    pub fn columns(&self) -> &[Quantity] {
        &self.columns
    }

    /// Number of recorded points (rows).
    pub fn len(&self) -> usize {
        self.data.first().map_or(0, Vec::len)
    }

    /// True if no point has been recorded.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The values of column `name`, if there is such a column.
    pub fn column(&self, name: &str) -> Option<&[f64]> {
        self.columns.iter().position(|q| q.name == name).map(|i| self.data[i].as_slice())
    }

    /// The values of column number `i` (0 is `t`).
    pub fn column_at(&self, i: usize) -> &[f64] {
        &self.data[i]
    }

    /// Row `k`: the values of every column at point k.
    pub fn row(&self, k: usize) -> impl Iterator<Item = f64> + '_ {
        self.data.iter().map(move |c| c[k])
    }

    /// Min, max, final value and the times of min and max of every column but
    /// `t`, in column order; `None` for an empty history.
    pub fn stats(&self) -> Option<Vec<(&Quantity, ColumnStats)>> {
        let t = self.data.first()?;
        if t.is_empty() {
            return None;
        }
        Some(self.columns.iter().zip(&self.data).skip(1).map(|(q, values)| (q, ColumnStats::of(t, values))).collect())
    }
}

impl Sink for History {
    fn begin(&mut self, columns: &[Quantity], points: usize) {
        self.columns = columns.to_vec();
        self.data = self.columns.iter().map(|_| Vec::with_capacity(points)).collect();
    }

    #[inline]
    fn record(&mut self, row: &[f64]) {
        for (column, &v) in self.data.iter_mut().zip(row) {
            column.push(v);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn records_by_column_without_reallocating() {
        let mut h = History::new();
        let columns = [
            Quantity::new("t", "s", "time"),
            Quantity::new("x", "m", "position"),
            Quantity::new("v", "m/s", "velocity"),
        ];
        h.begin(&columns, 3);
        let caps: Vec<_> = h.data.iter().map(|c| c.capacity()).collect();
        for k in 0..3 {
            h.record(&[k as f64, 2.0 * k as f64, -(k as f64)]);
        }
        assert_eq!(caps, h.data.iter().map(|c| c.capacity()).collect::<Vec<_>>());
        assert_eq!(h.column("x"), Some(&[0.0, 2.0, 4.0][..]));
        assert_eq!(h.row(1).collect::<Vec<_>>(), vec![1.0, 2.0, -1.0]);
        let stats = h.stats().unwrap();
        assert_eq!(stats[1].1.min, -2.0);
        assert_eq!(stats[1].1.t_min, 2.0);
    }
}
