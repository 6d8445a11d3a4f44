//! Every part's configuration keys and recorded columns, one line per part
//! ([`PARTS`]), and what the config reader, `vdsim explain`, the docs and
//! the history readers ask of them: a key by name, the keys known with a
//! selection of modes, those known only with another, and a column by name
//! ([`known_quantity`]).

use crate::key::Key;
use crate::quantity::Quantity;

/// One part's registration: its keys, and the columns it may record (every
/// one it can have, whatever its settings).
pub struct Entry {
    /// Its keys, in the order the docs list them.
    pub keys: &'static [Key],
    /// The columns it may record.
    pub columns: fn() -> Vec<Quantity>,
}

/// A part with `keys` that records `columns`.
const fn part(keys: &'static [Key], columns: fn() -> Vec<Quantity>) -> Entry {
    Entry { keys, columns }
}

/// No columns of its own.
fn none() -> Vec<Quantity> {
    Vec::new()
}

/// Every part, section by section; a part is one line here. The model's
/// columns (the body's, the path's, the relaxation's) are the vehicle
/// model's, [`every_model_column`](crate::layout::every_model_column).
#[rustfmt::skip]
pub const PARTS: [Entry; 20] = [
    part(&crate::params::keys::VEHICLE, crate::layout::every_model_column),
    part(&crate::tire::KEYS, none),
    part(&crate::tire::fiala_load::KEYS, none),
    part(&crate::body_roll::KEYS, none),
    part(&crate::sprung_body::KEYS, none),
    part(&crate::params::keys::SIMULATION, none),
    part(&crate::params::keys::INITIAL, none),
    part(&crate::params::keys::DRIVER, none),
    part(&crate::steering::step::KEYS, none),
    part(&crate::steering::ramp::KEYS, none),
    part(&crate::steering::sine::KEYS, none),
    part(&crate::steering::data::KEYS, none),
    part(&crate::steering::sine_dwell::KEYS, none),
    part(&crate::steering::lanekeeping::KEYS, crate::steering::lanekeeping::columns),
    part(&crate::steering::lag::KEYS, crate::steering::lag::columns),
    part(&crate::torques::KEYS, none),
    part(&crate::torques::speed_control::KEYS, crate::torques::speed_control::columns),
    part(&crate::params::keys::PATH, none),
    part(&crate::params::keys::TRACK, none),
    part(&crate::params::keys::LOG, none),
];

/// Every key, section by section.
pub fn all() -> Vec<&'static Key> {
    PARTS.iter().flat_map(|p| p.keys.iter()).collect()
}

/// Every column any part may record, `t` first, each name once (the first
/// part's meaning where two share one).
pub fn columns() -> Vec<Quantity> {
    let mut out = vec![Quantity::new("t", "s", "time")];
    for q in PARTS.iter().flat_map(|p| (p.columns)()) {
        if !out.iter().any(|o| o.name == q.name) {
            out.push(q);
        }
    }
    out
}

/// The description (unit, meaning) of a history column named `name` that
/// some configuration of the built-in parts records, or `t`.
pub fn known_quantity(name: &str) -> Option<Quantity> {
    columns().into_iter().find(|q| q.name == name)
}

/// The key `section.name` (`name` may be a `_deg` spelling of an angle
/// key), with its first definition if several modes share the name.
pub fn find(section: &str, name: &str) -> Option<&'static Key> {
    all().into_iter().find(|k| k.section == section && k.spellings().iter().any(|s| s == name))
}

/// The keys of `section` known always or with one of `selections`
/// (`[("steer_mode", "step")]`), every spelling, each once.
pub fn known(section: &str, selections: &[(&str, &str)]) -> Vec<String> {
    let mut names: Vec<String> = Vec::new();
    for k in all().into_iter().filter(|k| k.section == section) {
        if k.with.is_empty() || selections.iter().any(|(s, m)| k.applies_with(s, m)) {
            for name in k.spellings() {
                if !names.contains(&name) {
                    names.push(name);
                }
            }
        }
    }
    names
}

/// The keys of `section` not known with `selections`, each with the
/// selections that know it, as `{prefix}{selector} = "{mode}"` joined by
/// commas (for "is not used by ...; it belongs to ..." messages).
pub fn elsewhere(section: &str, selections: &[(&str, &str)], prefix: &str) -> Vec<(String, String)> {
    let known = known(section, selections);
    let mut out: Vec<(String, String)> = Vec::new();
    for k in all().into_iter().filter(|k| k.section == section && !k.with.is_empty()) {
        for name in k.spellings().into_iter().filter(|n| !known.contains(n)) {
            let owners = k.with.iter().map(|(s, m)| format!("{prefix}{s} = \"{m}\""));
            match out.iter_mut().find(|(n, _)| *n == name) {
                Some((_, o)) => {
                    for owner in owners {
                        if !o.split(", ").any(|x| x == owner) {
                            o.push_str(&format!(", {owner}"));
                        }
                    }
                }
                None => out.push((name, owners.collect::<Vec<_>>().join(", "))),
            }
        }
    }
    out
}

/// The description of a required key for a "missing" message: its doc and
/// unit (`vehicle mass, kg`); the name itself for a key not defined here.
pub fn why(section: &str, name: &str) -> String {
    match find(section, name) {
        Some(k) if !k.unit.is_empty() && k.unit != "1" => format!("{}, {}", k.doc, k.unit),
        Some(k) => k.doc.to_string(),
        None => name.to_string(),
    }
}
