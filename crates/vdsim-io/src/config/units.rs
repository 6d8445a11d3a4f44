//! The unit of each numeric config key, for axis labels and messages
//! (`simulation.speed` -> `m/s`). SI and radians, as the config reads them;
//! a key given in degrees (`driver.deltaf_deg`) is in `deg`.

/// The unit of `section.name` from its definition ([`vdsim::catalogue`]),
/// `-` for a pure number; None for a key without a unit (a name, a flag).
fn unit(section: &str, name: &str) -> Option<&'static str> {
    let key = vdsim::catalogue::all().into_iter().find(|k| k.section == section && k.name == name)?;
    match key.unit {
        "" => None,
        "1" => Some("-"),
        unit => Some(unit),
    }
}

/// The unit of the numeric key `key` as `--set` and `--vary` name it
/// (`simulation.speed`, `vehicle.Ca.front`, `driver.deltaf_deg`), or None for
/// a key that is no number or not known here.
pub fn unit_of(key: &str) -> Option<&'static str> {
    let mut parts = key.split('.');
    let (section, name) = (parts.next()?, parts.next()?);
    // A per-wheel or per-axle part (`.front`, `.lf`) has its key's unit.
    if let Some(base) = name.strip_suffix("_deg") {
        return match unit(section, base)? {
            "rad" => Some("deg"),
            "rad/s" => Some("deg/s"),
            _ => None, // an angle key only has a degree form
        };
    }
    unit(section, name)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keys_have_their_units_as_the_config_reads_them() {
        assert_eq!(unit_of("simulation.speed"), Some("m/s"));
        assert_eq!(unit_of("vehicle.Ca.front"), Some("N/rad"));
        assert_eq!(unit_of("driver.deltaf_deg"), Some("deg"));
        assert_eq!(unit_of("initial.r_deg"), Some("deg/s"));
        assert_eq!(unit_of("vehicle.mu_peak"), Some("-"));
        assert_eq!(unit_of("simulation.tmodel"), None);
        assert_eq!(unit_of("speed"), None);
    }
}
