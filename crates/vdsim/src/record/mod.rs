//! Recorders: where the points of a run go. [`Sink`] is the output trait;
//! [`History`] keeps every signal of every point, by column, preallocated.

mod gathered;
mod history;
mod recording;
mod stats;

pub use gathered::{Gathered, Slots};
pub use history::{History, SharedBlock};
pub use recording::{Recording, RunningStats};
pub use stats::ColumnStats;

use crate::quantity::Quantity;

/// Receives the points of a run, in time order.
pub trait Sink {
    /// Called once before the first point: the columns (`t` first), and about
    /// how many points will come (so storage can be allocated once).
    fn begin(&mut self, columns: &[Quantity], points: usize);

    /// One point: a value per column, in the order given to [`Sink::begin`].
    fn record(&mut self, row: &[f64]);

    /// One point given by where its values are ([`Gathered`]): the same
    /// point as [`Sink::record`] of the row [`Gathered::write`] makes. A sink
    /// that keeps columns can take each value straight to its place, in one
    /// pass instead of two. `scratch` is a buffer of at least
    /// [`Gathered::width`] values the caller lends. Default: writes the row
    /// into `scratch` and records it.
    #[inline(always)]
    fn record_gathered(&mut self, row: &Gathered<'_>, scratch: &mut [f64]) {
        self.record(row.write(scratch));
    }

    /// Called once after the last point, whether the run ended or failed
    /// (a streaming sink flushes here). Default: nothing.
    fn finish(&mut self) {}

    /// When the run recorded fewer points than it computed
    /// (`simulation.record_every`) or fewer columns (`simulation.record`):
    /// the statistics of each recorded column but `t` over every computed
    /// point, called before [`Sink::finish`]. Default: ignored.
    fn every_point_stats(&mut self, _stats: &[ColumnStats]) {}
}
