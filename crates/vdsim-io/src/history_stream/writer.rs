//! The writer thread's side of a [`HistoryStream`](super::HistoryStream):
//! the open files, the blocks formatted and written, the statistics merged,
//! the last rows kept, and the files finished and renamed into place.

use super::{BLOCK_ROWS, CSV_BUFFER_BYTES, GROUP_BYTES, TILE_ROWS};
use crate::OutputFormat;
use crate::atomic_file::{PendingGuard, WriteError, pending, reuse_or_create, temporary_name};
use crate::csv_helper::{CsvHelper, RowMajor, RowSource};
use crate::history_parquet::ParquetRows;
use crate::live_history::SharedRows;
use std::fs::File;
use std::io::{BufWriter, Seek, Write};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use vdsim::{ColumnStats, Quantity};

/// A block of rows, row by row: `width` values per row, the columns in order.
pub(super) type Block = Vec<f64>;

/// What the writer thread is handed.
pub(super) enum Rows {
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
pub(super) struct Writer {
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
    pub(super) running: Option<Vec<ColumnStats>>,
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
pub(super) struct Keeps {
    pub(super) keep_last: usize,
    pub(super) stats: bool,
}

impl Writer {
    /// Opens the temporary files of `format` in `dir` and writes the CSV
    /// header; Parquet row groups sized for about `points` rows. An earlier
    /// run's history files there are removed now, on this thread while the
    /// run goes, rather than when the new ones are renamed into place
    /// (removing a large file takes milliseconds, see
    /// [`crate::atomic_file::replace`]).
    pub(super) fn open(dir: &Path, format: OutputFormat, columns: &[Quantity], keeps: Keeps, points: usize) -> Writer {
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
    pub(super) fn fail(&mut self, path: &Path, source: std::io::Error) {
        if self.error.is_none() {
            self.error = Some(WriteError { path: path.to_path_buf(), source });
        }
    }

    /// Merges the block's statistics, keeps its last rows, writes it: the
    /// CSV rows at once, the Parquet rows into the row group being gathered
    /// (written when full). Gives the block back.
    pub(super) fn write_block(&mut self, block: Block) -> Block {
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
    pub(super) fn write_csv(&mut self, source: Arc<dyn RowSource>) {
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
    pub(super) fn merge_stats(&mut self, part: Vec<ColumnStats>) {
        self.running = Some(match self.running.take() {
            None => part,
            Some(before) => before.into_iter().zip(part).map(|(a, b)| a.merge(b)).collect(),
        });
    }

    /// Writes the gathered Parquet rows as one row group.
    pub(super) fn write_group(&mut self) {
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
    pub(super) fn write_shared(&mut self, rows: SharedRows) {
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
    pub(super) fn last_rows(&self) -> Vec<Vec<f64>> {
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
    pub(super) fn finish_files(&mut self) {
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
    pub(super) fn commit(&mut self) -> Result<(), WriteError> {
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
