//! The TOML configuration: the handout's structures under the handout's names.
//!
//! ```toml
//! [vehicle]      # m, Ca, Cx, Izz, L, a, b, mu_peak, mu_slide
//! [simulation]   # vmodel, tmodel, speed, g, dt, t_end, integrator, small_angle
//! [initial]      # Uy, r (optional, zeros)
//! [driver]       # steer_mode and its parameters
//! ```
//!
//! Every key is checked: unknown keys (with the closest known one suggested),
//! unknown names, missing keys, wrong types, and values the models cannot use
//! are [`ConfigError`]s that name the key. Angles are radians; any angle key may
//! be given in degrees with a `_deg` suffix instead.

mod driver;
mod error;
pub mod log;
mod overrides;
mod path;
mod reader;
mod simulation;
mod track;
pub mod units;
mod vehicle;

pub use error::ConfigError;
pub use log::LogReplay;
pub use overrides::Override;

pub(crate) use simulation::read_table;
use simulation::{read_initial, read_simulation, times_from_data};
use vehicle::read_vehicle;

use reader::unknown_hint;
use std::path::{Path, PathBuf};
use toml::{Table, Value};
use vdsim::path::track::Track;
use vdsim::{Simulation, Simulator, Speed, Vehicle};
use vdsim_analysis::speed_profile::{ProfileLimits, speed_profile};

/// The built-in configuration: the handout's Simulation #1.
pub const BUILTIN_TOML: &str = include_str!("default.toml");

const SECTIONS: [&str; 7] = ["vehicle", "simulation", "initial", "driver", "path", "track", "log"];
use vdsim::catalogue as keys;

/// The keys of `section` known with `selections`, as the reader's lists take
/// them.
fn names(list: &[String]) -> Vec<&str> {
    list.iter().map(String::as_str).collect()
}

/// A checked configuration, ready to run.
#[derive(Clone, Debug)]
pub struct Config {
    /// The validated simulation.
    pub simulator: Simulator,
    /// The configuration as resolved: every key with its value, defaults filled
    /// in, angles in radians, per-wheel values as 4-vectors.
    pub resolved: Table,
    /// Short name of the configuration: the file stem, or `default` for the
    /// built-in one. Names the default output folder.
    pub name: String,
    /// The file it was read from, if any.
    pub source: Option<PathBuf>,
    /// The overrides applied (`KEY=VALUE`, in order).
    pub overrides: Vec<String>,
    /// The `.tir` property files read (`vehicle.tir`, `tir_front`,
    /// `tir_rear`): key, file, and the optional coefficients the file did
    /// not have (taken at their neutral value).
    pub tire_files: Vec<TireFile>,
    /// `simulation.output_format`: the history's file format(s) (a
    /// command's `--format` overrides it).
    pub output_format: crate::OutputFormat,
    /// `[log]`: the measured drive the run replays and is compared with.
    pub log: Option<log::LogReplay>,
    /// `[track]`: the race track, if any.
    pub track: Option<Track>,
    /// The speed profile's and the lap's limits (`simulation.mu_profile`,
    /// `v_max`, `ax_max`, `ax_min`, `gg_exponent`, `ggv`, `drive_limit`,
    /// `P_max`).
    pub lap_limits: ProfileLimits,
}

/// A `.tir` property file a config read.
#[derive(Clone, Debug, PartialEq)]
pub struct TireFile {
    /// The config key that named it.
    pub key: String,
    /// The file.
    pub path: PathBuf,
    /// The optional coefficients it did not carry, at their neutral value.
    pub defaulted: Vec<&'static str>,
}

/// What gave the value a config error is about, for its message: the last
/// `--set` of one of the error's keys (or of a table holding it, or of a key
/// within it) as `` `--set KEY=VALUE` ``, else `origin` (the file's name, or
/// `the built-in config`).
pub fn blame(e: &ConfigError, origin: &str, overrides: &[Override]) -> String {
    let keys = e.keys();
    let within = |a: &str, b: &str| a == b || a.starts_with(&format!("{b}.")) || b.starts_with(&format!("{a}."));
    match overrides.iter().rev().find(|o| keys.iter().any(|k| within(k, &o.key))) {
        Some(o) => format!("`--set {}`", o.text),
        None => origin.to_string(),
    }
}

impl Config {
    /// The text of the built-in configuration (the handout's Simulation #1).
    pub const BUILTIN_TOML: &'static str = BUILTIN_TOML;

    /// The built-in configuration, the handout's Simulation #1.
    pub fn builtin() -> Result<Config, ConfigError> {
        Config::parse(BUILTIN_TOML, "the built-in config", Path::new("."), "default")
    }

    /// Reads and checks the config file at `path`. Files it names (steer data,
    /// speed logs) are relative to its folder.
    pub fn load(path: &Path) -> Result<Config, ConfigError> {
        Config::load_with(Some(path), &[])
    }

    /// The config file at `path` (or the built-in one for `None`) with
    /// `overrides` applied before it is checked.
    pub fn load_with(path: Option<&Path>, overrides: &[Override]) -> Result<Config, ConfigError> {
        Config::load_opts(path, overrides, true)
    }

    /// As [`Config::load_with`], for a caller that defines the driver itself
    /// (a standard test): a config of `[vehicle]` (and `[simulation]`) alone
    /// is complete, its driver then a zero steer that the caller replaces.
    pub fn load_vehicle(path: Option<&Path>, overrides: &[Override]) -> Result<Config, ConfigError> {
        Config::load_opts(path, overrides, false)
    }

    fn load_opts(path: Option<&Path>, overrides: &[Override], needs_driver: bool) -> Result<Config, ConfigError> {
        let (text, origin, base, name) = match path {
            Some(path) => {
                let text = crate::input::read_text(path).map_err(ConfigError::Read)?;
                let (base, name) = Config::base_and_name(path);
                (text, path.display().to_string(), base, name)
            }
            None => (BUILTIN_TOML.to_string(), "the built-in config".into(), PathBuf::from("."), "default".into()),
        };
        let mut config = Config::parse_opts(&text, &origin, &base, &name, overrides, needs_driver)?;
        config.source = path.map(Path::to_path_buf);
        Ok(config)
    }

    fn parse_opts(
        text: &str,
        origin: &str,
        base_dir: &Path,
        name: &str,
        overrides: &[Override],
        needs_driver: bool,
    ) -> Result<Config, ConfigError> {
        let mut root = parse_toml(text, origin)?;
        overrides::apply(&mut root, overrides)?;
        let mut config = Config::from_table_opts(&root, base_dir, name, needs_driver)?;
        config.overrides = overrides.iter().map(|o| o.text.clone()).collect();
        Ok(config)
    }

    /// The folder the files named in the config file at `path` are relative
    /// to, and the config's short name (the file stem).
    pub fn base_and_name(path: &Path) -> (PathBuf, String) {
        let base = path.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new(".")).to_path_buf();
        let name = path.file_stem().map_or("config".into(), |s| s.to_string_lossy().into_owned());
        (base, name)
    }

    /// Checks the configuration `text` with `overrides` applied first (see
    /// [`Config::parse`]).
    pub fn parse_with(
        text: &str,
        origin: &str,
        base_dir: &Path,
        name: &str,
        overrides: &[Override],
    ) -> Result<Config, ConfigError> {
        Config::parse_opts(text, origin, base_dir, name, overrides, true)
    }

    /// As [`Config::parse_with`], for a caller that defines the driver itself
    /// (see [`Config::load_vehicle`]).
    pub fn parse_vehicle_with(
        text: &str,
        origin: &str,
        base_dir: &Path,
        name: &str,
        overrides: &[Override],
    ) -> Result<Config, ConfigError> {
        Config::parse_opts(text, origin, base_dir, name, overrides, false)
    }

    /// Checks the configuration `text`. `origin` names it in messages; files it
    /// names are relative to `base_dir`; `name` becomes [`Config::name`].
    pub fn parse(text: &str, origin: &str, base_dir: &Path, name: &str) -> Result<Config, ConfigError> {
        Config::from_table(&parse_toml(text, origin)?, base_dir, name)
    }

    /// Checks an already parsed TOML table (see [`Config::parse`]).
    pub fn from_table(root: &Table, base_dir: &Path, name: &str) -> Result<Config, ConfigError> {
        Config::from_table_opts(root, base_dir, name, true)
    }

    fn from_table_opts(root: &Table, base_dir: &Path, name: &str, needs_driver: bool) -> Result<Config, ConfigError> {
        check_sections(root)?;
        // [log] names the steer and speed inputs it gives in the sections.
        let mut with_log = root.clone();
        let log = log::apply_log(&mut with_log, base_dir)?;
        let root = &with_log;
        let empty = Table::new();
        let section = |name: &str| root.get(name).and_then(Value::as_table);
        let (vehicle_table, driver_table) = required_sections(root, needs_driver)?;
        let (vehicle, vehicle_res, tire_files) = read_vehicle(vehicle_table, base_dir)?;
        let (mut simulation, mut simulation_res, profile, output_format, from_data) =
            read_simulation(section("simulation").unwrap_or(&empty), base_dir)?;
        let (track, track_res, path_res) =
            read_track_and_path(section("track"), section("path"), base_dir, &vehicle, &mut simulation)?;
        let (along_path, lap_limits) = profile;
        if along_path {
            simulation.speed = profile_speed(&simulation, &vehicle, &lap_limits)?;
        }
        let (initial, initial_res) = read_initial(section("initial").unwrap_or(&empty), simulation.longitudinal)?;
        let (driver, driver_res) = match driver_table {
            Some(table) => driver::read_driver(table, base_dir)?,
            None => {
                (vdsim::Driver::steering(vdsim::StepSteer { delta0: 0.0, deltaf: 0.0, steertime: 0.0 }), Table::new())
            }
        };
        times_from_data(&mut simulation, &mut simulation_res, from_data, &driver)?;
        let simulator = Simulator::new(vehicle, simulation, driver, initial)?;
        if let Some((replay, _)) = &log {
            check_compared(&simulator, replay)?;
        }
        let sections = [
            ("vehicle", Some(vehicle_res)),
            ("simulation", Some(simulation_res)),
            ("initial", Some(initial_res)),
            ("driver", driver_table.map(|_| driver_res)),
            ("path", path_res),
            ("track", track_res),
        ];
        let mut resolved: Table =
            sections.into_iter().filter_map(|(k, t)| Some((k.to_string(), Value::Table(t?)))).collect();
        let log = log.map(|(replay, table)| {
            resolved.insert("log".into(), Value::Table(table));
            replay
        });
        let name = name.to_string();
        Ok(Config {
            simulator,
            resolved,
            name,
            source: None,
            overrides: Vec::new(),
            tire_files,
            log,
            output_format,
            track,
            lap_limits,
        })
    }

    /// The car of the lap simulation: the vehicle's mass, drag and rolling
    /// resistance, its tires' least peak friction (as `speed = "profile"`
    /// uses), within [`Config::lap_limits`].
    pub fn lap_car(&self) -> vdsim_analysis::lap::LapCar {
        let sim = &self.simulator;
        let mu = vdsim_analysis::grip::least_peak_friction(sim.vehicle(), sim.simulation(), sim.tire());
        self.lap_limits.lap_car(sim.vehicle(), mu, sim.simulation().g)
    }

    /// The resolved configuration as TOML text.
    pub fn resolved_toml(&self) -> String {
        toml::to_string(&self.resolved).unwrap_or_default()
    }
}

/// The track, and the resolved `[track]` and `[path]` sections.
type TrackAndPath = (Option<Track>, Option<Table>, Option<Table>);

/// `[track]` and `[path]` (their tables, if given): the track, and the
/// path into `simulation` (without a `[path]`, the track's centre line);
/// the sections' resolved tables.
fn read_track_and_path(
    track: Option<&Table>,
    path: Option<&Table>,
    base_dir: &Path,
    vehicle: &Vehicle,
    simulation: &mut Simulation,
) -> Result<TrackAndPath, ConfigError> {
    let (track, track_res) = match track {
        Some(table) => track::read_track(table, base_dir).map(|(t, r)| (Some(t), Some(r)))?,
        None => (None, None),
    };
    let path_res = match path {
        Some(table) => {
            let (path, resolved) = path::read_path(table, base_dir, vehicle, simulation)?;
            simulation.path = Some(path);
            Some(resolved)
        }
        None => {
            simulation.path = track.as_ref().map(|t| std::sync::Arc::new(t.centre().clone()));
            None
        }
    };
    Ok((track, track_res, path_res))
}

/// The `[vehicle]` section, and `[driver]` (required if `needs_driver`).
fn required_sections(root: &Table, needs_driver: bool) -> Result<(&Table, Option<&Table>), ConfigError> {
    let section = |name: &str| root.get(name).and_then(Value::as_table);
    let vehicle = section("vehicle").ok_or_else(|| ConfigError::Missing {
        key: "vehicle".into(),
        why: format!("the [vehicle] section with {} is required", keys::known("vehicle", &[]).join(", ")),
    })?;
    let driver = section("driver");
    if driver.is_none() && needs_driver {
        return Err(ConfigError::Missing {
            key: "driver".into(),
            why: "the [driver] section with steer_mode and its parameters is required".into(),
        });
    }
    Ok((vehicle, driver))
}

/// Every top-level key of `root` is one of [`SECTIONS`], and a table.
fn check_sections(root: &Table) -> Result<(), ConfigError> {
    for (key, value) in root {
        if !SECTIONS.contains(&key.as_str()) {
            return Err(ConfigError::UnknownKey { key: key.clone(), hint: unknown_hint("", key, &SECTIONS) });
        }
        if !value.is_table() {
            return Err(ConfigError::Type {
                key: key.clone(),
                expected: "a table ([section])",
                found: format!("a {}", value.type_str()),
            });
        }
    }
    Ok(())
}

/// `simulation.speed = "profile"`: the speed profile of the run's path
/// within `limits`, at the tires' own peak friction (the road's mu_peak for
/// tires without one).
fn profile_speed(simulation: &Simulation, vehicle: &Vehicle, limits: &ProfileLimits) -> Result<Speed, ConfigError> {
    let path = simulation.path.as_ref().ok_or_else(|| ConfigError::Missing {
        key: "path".into(),
        why: "simulation.speed = \"profile\" is the speed profile of a path: give a [path]".into(),
    })?;
    let tire = simulation.tmodel.build(vehicle, simulation.g)?;
    let mu = vdsim_analysis::grip::least_peak_friction(vehicle, simulation, &*tire);
    Ok(Speed::AlongPath(speed_profile(path, &limits.lap_car(vehicle, mu, simulation.g))))
}

/// Each channel the log compares is a column the run records.
fn check_compared(simulator: &Simulator, replay: &LogReplay) -> Result<(), ConfigError> {
    use vdsim::Model;
    let names: Vec<&str> = simulator.columns().iter().map(|q| q.name.as_str()).collect();
    for c in &replay.drive.channels {
        if !names.contains(&c.column.as_str()) {
            let closest = vdsim::display::closest_names(&c.column, &names, 3);
            return Err(ConfigError::UnknownName {
                key: format!("log.compare.{}", c.column),
                value: c.column.clone(),
                what: "history column to compare (the key is the run's column, the value the log's)",
                allowed: if closest.is_empty() {
                    names.join(", ")
                } else {
                    format!("{}; did you mean {}?", names.join(", "), closest.join(", "))
                },
            });
        }
    }
    Ok(())
}

fn parse_toml(text: &str, origin: &str) -> Result<Table, ConfigError> {
    text.parse().map_err(|e: toml::de::Error| {
        let mut message = e.to_string().trim_end().to_string();
        if let Some(hint) = matlab_hint(text) {
            message.push('\n');
            message.push_str(&hint);
        }
        ConfigError::Syntax { origin: origin.to_string(), message }
    })
}

/// What to write instead, for a text with a line of MATLAB in it (the
/// course's `vehicle.m = 1737;`, `%` comments): None if none looks so.
fn matlab_hint(text: &str) -> Option<String> {
    text.lines().enumerate().find_map(|(i, line)| {
        let code = line.split('%').next().unwrap_or("").trim();
        let (lhs, rhs) = code.split_once('=')?;
        let (lhs, rhs) = (lhs.trim(), rhs.trim());
        let name_like = !lhs.is_empty() && lhs.chars().all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '.');
        if !(name_like && rhs.ends_with(';')) {
            return None;
        }
        let value = rhs.trim_end_matches(';').trim().replace('\'', "\"");
        let write = match lhs.rsplit_once('.') {
            Some((section, key)) => {
                format!("`{key} = {value}` under `[{section}]` (or the dotted key `{lhs} = {value}`)")
            }
            None => format!("`{lhs} = {value}`"),
        };
        Some(format!(
            "line {} looks like MATLAB (`{code}`): in TOML write {write}, with no `;`, strings in double quotes, \
             vectors as [a, b, c] and comments after `#` (or convert a whole parameter script: vdsim convert params.m > cfg.toml)",
            i + 1
        ))
    })
}
