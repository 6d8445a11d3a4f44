//! The `[driver]` section: the steering law and the torque law, each chosen
//! by its mode's name from a table (mode name -> reader and its keys).
//!
//! A new built-in mode is one row of [`STEER_MODES`] or [`TORQUE_MODES`] and
//! its reader; nothing else names the modes.

use super::reader::Section;
use super::{ConfigError, read_table};
use crate::table_csv::read_columns;
use std::path::Path;
use std::sync::Arc;
use toml::{Table, Value};
use vdsim::{
    ConstantTorque, DataSteer, DataTorque, Drive, Driver, Feedforward, Lanekeeping, Law, NoTorque, PerWheel, RampSteer,
    SineDwell, SineSteer, SpeedControl, StepSteer, StepTorque, Table1D, split_torque,
};

/// A mode of a driver law: its name and its reader (its keys are defined
/// beside its law: [`vdsim::catalogue`]).
pub(crate) struct Mode<T: ?Sized> {
    /// The name in the config (`steer_mode = "step"`).
    pub name: &'static str,
    /// Reads the mode's keys from the section (paths relative to the folder).
    pub read: fn(&mut Section, &Path) -> Result<Arc<T>, ConfigError>,
}

/// The steer modes (`driver.steer_mode`).
pub(crate) const STEER_MODES: [Mode<dyn Law>; 6] = [
    Mode { name: "step", read: read_step },
    Mode { name: "ramp", read: read_ramp },
    Mode { name: "sine", read: read_sine },
    Mode { name: "data", read: read_data_steer },
    Mode { name: "sine_dwell", read: read_sine_dwell },
    Mode { name: "lanekeeping", read: read_lanekeeping },
];

/// The torque modes (`driver.torque_mode`).
pub(crate) const TORQUE_MODES: [Mode<dyn Law>; 5] = [
    Mode { name: "none", read: |_, _| Ok(Arc::new(NoTorque)) },
    Mode { name: "constant", read: read_constant_torque },
    Mode { name: "step", read: read_step_torque },
    Mode { name: "data", read: read_data_torque },
    Mode { name: "speed_control", read: read_speed_control },
];

fn steer_needs(mode: &str, what: &str) -> String {
    format!("steer_mode = \"{mode}\" needs {what}")
}

fn read_step(s: &mut Section, _: &Path) -> Result<Arc<dyn Law>, ConfigError> {
    let after = steer_needs("step", "the steer angle after the step (rad; or deltaf_deg in degrees)");
    Ok(Arc::new(StepSteer {
        delta0: s.angle_or("delta0", 0.0)?,
        deltaf: s.angle("deltaf", &after)?,
        steertime: s.f64_or("steertime", 0.0)?,
    }))
}

fn read_ramp(s: &mut Section, _: &Path) -> Result<Arc<dyn Law>, ConfigError> {
    let rate = steer_needs("ramp", "the steer rate (rad/s; or deltaramp_deg in deg/s)");
    Ok(Arc::new(RampSteer {
        delta0: s.angle_or("delta0", 0.0)?,
        deltaramp: s.angle("deltaramp", &rate)?,
        steertime: s.f64_or("steertime", 0.0)?,
    }))
}

fn read_sine(s: &mut Section, _: &Path) -> Result<Arc<dyn Law>, ConfigError> {
    Ok(Arc::new(SineSteer {
        amplitude: s.angle("amplitude", &steer_needs("sine", "the amplitude (rad; or amplitude_deg in degrees)"))?,
        frequency: s.f64("frequency", &steer_needs("sine", "the frequency (Hz)"))?,
        steertime: s.f64_or("steertime", 0.0)?,
        delta0: s.angle_or("delta0", 0.0)?,
    }))
}

fn read_data_steer(s: &mut Section, base_dir: &Path) -> Result<Arc<dyn Law>, ConfigError> {
    let (t, delta) =
        read_table(s, base_dir, ("t_exp", "delta_exp"), ("t_column", "delta_column"), ("t", "delta"), true)?;
    let table = Table1D::new(t, delta)
        .map_err(|source| ConfigError::Table { key: s.key(if s.has("file") { "file" } else { "t_exp" }), source })?;
    Ok(Arc::new(DataSteer { table }))
}

fn read_sine_dwell(s: &mut Section, _: &Path) -> Result<Arc<dyn Law>, ConfigError> {
    Ok(Arc::new(SineDwell {
        amplitude: s
            .angle("amplitude", &steer_needs("sine_dwell", "the amplitude (rad; or amplitude_deg in degrees)"))?,
        frequency: s.f64_or("frequency", SineDwell::FREQUENCY)?,
        dwell: s.f64_or("dwell", SineDwell::DWELL)?,
        steertime: s.f64_or("steertime", 0.0)?,
    }))
}

fn read_lanekeeping(s: &mut Section, _: &Path) -> Result<Arc<dyn Law>, ConfigError> {
    let feedforward =
        s.choice("feedforward", "feedforward", &Feedforward::CHOICES, Some("fiala"), Feedforward::name)?;
    let law = Lanekeeping::new(s.f64_or("k_LK", Lanekeeping::K_LK)?, s.f64_or("x_LA", Lanekeeping::X_LA)?, feedforward);
    Ok(Arc::new(law.with_limits(s.opt_angle("delta_max")?, s.opt_angle("delta_rate_max")?)))
}

fn torque_needs(mode: &str, what: &str) -> String {
    format!("torque_mode = \"{mode}\" needs {what}")
}

/// A per-wheel torque `key` (N m), or `total_key` spread by `front_share`.
fn per_wheel_torque(
    s: &mut Section,
    mode: &str,
    (key, total_key): (&str, &str),
    default: Option<f64>,
) -> Result<PerWheel<f64>, ConfigError> {
    if s.has(key) && s.has(total_key) {
        return Err(ConfigError::Conflict {
            first: s.key(key),
            second: s.key(total_key),
            rule: format!("give the torque per wheel (`{key}`) or as a total with `front_share` (`{total_key}`)"),
        });
    }
    if s.has(total_key) || (!s.has(key) && default.is_none() && s.has("front_share")) {
        let total = s.f64(total_key, &torque_needs(mode, &format!("`{total_key}` (N m)")))?;
        let share = s.f64("front_share", &torque_needs(mode, "`front_share` (0..1) with a total torque"))?;
        if !(0.0..=1.0).contains(&share) {
            return Err(ConfigError::Param(vdsim::ParamError::OutOfRange {
                key: s.key("front_share"),
                value: share,
                requirement: "between 0 and 1",
            }));
        }
        return Ok(split_torque(total, share));
    }
    match (s.opt_per_wheel(key)?, default) {
        (Some(t), _) => Ok(t),
        (None, Some(d)) => {
            s.resolve(key, Value::Array(vec![Value::Float(d); 4]));
            Ok(PerWheel::splat(d))
        }
        (None, None) => {
            let what = format!("`{key}` (N m per wheel [lf, rf, lr, rr]) or `{total_key}` with `front_share`");
            Err(s.missing(key, &torque_needs(mode, &what)))
        }
    }
}

fn read_constant_torque(s: &mut Section, _: &Path) -> Result<Arc<dyn Law>, ConfigError> {
    Ok(Arc::new(ConstantTorque(per_wheel_torque(s, "constant", ("T", "T_total"), None)?)))
}

fn read_step_torque(s: &mut Section, _: &Path) -> Result<Arc<dyn Law>, ConfigError> {
    Ok(Arc::new(StepTorque {
        t0: per_wheel_torque(s, "step", ("T0", "T0_total"), Some(0.0))?,
        tf: per_wheel_torque(s, "step", ("Tf", "Tf_total"), None)?,
        torquetime: s.f64_or("torquetime", 0.0)?,
    }))
}

fn read_speed_control(s: &mut Section, _: &Path) -> Result<Arc<dyn Law>, ConfigError> {
    Ok(Arc::new(SpeedControl {
        k_speed: s.f64_or("k_speed", SpeedControl::K_SPEED)?,
        drive: s.choice("drive", "driven wheels", &Drive::CHOICES, Some("rwd"), Drive::name)?,
        brake_front: s.f64_or("brake_front", SpeedControl::BRAKE_FRONT)?,
    }))
}

/// `torque_columns`: four column names, default `T_lf` ... `T_rr`.
fn torque_column_names(s: &mut Section) -> Result<Vec<String>, ConfigError> {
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
    Ok(names)
}

fn read_data_torque(s: &mut Section, base_dir: &Path) -> Result<Arc<dyn Law>, ConfigError> {
    let (t, cols) = if let Some(file) = s.opt_string("torque_file")? {
        let t_col = s.string_or("torque_t_column", "t")?;
        let names = torque_column_names(s)?;
        let mut wanted: Vec<&str> = vec![t_col.as_str()];
        wanted.extend(names.iter().map(String::as_str));
        let mut read = read_columns(&base_dir.join(&file), &wanted)
            .map_err(|source| ConfigError::Csv { key: s.key("torque_file"), source })?;
        let t = read.remove(0);
        let cols: [Vec<f64>; 4] = [read.remove(0), read.remove(0), read.remove(0), read.remove(0)];
        (t, cols)
    } else {
        let why =
            torque_needs("data", "`torque_t` (s) and `torque_T` ([lf, rf, lr, rr] rows), or `torque_file` (a CSV)");
        let t = s.opt_numbers("torque_t")?.ok_or_else(|| s.missing("torque_t", &why))?;
        let cols = s.opt_rows4("torque_T")?.ok_or_else(|| s.missing("torque_T", &why))?;
        (t, cols)
    };
    let key = s.key(if s.has("torque_file") { "torque_file" } else { "torque_t" });
    Ok(Arc::new(DataTorque::new(&t, cols).map_err(|source| ConfigError::Table { key, source })?))
}

/// The mode of `modes` that `selector` names (default `default`), read.
fn read_mode<T: ?Sized>(
    s: &mut Section,
    base_dir: &Path,
    (selector, what): (&str, &'static str),
    modes: &[Mode<T>],
    default: Option<&str>,
) -> Result<(Arc<T>, &'static str), ConfigError> {
    let choices: Vec<(&'static str, usize)> = modes.iter().enumerate().map(|(i, m)| (m.name, i)).collect();
    let index = s.choice(selector, what, &choices, default, |i| modes[i].name)?;
    Ok(((modes[index].read)(s, base_dir)?, modes[index].name))
}

/// Reads `[driver]`: the steering law and the torque law by their modes,
/// each with exactly its own keys.
pub(crate) fn read_driver(table: &Table, base_dir: &Path) -> Result<(Driver, Table), ConfigError> {
    let mut s = Section::new("driver", table);
    let (steer, steer_mode) = read_mode(&mut s, base_dir, ("steer_mode", "steer mode"), &STEER_MODES, None)?;
    let steer = match s.opt_f64("steer_lag")? {
        Some(tau) => Arc::new(vdsim::steering::SteerLag::new(steer, tau)),
        None => steer,
    };
    let (torque, torque_mode) =
        read_mode(&mut s, base_dir, ("torque_mode", "torque mode"), &TORQUE_MODES, Some("none"))?;
    let e_abort = s.f64_or("e_abort", Driver::E_ABORT)?;
    let selections = [("steer_mode", steer_mode), ("torque_mode", torque_mode)];
    let known = vdsim::catalogue::known("driver", &selections);
    let known: Vec<&str> = known.iter().map(String::as_str).collect();
    let owners = vdsim::catalogue::elsewhere("driver", &selections, "");
    let others: Vec<(&str, &str)> = owners.iter().map(|(k, o)| (k.as_str(), o.as_str())).collect();
    let modes = format!("driver.steer_mode = \"{steer_mode}\" and driver.torque_mode = \"{torque_mode}\"");
    let resolved = s.finish(&known, &others, &modes)?;
    Ok((Driver { steer, torque, e_abort }, resolved))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_mode_can_be_explained() {
        // `vdsim explain NAME` for every steer and torque mode a config names.
        for name in STEER_MODES.iter().map(|m| m.name).chain(TORQUE_MODES.iter().map(|m| m.name)) {
            if name == "none" {
                continue; // no torque: nothing to explain beyond `torques`
            }
            let found = !matches!(vdsim::explain::lookup(name), vdsim::explain::Lookup::Unknown { .. });
            assert!(found, "`vdsim explain {name}` finds nothing");
        }
    }
}
