//! [`CsvError`]: what is wrong with a table file (CSV, MAT-file or Parquet
//! history), and [`NamedColumns`], the columns every table reader returns:
//! below the readers, which each use them.

use std::path::PathBuf;
use thiserror::Error;

/// Columns with their names, in file order.
pub type NamedColumns = Vec<(String, Vec<f64>)>;

/// A CSV input file that cannot be used.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum CsvError {
    /// The file cannot be read (missing, not a regular file, too large, not
    /// UTF-8).
    #[error(transparent)]
    Input(#[from] crate::input::InputError),
    /// Not well-formed CSV (ragged rows, bad encoding, no header).
    #[error("{} line {line}: malformed CSV: {message}", path.display())]
    Malformed {
        /// The file.
        path: PathBuf,
        /// 1-based line number.
        line: u64,
        /// What the CSV reader said.
        message: String,
    },
    /// A history file in Parquet that cannot be read as one.
    #[error("{}: {message}", path.display())]
    Parquet {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// A MATLAB MAT-file that cannot be read as one.
    #[error("{}: {message}", path.display())]
    Mat {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// A requested column is not in the header.
    #[error("{} has no column `{column}`; its columns are: {available}", path.display())]
    MissingColumn {
        /// The file.
        path: PathBuf,
        /// The column asked for.
        column: String,
        /// The header's columns, comma separated.
        available: String,
    },
    /// A cell that is not a number.
    #[error("{} line {line}, column `{column}`: `{value}` is not a number", path.display())]
    NotNumber {
        /// The file.
        path: PathBuf,
        /// 1-based line number.
        line: u64,
        /// The column.
        column: String,
        /// The cell's text.
        value: String,
    },
}
