//! [`HistoryStream`]: a [`Sink`] that writes a run's rows to `history.csv`
//! and/or `history.parquet` in blocks as they come. A writer thread formats
//! and writes each full block while the run computes the next, so the files
//! are written on the second core while the step loop runs on the first.
//!
//! Two uses. A streamed run ([`HistoryStream::new`]) keeps no history: a
//! long run needs memory for a few blocks only, and the writer also merges
//! the summary's statistics block by block and keeps the last rows for
//! `failure.csv`. A run that keeps its whole history too
//! ([`HistoryStream::keeping_whole`], for its summary and figures) hands the
//! writer its recorded rows in place ([`LiveHistory::shared_rows`]): no copy,
//! no memory besides the history's own.
//!
//! The files are written under temporary names (`history.csv.tmp<PID>`),
//! finished by the writer thread once the run ends, and renamed into place
//! by [`HistoryStream::commit`], which a run that failed calls too: its rows
//! up to the failure are kept.

mod writer;

use crate::OutputFormat;
use crate::atomic_file::WriteError;
use crate::live_history::LiveHistory;
use std::path::{Path, PathBuf};
use std::sync::mpsc::{Receiver, SyncSender, sync_channel};
use std::thread::JoinHandle;
use vdsim::{ColumnStats, Gathered, History, Quantity, Sink};
use writer::{Block, Keeps, Rows, Writer};

/// Rows of one block: 8,192 (1.8 MB for the bicycle's 27 columns). Small
/// enough that the writer starts early and finishes soon after the run;
/// a Parquet row group is one block, or several of a history of few
/// columns (at most 2 MB of values).
pub const BLOCK_ROWS: usize = 1 << 13;

/// Blocks a streamed run holds at most: one filling, one being written, one
/// waiting.
const STREAM_BLOCKS: usize = 3;

/// The largest Parquet row group, bytes of values, in whole blocks (and at
/// least one: a row group of the bicycle's 27 columns is one block, 1.8 MB);
/// a row group is also at most a sixteenth of the run's rows (rounded up to
/// whole blocks), so that the writer's last row group is short. The writer
/// gathers a row group, reads it for the statistics and encodes it while it
/// is in the cache: 1e7 streamed rows took 4.4 s with 2 MB groups against
/// 5.0 s with 4 MB (128 KB pages), and 4.9 s against 5.9 s with 16 MB (1 MB
/// pages). A reader pays a little: pyarrow read two columns of the 2 MB
/// groups' file in 0.95 s, of the 4 MB groups' in 0.78 s.
pub(super) const GROUP_BYTES: usize = 2 << 20;

/// Rows of a streamed block moved into the row group's columns at a time
/// (14 KB of the bicycle's 27 columns).
pub(super) const TILE_ROWS: usize = 64;

/// Bytes of the CSV file's buffer: the header and pieces of few columns
/// gather in it; a larger piece is written from where it was formatted.
pub(super) const CSV_BUFFER_BYTES: usize = 64 << 10;

/// Rows of the sample of the states kept for the stability checks.
pub const SAMPLES: usize = 4096;

/// The writer thread and its two channels: full blocks in, emptied blocks
/// back.
struct Worker {
    full: Option<SyncSender<Rows>>,
    empty: Receiver<Block>,
    /// The statistics over every row, sent once the last rows are in
    /// (before the files are finished).
    stats: Receiver<Option<Vec<ColumnStats>>>,
    handle: JoinHandle<Writer>,
}

/// A sink that writes rows to the history files as they come (see the
/// module docs).
pub struct HistoryStream {
    dir: PathBuf,
    format: OutputFormat,
    keep_last: usize,
    columns: Vec<Quantity>,
    /// The block being filled.
    block: Block,
    /// Blocks made so far (at most [`STREAM_BLOCKS`]).
    blocks: usize,
    rows: usize,
    /// Rows handed to the writer so far.
    handed: usize,
    /// Every row, when the run keeps its whole history.
    whole: Option<LiveHistory>,
    /// Set by [`Sink::every_point_stats`] when the run thinned its rows.
    every_point: Option<Vec<ColumnStats>>,
    /// Whether the run thinned its rows (its statistics over every point
    /// are given, not those of the rows).
    thinned: bool,
    /// Whether the kept history took the writer's statistics.
    stats_from_writer: bool,
    /// `t` and the model's states at every `sample_every`-th row (at most
    /// about [`SAMPLES`] rows): what the stability checks along the run
    /// read, when no whole history is kept.
    samples: History,
    state_names: Vec<String>,
    state_at: Vec<usize>,
    sample_every: usize,
    sample_row: Vec<f64>,
    /// The last row seen (for the state sample's end).
    last_row: Vec<f64>,
    worker: Option<Worker>,
    /// The writer, once its thread has finished.
    done: Option<Writer>,
}

impl HistoryStream {
    /// A stream into `dir` in `format` that keeps no history: the last
    /// `keep_last` rows and a sample of the columns named `states` (the
    /// model's states).
    pub fn new(dir: &Path, format: OutputFormat, keep_last: usize, states: &[Quantity]) -> Self {
        HistoryStream {
            dir: dir.to_path_buf(),
            format,
            keep_last,
            columns: Vec::new(),
            block: Vec::new(),
            blocks: 0,
            rows: 0,
            handed: 0,
            whole: None,
            every_point: None,
            thinned: false,
            stats_from_writer: false,
            samples: History::new(),
            state_names: states.iter().map(|q| q.name.clone()).collect(),
            state_at: Vec::new(),
            sample_every: 1,
            sample_row: Vec::new(),
            last_row: Vec::new(),
            worker: None,
            done: None,
        }
    }

    /// A stream into `dir` in `format` that also keeps every row in a
    /// [`History`] ([`HistoryStream::history`]): the files are written
    /// while the run goes on, and the history is there for the summary and
    /// the figures after it.
    pub fn keeping_whole(dir: &Path, format: OutputFormat) -> Self {
        let mut stream = HistoryStream::new(dir, format, 0, &[]);
        stream.whole = Some(LiveHistory::new());
        stream
    }

    /// The whole history, for a stream that keeps it, once the run has
    /// finished.
    pub fn history(&self) -> Option<&History> {
        self.whole.as_ref().map(LiveHistory::history)
    }

    /// Counts a row the kept history took, and hands a block's worth of
    /// them over when there are.
    #[inline]
    fn kept_one_more(&mut self) {
        self.rows += 1;
        if self.rows - self.handed == BLOCK_ROWS {
            self.hand_over();
        }
    }

    /// Hands what is recorded since the last hand-over to the writer
    /// thread: a kept history's rows in place, or the full block (then takes
    /// an empty one: one the writer gave back, a new one while fewer than
    /// [`STREAM_BLOCKS`] exist, or else waits for the writer).
    fn hand_over(&mut self) {
        let Some(worker) = &self.worker else { return };
        let rows = match &self.whole {
            Some(whole) if self.handed < self.rows => Rows::Shared(whole.shared_rows(self.handed..self.rows)),
            Some(_) => return,
            None if self.block.is_empty() => return,
            None => {
                let next = match worker.empty.try_recv() {
                    Ok(b) => b,
                    Err(_) if self.blocks < STREAM_BLOCKS => {
                        self.blocks += 1;
                        Vec::with_capacity(BLOCK_ROWS * self.columns.len().max(1))
                    }
                    Err(_) => worker.empty.recv().unwrap_or_default(),
                };
                Rows::Block(std::mem::replace(&mut self.block, next))
            }
        };
        self.handed = self.rows;
        if worker.full.as_ref().is_none_or(|f| f.send(rows).is_err()) {
            // The thread is gone (it panicked): nothing more is written.
            self.worker = None;
        }
    }

    /// Hands the last rows over and tells the writer no more come.
    fn close(&mut self) {
        self.hand_over();
        if let Some(worker) = &mut self.worker {
            worker.full = None;
        }
    }

    /// Ends the writer thread after the last block.
    fn join(&mut self) {
        self.close();
        if let Some(worker) = self.worker.take() {
            self.done = worker.handle.join().ok();
        }
    }

    /// Waits until the writer has taken every row (it then finishes the
    /// files while the caller goes on; [`HistoryStream::commit`] waits for
    /// that and renames them). A kept history of every point then
    /// takes the statistics the writer merged block by block while the run
    /// went, so that [`History::stats`] need not compute them again after
    /// the run: they are the same figures ([`ColumnStats::merge`] of
    /// consecutive parts is exact).
    pub fn settle(&mut self) {
        self.close();
        let stats = match (&self.worker, &self.done) {
            (Some(worker), _) => worker.stats.recv().ok().flatten(),
            (None, Some(writer)) => writer.running.clone(),
            (None, None) => None,
        };
        let (Some(whole), Some(stats), false) = (&mut self.whole, stats, self.thinned) else { return };
        if !whole.is_empty() {
            whole.every_point_stats(&stats);
            self.stats_from_writer = true;
        }
    }

    /// Rows streamed so far.
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// `t` and the states at a sample of the rows (every row for short
    /// runs, about [`SAMPLES`] rows for long ones), and the last row; every
    /// row of a kept history.
    pub fn state_samples(&self) -> &History {
        self.history().filter(|h| !h.is_empty()).unwrap_or(&self.samples)
    }

    /// Waits for the writer thread to finish the files (it writes the last
    /// rows and the Parquet footer as soon as the run has ended) and renames
    /// them into place, with the rows written so far (all of them after a
    /// finished run, those up to the failure after a failed one). Returns
    /// the whole history if the stream kept it, or else a [`History`] of the
    /// last rows whose [`History::stats`] are the statistics over every
    /// row; or the first write error (then no file is left under its final
    /// name, nor under its temporary one).
    pub fn commit(mut self) -> Result<History, WriteError> {
        if self.columns.is_empty() {
            return Ok(History::new()); // the run never started: nothing to write
        }
        self.join();
        let Some(mut writer) = self.done.take() else {
            return Err(WriteError {
                path: self.dir.join("history"),
                source: std::io::Error::other("the history writer stopped"),
            });
        };
        writer.commit()?;
        if let Some(whole) = self.whole.take() {
            return Ok(whole.into_history());
        }
        let mut tail = History::from_columns(self.columns.clone(), writer.last_rows()).unwrap_or_default();
        let stats = self.every_point.take().or_else(|| writer.running.take()).unwrap_or_default();
        if !tail.is_empty() {
            tail.every_point_stats(&stats);
        }
        Ok(tail)
    }
}

impl Drop for HistoryStream {
    /// A stream dropped without [`HistoryStream::commit`] ends its thread and
    /// leaves no file (the writer's own drop removes them).
    fn drop(&mut self) {
        self.join();
    }
}

impl Sink for HistoryStream {
    fn begin(&mut self, columns: &[Quantity], points: usize) {
        self.columns = columns.to_vec();
        let width = columns.len().max(1);
        if let Some(whole) = &mut self.whole {
            whole.begin(columns, points);
        } else {
            self.state_at = std::iter::once(0)
                .chain(self.state_names.iter().filter_map(|n| columns.iter().position(|q| &q.name == n)))
                .collect();
            let sampled: Vec<Quantity> = self.state_at.iter().map(|&i| columns[i].clone()).collect();
            self.sample_every = points.div_ceil(SAMPLES).max(1);
            self.samples.begin(&sampled, points.div_ceil(self.sample_every) + 1);
            self.sample_row = vec![0.0; sampled.len()];
            self.last_row = vec![0.0; columns.len()];
        }
        if self.whole.is_none() {
            self.block = Vec::with_capacity(BLOCK_ROWS * width);
            self.blocks = 1;
        }
        // A kept history's hand-overs never wait: as many as the run has.
        let queue = if self.whole.is_some() { points.div_ceil(BLOCK_ROWS) + 2 } else { STREAM_BLOCKS };
        let (full, full_rx) = sync_channel::<Rows>(queue);
        let (empty_tx, empty) = sync_channel::<Block>(STREAM_BLOCKS);
        let (stats_tx, stats) = sync_channel(1);
        // A kept history's statistics too: the writer merges them block by
        // block while the run goes (see `HistoryStream::settle`).
        let keeps = Keeps { keep_last: self.keep_last, stats: true };
        let (dir, format, cols) = (self.dir.clone(), self.format, self.columns.clone());
        let handle = std::thread::spawn(move || {
            let mut writer = Writer::open(&dir, format, &cols, keeps, points);
            for rows in full_rx {
                match rows {
                    Rows::Shared(rows) => writer.write_shared(rows),
                    Rows::Block(block) => {
                        let mut block = writer.write_block(block);
                        block.clear();
                        let _ = empty_tx.try_send(block);
                    }
                }
            }
            let _ = stats_tx.send(writer.running.clone());
            writer.finish_files();
            writer
        });
        self.worker = Some(Worker { full: Some(full), empty, stats, handle });
    }

    #[inline]
    fn record(&mut self, row: &[f64]) {
        if let Some(whole) = &mut self.whole {
            whole.record(row);
            return self.kept_one_more();
        }
        if self.rows % self.sample_every == 0 {
            for (o, &i) in self.sample_row.iter_mut().zip(&self.state_at) {
                *o = row[i];
            }
            self.samples.record(&self.sample_row);
        }
        self.rows += 1;
        if self.worker.is_none() {
            return; // the writer is gone: nothing more is written, nor kept
        }
        self.block.extend_from_slice(row);
        if self.block.len() == BLOCK_ROWS * row.len() {
            self.last_row.copy_from_slice(row);
            self.hand_over();
        }
    }

    /// A kept history takes each value straight into its column; a streamed
    /// run's block takes the row.
    #[inline]
    fn record_gathered(&mut self, row: &Gathered<'_>, scratch: &mut [f64]) {
        if let Some(whole) = &mut self.whole {
            whole.record_gathered(row, scratch);
            return self.kept_one_more();
        }
        self.record(row.write(scratch));
    }

    fn every_point_stats(&mut self, stats: &[ColumnStats]) {
        self.thinned = true;
        match &mut self.whole {
            Some(whole) => whole.every_point_stats(stats),
            None => self.every_point = Some(stats.to_vec()),
        }
    }

    /// Hands the last block over (the writer finishes it while the caller
    /// goes on; [`HistoryStream::commit`] waits for it); the last row joins
    /// the state sample (the checks look at the end).
    fn finish(&mut self) {
        if let Some(whole) = &mut self.whole {
            whole.finish();
        } else {
            let width = self.columns.len().max(1);
            if self.block.len() >= width {
                let last = &self.block[self.block.len() - width..];
                self.last_row.copy_from_slice(last);
            }
            if self.rows > 0 && (self.rows - 1) % self.sample_every != 0 {
                for (o, &i) in self.sample_row.iter_mut().zip(&self.state_at) {
                    *o = self.last_row[i];
                }
                self.samples.record(&self.sample_row);
            }
        }
        self.close();
    }
}

#[cfg(test)]
mod tests;
