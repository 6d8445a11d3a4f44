//! `[log]`: a measured drive named once for several inputs.
//!
//! ```toml
//! [log]
//! file = "drive.csv"                 # relative to the config
//! t_column = "t"                     # s (default "t")
//! delta_column = "deltaRoadwheels_rad"   # rad, road-wheel (default "delta")
//! Ux_column = "Ux"                   # m/s (default "Ux")
//! compare = { r = "r_radps", ay = "ay_mps2" }   # history column = log column
//! min_speed = 5.0                    # m/s: slower samples are not compared
//! ```
//!
//! The log gives the steer (`driver.steer_mode = "data"` from its t and delta
//! columns) unless `[driver]` names a steer mode itself, and the speed
//! (`simulation.speed` as a table over t from its Ux column) unless
//! `[simulation]` gives one. The `compare` channels are read here; a run's
//! `summary.json` then has `replay`: the error of each channel
//! ([`vdsim_analysis::replay`]).

use super::ConfigError;
use super::reader::Section;
use crate::table_csv::{read_columns, read_header};
use std::path::{Path, PathBuf};
use toml::{Table, Value};
use vdsim_analysis::replay::{MeasuredChannel, MeasuredDrive};

/// The measured drive of a config's `[log]`.
#[derive(Clone, Debug, PartialEq)]
pub struct LogReplay {
    /// The log file, as resolved (relative to the config's folder).
    pub file: PathBuf,
    /// Its samples, speed and the channels to compare.
    pub drive: MeasuredDrive,
    /// The measured road-wheel steer at the samples, rad (its delta column,
    /// if it has one).
    pub steer: Option<Vec<f64>>,
}

/// The keys of `[log]`, as read.
struct LogKeys {
    file: String,
    t_col: String,
    delta_col: String,
    /// Whether `Ux_column` was given (then the log must have it).
    ux_given: bool,
    ux_col: String,
    min_speed: f64,
    /// Each compared (history column, log column).
    compare: Vec<(String, String)>,
}

/// What `[log]` adds to the config before it is read: the steer and speed
/// entries it gives, in `root`; and the measured drive.
pub(crate) fn apply_log(root: &mut Table, base_dir: &Path) -> Result<Option<(LogReplay, Table)>, ConfigError> {
    let Some(Value::Table(table)) = root.get("log").cloned() else { return Ok(None) };
    let mut s = Section::new("log", &table);
    let keys = read_keys(&mut s)?;
    let known = vdsim::catalogue::known("log", &[]);
    let resolved = s.finish(&known.iter().map(String::as_str).collect::<Vec<_>>(), &[], "")?;
    let path = base_dir.join(&keys.file);
    let header = read_header(&path).map_err(csv_error)?;
    // A name the log has twice: which column is meant cannot be known.
    let used = [keys.t_col.as_str(), keys.delta_col.as_str(), keys.ux_col.as_str()];
    for name in used.into_iter().chain(keys.compare.iter().map(|c| c.1.as_str())) {
        if header.iter().filter(|h| *h == name).count() > 1 {
            return Err(ConfigError::Invalid {
                key: "log.file".into(),
                message: format!("{} has two columns named `{name}`: rename one", path.display()),
            });
        }
    }
    give_inputs(root, &keys, &path, &header)?;
    root.remove("log");
    let (drive, steer) = read_drive(keys, &path, &header)?;
    Ok(Some((LogReplay { file: path, drive, steer }, resolved)))
}

/// A CSV error of the log file.
fn csv_error(source: crate::table_csv::CsvError) -> ConfigError {
    ConfigError::Csv { key: "log.file".into(), source }
}

/// The error of a column `name` (`log.KEY`) the log at `path` lacks.
fn missing(path: &Path, header: &[String], key: &str, name: &str) -> ConfigError {
    ConfigError::Missing {
        key: format!("log.{key}"),
        why: format!("{} has no column `{name}`; its columns are {}", path.display(), header.join(", ")),
    }
}

/// The keys of `[log]`: the file, its columns, min_speed and `compare`.
fn read_keys(s: &mut Section) -> Result<LogKeys, ConfigError> {
    let file = s.opt_string("file")?.ok_or_else(|| ConfigError::Missing {
        key: "log.file".into(),
        why: "the log's CSV file, relative to the config (its t, delta and Ux columns and the compared ones)".into(),
    })?;
    let t_col = s.string_or("t_column", "t")?;
    let delta_col = s.string_or("delta_column", "delta")?;
    let ux_given = s.has("Ux_column");
    let ux_col = s.string_or("Ux_column", "Ux")?;
    let min_speed = s.f64_or("min_speed", 5.0)?;
    if !(min_speed.is_finite() && min_speed >= 0.0) {
        return Err(ConfigError::Param(vdsim::ParamError::OutOfRange {
            key: "log.min_speed".into(),
            value: min_speed,
            requirement: "finite and >= 0 (m/s)",
        }));
    }
    let mut compare: Vec<(String, String)> = Vec::new();
    match s.raw("compare") {
        None => {}
        Some(Value::Table(pairs)) => {
            for (column, measured) in pairs {
                let Value::String(measured) = measured else {
                    return Err(ConfigError::Type {
                        key: format!("log.compare.{column}"),
                        expected: "the log's column name (a string)",
                        found: measured.type_str().to_string(),
                    });
                };
                compare.push((column.clone(), measured.clone()));
            }
            s.resolve("compare", Value::Table(pairs.clone()));
        }
        Some(other) => {
            return Err(ConfigError::Type {
                key: "log.compare".into(),
                expected: "a table of history column = log column (`compare = { r = \"r_radps\" }`)",
                found: other.type_str().to_string(),
            });
        }
    }
    Ok(LogKeys { file, t_col, delta_col, ux_given, ux_col, min_speed, compare })
}

/// The steer and the speed from the log, in `root`, where the config does
/// not give its own: `driver.steer_mode = "data"` on its delta column, and
/// `simulation.speed` as a table over t from its Ux column.
fn give_inputs(root: &mut Table, keys: &LogKeys, path: &Path, header: &[String]) -> Result<(), ConfigError> {
    let has = |name: &str| header.iter().any(|h| h == name);
    let string = |v: &String| Value::String(v.clone());
    let driver_names_steer = root.get("driver").and_then(Value::as_table).is_some_and(|d| d.contains_key("steer_mode"));
    if !driver_names_steer {
        if !has(&keys.delta_col) {
            return Err(missing(path, header, "delta_column", &keys.delta_col));
        }
        let driver = root.entry("driver").or_insert_with(|| Value::Table(Table::new()));
        if let Value::Table(d) = driver {
            d.insert("steer_mode".into(), Value::String("data".into()));
            d.insert("file".into(), string(&keys.file));
            d.insert("t_column".into(), string(&keys.t_col));
            d.insert("delta_column".into(), string(&keys.delta_col));
        }
    }
    let simulation_gives_speed =
        root.get("simulation").and_then(Value::as_table).is_some_and(|d| d.contains_key("speed"));
    if (keys.ux_given || !simulation_gives_speed) && !has(&keys.ux_col) {
        return Err(missing(path, header, "Ux_column", &keys.ux_col));
    }
    if !simulation_gives_speed {
        let simulation = root.entry("simulation").or_insert_with(|| Value::Table(Table::new()));
        if let Value::Table(sim) = simulation {
            let mut speed = Table::new();
            speed.insert("file".into(), string(&keys.file));
            speed.insert("t_column".into(), string(&keys.t_col));
            speed.insert("column".into(), string(&keys.ux_col));
            sim.insert("speed".into(), Value::Table(speed));
        }
    }
    Ok(())
}

/// The measured samples: t, the speed and the steer where the log has
/// them, and the compared channels, each with something to compare.
fn read_drive(keys: LogKeys, path: &Path, header: &[String]) -> Result<(MeasuredDrive, Option<Vec<f64>>), ConfigError> {
    let has = |name: &str| header.iter().any(|h| h == name);
    let mut names: Vec<&str> = vec![&keys.t_col];
    let (with_speed, with_steer) = (has(&keys.ux_col), has(&keys.delta_col));
    if with_speed {
        names.push(&keys.ux_col);
    }
    if with_steer {
        names.push(&keys.delta_col);
    }
    for (column, measured) in &keys.compare {
        if !has(measured) {
            return Err(missing(path, header, &format!("compare.{column}"), measured));
        }
        names.push(measured);
    }
    let mut columns = read_columns(path, &names).map_err(csv_error)?.into_iter();
    let t = columns.next().unwrap_or_default();
    // The times as a table's are: finite, at least two, strictly increasing.
    vdsim::Table1D::new(t.clone(), vec![0.0; t.len()])
        .map_err(|source| ConfigError::Table { key: "log.t_column".into(), source })?;
    let speed = if with_speed { columns.next() } else { None };
    let steer = if with_steer { columns.next() } else { None };
    let channels: Vec<MeasuredChannel> = keys
        .compare
        .into_iter()
        .zip(columns)
        .map(|((column, measured_column), values)| MeasuredChannel { column, measured_column, values })
        .collect();
    check_comparable(path, &channels, speed.as_deref(), keys.min_speed, &keys.ux_col)?;
    Ok((MeasuredDrive { t, speed, channels, min_speed: keys.min_speed }, steer))
}

/// Something to compare: every channel has finite samples, and some sample
/// is at or above min_speed.
fn check_comparable(
    path: &Path,
    channels: &[MeasuredChannel],
    speed: Option<&[f64]>,
    min_speed: f64,
    ux_col: &str,
) -> Result<(), ConfigError> {
    for c in channels {
        if !c.values.iter().any(|v| v.is_finite()) {
            return Err(ConfigError::Invalid {
                key: format!("log.compare.{}", c.column),
                message: format!(
                    "{} column `{}` has no finite value: nothing to compare",
                    path.display(),
                    c.measured_column
                ),
            });
        }
    }
    if let (Some(speed), false) = (speed, channels.is_empty()) {
        let fastest = speed.iter().copied().filter(|v| v.is_finite()).fold(f64::NEG_INFINITY, f64::max);
        if fastest < min_speed {
            return Err(ConfigError::Invalid {
                key: "log.min_speed".into(),
                message: format!(
                    "{} m/s is above every sample's speed (at most {} m/s in column `{ux_col}`): no sample would be compared",
                    vdsim::display::short(min_speed),
                    vdsim::display::short(fastest)
                ),
            });
        }
    }
    Ok(())
}
