//! [`HistoryStream`]: a [`Sink`] that writes a run's rows to `history.csv`
//! and/or `history.parquet` in blocks as they come, instead of keeping the
//! whole history, so a long run needs memory for one block only. The
//! summary's statistics are accumulated on the fly, and the last rows are
//! kept for `failure.csv`.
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
use vdsim::{ColumnStats, History, Quantity, Sink};

/// Rows kept in memory between writes: 65,536 (14 MB for the bicycle's 27
/// columns).
pub const BLOCK_ROWS: usize = 1 << 16;

/// Rows of the sample of the states kept for the stability checks.
pub const SAMPLES: usize = 4096;

/// One output file being written.
struct Output<W> {
    /// The final name.
    path: PathBuf,
    /// The temporary name it is written under.
    tmp: PathBuf,
    writer: Option<W>,
    _pending: PendingGuard,
}

/// A sink that streams rows to the history files (see the module docs).
pub struct HistoryStream {
    dir: PathBuf,
    format: OutputFormat,
    keep_last: usize,
    columns: Vec<Quantity>,
    /// The block, column by column (`block[c]` holds column c's rows).
    block: Vec<Vec<f64>>,
    rows: usize,
    /// The statistics of every row so far, merged block by block.
    running: Option<Vec<ColumnStats>>,
    /// Set by [`Sink::every_point_stats`] when the run thinned its rows.
    every_point: Option<Vec<ColumnStats>>,
    /// The last `keep_last` rows, a ring of whole rows (`ring_len` of them,
    /// the next written at `ring_next`).
    ring: Vec<f64>,
    ring_next: usize,
    ring_len: usize,
    /// `t` and the model's states at every `sample_every`-th row (at most
    /// about [`SAMPLES`] rows): what the stability checks along the run read.
    samples: History,
    state_names: Vec<String>,
    state_at: Vec<usize>,
    sample_every: usize,
    sample_row: Vec<f64>,
    csv: Option<Output<BufWriter<File>>>,
    parquet: Option<Output<ParquetRows<BufWriter<File>>>>,
    error: Option<WriteError>,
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
            running: None,
            every_point: None,
            samples: History::new(),
            state_names: states.iter().map(|q| q.name.clone()).collect(),
            state_at: Vec::new(),
            sample_every: 1,
            sample_row: Vec::new(),
            ring: Vec::new(),
            ring_next: 0,
            ring_len: 0,
            csv: None,
            parquet: None,
            error: None,
        }
    }

    /// Records the first error; later writes are skipped.
    fn fail(&mut self, path: &Path, source: std::io::Error) {
        if self.error.is_none() {
            self.error = Some(WriteError { path: path.to_path_buf(), source });
        }
    }

    /// Opens the temporary files and writes the CSV header.
    fn open(&mut self) {
        let names: Vec<&str> = self.columns.iter().map(|q| q.name.as_str()).collect();
        if self.format.csv() {
            let path = self.dir.join("history.csv");
            let tmp = temporary_name(&path);
            let guard = pending(&tmp);
            match File::create(&tmp).and_then(|f| {
                let mut w = BufWriter::with_capacity(1 << 20, f);
                writeln!(w, "{}", names.join(","))?;
                Ok(w)
            }) {
                Ok(w) => self.csv = Some(Output { path, tmp, writer: Some(w), _pending: guard }),
                Err(e) => self.fail(&path, e),
            }
        }
        if self.format.parquet() {
            let path = self.dir.join("history.parquet");
            let tmp = temporary_name(&path);
            let guard = pending(&tmp);
            match File::create(&tmp)
                .and_then(|f| ParquetRows::begin(&self.columns, BufWriter::with_capacity(1 << 20, f)))
            {
                Ok(w) => self.parquet = Some(Output { path, tmp, writer: Some(w), _pending: guard }),
                Err(e) => self.fail(&path, e),
            }
        }
    }

    /// Writes the block's rows and empties it, after merging its
    /// statistics and keeping its last rows.
    fn flush_block(&mut self) {
        let n = self.block.first().map_or(0, Vec::len);
        if n == 0 {
            return;
        }
        let t = &self.block[0];
        let part: Vec<ColumnStats> = self.block[1..].iter().map(|c| ColumnStats::of(t, c)).collect();
        self.running = Some(match self.running.take() {
            None => part,
            Some(before) => before.into_iter().zip(part).map(|(a, b)| a.merge(b)).collect(),
        });
        if self.keep_last > 0 {
            let width = self.columns.len();
            for k in n.saturating_sub(self.keep_last)..n {
                let at = self.ring_next * width;
                for (c, column) in self.block.iter().enumerate() {
                    self.ring[at + c] = column[k];
                }
                self.ring_next = (self.ring_next + 1) % self.keep_last;
                self.ring_len = (self.ring_len + 1).min(self.keep_last);
            }
        }
        if self.error.is_none() {
            let columns: Vec<&[f64]> = self.block.iter().map(Vec::as_slice).collect();
            let mut failed = None;
            if let Some(out) = &mut self.csv {
                if let Some(w) = &mut out.writer {
                    if let Err(e) = write_rows(&columns, 0..n, w) {
                        failed = Some((out.path.clone(), e));
                    }
                }
            }
            if let Some(out) = &mut self.parquet {
                if let Some(w) = &mut out.writer {
                    if let Err(e) = w.write(&columns) {
                        failed.get_or_insert((out.path.clone(), e));
                    }
                }
            }
            if let Some((path, e)) = failed {
                self.fail(&path, e);
            }
        }
        self.block.iter_mut().for_each(Vec::clear);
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
        self.flush_block();
        let tmps: Vec<PathBuf> = self
            .csv
            .as_ref()
            .map(|o| o.tmp.clone())
            .into_iter()
            .chain(self.parquet.as_ref().map(|o| o.tmp.clone()))
            .collect();
        let mut renames = Vec::new();
        if let Some(mut out) = self.csv.take() {
            if let Some(w) = out.writer.take() {
                let done = w.into_inner().map_err(|e| e.into_error()).and_then(|f| f.sync_all());
                match done {
                    Ok(()) => renames.push((out.tmp.clone(), out.path.clone())),
                    Err(e) => self.fail(&out.path, e),
                }
            }
        }
        if let Some(mut out) = self.parquet.take() {
            if let Some(w) = out.writer.take() {
                let done =
                    w.into_inner().and_then(|w| w.into_inner().map_err(|e| e.into_error())).and_then(|f| f.sync_all());
                match done {
                    Ok(()) => renames.push((out.tmp.clone(), out.path.clone())),
                    Err(e) => self.fail(&out.path, e),
                }
            }
        }
        if let Some(e) = self.error.take() {
            for tmp in &tmps {
                let _ = std::fs::remove_file(tmp);
            }
            return Err(e);
        }
        for (tmp, path) in &renames {
            std::fs::rename(tmp, path).map_err(|source| WriteError { path: path.clone(), source })?;
        }
        let width = self.columns.len();
        let first = (self.ring_next + self.keep_last - self.ring_len) % self.keep_last.max(1);
        let row = |j: usize| (first + j) % self.keep_last.max(1);
        let data: Vec<Vec<f64>> =
            (0..width).map(|c| (0..self.ring_len).map(|j| self.ring[row(j) * width + c]).collect()).collect();
        let mut tail = History::from_columns(self.columns.clone(), data).unwrap_or_default();
        let stats = self.every_point.take().or_else(|| self.running.take()).unwrap_or_default();
        if !tail.is_empty() {
            tail.every_point_stats(&stats);
        }
        Ok(tail)
    }
}

impl Drop for HistoryStream {
    /// A stream dropped without [`HistoryStream::commit`] leaves no file.
    fn drop(&mut self) {
        for tmp in [self.csv.as_ref().map(|o| o.tmp.clone()), self.parquet.as_ref().map(|o| o.tmp.clone())]
            .into_iter()
            .flatten()
        {
            let _ = std::fs::remove_file(tmp);
        }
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
        self.block = vec![Vec::with_capacity(BLOCK_ROWS); columns.len()];
        self.ring = vec![0.0; self.keep_last * columns.len()];
        self.open();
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
            self.flush_block();
        }
    }

    fn every_point_stats(&mut self, stats: &[ColumnStats]) {
        self.every_point = Some(stats.to_vec());
    }

    /// Writes the last block; the last row joins the state sample (the checks
    /// look at the end).
    fn finish(&mut self) {
        self.flush_block();
        if self.rows > 0 && (self.rows - 1) % self.sample_every != 0 && self.ring_len > 0 {
            let width = self.columns.len();
            let last = (self.ring_next + self.keep_last - 1) % self.keep_last;
            for (o, &i) in self.sample_row.iter_mut().zip(&self.state_at) {
                *o = self.ring[last * width + i];
            }
            self.samples.record(&self.sample_row);
        }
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
