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
pub mod units;

pub use error::ConfigError;
pub use log::LogReplay;
pub use overrides::Override;

use crate::table_csv::read_columns;
use reader::{Section, unknown_hint};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use toml::{Table, Value};
use vdsim::PerWheel;
use vdsim::tire::pacejka::MagicFormula;
use vdsim::{
    Initial, IntegratorKind, LoadModel, OutputMode, Simulation, Simulator, Speed, Table1D, TireModel, Tolerances,
    Vehicle, VehicleModel,
};
use vdsim_analysis::speed_profile::{ProfileLimits, speed_profile};

/// The built-in configuration: the handout's Simulation #1.
pub const BUILTIN_TOML: &str = include_str!("default.toml");

const SECTIONS: [&str; 6] = ["vehicle", "simulation", "initial", "driver", "path", "log"];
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
        // [log] names the steer and speed inputs it gives in the sections.
        let mut with_log = root.clone();
        let log = log::apply_log(&mut with_log, base_dir)?;
        let root = &with_log;
        let empty = Table::new();
        let section = |name: &str| root.get(name).and_then(Value::as_table);
        let vehicle_table = section("vehicle").ok_or_else(|| ConfigError::Missing {
            key: "vehicle".into(),
            why: format!("the [vehicle] section with {} is required", keys::known("vehicle", &[]).join(", ")),
        })?;
        let driver_table = match section("driver") {
            Some(table) => Some(table),
            None if !needs_driver => None,
            None => {
                return Err(ConfigError::Missing {
                    key: "driver".into(),
                    why: "the [driver] section with steer_mode and its parameters is required".into(),
                });
            }
        };
        let (vehicle, vehicle_res, tire_files) = read_vehicle(vehicle_table, base_dir)?;
        let (mut simulation, mut simulation_res, profile, output_format, from_data) =
            read_simulation(section("simulation").unwrap_or(&empty), base_dir)?;
        let path_res = match section("path") {
            Some(table) => {
                let (path, resolved) = path::read_path(table, base_dir, &vehicle, &simulation)?;
                simulation.path = Some(path);
                Some(resolved)
            }
            None => None,
        };
        if let Some(limits) = profile {
            let path = simulation.path.as_ref().ok_or_else(|| ConfigError::Missing {
                key: "path".into(),
                why: "simulation.speed = \"profile\" is the speed profile of a path: give a [path]".into(),
            })?;
            // The tires' own peak friction (the road's mu_peak for tires without one).
            let tire = simulation.tmodel.build(&vehicle)?;
            let mu = vdsim_analysis::grip::least_peak_friction(&vehicle, &simulation, &*tire);
            simulation.speed = Speed::AlongPath(speed_profile(path, mu, simulation.g, &limits));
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
            // Each compared channel is a column the run records.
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
        }
        let mut resolved = Table::new();
        resolved.insert("vehicle".into(), Value::Table(vehicle_res));
        resolved.insert("simulation".into(), Value::Table(simulation_res));
        resolved.insert("initial".into(), Value::Table(initial_res));
        if driver_table.is_some() {
            resolved.insert("driver".into(), Value::Table(driver_res));
        }
        if let Some(p) = path_res {
            resolved.insert("path".into(), Value::Table(p));
        }
        let log = log.map(|(replay, table)| {
            resolved.insert("log".into(), Value::Table(table));
            replay
        });
        Ok(Config {
            simulator,
            resolved,
            name: name.to_string(),
            source: None,
            overrides: Vec::new(),
            tire_files,
            log,
            output_format,
        })
    }

    /// The resolved configuration as TOML text.
    pub fn resolved_toml(&self) -> String {
        toml::to_string(&self.resolved).unwrap_or_default()
    }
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

/// Each wheel's Magic Formula.
type WheelFormulas = PerWheel<Arc<MagicFormula>>;

/// The Magic Formula of each wheel from `vehicle.tir` (every wheel) or
/// `tir_front` and `tir_rear`, files relative to `base_dir`.
fn read_tire_files(s: &mut Section, base_dir: &Path) -> Result<(Option<WheelFormulas>, Vec<TireFile>), ConfigError> {
    let (all, front, rear) = (s.opt_string("tir")?, s.opt_string("tir_front")?, s.opt_string("tir_rear")?);
    let read = |key: &str, file: &str| -> Result<(Arc<MagicFormula>, TireFile), ConfigError> {
        let path = base_dir.join(file);
        let tir = crate::tir::read_tir(&path)
            .map_err(|source| ConfigError::Tire { key: format!("vehicle.{key}"), source })?;
        let (formula, defaulted) =
            tir.magic_formula().map_err(|source| ConfigError::Tire { key: format!("vehicle.{key}"), source })?;
        Ok((Arc::new(formula), TireFile { key: format!("vehicle.{key}"), path, defaulted }))
    };
    match (all, front, rear) {
        (None, None, None) => Ok((None, Vec::new())),
        (Some(file), None, None) => {
            let (f, info) = read("tir", &file)?;
            Ok((Some(PerWheel([f.clone(), f.clone(), f.clone(), f])), vec![info]))
        }
        (None, Some(front), Some(rear)) => {
            let (f, fi) = read("tir_front", &front)?;
            let (r, ri) = read("tir_rear", &rear)?;
            Ok((Some(PerWheel([f.clone(), f, r.clone(), r])), vec![fi, ri]))
        }
        _ => Err(ConfigError::Missing {
            key: s.key("tir"),
            why: "give `tir` (every wheel) or both `tir_front` and `tir_rear`".into(),
        }),
    }
}

fn read_vehicle(table: &Table, base_dir: &Path) -> Result<(Vehicle, Table, Vec<TireFile>), ConfigError> {
    let mut s = Section::new("vehicle", table);
    let (magic_formula, tire_files) = read_tire_files(&mut s, base_dir)?;
    let vehicle = Vehicle {
        m: s.f64("m", &keys::why("vehicle", "m"))?,
        ca: s.per_wheel("Ca", &keys::why("vehicle", "Ca"))?,
        cx: s.opt_per_wheel("Cx")?,
        izz: s.f64("Izz", &keys::why("vehicle", "Izz"))?,
        l: s.f64("L", &keys::why("vehicle", "L"))?,
        a: s.f64("a", &keys::why("vehicle", "a"))?,
        b: s.f64("b", &keys::why("vehicle", "b"))?,
        mu_peak: s.per_wheel("mu_peak", &keys::why("vehicle", "mu_peak"))?,
        mu_slide: s.per_wheel("mu_slide", &keys::why("vehicle", "mu_slide"))?,
        d: s.opt_pair("d")?,
        re: s.opt_f64("Re")?,
        jw: s.opt_per_wheel("Jw")?,
        drag: s.f64_or("drag", 0.0)?,
        rolling: s.f64_or("rolling", 0.0)?,
        h: s.opt_f64("h")?,
        roll_share_front: s.f64_or("roll_share_front", 0.5)?,
        width: s.opt_f64("width")?,
        length: s.opt_f64("length")?,
        front_overhang: s.opt_f64("front_overhang")?,
        steering_ratio: s.opt_f64("steering_ratio")?,
        magic_formula,
        sigma_alpha: s.opt_per_wheel("sigma_alpha")?,
        sigma_kappa: s.opt_per_wheel("sigma_kappa")?,
    };
    Ok((vehicle, s.finish(&names(&keys::known("vehicle", &[])), &[], "")?, tire_files))
}

/// The limits of `speed = "profile"` (defaults of [`ProfileLimits`]).
fn read_profile_limits(s: &mut Section) -> Result<ProfileLimits, ConfigError> {
    let d = ProfileLimits::default();
    let limits = ProfileLimits {
        mu_profile: s.f64_or("mu_profile", d.mu_profile)?,
        v_max: s.f64_or("v_max", d.v_max)?,
        ax_max: s.f64_or("ax_max", d.ax_max)?,
        ax_min: s.f64_or("ax_min", d.ax_min)?,
    };
    let bad = |key: &str, value: f64, requirement: &'static str| {
        ConfigError::Param(vdsim::ParamError::OutOfRange { key: s.key(key), value, requirement })
    };
    if !(limits.mu_profile > 0.0 && limits.mu_profile <= 1.0) {
        return Err(bad("mu_profile", limits.mu_profile, "in (0, 1]"));
    }
    for (key, v) in [("v_max", limits.v_max), ("ax_max", limits.ax_max)] {
        if !(v.is_finite() && v > 0.0) {
            return Err(bad(key, v, "finite and > 0"));
        }
    }
    if !(limits.ax_min.is_finite() && limits.ax_min < 0.0) {
        return Err(bad("ax_min", limits.ax_min, "finite and < 0 (m/s^2, braking)"));
    }
    Ok(limits)
}

/// The adaptive method's tolerances (its keys only with it).
fn read_tolerances(s: &mut Section, integrator: IntegratorKind) -> Result<Tolerances, ConfigError> {
    let mut tolerances = Tolerances::default();
    if integrator == IntegratorKind::Dopri5 {
        tolerances.rtol = s.f64_or("rtol", tolerances.rtol)?;
        tolerances.atol = s.f64_or("atol", tolerances.atol)?;
        tolerances.h_max = s.opt_f64("h_max")?;
        tolerances.h_init = s.opt_f64("h_init")?;
        tolerances.stop_when_stiff = s.bool_or("stop_when_stiff", true)?;
    }
    Ok(tolerances)
}

/// `[simulation]`: the structure, its resolved table, the speed profile's
/// limits (`speed = "profile"`) and the history's format.
type SimulationRead = (Simulation, Table, Option<ProfileLimits>, crate::OutputFormat, FromData);

fn read_simulation(table: &Table, base_dir: &Path) -> Result<SimulationRead, ConfigError> {
    let d = Simulation::default();
    let mut s = Section::new("simulation", table);
    let vmodel = s.choice("vmodel", "vehicle model", &VehicleModel::CHOICES, Some("bike"), VehicleModel::name)?;
    let tmodel = s.choice("tmodel", "tire model", &TireModel::CHOICES, Some("linear"), TireModel::name)?;
    let speed = read_speed(&mut s, base_dir)?;
    let profile = if speed.is_none() { Some(read_profile_limits(&mut s)?) } else { None };
    // The profile is built once the path is known.
    let speed = speed.unwrap_or(Speed::Constant(1.0));
    let g = s.f64_or("g", d.g)?;
    let dt = s.f64_or("dt", d.dt)?;
    let (t_start, start_from_data) = time_or_data(&mut s, "t_start", d.t_start)?;
    let (t_end, end_from_data) = time_or_data(&mut s, "t_end", d.t_end)?;
    let integrator =
        s.choice("integrator", "integrator", &IntegratorKind::CHOICES, Some("euler"), IntegratorKind::name)?;
    let small_angle = s.bool_or("small_angle", d.small_angle)?;
    let v_low = s.f64_or("v_low", d.v_low)?;
    let outputs = [("grid", OutputMode::Grid), ("steps", OutputMode::Steps)];
    let output = s.choice("output", "output mode", &outputs, Some("grid"), |m| match m {
        OutputMode::Grid => "grid",
        OutputMode::Steps => "steps",
    })?;
    let tolerances = read_tolerances(&mut s, integrator)?;
    let longitudinal = s.bool_or("longitudinal", false)?;
    let loads = s.choice("loads", "load model", &LoadModel::CHOICES, Some("static"), LoadModel::name)?;
    let path_states = s.bool_or("path_states", false)?;
    let relaxation = s.bool_or("relaxation", false)?;
    let formats = crate::OutputFormat::CHOICES;
    let output_format =
        s.choice("output_format", "history format", &formats, Some("csv"), crate::OutputFormat::name)?;
    let record_every = s.count_or("record_every", 1)?;
    let record = s.opt_strings("record")?;
    let simulation = Simulation {
        vmodel,
        tmodel,
        speed,
        g,
        dt,
        t_start,
        t_end,
        integrator,
        small_angle,
        v_low,
        tolerances,
        output,
        longitudinal,
        loads,
        path: None,
        path_states,
        relaxation,
        record_every,
        record,
    };
    let mut selections = vec![("integrator", integrator.name())];
    if profile.is_some() {
        selections.push(("speed", "profile"));
    }
    let known = keys::known("simulation", &selections);
    let others = keys::elsewhere("simulation", &selections, "simulation.");
    let others: Vec<(&str, &str)> = others.iter().map(|(k, o)| (k.as_str(), o.as_str())).collect();
    let mode = format!("simulation.integrator = \"{}\"", integrator.name());
    let from_data = FromData { start: start_from_data, end: end_from_data };
    Ok((simulation, s.finish(&names(&known), &others, &mode)?, profile, output_format, from_data))
}

/// Which of `t_start`, `t_end` are `"data"`: the steer table's first and
/// last time, known once the driver is read.
#[derive(Clone, Copy, Debug, Default)]
struct FromData {
    start: bool,
    end: bool,
}

/// `key` (s) as a number, or `"data"` (returned as `default` and true).
fn time_or_data(s: &mut Section, key: &str, default: f64) -> Result<(f64, bool), ConfigError> {
    match s.peek(key) {
        Some(Value::String(word)) => {
            let word = word.clone();
            s.raw(key);
            if word == "data" {
                return Ok((default, true));
            }
            Err(ConfigError::Type {
                key: s.key(key),
                expected: "a number (s) or \"data\" (the steer table's first or last time)",
                found: format!("the string \"{word}\""),
            })
        }
        // A number, absent (the default), or the number reader's type error.
        _ => Ok((s.f64_or(key, default)?, false)),
    }
}

/// Sets the `"data"` times of `simulation` from the steer table of
/// `driver`, in `simulation` and its resolved table.
fn times_from_data(
    simulation: &mut Simulation,
    resolved: &mut Table,
    from_data: FromData,
    driver: &vdsim::Driver,
) -> Result<(), ConfigError> {
    if !(from_data.start || from_data.end) {
        return Ok(());
    }
    let key = if from_data.start { "simulation.t_start" } else { "simulation.t_end" };
    let Some((_, first, last)) = driver.steer.data_span() else {
        return Err(ConfigError::Missing {
            key: key.into(),
            why: format!(
                "\"data\" is the steer table's first or last time, and driver.steer_mode = \"{}\" has no table: give a number (s) or steer_mode = \"data\"",
                driver.steer.name()
            ),
        });
    };
    if from_data.start {
        simulation.t_start = first;
        resolved.insert("t_start".into(), Value::Float(first));
    }
    if from_data.end {
        simulation.t_end = last;
        resolved.insert("t_end".into(), Value::Float(last));
    }
    Ok(())
}

/// `simulation.speed`: a number, a table over t or over s, or `"profile"`
/// (None: built from the path later).
fn read_speed(s: &mut Section, base_dir: &Path) -> Result<Option<Speed>, ConfigError> {
    let key = s.key("speed");
    match s.raw("speed") {
        None => {
            s.resolve("speed", Value::Float(20.0));
            Ok(Some(Speed::Constant(20.0)))
        }
        Some(&Value::Float(ux)) => {
            s.resolve("speed", Value::Float(ux));
            Ok(Some(Speed::Constant(ux)))
        }
        Some(&Value::Integer(ux)) => {
            s.resolve("speed", Value::Float(ux as f64));
            Ok(Some(Speed::Constant(ux as f64)))
        }
        Some(Value::String(text)) if text == "profile" => {
            s.resolve("speed", Value::String("profile".into()));
            Ok(None)
        }
        Some(Value::Table(t)) => {
            let mut sub = Section::new(key.clone(), t);
            // Over the path's arc length s when the table says so.
            let along = sub.has("s") || sub.has("s_column");
            let (x, xcol) = if along { ("s", "s_column") } else { ("t", "t_column") };
            let (xs, values) = read_table(&mut sub, base_dir, (x, "Ux"), (xcol, "column"), (x, "Ux"), false)?;
            let table = Table1D::new(xs, values).map_err(|source| ConfigError::Table { key, source })?;
            let resolved = if sub.has("file") {
                sub.finish(&["file", xcol, "column"], &[], "")?
            } else {
                let file_only = [(xcol, "a table read from `file`"), ("column", "a table read from `file`")];
                sub.finish(&[x, "Ux", "file"], &file_only, "an inline table")?
            };
            s.resolve("speed", Value::Table(resolved));
            Ok(Some(if along { Speed::AlongPath(table) } else { Speed::Table(table) }))
        }
        Some(other) => Err(ConfigError::Type {
            key,
            expected: "a number (m/s), a table { t = [...], Ux = [...] } or { s = [...], Ux = [...] } (or from a `file`), or \"profile\"",
            found: format!("a {}", other.type_str()),
        }),
    }
}

/// Reads a table y(t) from `sub`: inline arrays under `inline = (t, y)` keys, or
/// a CSV `file` with the column names under the keys `columns = (t_key, y_key)`,
/// by default `defaults`. `angles`: the y values are angles (`y_deg` allowed
/// inline).
pub(crate) fn read_table(
    sub: &mut Section,
    base_dir: &Path,
    inline: (&str, &str),
    columns: (&str, &str),
    defaults: (&str, &str),
    angles: bool,
) -> Result<(Vec<f64>, Vec<f64>), ConfigError> {
    let y_deg = format!("{}_deg", inline.1);
    if sub.has("file") {
        if let Some(other) = [inline.0, inline.1, y_deg.as_str()].into_iter().find(|k| sub.has(k)) {
            return Err(ConfigError::Conflict {
                first: sub.key("file"),
                second: sub.key(other),
                rule: format!(
                    "a table comes either from `file` (a CSV) or from the inline arrays `{}` and `{}`",
                    inline.0, inline.1
                ),
            });
        }
    }
    if let Some(file) = sub.opt_string("file")? {
        let t_col = sub.string_or(columns.0, defaults.0)?;
        let y_col = sub.string_or(columns.1, defaults.1)?;
        let path = base_dir.join(&file);
        let mut cols = read_columns(&path, &[&t_col, &y_col])
            .map_err(|source| ConfigError::Csv { key: sub.key("file"), source })?;
        let y = cols.pop().unwrap_or_default();
        let t = cols.pop().unwrap_or_default();
        return Ok((t, y));
    }
    let why = format!(
        "a table needs `{}` and `{}` (inline arrays of the same length), or `file` (a CSV)",
        inline.0, inline.1
    );
    let t = sub.opt_numbers(inline.0)?.ok_or_else(|| sub.missing(inline.0, &why))?;
    let y = if angles { sub.opt_angles(inline.1)? } else { sub.opt_numbers(inline.1)? };
    let y = y.ok_or_else(|| sub.missing(inline.1, &why))?;
    Ok((t, y))
}

/// `[initial]`; `Ux` and `omega` only with longitudinal states (a lateral
/// run's Ux is `simulation.speed`, and it has no wheel spin).
fn read_initial(table: &Table, longitudinal: bool) -> Result<(Initial, Table), ConfigError> {
    let longitudinal_only = ["Ux", "omega"];
    if !longitudinal {
        for key in longitudinal_only {
            if table.contains_key(key) {
                return Err(ConfigError::WrongMode {
                    key: format!("initial.{key}"),
                    mode: "simulation.longitudinal = false (Ux is the input simulation.speed)".into(),
                    owner: "simulation.longitudinal = true".into(),
                });
            }
        }
    }
    let mut s = Section::new("initial", table);
    let initial = Initial {
        uy: s.f64_or("Uy", 0.0)?,
        r: s.angle_or("r", 0.0)?,
        ux: s.opt_f64("Ux")?,
        omega: s.opt_per_wheel("omega")?,
        east: s.opt_f64("E")?,
        north: s.opt_f64("N")?,
        psi: s.opt_angle("psi")?,
    };
    Ok((initial, s.finish(&names(&keys::known("initial", &[])), &[], "")?))
}
