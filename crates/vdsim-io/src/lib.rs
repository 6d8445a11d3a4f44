//! vdsim's file formats: the TOML configuration (the handout's `vehicle`,
//! `simulation` and `driver` structures), CSV input tables, and the run's
//! outputs `history.csv` and `summary.json`.

#![warn(missing_docs)]

pub mod analysis_json;
pub mod atomic_file;
pub mod config;
pub mod history_csv;
pub mod input;
pub mod report;
pub mod summary;
pub mod table_csv;
pub mod tir;

pub use atomic_file::{WriteError, write_atomic};
pub use config::{Config, ConfigError, Override};
pub use history_csv::{parse_history, read_history, write_history, write_history_to};
pub use input::{InputError, MAX_INPUT_BYTES, read_bytes, read_text};
pub use report::Report;
pub use summary::{run_summary, summary_json, write_json};
pub use table_csv::{CsvError, parse_columns, read_columns};

/// The TOML crate this one reads configs with (for tables built elsewhere).
pub use toml;
