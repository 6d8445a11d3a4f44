//! [`HistoryStream`]: a [`Sink`] that writes a run's rows to `history.csv`
//! and/or `history.parquet` in blocks as they come, instead of keeping the
//! whole history, so a long run needs memory for a few blocks only. A
//! writer thread formats and writes each full block while the run computes
//! the next; it also merges the summary's statistics block by block and
//! keeps the last rows for `failure.csv`.
//!
//! The files are written under temporary names (`history.csv.tmp<PID>`) and
//! renamed into place by [`HistoryStream::commit`], which a run that failed
//! calls too: its rows up to the failure are kept.

use crate::OutputFormat;
use crate::atomic_file::{PendingGuard, WriteError, pending, temporary_name};
use crate::history_csv::write_rows;
use crate::history_parquet::ParquetRows;
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::mpsc::{Receiver, SyncSender, sync_channel};
use std::thread::JoinHandle;
use vdsim::{ColumnStats, History, Quantity, Sink};

/// Rows of one block: 65,536 (14 MB for the bicycle's 27 columns; a run
/// holds three: one filling, one being written, one spare).
pub const BLOCK_ROWS: usize = 1 << 16;

/// Rows of the sample of the states kept for the stability checks.
pub const SAMPLES: usize = 4096;

/// A block of rows, column by column (`block[c]` holds column c's rows).
type Block = Vec<Vec<f64>>;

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
    parquet: Option<Output<ParquetRows<BufWriter<File>>>>,
    /// The temporary files, removed unless committed.
    tmps: Vec<PathBuf>,
    width: usize,
    keep_last: usize,
    /// The statistics of every row so far, merged block by block.
    running: Option<Vec<ColumnStats>>,
    /// The last `keep_last` rows, a ring of whole rows (`ring_len` of them,
    /// the next written at `ring_next`).
    ring: Vec<f64>,
    ring_next: usize,
    ring_len: usize,
    error: Option<WriteError>,
    committed: bool,
}

impl Writer {
    /// Opens the temporary files of `format` in `dir` and writes the CSV
    /// header.
    fn open(dir: &Path, format: OutputFormat, columns: &[Quantity], keep_last: usize) -> Writer {
        let mut w = Writer {
            csv: None,
            parquet: None,
            tmps: Vec::new(),
            width: columns.len(),
            keep_last,
            running: None,
            ring: vec![0.0; keep_last * columns.len()],
            ring_next: 0,
            ring_len: 0,
            error: None,
            committed: false,
        };
        let names: Vec<&str> = columns.iter().map(|q| q.name.as_str()).collect();
        if format.csv() {
            let path = dir.join("history.csv");
            let tmp = temporary_name(&path);
            let guard = pending(&tmp);
            w.tmps.push(tmp.clone());
            match File::create(&tmp).and_then(|f| {
                let mut b = BufWriter::with_capacity(1 << 20, f);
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
            match File::create(&tmp).and_then(|f| ParquetRows::begin(columns, BufWriter::with_capacity(1 << 20, f))) {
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

    /// Merges the block's statistics, keeps its last rows, writes it.
    fn write_block(&mut self, block: &Block) {
        let n = block.first().map_or(0, Vec::len);
        if n == 0 {
            return;
        }
        let t = &block[0];
        let part: Vec<ColumnStats> = block[1..].iter().map(|c| ColumnStats::of(t, c)).collect();
        self.running = Some(match self.running.take() {
            None => part,
            Some(before) => before.into_iter().zip(part).map(|(a, b)| a.merge(b)).collect(),
        });
        if self.keep_last > 0 {
            for k in n.saturating_sub(self.keep_last)..n {
                let at = self.ring_next * self.width;
                for (c, column) in block.iter().enumerate() {
                    self.ring[at + c] = column[k];
                }
                self.ring_next = (self.ring_next + 1) % self.keep_last;
                self.ring_len = (self.ring_len + 1).min(self.keep_last);
            }
        }
        if self.error.is_some() {
            return;
        }
        let columns: Vec<&[f64]> = block.iter().map(Vec::as_slice).collect();
        let mut failed = None;
        if let Some(out) = &mut self.csv {
            if let Err(e) = write_rows(&columns, 0..n, &mut out.writer) {
                failed = Some((out.path.clone(), e));
            }
        }
        if let Some(out) = &mut self.parquet {
            if let Err(e) = out.writer.write(&columns) {
                failed.get_or_insert((out.path.clone(), e));
            }
        }
        if let Some((path, e)) = failed {
            self.fail(&path, e);
        }
    }

    /// The last rows, oldest first, column by column.
    fn last_rows(&self) -> Block {
        let ring = self.keep_last.max(1);
        let first = (self.ring_next + ring - self.ring_len) % ring;
        (0..self.width)
            .map(|c| (0..self.ring_len).map(|j| self.ring[((first + j) % ring) * self.width + c]).collect())
            .collect()
    }

    /// Finishes the files and renames them into place; on any error removes
    /// them and returns it.
    fn commit(&mut self) -> Result<(), WriteError> {
        let mut renames = Vec::new();
        if let Some(out) = self.csv.take() {
            match out.writer.into_inner().map_err(|e| e.into_error()).and_then(|f| f.sync_all()) {
                Ok(()) => renames.push((out.tmp, out.path)),
                Err(e) => self.fail(&out.path, e),
            }
        }
        if let Some(out) = self.parquet.take() {
            let done = out
                .writer
                .into_inner()
                .and_then(|w| w.into_inner().map_err(|e| e.into_error()))
                .and_then(|f| f.sync_all());
            match done {
                Ok(()) => renames.push((out.tmp, out.path)),
                Err(e) => self.fail(&out.path, e),
            }
        }
        if let Some(e) = self.error.take() {
            return Err(e);
        }
        for (tmp, path) in &renames {
            std::fs::rename(tmp, path).map_err(|source| WriteError { path: path.clone(), source })?;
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
    full: SyncSender<Block>,
    empty: Receiver<Block>,
    handle: JoinHandle<Writer>,
}

/// A sink that streams rows to the history files (see the module docs).
pub struct HistoryStream {
    dir: PathBuf,
    format: OutputFormat,
    keep_last: usize,
    columns: Vec<Quantity>,
    /// The block being filled.
    block: Block,
    rows: usize,
    /// Set by [`Sink::every_point_stats`] when the run thinned its rows.
    every_point: Option<Vec<ColumnStats>>,
    /// `t` and the model's states at every `sample_every`-th row (at most
    /// about [`SAMPLES`] rows): what the stability checks along the run read.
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
    /// A stream into `dir` in `format`, keeping the last `keep_last` rows
    /// and a sample of the columns named `states` (the model's states).
    pub fn new(dir: &Path, format: OutputFormat, keep_last: usize, states: &[Quantity]) -> Self {
        HistoryStream {
            dir: dir.to_path_buf(),
            format,
            keep_last,
            columns: Vec::new(),
            block: Vec::new(),
            rows: 0,
            every_point: None,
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

    /// Hands the full block to the writer thread and takes an empty one
    /// back (a new one only while fewer than three exist).
    fn flush_block(&mut self) {
        if self.block.first().is_none_or(Vec::is_empty) {
            return;
        }
        let Some(worker) = &self.worker else { return };
        let next = worker.empty.try_recv().unwrap_or_else(|_| vec![Vec::with_capacity(BLOCK_ROWS); self.columns.len()]);
        let full = std::mem::replace(&mut self.block, next);
        if worker.full.send(full).is_err() {
            // The thread is gone (it panicked): nothing more is written.
            self.worker = None;
        }
    }

    /// Ends the writer thread after the last block.
    fn join(&mut self) {
        self.flush_block();
        if let Some(worker) = self.worker.take() {
            drop(worker.full);
            self.done = worker.handle.join().ok();
        }
    }

    /// Rows streamed so far.
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// `t` and the states at a sample of the rows (every row for short
    /// runs, about [`SAMPLES`] rows for long ones), and the last row.
    pub fn state_samples(&self) -> &History {
        &self.samples
    }

    /// Finishes the files (the footer of the Parquet file) and renames them
    /// into place, with the rows written so far (all of them after a
    /// finished run, those up to the failure after a failed one). Returns a
    /// [`History`] of the last rows, whose [`History::stats`] are the
    /// statistics over every row; or the first write error (then no file is
    /// left under its final name, nor under its temporary one).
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
        self.state_at = std::iter::once(0)
            .chain(self.state_names.iter().filter_map(|n| columns.iter().position(|q| &q.name == n)))
            .collect();
        let sampled: Vec<Quantity> = self.state_at.iter().map(|&i| columns[i].clone()).collect();
        self.sample_every = points.div_ceil(SAMPLES).max(1);
        self.samples.begin(&sampled, points.div_ceil(self.sample_every) + 1);
        self.sample_row = vec![0.0; sampled.len()];
        self.last_row = vec![0.0; columns.len()];
        self.block = vec![Vec::with_capacity(BLOCK_ROWS); columns.len()];
        let (full, full_rx) = sync_channel::<Block>(1);
        let (empty_tx, empty) = sync_channel::<Block>(2);
        let (dir, format, keep_last, cols) = (self.dir.clone(), self.format, self.keep_last, self.columns.clone());
        let handle = std::thread::spawn(move || {
            let mut writer = Writer::open(&dir, format, &cols, keep_last);
            for mut block in full_rx {
                writer.write_block(&block);
                block.iter_mut().for_each(Vec::clear);
                let _ = empty_tx.try_send(block);
            }
            writer
        });
        self.worker = Some(Worker { full, empty, handle });
    }

    #[inline]
    fn record(&mut self, row: &[f64]) {
        for (column, &v) in self.block.iter_mut().zip(row) {
            column.push(v);
        }
        if self.rows % self.sample_every == 0 {
            for (o, &i) in self.sample_row.iter_mut().zip(&self.state_at) {
                *o = row[i];
            }
            self.samples.record(&self.sample_row);
        }
        self.rows += 1;
        if self.block[0].len() == BLOCK_ROWS {
            self.last_row.copy_from_slice(row);
            self.flush_block();
        }
    }

    fn every_point_stats(&mut self, stats: &[ColumnStats]) {
        self.every_point = Some(stats.to_vec());
    }

    /// Writes the last block; the last row joins the state sample (the checks
    /// look at the end).
    fn finish(&mut self) {
        if let Some(last) = self.block.first().filter(|c| !c.is_empty()).map(|c| c.len() - 1) {
            for (o, c) in self.last_row.iter_mut().zip(&self.block) {
                *o = c[last];
            }
        }
        if self.rows > 0 && (self.rows - 1) % self.sample_every != 0 {
            for (o, &i) in self.sample_row.iter_mut().zip(&self.state_at) {
                *o = self.last_row[i];
            }
            self.samples.record(&self.sample_row);
        }
        self.join();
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
    fn a_stream_dropped_without_commit_leaves_no_file() {
        let dir = tempfile::tempdir().unwrap();
        let mut stream = HistoryStream::new(dir.path(), OutputFormat::Both, 50, &[]);
        stream.begin(&columns(), 10);
        stream.record(&row(0));
        drop(stream);
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
    }
}
