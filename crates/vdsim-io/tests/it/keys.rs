//! The key definitions (`vdsim::catalogue`) against the reader: every key
//! a config resolves is defined, and every default the definitions state is
//! the value the reader fills in, in every mode.

use std::path::Path;
use toml::{Table, Value};
use vdsim::catalogue as keys;
use vdsim::key::{Fallback, Kind};
use vdsim_io::Config;

/// A config for each mode a key can belong to: the built-in one with TOML
/// put under its sections (replacing them where they repeat a section).
const CASES: [&str; 11] = [
    "",
    "[driver]\nsteer_mode = \"ramp\"\ndeltaramp = 0.01",
    "[driver]\nsteer_mode = \"sine\"\namplitude = 0.01\nfrequency = 1.0",
    "[driver]\nsteer_mode = \"sine_dwell\"\namplitude = 0.01",
    "[driver]\nsteer_mode = \"data\"\nt_exp = [0.0, 1.0]\ndelta_exp = [0.0, 0.01]",
    "[driver]\nsteer_mode = \"lanekeeping\"\n[path]\nshape = \"straight\"",
    "[simulation]\nintegrator = \"dopri5\"",
    "[simulation]\nspeed = \"profile\"\n[driver]\nsteer_mode = \"lanekeeping\"\n[path]\nshape = \"circle\"\nradius = 100.0",
    "[simulation]\nlongitudinal = true\n[driver]\nsteer_mode = \"step\"\ndeltaf = 0.01\ntorque_mode = \"step\"\nTf = 10.0",
    "[simulation]\nlongitudinal = true\n[driver]\nsteer_mode = \"step\"\ndeltaf = 0.01\ntorque_mode = \"speed_control\"",
    "[simulation]\nlongitudinal = true\n[driver]\nsteer_mode = \"step\"\ndeltaf = 0.01\ntorque_mode = \"data\"\ntorque_t = [0.0, 1.0]\ntorque_T = [[0.0, 0.0, 0.0, 0.0], [1.0, 1.0, 1.0, 1.0]]",
];

/// The config of `case`, read: the built-in config with the case's
/// sections laid over it (a case's section replaces the built-in's `driver`;
/// others are merged), and the vehicle's longitudinal parameters.
fn read(case: &str) -> Config {
    let mut root: Table = vdsim_io::config::BUILTIN_TOML.parse().unwrap();
    let extra: Table = case.parse().unwrap();
    for (section, table) in extra {
        let Value::Table(table) = table else { unreachable!() };
        if section == "driver" {
            root.insert(section, Value::Table(table));
            continue;
        }
        let into = root.entry(section).or_insert_with(|| Value::Table(Table::new())).as_table_mut().unwrap();
        into.extend(table);
    }
    let vehicle = root["vehicle"].as_table().cloned().unwrap();
    let mut vehicle = vehicle;
    for (k, v) in [("Re", "0.31"), ("Jw", "1.2"), ("d", "[1.5, 1.5]"), ("h", "0.55"), ("width", "1.8")] {
        vehicle.insert(k.into(), format!("x = {v}").parse::<Table>().unwrap()["x"].clone());
    }
    root.insert("vehicle".into(), Value::Table(vehicle));
    Config::from_table(&root, Path::new("."), "keys").unwrap_or_else(|e| panic!("case {case:?}: {e}"))
}

/// Whether a resolved value is the default `text` (TOML): equal, or a
/// per-wheel default spread over the four wheels.
fn is_default(resolved: &Value, text: &str) -> bool {
    let default = format!("x = {text}").parse::<Table>().unwrap()["x"].clone();
    let number = |v: &Value| v.as_float().or_else(|| v.as_integer().map(|i| i as f64));
    match (resolved, &default) {
        (Value::Array(items), d) if !matches!(d, Value::Array(_)) => items.iter().all(|v| is_default(v, text)),
        (r, d) if number(r).is_some() && number(d).is_some() => number(r) == number(d),
        (r, d) => r == d,
    }
}

#[test]
fn every_resolved_key_is_defined_and_every_stated_default_is_the_readers() {
    let mut checked = 0;
    for case in CASES {
        let config = read(case);
        let given: Table = case.parse().unwrap();
        for (section, table) in &config.resolved {
            let Some(table) = table.as_table() else { continue };
            for (name, value) in table {
                let key = keys::find(section, name)
                    .unwrap_or_else(|| panic!("`{section}.{name}` resolved in case {case:?} but not defined"));
                let stated_in_case = given.get(section).and_then(|s| s.get(name)).is_some();
                let builtin: Table = vdsim_io::config::BUILTIN_TOML.parse().unwrap();
                let in_builtin = (builtin.get(section.as_str()).and_then(Value::as_table))
                    .is_some_and(|t| t.contains_key(name.as_str()) || t.contains_key(&format!("{name}_deg")));
                let Fallback::Value(text) = key.default else { continue };
                // A case's [driver] replaces the built-in one.
                let builtin_given = in_builtin && !(section == "driver" && case.contains("[driver]"));
                if stated_in_case || builtin_given {
                    continue; // given, not defaulted
                }
                assert!(
                    is_default(value, text),
                    "`{section}.{name}` defaults to {value} in case {case:?}, but its definition says {text}"
                );
                checked += 1;
            }
        }
    }
    assert!(checked >= 40, "only {checked} defaults checked");
}

#[test]
fn every_choice_lists_the_names_the_reader_takes() {
    let choices = |section: &str, name: &str| match keys::find(section, name).unwrap().kind {
        Kind::Choice(names) => names.to_vec(),
        other => panic!("{section}.{name} is {other:?}"),
    };
    let canonical = |names: Vec<&'static str>| {
        let mut out: Vec<&str> = Vec::new();
        for n in names {
            if !out.contains(&n) {
                out.push(n);
            }
        }
        out
    };
    assert_eq!(
        choices("simulation", "tmodel"),
        canonical(vdsim::TireModel::CHOICES.iter().map(|(_, m)| m.name()).collect())
    );
    assert_eq!(
        choices("simulation", "vmodel"),
        canonical(vdsim::VehicleModel::CHOICES.iter().map(|(n, _)| *n).collect())
    );
    assert_eq!(
        choices("simulation", "integrator"),
        canonical(vdsim::IntegratorKind::CHOICES.iter().map(|(_, m)| m.name()).collect())
    );
    assert_eq!(
        choices("simulation", "loads"),
        canonical(vdsim::LoadModel::CHOICES.iter().map(|(_, m)| m.name()).collect())
    );
    assert_eq!(
        choices("simulation", "output_format"),
        canonical(vdsim_io::OutputFormat::CHOICES.iter().map(|(_, m)| m.name()).collect())
    );
    assert_eq!(
        choices("driver", "feedforward"),
        canonical(vdsim::Feedforward::CHOICES.iter().map(|(_, m)| m.name()).collect())
    );
    assert_eq!(choices("driver", "drive"), canonical(vdsim::Drive::CHOICES.iter().map(|(_, m)| m.name()).collect()));
}

#[test]
fn every_numeric_key_has_a_unit_and_every_key_a_doc() {
    for k in keys::all() {
        assert!(!k.doc.is_empty(), "{} has no doc", k.dotted());
        if k.kind.is_numeric() {
            assert!(!k.unit.is_empty(), "{} is a number without a unit", k.dotted());
            assert!(vdsim_io::config::units::unit_of(&k.dotted()).is_some(), "{}", k.dotted());
        }
    }
}
