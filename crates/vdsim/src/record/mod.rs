//! Recorders: where the points of a run go. [`Sink`] is the output trait;
//! [`History`] keeps every signal of every point, by column, preallocated.

mod history;
mod stats;

pub use history::History;
pub use stats::ColumnStats;

use crate::quantity::Quantity;

/// Receives the points of a run, in time order.
pub trait Sink {
    /// Called once before the first point: the state and signal columns, and how
    /// many points will come (so storage can be allocated once).
    fn begin(&mut self, states: &[Quantity], signals: &[Quantity], points: usize);

    /// One point: time `t` (s), state `x` and signal values, in the orders given
    /// to [`Sink::begin`].
    fn record(&mut self, t: f64, x: &[f64], signals: &[f64]);
}
