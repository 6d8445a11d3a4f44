//! Every part's configuration keys, one line per part ([`all`]), and what
//! the config reader, `vdsim explain` and the docs ask of them: a key by
//! name, the keys known with a selection of modes, and those known only
//! with another.

use crate::key::Key;

/// Every key, section by section; a part's keys are one line here.
pub fn all() -> Vec<&'static Key> {
    let tables: [&'static [Key]; 16] = [
        &crate::params::keys::VEHICLE,
        &crate::tire::KEYS,
        &crate::params::keys::SIMULATION,
        &crate::params::keys::INITIAL,
        &crate::params::keys::DRIVER,
        &crate::steering::step::KEYS,
        &crate::steering::ramp::KEYS,
        &crate::steering::sine::KEYS,
        &crate::steering::data::KEYS,
        &crate::steering::sine_dwell::KEYS,
        &crate::steering::lanekeeping::KEYS,
        &crate::steering::lag::KEYS,
        &crate::torques::KEYS,
        &crate::torques::speed_control::KEYS,
        &crate::params::keys::PATH,
        &crate::params::keys::LOG,
    ];
    tables.into_iter().flatten().collect()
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
