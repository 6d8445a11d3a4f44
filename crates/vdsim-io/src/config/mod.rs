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

mod error;
mod overrides;
mod reader;

pub use error::ConfigError;
pub use overrides::Override;

use crate::table_csv::read_columns;
use reader::{Section, unknown_hint};
use std::path::{Path, PathBuf};
use toml::{Table, Value};
use vdsim::{
    DataSteer, Driver, Initial, IntegratorKind, LoadModel, OutputMode, RampSteer, Simulation, Simulator, SineSteer,
    Speed, SteerInput, StepSteer, Table1D, TireModel, Tolerances, TorqueInput, Vehicle, VehicleModel,
};

/// The built-in configuration: the handout's Simulation #1.
pub const BUILTIN_TOML: &str = include_str!("default.toml");

const SECTIONS: [&str; 4] = ["vehicle", "simulation", "initial", "driver"];
const VEHICLE_KEYS: [&str; 16] = [
    "m",
    "Ca",
    "Cx",
    "Izz",
    "L",
    "a",
    "b",
    "mu_peak",
    "mu_slide",
    "d",
    "Re",
    "Jw",
    "drag",
    "rolling",
    "h",
    "roll_share_front",
];
const SIMULATION_KEYS: [&str; 11] =
    ["vmodel", "tmodel", "speed", "g", "dt", "t_end", "integrator", "small_angle", "output", "longitudinal", "loads"];
/// Keys only the adaptive integrator uses.
const ADAPTIVE_KEYS: [&str; 4] = ["rtol", "atol", "h_max", "h_init"];
const INITIAL_KEYS: [&str; 9] = ["Uy", "r", "r_deg", "Ux", "omega", "E", "N", "psi", "psi_deg"];

/// Keys of each torque mode, besides `torque_mode`.
const TORQUE_KEYS: [(&str, &[&str]); 4] = [
    ("none", &[]),
    ("constant", &["T", "T_total", "front_share"]),
    ("step", &["T0", "Tf", "T0_total", "Tf_total", "front_share", "torquetime"]),
    ("data", &["torque_t", "torque_T", "torque_file", "torque_t_column", "torque_columns"]),
];

/// Keys of each steer mode (besides `steer_mode`), `_deg` forms included.
const STEER_KEYS: [(&str, &[&str]); 4] = [
    ("step", &["delta0", "delta0_deg", "deltaf", "deltaf_deg", "steertime"]),
    ("ramp", &["delta0", "delta0_deg", "deltaramp", "deltaramp_deg", "steertime"]),
    ("sine", &["delta0", "delta0_deg", "amplitude", "amplitude_deg", "frequency", "steertime"]),
    ("data", &["t_exp", "delta_exp", "delta_exp_deg", "file", "t_column", "delta_column"]),
];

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
}

impl Config {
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
        let (text, origin, base, name) = match path {
            Some(path) => {
                let text = std::fs::read_to_string(path)
                    .map_err(|source| ConfigError::Read { path: path.to_path_buf(), source })?;
                let base = path.parent().unwrap_or(Path::new(".")).to_path_buf();
                let name = path.file_stem().map_or("config".into(), |s| s.to_string_lossy().into_owned());
                (text, path.display().to_string(), base, name)
            }
            None => (BUILTIN_TOML.to_string(), "the built-in config".into(), PathBuf::from("."), "default".into()),
        };
        let mut root = parse_toml(&text, &origin)?;
        overrides::apply(&mut root, overrides)?;
        let mut config = Config::from_table(&root, &base, &name)?;
        config.source = path.map(Path::to_path_buf);
        config.overrides = overrides.iter().map(|o| o.text.clone()).collect();
        Ok(config)
    }

    /// Checks the configuration `text`. `origin` names it in messages; files it
    /// names are relative to `base_dir`; `name` becomes [`Config::name`].
    pub fn parse(text: &str, origin: &str, base_dir: &Path, name: &str) -> Result<Config, ConfigError> {
        Config::from_table(&parse_toml(text, origin)?, base_dir, name)
    }

    /// Checks an already parsed TOML table (see [`Config::parse`]).
    pub fn from_table(root: &Table, base_dir: &Path, name: &str) -> Result<Config, ConfigError> {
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
        let empty = Table::new();
        let section = |name: &str| root.get(name).and_then(Value::as_table);
        let vehicle_table = section("vehicle").ok_or_else(|| ConfigError::Missing {
            key: "vehicle".into(),
            why: format!("the [vehicle] section with {} is required", VEHICLE_KEYS.join(", ")),
        })?;
        let driver_table = section("driver").ok_or_else(|| ConfigError::Missing {
            key: "driver".into(),
            why: "the [driver] section with steer_mode and its parameters is required".into(),
        })?;
        let (vehicle, vehicle_res) = read_vehicle(vehicle_table)?;
        let (simulation, simulation_res) = read_simulation(section("simulation").unwrap_or(&empty), base_dir)?;
        let (initial, initial_res) = read_initial(section("initial").unwrap_or(&empty))?;
        let (driver, driver_res) = read_driver(driver_table, base_dir)?;
        let simulator = Simulator::new(vehicle, simulation, driver, initial)?;
        let mut resolved = Table::new();
        resolved.insert("vehicle".into(), Value::Table(vehicle_res));
        resolved.insert("simulation".into(), Value::Table(simulation_res));
        resolved.insert("initial".into(), Value::Table(initial_res));
        resolved.insert("driver".into(), Value::Table(driver_res));
        Ok(Config { simulator, resolved, name: name.to_string(), source: None, overrides: Vec::new() })
    }

    /// The resolved configuration as TOML text.
    pub fn resolved_toml(&self) -> String {
        toml::to_string(&self.resolved).unwrap_or_default()
    }
}

fn parse_toml(text: &str, origin: &str) -> Result<Table, ConfigError> {
    text.parse().map_err(|e: toml::de::Error| ConfigError::Syntax {
        origin: origin.to_string(),
        message: e.to_string().trim_end().to_string(),
    })
}

fn read_vehicle(table: &Table) -> Result<(Vehicle, Table), ConfigError> {
    let mut s = Section::new("vehicle", table);
    let vehicle = Vehicle {
        m: s.f64("m", "vehicle mass, kg")?,
        ca: s.per_wheel("Ca", "cornering stiffness per wheel [lf, rf, lr, rr], N/rad")?,
        cx: s.per_wheel("Cx", "longitudinal stiffness per wheel [lf, rf, lr, rr], N per unit slip")?,
        izz: s.f64("Izz", "yaw moment of inertia, kg m^2")?,
        l: s.f64("L", "wheelbase, m")?,
        a: s.f64("a", "CG to front axle, m")?,
        b: s.f64("b", "CG to rear axle, m")?,
        mu_peak: s.per_wheel("mu_peak", "peak friction coefficient, a number or per wheel")?,
        mu_slide: s.per_wheel("mu_slide", "sliding friction coefficient, a number or per wheel")?,
        d: s.opt_pair("d")?,
        re: s.opt_f64("Re")?,
        jw: s.opt_per_wheel("Jw")?,
        drag: s.f64_or("drag", 0.0)?,
        rolling: s.f64_or("rolling", 0.0)?,
        h: s.opt_f64("h")?,
        roll_share_front: s.f64_or("roll_share_front", 0.5)?,
    };
    Ok((vehicle, s.finish(&VEHICLE_KEYS, &[], "")?))
}

fn read_simulation(table: &Table, base_dir: &Path) -> Result<(Simulation, Table), ConfigError> {
    let d = Simulation::default();
    let mut s = Section::new("simulation", table);
    let vmodel = s.choice("vmodel", "vehicle model", &VehicleModel::CHOICES, Some("bike"), VehicleModel::name)?;
    let tmodel = s.choice("tmodel", "tire model", &TireModel::CHOICES, Some("linear"), TireModel::name)?;
    let speed = read_speed(&mut s, base_dir)?;
    let g = s.f64_or("g", d.g)?;
    let dt = s.f64_or("dt", d.dt)?;
    let t_end = s.f64_or("t_end", d.t_end)?;
    let integrator =
        s.choice("integrator", "integrator", &IntegratorKind::CHOICES, Some("euler"), IntegratorKind::name)?;
    let small_angle = s.bool_or("small_angle", d.small_angle)?;
    let outputs = [("grid", OutputMode::Grid), ("steps", OutputMode::Steps)];
    let output = s.choice("output", "output mode", &outputs, Some("grid"), |m| match m {
        OutputMode::Grid => "grid",
        OutputMode::Steps => "steps",
    })?;
    let mut tolerances = Tolerances::default();
    if integrator == IntegratorKind::Dopri5 {
        tolerances.rtol = s.f64_or("rtol", tolerances.rtol)?;
        tolerances.atol = s.f64_or("atol", tolerances.atol)?;
        tolerances.h_max = s.opt_f64("h_max")?;
        tolerances.h_init = s.opt_f64("h_init")?;
    }
    let longitudinal = s.bool_or("longitudinal", false)?;
    let loads = s.choice("loads", "load model", &LoadModel::CHOICES, Some("static"), LoadModel::name)?;
    let simulation = Simulation {
        vmodel,
        tmodel,
        speed,
        g,
        dt,
        t_end,
        integrator,
        small_angle,
        tolerances,
        output,
        longitudinal,
        loads,
    };
    let adaptive_only: Vec<(&str, &str)> =
        ADAPTIVE_KEYS.iter().map(|&k| (k, "simulation.integrator = \"dopri5\"")).collect();
    let mut known = SIMULATION_KEYS.to_vec();
    if integrator == IntegratorKind::Dopri5 {
        known.extend(ADAPTIVE_KEYS);
    }
    let mode = format!("simulation.integrator = \"{}\"", integrator.name());
    let others = if integrator == IntegratorKind::Dopri5 { Vec::new() } else { adaptive_only };
    Ok((simulation, s.finish(&known, &others, &mode)?))
}

fn read_speed(s: &mut Section, base_dir: &Path) -> Result<Speed, ConfigError> {
    let key = s.key("speed");
    match s.raw("speed") {
        None => {
            s.resolve("speed", Value::Float(20.0));
            Ok(Speed::Constant(20.0))
        }
        Some(&Value::Float(ux)) => {
            s.resolve("speed", Value::Float(ux));
            Ok(Speed::Constant(ux))
        }
        Some(&Value::Integer(ux)) => {
            s.resolve("speed", Value::Float(ux as f64));
            Ok(Speed::Constant(ux as f64))
        }
        Some(Value::Table(t)) => {
            let mut sub = Section::new(key.clone(), t);
            let (times, values) =
                read_table(&mut sub, base_dir, ("t", "Ux"), ("t_column", "column"), ("t", "Ux"), false)?;
            let table = Table1D::new(times, values).map_err(|source| ConfigError::Table { key, source })?;
            let resolved = if sub.has("file") {
                sub.finish(&["file", "t_column", "column"], &[], "")?
            } else {
                let file_only = [("t_column", "a table read from `file`"), ("column", "a table read from `file`")];
                sub.finish(&["t", "Ux", "file"], &file_only, "an inline table")?
            };
            s.resolve("speed", Value::Table(resolved));
            Ok(Speed::Table(table))
        }
        Some(other) => Err(ConfigError::Type {
            key,
            expected: "a number (m/s), or a table { t = [...], Ux = [...] } or { file = \"log.csv\", t_column = \"t\", column = \"Ux\" }",
            found: format!("a {}", other.type_str()),
        }),
    }
}

/// Reads a table y(t) from `sub`: inline arrays under `inline = (t, y)` keys, or
/// a CSV `file` with the column names under the keys `columns = (t_key, y_key)`,
/// by default `defaults`. `angles`: the y values are angles (`y_deg` allowed
/// inline).
fn read_table(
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

fn read_torque(s: &mut Section, base_dir: &Path) -> Result<TorqueInput, ConfigError> {
    let names: Vec<(&'static str, &'static str)> = TorqueInput::NAMES.iter().map(|&n| (n, n)).collect();
    let mode = s.choice("torque_mode", "torque mode", &names, Some("none"), |n| n)?;
    let needs = |what: &str| format!("torque_mode = \"{mode}\" needs {what}");
    // A per-wheel torque `key`, or `total_key` spread by `front_share`.
    let torques = |s: &mut Section, key: &str, total_key: &str, default: Option<f64>| -> Result<_, ConfigError> {
        if s.has(key) && s.has(total_key) {
            return Err(ConfigError::Conflict {
                first: s.key(key),
                second: s.key(total_key),
                rule: format!("give the torque per wheel (`{key}`) or as a total with `front_share` (`{total_key}`)"),
            });
        }
        if s.has(total_key) || (!s.has(key) && default.is_none() && s.has("front_share")) {
            let total = s.f64(total_key, &needs(&format!("`{total_key}` (N m)")))?;
            let share = s.f64("front_share", &needs("`front_share` (0..1) with a total torque"))?;
            if !(0.0..=1.0).contains(&share) {
                return Err(ConfigError::Param(vdsim::ParamError::OutOfRange {
                    key: s.key("front_share"),
                    value: share,
                    requirement: "between 0 and 1",
                }));
            }
            return Ok(TorqueInput::split(total, share));
        }
        match (s.opt_per_wheel(key)?, default) {
            (Some(t), _) => Ok(t),
            (None, Some(d)) => {
                s.resolve(key, Value::Array(vec![Value::Float(d); 4]));
                Ok(vdsim::PerWheel::splat(d))
            }
            (None, None) => Err(s.missing(
                key,
                &needs(&format!("`{key}` (N m per wheel [lf, rf, lr, rr]) or `{total_key}` with `front_share`")),
            )),
        }
    };
    Ok(match mode {
        "none" => TorqueInput::None,
        "constant" => TorqueInput::Constant(torques(s, "T", "T_total", None)?),
        "step" => TorqueInput::Step {
            t0: torques(s, "T0", "T0_total", Some(0.0))?,
            tf: torques(s, "Tf", "Tf_total", None)?,
            torquetime: s.f64_or("torquetime", 0.0)?,
        },
        _ => {
            let (t, cols) = if let Some(file) = s.opt_string("torque_file")? {
                let t_col = s.string_or("torque_t_column", "t")?;
                let names: Vec<String> = match s.raw("torque_columns") {
                    None => ["T_lf", "T_rf", "T_lr", "T_rr"].map(String::from).to_vec(),
                    Some(Value::Array(a)) if a.len() == 4 && a.iter().all(Value::is_str) => {
                        a.iter().filter_map(|v| v.as_str().map(String::from)).collect()
                    }
                    Some(other) => {
                        return Err(ConfigError::Type {
                            key: s.key("torque_columns"),
                            expected: "4 column names [lf, rf, lr, rr]",
                            found: format!("a {}", other.type_str()),
                        });
                    }
                };
                s.resolve("torque_columns", Value::Array(names.iter().cloned().map(Value::String).collect()));
                let mut wanted: Vec<&str> = vec![t_col.as_str()];
                wanted.extend(names.iter().map(String::as_str));
                let mut read = read_columns(&base_dir.join(&file), &wanted)
                    .map_err(|source| ConfigError::Csv { key: s.key("torque_file"), source })?;
                let t = read.remove(0);
                let cols: [Vec<f64>; 4] = [read.remove(0), read.remove(0), read.remove(0), read.remove(0)];
                (t, cols)
            } else {
                let why = needs("`torque_t` (s) and `torque_T` ([lf, rf, lr, rr] rows), or `torque_file` (a CSV)");
                let t = s.opt_numbers("torque_t")?.ok_or_else(|| s.missing("torque_t", &why))?;
                let cols = s.opt_rows4("torque_T")?.ok_or_else(|| s.missing("torque_T", &why))?;
                (t, cols)
            };
            let key = s.key(if s.has("torque_file") { "torque_file" } else { "torque_t" });
            TorqueInput::Data(
                vdsim::PerWheel::torque_tables(&t, cols).map_err(|source| ConfigError::Table { key, source })?,
            )
        }
    })
}

fn read_initial(table: &Table) -> Result<(Initial, Table), ConfigError> {
    let mut s = Section::new("initial", table);
    let initial = Initial {
        uy: s.f64_or("Uy", 0.0)?,
        r: s.angle_or("r", 0.0)?,
        ux: s.opt_f64("Ux")?,
        omega: s.opt_per_wheel("omega")?,
        e: s.f64_or("E", 0.0)?,
        n: s.f64_or("N", 0.0)?,
        psi: s.angle_or("psi", 0.0)?,
    };
    Ok((initial, s.finish(&INITIAL_KEYS, &[], "")?))
}

fn read_driver(table: &Table, base_dir: &Path) -> Result<(Driver, Table), ConfigError> {
    let mut s = Section::new("driver", table);
    let names = SteerInput::NAMES;
    let choices: Vec<(&'static str, &'static str)> = names.iter().map(|&n| (n, n)).collect();
    let mode = s.choice("steer_mode", "steer mode", &choices, None, |n| n)?;
    let needs = |what: &str| format!("steer_mode = \"{mode}\" needs {what}");
    let steer = match mode {
        "step" => SteerInput::Step(StepSteer {
            delta0: s.angle_or("delta0", 0.0)?,
            deltaf: s.angle("deltaf", &needs("the steer angle after the step (rad; or deltaf_deg in degrees)"))?,
            steertime: s.f64_or("steertime", 0.0)?,
        }),
        "ramp" => SteerInput::Ramp(RampSteer {
            delta0: s.angle_or("delta0", 0.0)?,
            deltaramp: s.angle("deltaramp", &needs("the steer rate (rad/s; or deltaramp_deg in deg/s)"))?,
            steertime: s.f64_or("steertime", 0.0)?,
        }),
        "sine" => SteerInput::Sine(SineSteer {
            amplitude: s.angle("amplitude", &needs("the amplitude (rad; or amplitude_deg in degrees)"))?,
            frequency: s.f64("frequency", &needs("the frequency (Hz)"))?,
            steertime: s.f64_or("steertime", 0.0)?,
            delta0: s.angle_or("delta0", 0.0)?,
        }),
        _ => {
            let (t, delta) = read_table(
                &mut s,
                base_dir,
                ("t_exp", "delta_exp"),
                ("t_column", "delta_column"),
                ("t", "delta"),
                true,
            )?;
            let table = Table1D::new(t, delta).map_err(|source| ConfigError::Table {
                key: s.key(if s.has("file") { "file" } else { "t_exp" }),
                source,
            })?;
            SteerInput::Data(DataSteer { table })
        }
    };
    let torque = read_torque(&mut s, base_dir)?;
    let torque_mode = torque.name();
    let mut known = vec!["steer_mode", "torque_mode"];
    let mut owner_text: Vec<(&str, String)> = Vec::new();
    for (selector, table, chosen) in
        [("steer_mode", &STEER_KEYS[..], mode), ("torque_mode", &TORQUE_KEYS[..], torque_mode)]
    {
        for (m, keys) in table {
            if *m == chosen {
                known.extend_from_slice(keys);
            }
        }
        for (m, keys) in table {
            for k in keys.iter().filter(|k| !known.contains(k)) {
                match owner_text.iter_mut().find(|(kk, _)| kk == k) {
                    Some((_, owners)) => owners.push_str(&format!(", {selector} = \"{m}\"")),
                    None => owner_text.push((k, format!("{selector} = \"{m}\""))),
                }
            }
        }
    }
    let others: Vec<(&str, &str)> = owner_text.iter().map(|(k, o)| (*k, o.as_str())).collect();
    let modes = format!("driver.steer_mode = \"{mode}\" and driver.torque_mode = \"{torque_mode}\"");
    let resolved = s.finish(&known, &others, &modes)?;
    Ok((Driver { steer, torque }, resolved))
}
