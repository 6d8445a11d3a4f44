//! Recorders: where the points of a run go. [`Sink`] is the output trait;
//! [`History`] keeps every signal of every point, by column, preallocated.

mod history;
mod stats;

pub use history::History;
pub use stats::ColumnStats;

use crate::quantity::Quantity;

/// Receives the points of a run, in time order.
pub trait Sink {
    /// Called once before the first point: the columns (`t` first), and about
    /// how many points will come (so storage can be allocated once).
    fn begin(&mut self, columns: &[Quantity], points: usize);

    /// One point: a value per column, in the order given to [`Sink::begin`].
    fn record(&mut self, row: &[f64]);
}
