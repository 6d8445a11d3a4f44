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

/// What `[log]` adds to the config before it is read: the steer and speed
/// entries it gives, in `root`; and the measured drive.
pub(crate) fn apply_log(root: &mut Table, base_dir: &Path) -> Result<Option<(LogReplay, Table)>, ConfigError> {
    let Some(Value::Table(table)) = root.get("log").cloned() else { return Ok(None) };
    let mut s = Section::new("log", &table);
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
    let known = vdsim::catalogue::known("log", &[]);
    let resolved = s.finish(&known.iter().map(String::as_str).collect::<Vec<_>>(), &[], "")?;
    let path = base_dir.join(&file);
    let csv_error = |source| ConfigError::Csv { key: "log.file".into(), source };
    let header = read_header(&path).map_err(csv_error)?;
    let has = |name: &str| header.iter().any(|h| h == name);
    // A name the log has twice: which column is meant cannot be known.
    let used = [t_col.as_str(), delta_col.as_str(), ux_col.as_str()];
    for name in used.into_iter().chain(compare.iter().map(|c| c.1.as_str())) {
        if header.iter().filter(|h| *h == name).count() > 1 {
            return Err(ConfigError::Invalid {
                key: "log.file".into(),
                message: format!("{} has two columns named `{name}`: rename one", path.display()),
            });
        }
    }
    let missing = |key: &str, name: &str| ConfigError::Missing {
        key: format!("log.{key}"),
        why: format!("{} has no column `{name}`; its columns are {}", path.display(), header.join(", ")),
    };
    // The steer and the speed, where the config does not give its own.
    let driver_names_steer = root.get("driver").and_then(Value::as_table).is_some_and(|d| d.contains_key("steer_mode"));
    if !driver_names_steer {
        if !has(&delta_col) {
            return Err(missing("delta_column", &delta_col));
        }
        let driver = root.entry("driver").or_insert_with(|| Value::Table(Table::new()));
        if let Value::Table(d) = driver {
            d.insert("steer_mode".into(), Value::String("data".into()));
            d.insert("file".into(), Value::String(file.clone()));
            d.insert("t_column".into(), Value::String(t_col.clone()));
            d.insert("delta_column".into(), Value::String(delta_col.clone()));
        }
    }
    let simulation_gives_speed =
        root.get("simulation").and_then(Value::as_table).is_some_and(|d| d.contains_key("speed"));
    if ux_given && !has(&ux_col) {
        return Err(missing("Ux_column", &ux_col));
    }
    if !simulation_gives_speed {
        if !has(&ux_col) {
            return Err(missing("Ux_column", &ux_col));
        }
        let simulation = root.entry("simulation").or_insert_with(|| Value::Table(Table::new()));
        if let Value::Table(sim) = simulation {
            let mut speed = Table::new();
            speed.insert("file".into(), Value::String(file.clone()));
            speed.insert("t_column".into(), Value::String(t_col.clone()));
            speed.insert("column".into(), Value::String(ux_col.clone()));
            sim.insert("speed".into(), Value::Table(speed));
        }
    }
    root.remove("log");
    // The measured samples: t, the speed where the log has one, the channels.
    let mut names: Vec<&str> = vec![&t_col];
    let with_speed = has(&ux_col);
    if with_speed {
        names.push(&ux_col);
    }
    let with_steer = has(&delta_col);
    if with_steer {
        names.push(&delta_col);
    }
    for (_, measured) in &compare {
        if !has(measured) {
            return Err(missing(
                &format!("compare.{}", compare.iter().find(|c| &c.1 == measured).map_or("", |c| &c.0)),
                measured,
            ));
        }
        names.push(measured);
    }
    let mut columns = read_columns(&path, &names).map_err(csv_error)?.into_iter();
    let t = columns.next().unwrap_or_default();
    // The times as a table's are: finite, at least two, strictly increasing.
    vdsim::Table1D::new(t.clone(), vec![0.0; t.len()])
        .map_err(|source| ConfigError::Table { key: "log.t_column".into(), source })?;
    let speed = if with_speed { columns.next() } else { None };
    let steer = if with_steer { columns.next() } else { None };
    let channels: Vec<MeasuredChannel> = compare
        .into_iter()
        .zip(columns)
        .map(|((column, measured_column), values)| MeasuredChannel { column, measured_column, values })
        .collect();
    // Something to compare: a channel with finite samples, at speeds at or
    // above min_speed.
    for c in &channels {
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
    if let (Some(speed), false) = (&speed, channels.is_empty()) {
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
    let drive = MeasuredDrive { t, speed, channels, min_speed };
    Ok(Some((LogReplay { file: path, drive, steer }, resolved)))
}
