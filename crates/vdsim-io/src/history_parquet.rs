//! `history.parquet`: the history as an Apache Parquet file, one float64
//! column per history column (`t` first), each with its unit and
//! description in the column's metadata (`unit`, `description`), readable
//! by pandas, polars, pyarrow and MATLAB's `parquetread`. Values are stored
//! as they are (PLAIN, uncompressed): they read back bit for bit.

use crate::atomic_file::{WriteError, write_atomic_file};
use crate::live_history::SharedRows;
use crate::table_error::CsvError;
use arrow_array::{Array, Float64Array};
use arrow_schema::{DataType, Field, Schema};
use bytes::Bytes;
use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;
use parquet::arrow::{ArrowSchemaConverter, add_encoded_arrow_schema_to_metadata};
use parquet::basic::{Compression, Encoding};
use parquet::column::page::{CompressedPage, Page, PageWriter};
use parquet::file::metadata::{
    ColumnChunkMetaData, FileMetaData, KeyValue, ParquetMetaDataBuilder, ParquetMetaDataWriter, RowGroupMetaData,
};
use parquet::file::properties::WriterProperties;
use parquet::file::writer::{SerializedPageWriter, TrackedWrite};
use parquet::schema::types::SchemaDescPtr;
use std::collections::HashMap;
use std::io::Write;
use std::path::Path;
use std::sync::Arc;
use vdsim::{History, Quantity, known_quantity};

/// Rows per row group of a whole history.
const BATCH_ROWS: usize = 1 << 20;

/// The Arrow schema of a history with `columns`: float64, not nullable,
/// metadata `unit` and `description`.
pub fn schema(columns: &[Quantity]) -> Arc<Schema> {
    let fields: Vec<Field> = columns
        .iter()
        .map(|q| {
            let metadata = HashMap::from([
                ("unit".to_string(), q.unit.to_string()),
                ("description".to_string(), q.description.clone()),
            ]);
            Field::new(&q.name, DataType::Float64, false).with_metadata(metadata)
        })
        .collect();
    let file = HashMap::from([("vdsim_version".to_string(), env!("CARGO_PKG_VERSION").to_string())]);
    Arc::new(Schema::new_with_metadata(fields, file))
}

/// Values per data page at most: 131,072 (1 MB, the Parquet writers'
/// usual page size). A row group's column is one page or a few; the page
/// is the column's values themselves, not a copy.
const PAGE_VALUES: usize = 1 << 17;

/// What the file says wrote it, as Parquet writers do: the parquet crate's
/// name and version (its page and footer code writes the file).
fn created_by() -> String {
    WriterProperties::builder().build().created_by().to_string()
}

/// Writes Parquet rows: [`ParquetRows::begin`], then any number of row
/// groups ([`ParquetRows::write`] of whole columns' slices,
/// [`ParquetRows::write_shared`] of a history's recorded rows), then
/// [`ParquetRows::finish`]. What both a whole history and a streamed run
/// write through.
///
/// Each column is stored as it is, PLAIN and uncompressed, without
/// statistics (vdsim's summary has them) or dictionary: a page is then its
/// header and the column's values as
/// little-endian bytes, so the values go from the history to the file with
/// no copy but the kernel's. The page headers and the footer are the
/// parquet crate's ([`SerializedPageWriter`], [`ParquetMetaDataWriter`]);
/// its column writers would copy every value three times (into the
/// encoder, into the page, into the buffered file), which cost as much as
/// the run's step loop. The Arrow schema (with the columns' metadata) is
/// stored in the file's metadata, as Arrow's own writer stores it, so Arrow
/// readers see the units.
pub struct ParquetRows<W: Write + Send> {
    sink: TrackedWrite<Gathering<W>>,
    schema: SchemaDescPtr,
    key_value: Option<Vec<KeyValue>>,
    groups: Vec<RowGroupMetaData>,
}

impl<W: Write + Send> ParquetRows<W> {
    /// A writer of histories with `columns` into `w` (it writes the magic
    /// number now).
    pub fn begin(columns: &[Quantity], w: W) -> std::io::Result<Self> {
        let arrow = schema(columns);
        let descriptor = ArrowSchemaConverter::new().convert(&arrow).map_err(std::io::Error::other)?;
        let mut props = WriterProperties::builder().build();
        add_encoded_arrow_schema_to_metadata(&arrow, &mut props);
        let mut sink = TrackedWrite::new(Gathering { inner: w, small: Vec::new() });
        sink.write_all(b"PAR1")?;
        Ok(ParquetRows {
            sink,
            schema: Arc::new(descriptor),
            key_value: props.key_value_metadata().cloned(),
            groups: Vec::new(),
        })
    }

    /// Appends rows as one row group: one slice per column, all of one
    /// length (copied once, into the pages).
    pub fn write(&mut self, columns: &[&[f64]]) -> std::io::Result<()> {
        let rows = columns.first().map_or(0, |c| c.len());
        self.write_group(rows, columns.iter().map(|c| le_bytes(c)).collect())
    }

    /// Appends a history's recorded `rows` as one row group; the pages are
    /// the history's own values (on a little-endian machine), not copies.
    pub fn write_shared(&mut self, rows: &SharedRows) -> std::io::Result<()> {
        let columns = (0..rows.width())
            .map(|c| {
                if cfg!(target_endian = "little") {
                    Bytes::from_owner(SharedColumn { rows: rows.clone(), column: c })
                } else {
                    le_bytes(rows.column(c))
                }
            })
            .collect();
        self.write_group(rows.len(), columns)
    }

    /// Appends `columns` (one vector per column, all of one length) as one
    /// row group; the pages are the vectors' own values (on a little-endian
    /// machine), not copies.
    pub fn write_owned(&mut self, columns: Vec<Vec<f64>>) -> std::io::Result<()> {
        let rows = columns.first().map_or(0, Vec::len);
        let columns = columns
            .into_iter()
            .map(|c| if cfg!(target_endian = "little") { Bytes::from_owner(OwnedColumn(c)) } else { le_bytes(&c) })
            .collect();
        self.write_group(rows, columns)
    }

    /// Writes one row group of `rows` rows: each column's PLAIN bytes (8
    /// per value) as pages of at most [`PAGE_VALUES`] values.
    /// One column's `rows` values (`bytes`, little-endian f64) as plain
    /// data pages of [`PAGE_VALUES`] values: the first page's offset and the
    /// pages' size, bytes.
    fn write_pages(&mut self, rows: usize, bytes: &Bytes) -> std::io::Result<(i64, i64)> {
        let io = std::io::Error::other::<parquet::errors::ParquetError>;
        let mut pages = SerializedPageWriter::new(&mut self.sink);
        let (mut first, mut size) = (None, 0);
        for start in (0..rows).step_by(PAGE_VALUES) {
            let end = (start + PAGE_VALUES).min(rows);
            let buf = bytes.slice(8 * start..8 * end);
            let len = buf.len();
            let page = Page::DataPage {
                buf,
                num_values: (end - start) as u32,
                encoding: Encoding::PLAIN,
                def_level_encoding: Encoding::RLE,
                rep_level_encoding: Encoding::RLE,
                statistics: None,
            };
            let spec = pages.write_page(CompressedPage::new(page, len)).map_err(io)?;
            first.get_or_insert(spec.offset as i64);
            size += spec.compressed_size as i64;
        }
        Ok((first.unwrap_or_default(), size))
    }

    fn write_group(&mut self, rows: usize, columns: Vec<Bytes>) -> std::io::Result<()> {
        let io = std::io::Error::other::<parquet::errors::ParquetError>;
        if columns.len() != self.schema.num_columns() {
            return Err(std::io::Error::other(format!(
                "{} columns, not the schema's {}",
                columns.len(),
                self.schema.num_columns()
            )));
        }
        if columns.iter().any(|c| c.len() != 8 * rows) {
            return Err(std::io::Error::other("columns of different lengths"));
        }
        if rows == 0 {
            return Ok(());
        }
        let mut chunks = Vec::with_capacity(columns.len());
        let mut group_bytes = 0;
        for (c, bytes) in columns.into_iter().enumerate() {
            let (first, size) = self.write_pages(rows, &bytes)?;
            let chunk = ColumnChunkMetaData::builder(self.schema.column(c))
                .set_encodings(vec![Encoding::PLAIN, Encoding::RLE])
                .set_compression(Compression::UNCOMPRESSED)
                .set_num_values(rows as i64)
                .set_data_page_offset(first)
                .set_total_compressed_size(size)
                .set_total_uncompressed_size(size)
                .build()
                .map_err(io)?;
            chunks.push(chunk);
            group_bytes += size;
        }
        let file_offset = chunks.first().map_or(0, |c| c.data_page_offset());
        let group = RowGroupMetaData::builder(self.schema.clone())
            .set_num_rows(rows as i64)
            .set_total_byte_size(group_bytes)
            .set_column_metadata(chunks)
            .set_ordinal(self.groups.len() as i32)
            .set_file_offset(file_offset)
            .build()
            .map_err(io)?;
        self.groups.push(group);
        Ok(())
    }

    /// Writes the footer: the schema, the row groups, the Arrow schema.
    fn write_footer(&mut self) -> std::io::Result<()> {
        let io = std::io::Error::other::<parquet::errors::ParquetError>;
        let rows = self.groups.iter().map(RowGroupMetaData::num_rows).sum();
        let file = FileMetaData::new(1, rows, Some(created_by()), self.key_value.clone(), self.schema.clone(), None);
        let metadata = ParquetMetaDataBuilder::new(file).set_row_groups(std::mem::take(&mut self.groups)).build();
        // Into memory first: the footer writer keeps its write errors to
        // itself when it is dropped.
        let mut footer = Vec::new();
        ParquetMetaDataWriter::new(&mut footer, &metadata).finish().map_err(io)?;
        self.sink.write_all(&footer)
    }

    /// Writes the footer and flushes.
    pub fn finish(self) -> std::io::Result<()> {
        self.into_inner().map(drop)
    }

    /// Writes the footer and returns the writer (to flush and sync it).
    pub fn into_inner(mut self) -> std::io::Result<W> {
        self.write_footer()?;
        self.sink.into_inner().map_err(std::io::Error::other)?.into_inner()
    }
}

/// Writes below this size (page headers, the footer) wait to go with the
/// next large one.
const GATHER_BYTES: usize = 16 << 10;

/// A writer that holds small writes (a page's header) and sends them with
/// the large write that follows (the page's values) in one vectored write:
/// one system call per page, not two.
struct Gathering<W: Write> {
    inner: W,
    small: Vec<u8>,
}

impl<W: Write> Gathering<W> {
    /// Sends what is held and returns the writer.
    fn into_inner(mut self) -> std::io::Result<W> {
        self.inner.write_all(&self.small)?;
        Ok(self.inner)
    }
}

impl<W: Write> Write for Gathering<W> {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        if self.small.len() + buf.len() <= GATHER_BYTES {
            self.small.extend_from_slice(buf);
            return Ok(buf.len());
        }
        let mut parts = [std::io::IoSlice::new(&self.small), std::io::IoSlice::new(buf)];
        let mut left = &mut parts[..];
        while !left.is_empty() {
            match self.inner.write_vectored(left) {
                Ok(0) => return Err(std::io::ErrorKind::WriteZero.into()),
                Ok(n) => std::io::IoSlice::advance_slices(&mut left, n),
                Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
                Err(e) => return Err(e),
            }
        }
        self.small.clear();
        Ok(buf.len())
    }

    fn flush(&mut self) -> std::io::Result<()> {
        self.inner.write_all(&self.small)?;
        self.small.clear();
        self.inner.flush()
    }
}

/// Column `column` of a history's recorded rows, as the bytes a PLAIN
/// float64 page stores (little-endian machines only: their own bytes).
struct SharedColumn {
    rows: SharedRows,
    column: usize,
}

impl AsRef<[u8]> for SharedColumn {
    fn as_ref(&self) -> &[u8] {
        bytemuck::cast_slice(self.rows.column(self.column))
    }
}

/// A column's values, as the bytes a PLAIN float64 page stores
/// (little-endian machines only: their own bytes).
struct OwnedColumn(Vec<f64>);

impl AsRef<[u8]> for OwnedColumn {
    fn as_ref(&self) -> &[u8] {
        bytemuck::cast_slice(&self.0)
    }
}

/// `values` as little-endian float64 bytes, copied.
fn le_bytes(values: &[f64]) -> Bytes {
    if cfg!(target_endian = "little") {
        Bytes::copy_from_slice(bytemuck::cast_slice(values))
    } else {
        values.iter().flat_map(|v| v.to_le_bytes()).collect::<Vec<u8>>().into()
    }
}

/// Part of a finished history's block, as the bytes a PLAIN float64 page
/// stores (little-endian machines only: their own bytes).
struct BlockColumn {
    block: vdsim::SharedBlock,
    range: std::ops::Range<usize>,
}

impl AsRef<[u8]> for BlockColumn {
    fn as_ref(&self) -> &[u8] {
        bytemuck::cast_slice(&(*self.block).as_ref()[self.range.clone()])
    }
}

/// Writes `history` as Parquet to `w`: row groups of at most 1,048,576
/// rows, whose pages are the history's own values where its block is
/// finished (a run's history: [`History::shared_block`]), else copies.
pub fn write_history_parquet_to<W: Write + Send>(history: &History, w: W) -> std::io::Result<()> {
    let mut rows = ParquetRows::begin(history.columns(), w)?;
    let block = history.shared_block().filter(|_| cfg!(target_endian = "little"));
    let mut start = 0;
    while start < history.len() {
        let end = (start + BATCH_ROWS).min(history.len());
        match &block {
            Some((block, capacity)) => {
                let page =
                    |c: usize| BlockColumn { block: block.clone(), range: c * capacity + start..c * capacity + end };
                rows.write_group(
                    end - start,
                    (0..history.columns().len()).map(|c| Bytes::from_owner(page(c))).collect(),
                )?;
            }
            None => {
                let columns: Vec<&[f64]> =
                    (0..history.columns().len()).map(|c| &history.column_at(c)[start..end]).collect();
                rows.write(&columns)?;
            }
        }
        start = end;
    }
    rows.finish()
}

/// Writes `history` to the Parquet file `path`, atomically.
pub fn write_history_parquet(history: &History, path: &Path) -> Result<(), WriteError> {
    write_atomic_file(path, |w| write_history_parquet_to(history, w))
}

/// Reads a Parquet history (any Parquet file of float64 columns) back into
/// a [`History`]. Units come from the models' column lists where the name is
/// known, and are empty otherwise (the file's own `unit` metadata says the
/// same for vdsim's files).
pub fn read_history_parquet(path: &Path) -> Result<History, CsvError> {
    parse_history_parquet(crate::input::read_bytes(path)?, path)
}

/// The [`History`] of the Parquet file's `bytes` (see
/// [`read_history_parquet`]); `path` names it in messages.
pub fn parse_history_parquet(bytes: Vec<u8>, path: &Path) -> Result<History, CsvError> {
    // The parquet crate can panic on malformed pages (found by fuzzing: a
    // page that names a dictionary the file does not have); a malformed file
    // is bad input, not a crash. Its panic message is kept off the terminal.
    crate::input::without_reader_panics(|| decode(bytes, path)).unwrap_or_else(|| {
        Err(CsvError::Parquet {
            path: path.to_path_buf(),
            message: "malformed Parquet data (the reader gave up)".into(),
        })
    })
}

fn decode(bytes: Vec<u8>, path: &Path) -> Result<History, CsvError> {
    let bad = |message: String| CsvError::Parquet { path: path.to_path_buf(), message };
    let bytes = bytes::Bytes::from(bytes);
    let builder = ParquetRecordBatchReaderBuilder::try_new(bytes)
        .map_err(|e| bad(format!("not a Parquet file: {}", vdsim::display::clip(&e.to_string(), 200))))?;
    let schema = builder.schema().clone();
    let reader = builder.build().map_err(|e| bad(e.to_string()))?;
    let mut data: Vec<Vec<f64>> = vec![Vec::new(); schema.fields().len()];
    for batch in reader {
        let batch = batch.map_err(|e| bad(e.to_string()))?;
        for (i, column) in batch.columns().iter().enumerate() {
            let values = column.as_any().downcast_ref::<Float64Array>().ok_or_else(|| {
                bad(format!("column `{}` is {}, not float64", schema.field(i).name(), column.data_type()))
            })?;
            if values.null_count() > 0 {
                return Err(bad(format!("column `{}` has missing values", schema.field(i).name())));
            }
            data[i].extend_from_slice(values.values());
        }
    }
    let columns = schema
        .fields()
        .iter()
        .map(|f| known_quantity(f.name()).unwrap_or_else(|| Quantity::new(f.name(), "", "")))
        .collect();
    History::from_columns(columns, data).ok_or_else(|| bad("columns of different lengths".into()))
}

#[cfg(test)]
mod tests {
    use super::*;
    use vdsim::Sink;

    #[test]
    fn values_units_and_descriptions_read_back() {
        let mut h = History::new();
        h.begin(&[Quantity::new("t", "s", "time"), Quantity::new("r", "rad/s", "yaw rate")], 3);
        for row in [[0.0, 0.1], [0.001, 1e-300], [0.002, f64::MAX]] {
            h.record(&row);
        }
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("history.parquet");
        write_history_parquet(&h, &path).unwrap();
        let back = read_history_parquet(&path).unwrap();
        assert_eq!(
            back.column("r").unwrap().iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
            [0.1f64.to_bits(), 1e-300f64.to_bits(), f64::MAX.to_bits()]
        );
        assert_eq!(back.columns()[0].unit, "s");
        let file = std::fs::File::open(&path).unwrap();
        let builder = ParquetRecordBatchReaderBuilder::try_new(file).unwrap();
        let field = builder.schema().field(1).clone();
        assert_eq!(field.metadata().get("unit").map(String::as_str), Some("rad/s"));
        assert_eq!(field.metadata().get("description").map(String::as_str), Some("yaw rate"));
    }

    /// A history of `rows` rows: `t` and two columns whose values are
    /// every kind of float (subnormal, ±0, ±inf, NaN with a payload, MAX).
    fn varied(rows: usize) -> History {
        let columns = [Quantity::new("t", "s", "time"), Quantity::new("a", "m", ""), Quantity::new("b", "1", "")];
        let odd =
            [5e-324, -0.0, 0.0, f64::INFINITY, f64::NEG_INFINITY, f64::from_bits(0x7ff8_dead_beef_0001), f64::MAX];
        let mut h = History::new();
        h.begin(&columns, rows);
        for k in 0..rows {
            h.record(&[k as f64 * 1e-4, odd[k % odd.len()], (k as f64).sin() * 1e-3]);
        }
        h
    }

    /// `h` recorded into a [`crate::LiveHistory`], whose rows can be lent.
    fn live(h: &History) -> crate::LiveHistory {
        use vdsim::Sink;
        let mut live = crate::LiveHistory::new();
        live.begin(h.columns(), h.len());
        for k in 0..h.len() {
            live.record(&h.row(k).collect::<Vec<_>>());
        }
        live
    }

    fn bits(values: &[f64]) -> Vec<u64> {
        values.iter().map(|x| x.to_bits()).collect()
    }

    #[test]
    fn columns_of_several_pages_and_row_groups_read_back_bit_for_bit() {
        // 300,000 rows: up to two pages per column of a row group (at most
        // 131,072 values each), in four row groups: two from the history's
        // own rows, one copied from slices, one from vectors.
        let h = varied(300_000);
        let live = live(&h);
        let mut file = Vec::new();
        let mut rows = ParquetRows::begin(h.columns(), &mut file).unwrap();
        rows.write_shared(&live.shared_rows(0..1)).unwrap();
        rows.write_shared(&live.shared_rows(1..200_000)).unwrap();
        let rest: Vec<&[f64]> = (0..3).map(|c| &h.column_at(c)[200_000..250_000]).collect();
        rows.write(&rest).unwrap();
        rows.write_owned((0..3).map(|c| h.column_at(c)[250_000..].to_vec()).collect()).unwrap();
        rows.finish().unwrap();
        let back = parse_history_parquet(file.clone(), Path::new("x.parquet")).unwrap();
        for c in 0..3 {
            assert_eq!(bits(back.column_at(c)), bits(h.column_at(c)), "column {c}");
        }
        let reader = parquet::file::serialized_reader::SerializedFileReader::new(bytes::Bytes::from(file)).unwrap();
        let metadata = parquet::file::reader::FileReader::metadata(&reader);
        let groups: Vec<i64> = metadata.row_groups().iter().map(|g| g.num_rows()).collect();
        assert_eq!(groups, [1, 199_999, 50_000, 50_000]);
        assert_eq!(metadata.file_metadata().num_rows(), 300_000);
        let column = metadata.row_group(1).column(2);
        assert_eq!(column.num_values(), 199_999);
        // Two pages of 8 bytes a value, each with a short header.
        let values = 8 * 199_999;
        assert!((values..values + 2 * 64).contains(&(column.compressed_size() as usize)), "{column:?}");
    }

    #[test]
    fn a_whole_history_reads_back_bit_for_bit_with_the_magic_at_both_ends() {
        let h = varied(1000);
        let mut file = Vec::new();
        write_history_parquet_to(&h, &mut file).unwrap();
        let back = parse_history_parquet(file.clone(), Path::new("x.parquet")).unwrap();
        for c in 0..3 {
            assert_eq!(bits(back.column_at(c)), bits(h.column_at(c)), "column {c}");
        }
        assert_eq!(&file[..4], b"PAR1");
        assert_eq!(&file[file.len() - 4..], b"PAR1");
    }

    /// A writer that takes at most 7 bytes a call (and the first buffer of
    /// a vectored write only): every write is partial.
    struct Trickle(Vec<u8>);

    impl Write for Trickle {
        fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
            let n = buf.len().min(7);
            self.0.extend_from_slice(&buf[..n]);
            Ok(n)
        }

        fn flush(&mut self) -> std::io::Result<()> {
            Ok(())
        }
    }

    #[test]
    fn headers_and_values_sent_together_arrive_whole_through_partial_writes() {
        let h = varied(20_000);
        let mut whole = Vec::new();
        write_history_parquet_to(&h, &mut whole).unwrap();
        let mut trickled = Trickle(Vec::new());
        write_history_parquet_to(&h, &mut trickled).unwrap();
        assert_eq!(trickled.0, whole);
        let back = parse_history_parquet(whole, Path::new("x.parquet")).unwrap();
        assert_eq!(bits(back.column_at(1)), bits(h.column_at(1)));
    }

    #[test]
    fn rows_that_do_not_match_the_schema_are_an_error() {
        let h = varied(10);
        let mut rows = ParquetRows::begin(h.columns(), Vec::new()).unwrap();
        let err = rows.write(&[h.column_at(0), h.column_at(1)]).unwrap_err().to_string();
        assert!(err.contains("2 columns, not the schema's 3"), "{err}");
        let err = rows.write(&[h.column_at(0), h.column_at(1), &h.column_at(2)[..9]]).unwrap_err().to_string();
        assert!(err.contains("different lengths"), "{err}");
        // Nothing was written: the file is still whole.
        rows.write_shared(&live(&h).shared_rows(0..10)).unwrap();
        let file = rows.into_inner().unwrap();
        assert_eq!(parse_history_parquet(file, Path::new("x.parquet")).unwrap().len(), 10);
    }

    #[test]
    fn a_malformed_file_the_parquet_reader_panics_on_is_an_error() {
        // Found by fuzzing: a page that names a dictionary the file lacks.
        let bytes = include_bytes!("../../../fuzz/corpus/parquet/regression-dictionary-page").to_vec();
        let err = parse_history_parquet(bytes, Path::new("bad.parquet")).unwrap_err().to_string();
        assert!(err.starts_with("bad.parquet: "), "{err}");
    }

    #[test]
    fn a_file_that_is_not_parquet_is_an_error_naming_it() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("x.parquet");
        std::fs::write(&path, "t,x\n0,1\n").unwrap();
        let err = read_history_parquet(&path).unwrap_err().to_string();
        assert!(err.contains("x.parquet") && err.contains("not a Parquet file"), "{err}");
    }
}
