//! `[simulation]` and `[initial]`: how the run is made (models, speed,
//! times, integrator, outputs) and where it starts; the tables a speed or a
//! steer reads.

use super::reader::Section;
use super::{ConfigError, keys, names};
use crate::table_csv::read_columns;
use std::path::Path;
use toml::{Table, Value};
use vdsim::{
    BodyModel, Initial, IntegratorKind, LoadModel, OutputMode, Simulation, Speed, Table1D, TireModel, Tolerances,
    VehicleModel,
};
use vdsim_analysis::speed_profile::ProfileLimits;

/// A table against speed from the CSV file `file` (relative to
/// `base_dir`): the column `v_mps` and the columns `names`, for the key
/// `key`; speeds increasing, values finite and > 0.
fn speed_table(key: String, base_dir: &Path, file: &str, names: &[&str]) -> Result<Vec<Table1D>, ConfigError> {
    let mut all = vec!["v_mps"];
    all.extend_from_slice(names);
    let cols =
        read_columns(&base_dir.join(file), &all).map_err(|source| ConfigError::Csv { key: key.clone(), source })?;
    for (name, col) in all.iter().zip(&cols).skip(1) {
        if let Some(&v) = col.iter().find(|v| !(v.is_finite() && **v > 0.0)) {
            return Err(ConfigError::Param(vdsim::ParamError::OutOfRange {
                key: format!("{key} ({file}, column {name})"),
                value: v,
                requirement: "finite and > 0 (m/s^2)",
            }));
        }
    }
    cols[1..]
        .iter()
        .map(|c| {
            Table1D::new(cols[0].clone(), c.clone()).map_err(|source| ConfigError::Table { key: key.clone(), source })
        })
        .collect()
}

/// The limits of the speed profile and the lap (defaults of
/// [`ProfileLimits`]), read whatever the speed: `vdsim raceline` laps
/// with them too.
fn read_profile_limits(s: &mut Section, base_dir: &Path) -> Result<ProfileLimits, ConfigError> {
    let d = ProfileLimits::default();
    let mut limits = ProfileLimits {
        mu_profile: s.f64_or("mu_profile", d.mu_profile)?,
        v_max: s.f64_or("v_max", d.v_max)?,
        ax_max: s.f64_or("ax_max", d.ax_max)?,
        ax_min: s.f64_or("ax_min", d.ax_min)?,
        gg_exponent: s.f64_or("gg_exponent", d.gg_exponent)?,
        power: s.opt_f64("P_max")?,
        ..d
    };
    let bad = |key: &str, value: f64, requirement: &'static str| {
        ConfigError::Param(vdsim::ParamError::OutOfRange { key: s.key(key), value, requirement })
    };
    if !(limits.mu_profile > 0.0 && limits.mu_profile <= 1.0) {
        return Err(bad("mu_profile", limits.mu_profile, "in (0, 1]"));
    }
    if !(1.0..=2.0).contains(&limits.gg_exponent) {
        return Err(bad("gg_exponent", limits.gg_exponent, "in [1, 2] (1 a diamond, 2 an ellipse)"));
    }
    for (key, v) in [("v_max", limits.v_max), ("ax_max", limits.ax_max), ("P_max", limits.power.unwrap_or(1.0))] {
        if !(v.is_finite() && v > 0.0) {
            return Err(bad(key, v, "finite and > 0"));
        }
    }
    if !(limits.ax_min.is_finite() && limits.ax_min < 0.0) {
        return Err(bad("ax_min", limits.ax_min, "finite and < 0 (m/s^2, braking)"));
    }
    if let Some(file) = s.opt_string("ggv")? {
        let mut t = speed_table(s.key("ggv"), base_dir, &file, &["ax_max_mps2", "ay_max_mps2"])?.into_iter();
        limits.ggv = t.next().zip(t.next());
    }
    if let Some(file) = s.opt_string("drive_limit")? {
        let t = speed_table(s.key("drive_limit"), base_dir, &file, &["ax_max_machines_mps2"])?;
        limits.drive_limit = t.into_iter().next();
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

/// `[simulation]`: the structure, its resolved table, whether the speed is
/// the profile (`speed = "profile"`) and the profile's and the lap's
/// limits, and the history's format.
pub(super) type SimulationRead = (Simulation, Table, (bool, ProfileLimits), crate::OutputFormat, FromData);

pub(super) fn read_simulation(table: &Table, base_dir: &Path) -> Result<SimulationRead, ConfigError> {
    let d = Simulation::default();
    let mut s = Section::new("simulation", table);
    let vmodel = s.choice("vmodel", "vehicle model", &VehicleModel::CHOICES, Some("bike"), VehicleModel::name)?;
    let tmodel = s.choice("tmodel", "tire model", &TireModel::CHOICES, Some("linear"), TireModel::name)?;
    let speed = read_speed(&mut s, base_dir)?;
    let profile = (speed.is_none(), read_profile_limits(&mut s, base_dir)?); // built once the path is known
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
    let body = s.choice("body", "body model", &BodyModel::CHOICES, Some("rigid"), BodyModel::name)?;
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
        body,
        path: None,
        path_states,
        relaxation,
        record_every,
        record,
    };
    let from_data = FromData { start: start_from_data, end: end_from_data };
    let resolved = finish(s, integrator, profile.0)?;
    Ok((simulation, resolved, profile, output_format, from_data))
}

/// `[simulation]`'s resolved table, every key checked against those the
/// integrator (and a speed profile) know.
fn finish(s: Section, integrator: IntegratorKind, profile: bool) -> Result<Table, ConfigError> {
    let mut selections = vec![("integrator", integrator.name())];
    if profile {
        selections.push(("speed", "profile"));
    }
    let known = keys::known("simulation", &selections);
    let others = keys::elsewhere("simulation", &selections, "simulation.");
    let others: Vec<(&str, &str)> = others.iter().map(|(k, o)| (k.as_str(), o.as_str())).collect();
    let mode = format!("simulation.integrator = \"{}\"", integrator.name());
    s.finish(&names(&known), &others, &mode)
}

/// Which of `t_start`, `t_end` are `"data"`: the steer table's first and
/// last time, known once the driver is read.
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct FromData {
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
pub(super) fn times_from_data(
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
pub(super) fn read_initial(table: &Table, longitudinal: bool) -> Result<(Initial, Table), ConfigError> {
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
        phi: s.angle_or("phi", 0.0)?,
        p: s.angle_or("p", 0.0)?,
    };
    Ok((initial, s.finish(&names(&keys::known("initial", &[])), &[], "")?))
}
