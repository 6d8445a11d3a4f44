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

use crate::OutputFormat;
use crate::atomic_file::{PendingGuard, WriteError, pending, reuse_or_create, temporary_name};
use crate::csv_helper::{CsvHelper, RowMajor, RowSource};
use crate::history_parquet::ParquetRows;
use crate::live_history::{LiveHistory, SharedRows};
use std::fs::File;
use std::io::{BufWriter, Seek, Write};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::mpsc::{Receiver, SyncSender, sync_channel};
use std::thread::JoinHandle;
use vdsim::{ColumnStats, Gathered, History, Quantity, Sink};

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
const GROUP_BYTES: usize = 2 << 20;

/// Rows of a streamed block moved into the row group's columns at a time
/// (14 KB of the bicycle's 27 columns).
const TILE_ROWS: usize = 64;

/// Bytes of the CSV file's buffer: the header and pieces of few columns
/// gather in it; a larger piece is written from where it was formatted.
const CSV_BUFFER_BYTES: usize = 64 << 10;

/// Rows of the sample of the states kept for the stability checks.
pub const SAMPLES: usize = 4096;

/// A block of rows, row by row: `width` values per row, the columns in order.
type Block = Vec<f64>;

/// What the writer thread is handed.
enum Rows {
    /// A streamed run's block (given back emptied).
    Block(Block),
    /// Rows of a kept history, read where they are.
    Shared(SharedRows),
}

/// One output file being written.
struct Output<W> {
    /// The final name.
    path: PathBuf,
    /// The temporary name it is written under.
    tmp: PathBuf,
    writer: W,
    _pending: PendingGuard,
}

/// What the writer thread owns: the open files, the statistics, the last
/// rows, the first error.
struct Writer {
    csv: Option<Output<BufWriter<File>>>,
    /// The CSV lines' second formatting thread.
    csv_helper: Option<CsvHelper>,
    parquet: Option<Output<ParquetRows<File>>>,
    /// The temporary files, removed unless committed.
    tmps: Vec<PathBuf>,
    width: usize,
    keep_last: usize,
    /// Whether to merge the statistics of the rows written.
    stats: bool,
    /// The statistics of every row so far, merged block by block.
    running: Option<Vec<ColumnStats>>,
    /// The rows of the Parquet row group being gathered, column by column
    /// (from blocks), or in place (from a kept history).
    group: Vec<Vec<f64>>,
    shared_group: Option<SharedRows>,
    /// Rows per Parquet row group.
    group_rows: usize,
    /// The last `keep_last` rows, a ring of whole rows (`ring_len` of them,
    /// the next written at `ring_next`).
    ring: Vec<f64>,
    ring_next: usize,
    ring_len: usize,
    /// Files written to the end, waiting to be renamed into place: the
    /// temporary name, the final one, and the temporary's registration.
    finished: Vec<(PathBuf, PathBuf, PendingGuard)>,
    error: Option<WriteError>,
    committed: bool,
}

/// What the writer keeps besides the files: the last `keep_last` rows and,
/// with `stats`, the statistics over every row.
#[derive(Clone, Copy)]
struct Keeps {
    keep_last: usize,
    stats: bool,
}

impl Writer {
    /// Opens the temporary files of `format` in `dir` and writes the CSV
    /// header; Parquet row groups sized for about `points` rows. An earlier
    /// run's history files there are removed now, on this thread while the
    /// run goes, rather than when the new ones are renamed into place
    /// (removing a large file takes milliseconds, see
    /// [`crate::atomic_file::replace`]).
    fn open(dir: &Path, format: OutputFormat, columns: &[Quantity], keeps: Keeps, points: usize) -> Writer {
        let width = columns.len();
        let most = (GROUP_BYTES / (8 * width.max(1)) / BLOCK_ROWS).max(1) * BLOCK_ROWS;
        let group_rows = points.div_ceil(16).next_multiple_of(BLOCK_ROWS).clamp(BLOCK_ROWS, most);
        let mut w = Writer {
            csv: None,
            csv_helper: format.csv().then(CsvHelper::new),
            parquet: None,
            tmps: Vec::new(),
            width,
            keep_last: keeps.keep_last,
            stats: keeps.stats,
            running: None,
            group: vec![Vec::new(); width],
            shared_group: None,
            group_rows,
            ring: vec![0.0; keeps.keep_last * width],
            ring_next: 0,
            ring_len: 0,
            finished: Vec::new(),
            error: None,
            committed: false,
        };
        let names: Vec<&str> = columns.iter().map(|q| q.name.as_str()).collect();
        if format.csv() {
            let path = dir.join("history.csv");
            let tmp = temporary_name(&path);
            let guard = pending(&tmp);
            w.tmps.push(tmp.clone());
            match reuse_or_create(&path, &tmp).and_then(|f| {
                // The formatted pieces (about 1 MB of lines for the bicycle)
                // are larger than the buffer, so they go to the file as they
                // are rather than copied into it first.
                let mut b = BufWriter::with_capacity(CSV_BUFFER_BYTES, f);
                writeln!(b, "{}", names.join(","))?;
                Ok(b)
            }) {
                Ok(b) => w.csv = Some(Output { path, tmp, writer: b, _pending: guard }),
                Err(e) => w.fail(&path, e),
            }
        }
        if format.parquet() {
            let path = dir.join("history.parquet");
            let tmp = temporary_name(&path);
            let guard = pending(&tmp);
            w.tmps.push(tmp.clone());
            match reuse_or_create(&path, &tmp).and_then(|f| ParquetRows::begin(columns, f)) {
                Ok(b) => w.parquet = Some(Output { path, tmp, writer: b, _pending: guard }),
                Err(e) => w.fail(&path, e),
            }
        }
        w
    }

    /// Records the first error; later writes are skipped.
    fn fail(&mut self, path: &Path, source: std::io::Error) {
        if self.error.is_none() {
            self.error = Some(WriteError { path: path.to_path_buf(), source });
        }
    }

    /// Merges the block's statistics, keeps its last rows, writes it: the
    /// CSV rows at once, the Parquet rows into the row group being gathered
    /// (written when full). Gives the block back.
    fn write_block(&mut self, block: Block) -> Block {
        let width = self.width;
        let n = block.len() / width.max(1);
        if n == 0 {
            return block;
        }
        let gathered = self.group[0].len();
        // Column by column within tiles of rows that stay in the L1 cache
        // (4.7 s against 5.3 s for 1e7 rows): the block is read once, not
        // once per column.
        for tile in block.chunks(TILE_ROWS * width) {
            for (c, column) in self.group.iter_mut().enumerate() {
                column.extend(tile.chunks_exact(width).map(|row| row[c]));
            }
        }
        if self.stats {
            let t = &self.group[0][gathered..];
            let part = self.group[1..].iter().map(|c| ColumnStats::of(t, &c[gathered..])).collect();
            self.merge_stats(part);
        }
        for row in block.chunks_exact(width).skip(n.saturating_sub(self.keep_last)) {
            let at = self.ring_next * width;
            self.ring[at..at + width].copy_from_slice(row);
            self.ring_next = (self.ring_next + 1) % self.keep_last;
            self.ring_len = (self.ring_len + 1).min(self.keep_last);
        }
        if self.parquet.is_none() {
            self.group.iter_mut().for_each(Vec::clear);
        } else if self.group[0].len() >= self.group_rows {
            self.write_group();
        }
        let source = Arc::new(RowMajor { values: block, width });
        self.write_csv(source.clone());
        // The helper has let go of it once its pieces are written.
        Arc::try_unwrap(source).map(|b| b.values).unwrap_or_default()
    }

    /// Writes the rows of `source` to the CSV file, formatted on this thread
    /// and the helper.
    fn write_csv(&mut self, source: Arc<dyn RowSource>) {
        if self.error.is_some() {
            return;
        }
        if let (Some(out), Some(helper)) = (&mut self.csv, &self.csv_helper) {
            if let Err(e) = helper.write(source, &mut out.writer) {
                let path = out.path.clone();
                self.fail(&path, e);
            }
        }
    }

    /// Merges the statistics `part` of the rows that follow those so far.
    fn merge_stats(&mut self, part: Vec<ColumnStats>) {
        self.running = Some(match self.running.take() {
            None => part,
            Some(before) => before.into_iter().zip(part).map(|(a, b)| a.merge(b)).collect(),
        });
    }

    /// Writes the gathered Parquet rows as one row group.
    fn write_group(&mut self) {
        let shared = self.shared_group.take();
        if shared.as_ref().map_or(self.group.first().is_none_or(Vec::is_empty), SharedRows::is_empty) {
            return;
        }
        if let (None, Some(out)) = (&self.error, &mut self.parquet) {
            let written = match &shared {
                Some(rows) => out.writer.write_shared(rows),
                None => {
                    // The gathered columns become the pages; the next group
                    // gathers into new ones.
                    let fresh = (0..self.width).map(|_| Vec::with_capacity(self.group_rows)).collect();
                    out.writer.write_owned(std::mem::replace(&mut self.group, fresh))
                }
            };
            if let Err(e) = written {
                let path = out.path.clone();
                self.fail(&path, e);
            }
        }
        self.group.iter_mut().for_each(Vec::clear);
    }

    /// Writes rows of a kept history: the CSV rows at once, the Parquet
    /// rows joined to the row group being gathered (written when full).
    fn write_shared(&mut self, rows: SharedRows) {
        if rows.is_empty() {
            return;
        }
        if self.stats {
            let t = rows.column(0);
            let part = (1..rows.width()).map(|c| ColumnStats::of(t, rows.column(c))).collect();
            self.merge_stats(part);
        }
        self.write_csv(Arc::new(rows.clone()));
        if self.parquet.is_none() {
            return;
        }
        let joined = self.shared_group.as_mut().is_some_and(|group| group.join(&rows));
        if !joined {
            self.write_group();
            self.shared_group = Some(rows);
        }
        if self.shared_group.as_ref().is_some_and(|g| g.len() >= self.group_rows) {
            self.write_group();
        }
    }

    /// The last rows, oldest first, column by column.
    fn last_rows(&self) -> Vec<Vec<f64>> {
        let ring = self.keep_last.max(1);
        let first = (self.ring_next + ring - self.ring_len) % ring;
        (0..self.width)
            .map(|c| (0..self.ring_len).map(|j| self.ring[((first + j) % ring) * self.width + c]).collect())
            .collect()
    }

    /// Finishes the files: the last row group, the Parquet footer, the
    /// buffers flushed and the files closed (under their temporary names).
    /// The writer thread does this once the run's last rows are in, while
    /// the run's caller goes on; [`Writer::commit`] if it has not.
    fn finish_files(&mut self) {
        self.write_group();
        // A file written over an earlier run's is cut to what was written.
        let cut = |mut f: File| f.stream_position().and_then(|end| f.set_len(end));
        if let Some(out) = self.csv.take() {
            match out.writer.into_inner().map_err(|e| e.into_error()).and_then(cut) {
                Ok(()) => self.finished.push((out.tmp, out.path, out._pending)),
                Err(e) => self.fail(&out.path, e),
            }
        }
        if let Some(out) = self.parquet.take() {
            match out.writer.into_inner().and_then(cut) {
                Ok(()) => self.finished.push((out.tmp, out.path, out._pending)),
                Err(e) => self.fail(&out.path, e),
            }
        }
    }

    /// Finishes the files (if not yet) and renames them into place (not
    /// forced to disk, as [`crate::atomic_file::write_atomic`]); on any
    /// error removes them and returns it.
    fn commit(&mut self) -> Result<(), WriteError> {
        self.finish_files();
        if let Some(e) = self.error.take() {
            return Err(e);
        }
        for (tmp, path, _pending) in &self.finished {
            crate::atomic_file::replace(tmp, path).map_err(|source| WriteError { path: path.clone(), source })?;
        }
        self.committed = true;
        Ok(())
    }
}

impl Drop for Writer {
    /// Files not committed (a failed write, a stream dropped) are removed.
    fn drop(&mut self) {
        if !self.committed {
            for tmp in &self.tmps {
                let _ = std::fs::remove_file(tmp);
            }
        }
    }
}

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
mod tests {
    use super::*;

    fn columns() -> Vec<Quantity> {
        vec![Quantity::new("t", "s", "time"), Quantity::new("x", "m", "x"), Quantity::new("v", "m/s", "v")]
    }

    fn row(k: usize) -> [f64; 3] {
        let t = k as f64 * 1e-3;
        [t, (t * 7.0).sin() * 1e3 + if k == 100_003 { 5e6 } else { 0.0 }, -(t * 3.0).cos()]
    }

    #[test]
    fn streamed_files_equal_the_whole_historys_across_blocks() {
        let n = 2 * BLOCK_ROWS + 4321;
        let mut whole = History::new();
        whole.begin(&columns(), n);
        let dir = tempfile::tempdir().unwrap();
        let mut stream = HistoryStream::new(dir.path(), OutputFormat::Both, 50, &columns()[1..2]);
        stream.begin(&columns(), n);
        for k in 0..n {
            whole.record(&row(k));
            stream.record(&row(k));
        }
        stream.finish();
        assert_eq!(stream.state_samples().columns().len(), 2, "t and the state x");
        assert_eq!(stream.state_samples().column("t").unwrap().last(), Some(&row(n - 1)[0]), "the last row sampled");
        let tail = stream.commit().unwrap();
        let mut expected = Vec::new();
        crate::write_history_to(&whole, &mut expected).unwrap();
        assert_eq!(std::fs::read(dir.path().join("history.csv")).unwrap(), expected);
        let back = crate::read_history_parquet(&dir.path().join("history.parquet")).unwrap();
        assert_eq!(back.column("x").unwrap(), whole.column("x").unwrap());
        assert_eq!(tail.len(), 50);
        assert_eq!(tail.column("t").unwrap(), &whole.column("t").unwrap()[n - 50..]);
        assert_eq!(tail.stats(), whole.stats(), "statistics over every row, the peak in the second block");
        let names: Vec<String> =
            std::fs::read_dir(dir.path()).unwrap().map(|e| e.unwrap().file_name().into_string().unwrap()).collect();
        assert!(!names.iter().any(|n| n.contains(".tmp")), "{names:?}");
    }

    #[test]
    fn a_kept_history_takes_the_statistics_the_writer_merged_and_they_are_its_own() {
        let n = 3 * BLOCK_ROWS + 77;
        let mut whole = History::new();
        whole.begin(&columns(), n);
        let dir = tempfile::tempdir().unwrap();
        let mut stream = HistoryStream::keeping_whole(dir.path(), OutputFormat::Parquet);
        stream.begin(&columns(), n);
        for k in 0..n {
            // A NaN in the first block, the peak (row 100,003 is past n) moved
            // into the third: merges across blocks decide both.
            let mut r = row(k);
            if k == 17 {
                r[2] = f64::NAN;
            }
            if k == 2 * BLOCK_ROWS + 5 {
                r[1] = 4e6;
            }
            whole.record(&r);
            stream.record(&r);
        }
        stream.finish();
        stream.settle();
        assert!(stream.stats_from_writer, "the writer's statistics handed over");
        assert_eq!(stream.history().unwrap().stats(), whole.stats());
        let kept = stream.commit().unwrap();
        assert_eq!(kept.stats(), whole.stats());
        assert_eq!(kept.stats().unwrap()[0].1.t_max, whole.column("t").unwrap()[2 * BLOCK_ROWS + 5]);
    }

    #[test]
    fn a_thinned_runs_statistics_over_every_point_stay_those() {
        let dir = tempfile::tempdir().unwrap();
        let mut stream = HistoryStream::keeping_whole(dir.path(), OutputFormat::Parquet);
        stream.begin(&columns(), 10);
        for k in 0..10 {
            stream.record(&row(k));
        }
        let every = vec![ColumnStats { min: -9.0, t_min: 0.5, max: 9.0, t_max: 0.25, final_value: 1.0 }; 2];
        stream.every_point_stats(&every);
        stream.finish();
        stream.settle();
        let stats: Vec<ColumnStats> = stream.history().unwrap().stats().unwrap().into_iter().map(|s| s.1).collect();
        assert_eq!(stats, every);
        assert!(!stream.stats_from_writer);
    }

    #[test]
    fn a_stream_dropped_without_commit_leaves_no_file() {
        let dir = tempfile::tempdir().unwrap();
        let mut stream = HistoryStream::new(dir.path(), OutputFormat::Both, 50, &[]);
        stream.begin(&columns(), 10);
        stream.record(&row(0));
        drop(stream);
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
    }

    #[test]
    fn a_kept_history_is_written_while_recorded_and_returned_whole() {
        let n = 3 * BLOCK_ROWS + 77;
        let mut whole = History::new();
        whole.begin(&columns(), n);
        let dir = tempfile::tempdir().unwrap();
        // An earlier run's files, longer than this run's: written over, cut.
        std::fs::write(dir.path().join("history.csv"), "an earlier run's\n".repeat(200_000)).unwrap();
        std::fs::write(dir.path().join("history.parquet"), vec![7u8; 3 << 20]).unwrap();
        let mut stream = HistoryStream::keeping_whole(dir.path(), OutputFormat::Both);
        stream.begin(&columns(), n / 2); // fewer than come: the history grows
        for k in 0..n {
            whole.record(&row(k));
            stream.record(&row(k));
        }
        stream.finish();
        assert_eq!(stream.history().map(History::len), Some(n));
        let kept = stream.commit().unwrap();
        assert_eq!(kept.column("x"), whole.column("x"));
        assert_eq!(kept.stats(), whole.stats());
        let mut expected = Vec::new();
        crate::write_history_to(&whole, &mut expected).unwrap();
        assert_eq!(std::fs::read(dir.path().join("history.csv")).unwrap(), expected, "replaced, bit for bit");
        let back = crate::read_history_parquet(&dir.path().join("history.parquet")).unwrap();
        for name in ["t", "x", "v"] {
            assert_eq!(back.column(name), whole.column(name), "{name}");
        }
        let names: Vec<String> =
            std::fs::read_dir(dir.path()).unwrap().map(|e| e.unwrap().file_name().into_string().unwrap()).collect();
        assert!(!names.iter().any(|n| n.contains(".tmp")), "{names:?}");
    }
}
