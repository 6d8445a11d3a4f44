//! Colours and unit display shared by every figure.

use vdsim::Wheel;

/// The fixed colour of each wheel, the same in every figure of the project:
/// lf blue, rf orange, lr green, rr red.
pub fn wheel_color(wheel: Wheel) -> (u8, u8, u8) {
    match wheel {
        Wheel::Lf => (31, 119, 180),
        Wheel::Rf => (255, 127, 14),
        Wheel::Lr => (44, 160, 44),
        Wheel::Rr => (214, 39, 40),
    }
}

/// Colours for runs or columns in overlays, in order (cycled).
pub const PALETTE: [(u8, u8, u8); 10] = [
    (31, 119, 180),
    (214, 39, 40),
    (44, 160, 44),
    (148, 103, 189),
    (255, 127, 14),
    (23, 190, 207),
    (140, 86, 75),
    (227, 119, 194),
    (127, 127, 127),
    (188, 189, 34),
];

/// The `i`-th overlay colour.
pub fn palette(i: usize) -> (u8, u8, u8) {
    PALETTE[i % PALETTE.len()]
}

/// How values of `unit` are shown: the factor to multiply them by and the
/// unit to print. With `degrees`, radians become degrees (`rad/s` -> `deg/s`).
pub fn display_unit(unit: &str, degrees: bool) -> (f64, String) {
    if degrees && unit.starts_with("rad") {
        (180.0 / std::f64::consts::PI, unit.replacen("rad", "deg", 1))
    } else {
        (1.0, unit.to_string())
    }
}

/// An axis label `name [unit]`: `name [-]` for a dimensionless quantity
/// (unit `1`), `name` alone for an unknown unit.
pub fn axis_label(name: &str, unit: &str) -> String {
    match unit {
        "" => name.to_string(),
        "1" | "-" => format!("{name} [-]"),
        _ => format!("{name} [{unit}]"),
    }
}
