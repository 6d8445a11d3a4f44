//! `history.parquet`: the history as an Apache Parquet file, one float64
//! column per history column (`t` first), each with its unit and
//! description in the column's metadata (`unit`, `description`), readable
//! by pandas, polars, pyarrow and MATLAB's `parquetread`. Values are stored
//! as they are (PLAIN, uncompressed): they read back bit for bit.

use crate::atomic_file::{WriteError, write_atomic_file};
use crate::table_csv::CsvError;
use arrow_array::{Array, Float64Array};
use arrow_schema::{DataType, Field, Schema};
use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;
use parquet::arrow::{ArrowSchemaConverter, add_encoded_arrow_schema_to_metadata};
use parquet::basic::Compression;
use parquet::data_type::DoubleType;
use parquet::file::properties::{EnabledStatistics, WriterProperties};
use parquet::file::writer::SerializedFileWriter;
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

/// Bytes of values per data page (the writer's default is 1 MB): the
/// writer copies each page once more to add its header, and a smaller page
/// is copied within the cache (1e7 streamed rows: 4.4 s against 4.9 s).
const PAGE_BYTES: usize = 128 << 10;

/// The writer's settings: uncompressed PLAIN pages, no dictionaries
/// (floats rarely repeat), no min/max statistics (vdsim's summary has them;
/// they cost as much as the rest of the writing).
fn properties() -> WriterProperties {
    WriterProperties::builder()
        .set_compression(Compression::UNCOMPRESSED)
        .set_dictionary_enabled(false)
        .set_statistics_enabled(EnabledStatistics::None)
        .set_data_page_size_limit(PAGE_BYTES)
        .build()
}

/// Writes Parquet rows: [`ParquetRows::begin`], then any number of
/// [`ParquetRows::write`] of whole columns' slices (each one row group),
/// then [`ParquetRows::finish`]. What both a whole history and a streamed
/// run write through. The values go from the slices into the column writers
/// as they are, without building Arrow arrays; the Arrow schema (with the
/// columns' metadata) is stored in the file's metadata, as Arrow's own
/// writer stores it, so Arrow readers see the units.
pub struct ParquetRows<W: Write + Send> {
    writer: SerializedFileWriter<W>,
}

impl<W: Write + Send> ParquetRows<W> {
    /// A writer of histories with `columns` into `w`.
    pub fn begin(columns: &[Quantity], w: W) -> std::io::Result<Self> {
        let arrow = schema(columns);
        let descriptor = ArrowSchemaConverter::new().convert(&arrow).map_err(std::io::Error::other)?;
        let mut props = properties();
        add_encoded_arrow_schema_to_metadata(&arrow, &mut props);
        let writer = SerializedFileWriter::new(w, descriptor.root_schema_ptr(), Arc::new(props))
            .map_err(std::io::Error::other)?;
        Ok(ParquetRows { writer })
    }

    /// Appends rows as one row group: one slice per column, all of one
    /// length.
    pub fn write(&mut self, columns: &[&[f64]]) -> std::io::Result<()> {
        let mut group = self.writer.next_row_group().map_err(std::io::Error::other)?;
        for values in columns {
            let Some(mut column) = group.next_column().map_err(std::io::Error::other)? else {
                return Err(std::io::Error::other("more columns than the schema"));
            };
            column.typed::<DoubleType>().write_batch(values, None, None).map_err(std::io::Error::other)?;
            column.close().map_err(std::io::Error::other)?;
        }
        group.close().map(|_| ()).map_err(std::io::Error::other)
    }

    /// Writes the footer.
    pub fn finish(self) -> std::io::Result<()> {
        self.writer.close().map(|_| ()).map_err(std::io::Error::other)
    }

    /// Writes the footer and returns the writer (to flush and sync it).
    pub fn into_inner(self) -> std::io::Result<W> {
        self.writer.into_inner().map_err(std::io::Error::other)
    }
}

/// Writes `history` as Parquet to `w`.
pub fn write_history_parquet_to<W: Write + Send>(history: &History, w: W) -> std::io::Result<()> {
    let mut rows = ParquetRows::begin(history.columns(), w)?;
    let columns: Vec<&[f64]> = (0..history.columns().len()).map(|i| history.column_at(i)).collect();
    let mut start = 0;
    while start < history.len() {
        let end = (start + BATCH_ROWS).min(history.len());
        let part: Vec<&[f64]> = columns.iter().map(|c| &c[start..end]).collect();
        rows.write(&part)?;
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
    let hook = std::panic::take_hook();
    std::panic::set_hook(Box::new(|_| {}));
    let result = std::panic::catch_unwind(|| decode(bytes, path));
    std::panic::set_hook(hook);
    result.unwrap_or_else(|_| {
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
