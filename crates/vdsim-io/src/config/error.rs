use crate::table_csv::CsvError;
use thiserror::Error;
use vdsim::{ParamError, TableError};

/// A configuration that cannot be used. Every variant names the key.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum ConfigError {
    /// The config file could not be read (missing, not a regular file,
    /// too large, not UTF-8).
    #[error("{}", read_message(.0))]
    Read(crate::input::InputError),
    /// Not valid TOML.
    #[error("{origin} is not valid TOML: {message}")]
    Syntax {
        /// The file name, or `the built-in config`.
        origin: String,
        /// The parser's message, with line and column.
        message: String,
    },
    /// A key or section nobody knows.
    #[error("unknown key `{key}`{hint}")]
    UnknownKey {
        /// Dotted key.
        key: String,
        /// `; did you mean ...?` and the keys that are allowed there.
        hint: String,
    },
    /// A key that belongs to another mode than the one chosen.
    #[error("`{key}` is not used by {mode}; it belongs to {owner}")]
    WrongMode {
        /// Dotted key.
        key: String,
        /// The chosen mode, e.g. `driver.steer_mode = "step"`.
        mode: String,
        /// The modes that use the key.
        owner: String,
    },
    /// A model or mode name nobody knows.
    #[error("`{key}` = \"{value}\" is not a known {what}; valid: {allowed}")]
    UnknownName {
        /// Dotted key.
        key: String,
        /// The given name.
        value: String,
        /// What kind of name (`tire model`).
        what: &'static str,
        /// The valid names, comma separated.
        allowed: String,
    },
    /// A required key is absent.
    #[error("missing key `{key}`: {why}")]
    Missing {
        /// Dotted key.
        key: String,
        /// Who needs it and what it is.
        why: String,
    },
    /// A number that is NaN or infinite (TOML writes `nan` and `inf`; no
    /// parameter may be either).
    #[error("`{key}` = {}: must be a finite number", vdsim::display::short(*.value))]
    NotFinite {
        /// Dotted key, as written (`driver.deltaf_deg`).
        key: String,
        /// The value.
        value: f64,
    },
    /// A `.tir` property file that cannot be used.
    #[error("`{key}`: {source}")]
    Tire {
        /// The config key that names the file.
        key: String,
        /// What is wrong with it (with its file and line).
        #[source]
        source: crate::tir::TirError,
    },
    /// A value of the wrong type.
    #[error("`{key}` must be {expected}, found {found}")]
    Type {
        /// Dotted key.
        key: String,
        /// What is allowed.
        expected: &'static str,
        /// What was given.
        found: String,
    },
    /// An angle given both in radians and in degrees.
    #[error(
        "`{key}` and `{key}_deg` are both given; give the angle once, in radians (`{key}`) or degrees (`{key}_deg`)"
    )]
    BothAngleUnits {
        /// Dotted key without the suffix.
        key: String,
    },
    /// Two keys that exclude each other.
    #[error("`{first}` and `{second}` are both given; {rule}")]
    Conflict {
        /// The first dotted key.
        first: String,
        /// The second dotted key.
        second: String,
        /// Which to give.
        rule: String,
    },
    /// A per-wheel vector of the wrong length.
    #[error("`{key}` must be a number or 4 numbers [lf, rf, lr, rr], found {len} values")]
    PerWheelLength {
        /// Dotted key.
        key: String,
        /// How many values were given.
        len: usize,
    },
    /// A table (inline or from CSV) that is malformed.
    #[error("`{key}`: {source}")]
    Table {
        /// Dotted key.
        key: String,
        /// What is wrong.
        #[source]
        source: TableError,
    },
    /// A CSV input file that cannot be used.
    #[error("`{key}`: {source}")]
    Csv {
        /// Dotted key that names the file.
        key: String,
        /// What is wrong with the file.
        #[source]
        source: CsvError,
    },
    /// A track file that cannot be used.
    #[error("`{key}`: {source}")]
    Track {
        /// Dotted key that names the file.
        key: String,
        /// What is wrong with the file.
        #[source]
        source: crate::track_csv::TrackFileError,
    },
    /// A `--set` or `--vary` that cannot be applied.
    #[error("cannot apply `{text}`: {why}")]
    Override {
        /// The override as given.
        text: String,
        /// What is wrong.
        why: String,
    },
    /// A path that cannot be built (from `[path]` or its file).
    #[error("`{key}`: {source}")]
    Path {
        /// Dotted key (`path.radius`) or the file (`path.file` = ...).
        key: String,
        /// What is wrong.
        #[source]
        source: vdsim::PathError,
    },
    /// A value the config has that leaves nothing to do (a replay that would
    /// compare no sample).
    #[error("`{key}`: {message}")]
    Invalid {
        /// Which key.
        key: String,
        /// What is wrong, with the value.
        message: String,
    },
    /// A value the models cannot use.
    #[error(transparent)]
    Param(#[from] ParamError),
}

impl ConfigError {
    /// The dotted keys the error is about (none for a file that cannot be
    /// read or parsed), so that a caller can say which of its inputs (a
    /// file, a `--set`) gave them.
    pub fn keys(&self) -> Vec<String> {
        match self {
            ConfigError::Read(_) | ConfigError::Syntax { .. } | ConfigError::Override { .. } => Vec::new(),
            ConfigError::UnknownKey { key, .. }
            | ConfigError::WrongMode { key, .. }
            | ConfigError::UnknownName { key, .. }
            | ConfigError::Missing { key, .. }
            | ConfigError::NotFinite { key, .. }
            | ConfigError::Tire { key, .. }
            | ConfigError::Type { key, .. }
            | ConfigError::PerWheelLength { key, .. }
            | ConfigError::Table { key, .. }
            | ConfigError::Csv { key, .. }
            | ConfigError::Track { key, .. }
            | ConfigError::Path { key, .. }
            | ConfigError::Invalid { key, .. } => vec![key.clone()],
            ConfigError::BothAngleUnits { key } => vec![key.clone(), format!("{key}_deg")],
            ConfigError::Conflict { first, second, .. } => vec![first.clone(), second.clone()],
            ConfigError::Param(p) => p.keys(),
        }
    }
}

/// `cannot read config file PATH: why` for a file that cannot be opened, the
/// input's own message otherwise (a FIFO, too large, not UTF-8).
fn read_message(e: &crate::input::InputError) -> String {
    match e {
        crate::input::InputError::Io { path, source } => {
            format!("cannot read config file {}: {source}", path.display())
        }
        other => format!("config file {other}"),
    }
}
