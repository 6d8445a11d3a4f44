//! vdsim's file formats: the TOML configuration (the handout's `vehicle`,
//! `simulation` and `driver` structures), CSV input tables, and the run's
//! outputs `history.csv` (or `history.parquet`) and `summary.json`.

#![warn(missing_docs)]

pub mod analysis_json;
pub mod atomic_file;
pub mod config;
mod csv_helper;
pub mod history_csv;
pub mod history_parquet;
pub mod history_stream;
pub mod input;
pub mod live_history;
pub mod matlab_params;
pub mod raceline_files;
pub mod report;
pub mod standard_test;
pub mod summary;
pub mod table_csv;
mod table_error;
pub mod table_mat;
pub mod tir;
pub mod track_csv;

pub use atomic_file::{WriteError, write_atomic};
pub use config::{Config, ConfigError, Override};
pub use history_csv::{parse_history, read_history, write_history, write_history_to};
pub use history_parquet::{
    parse_history_parquet, read_history_parquet, write_history_parquet, write_history_parquet_to,
};
pub use history_stream::HistoryStream;
pub use input::{InputError, MAX_INPUT_BYTES, read_bytes, read_text};
pub use live_history::{LiveHistory, SharedRows};
pub use report::Report;
pub use summary::{run_summary, streamed_summary, summary_json, write_json};
pub use table_csv::{CsvError, parse_columns, read_columns};

/// The TOML crate this one reads configs with (for tables built elsewhere).
pub use toml;

/// `--format` / `simulation.output_format`: the file format(s) of a run's
/// history.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum OutputFormat {
    /// `"csv"`: `history.csv` (the default).
    #[default]
    Csv,
    /// `"parquet"`: `history.parquet`.
    Parquet,
    /// `"both"`: both files.
    Both,
}

impl OutputFormat {
    /// Accepted names, with the format each selects.
    pub const CHOICES: [(&'static str, OutputFormat); 3] =
        [("csv", OutputFormat::Csv), ("parquet", OutputFormat::Parquet), ("both", OutputFormat::Both)];

    /// Its name.
    pub fn name(self) -> &'static str {
        match self {
            OutputFormat::Csv => "csv",
            OutputFormat::Parquet => "parquet",
            OutputFormat::Both => "both",
        }
    }

    /// Whether it writes `history.csv`.
    pub fn csv(self) -> bool {
        self != OutputFormat::Parquet
    }

    /// Whether it writes `history.parquet`.
    pub fn parquet(self) -> bool {
        self != OutputFormat::Csv
    }
}
