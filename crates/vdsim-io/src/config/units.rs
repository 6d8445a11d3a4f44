//! The unit of each numeric config key, for axis labels and messages
//! (`simulation.speed` -> `m/s`). SI and radians, as the config reads them;
//! a key given in degrees (`driver.deltaf_deg`) is in `deg`.

/// (section, key, unit); `-` is a dimensionless number.
const UNITS: [(&str, &str, &str); 58] = [
    ("vehicle", "m", "kg"),
    ("vehicle", "Ca", "N/rad"),
    ("vehicle", "Cx", "N"),
    ("vehicle", "Izz", "kg m^2"),
    ("vehicle", "L", "m"),
    ("vehicle", "a", "m"),
    ("vehicle", "b", "m"),
    ("vehicle", "mu_peak", "-"),
    ("vehicle", "mu_slide", "-"),
    ("vehicle", "d", "m"),
    ("vehicle", "Re", "m"),
    ("vehicle", "Jw", "kg m^2"),
    ("vehicle", "drag", "kg/m"),
    ("vehicle", "rolling", "-"),
    ("vehicle", "h", "m"),
    ("vehicle", "roll_share_front", "-"),
    ("vehicle", "width", "m"),
    ("vehicle", "length", "m"),
    ("vehicle", "front_overhang", "m"),
    ("vehicle", "steering_ratio", "-"),
    ("vehicle", "sigma_alpha", "m"),
    ("vehicle", "sigma_kappa", "m"),
    ("simulation", "speed", "m/s"),
    ("simulation", "g", "m/s^2"),
    ("simulation", "dt", "s"),
    ("simulation", "t_start", "s"),
    ("simulation", "t_end", "s"),
    ("simulation", "v_low", "m/s"),
    ("simulation", "rtol", "-"),
    ("simulation", "atol", "-"),
    ("simulation", "h_max", "s"),
    ("simulation", "h_init", "s"),
    ("simulation", "record_every", "-"),
    ("simulation", "mu_profile", "-"),
    ("simulation", "v_max", "m/s"),
    ("simulation", "ax_max", "m/s^2"),
    ("simulation", "ax_min", "m/s^2"),
    ("initial", "Uy", "m/s"),
    ("initial", "r", "rad/s"),
    ("initial", "Ux", "m/s"),
    ("initial", "omega", "rad/s"),
    ("initial", "E", "m"),
    ("initial", "N", "m"),
    ("initial", "psi", "rad"),
    ("driver", "delta0", "rad"),
    ("driver", "deltaf", "rad"),
    ("driver", "steertime", "s"),
    ("driver", "deltaramp", "rad/s"),
    ("driver", "amplitude", "rad"),
    ("driver", "frequency", "Hz"),
    ("driver", "dwell", "s"),
    ("driver", "k_LK", "rad/m"),
    ("driver", "x_LA", "m"),
    ("driver", "e_abort", "m"),
    ("driver", "k_speed", "1/s"),
    ("driver", "torquetime", "s"),
    ("driver", "delta_max", "rad"),
    ("driver", "delta_rate_max", "rad/s"),
];

/// The unit of the numeric key `key` as `--set` and `--vary` name it
/// (`simulation.speed`, `vehicle.Ca.front`, `driver.deltaf_deg`), or None for
/// a key that is no number or not known here.
pub fn unit_of(key: &str) -> Option<&'static str> {
    let mut parts = key.split('.');
    let (section, name) = (parts.next()?, parts.next()?);
    // A per-wheel or per-axle part (`.front`, `.lf`) has its key's unit.
    if let Some(base) = name.strip_suffix("_deg") {
        return match UNITS.iter().find(|(s, k, _)| *s == section && *k == base)?.2 {
            "rad" => Some("deg"),
            "rad/s" => Some("deg/s"),
            _ => None, // an angle key only has a degree form
        };
    }
    UNITS.iter().find(|(s, k, _)| *s == section && *k == name).map(|u| u.2)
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
