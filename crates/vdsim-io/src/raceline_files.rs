//! The files of `vdsim raceline`: `raceline.csv`, the line's samples and
//! its lap (s, x, y, psi, kappa, v, ax, ay, t), and `raceline.json`, what
//! the lap and the solve came to and the car's limits.
//!
//! `raceline.csv` is also a path file (`[path] file = "raceline.csv"`: its
//! x, y) and a speed table (`speed = { file = "raceline.csv", s_column =
//! "s", column = "v" }`).

use serde_json::{Value, json};
use vdsim_analysis::lap::{Grip, LapCar};
use vdsim_analysis::raceline::{Raceline, RacelineSettings};

/// The columns of `raceline.csv` with their units.
pub const COLUMNS: [(&str, &str); 9] = [
    ("s", "m, arc length along the line"),
    ("x", "m, east"),
    ("y", "m, north"),
    ("psi", "rad, heading counter-clockwise from east"),
    ("kappa", "1/m, curvature (positive left)"),
    ("v", "m/s, speed"),
    ("ax", "m/s^2, longitudinal acceleration"),
    ("ay", "m/s^2, lateral acceleration v^2 kappa"),
    ("t", "s, time from the first sample"),
];

/// `raceline.csv`'s text: a `#` line of units, the header, a row per sample.
pub fn raceline_csv(line: &Raceline) -> String {
    let units: Vec<String> = COLUMNS.iter().map(|(n, u)| format!("{n} [{u}]")).collect();
    let mut out = format!("# {}\n", units.join("; "));
    out.push_str(&COLUMNS.iter().map(|(n, _)| *n).collect::<Vec<_>>().join(","));
    out.push('\n');
    let [s, x, y, psi, kappa] = &line.samples;
    let lap = &line.lap;
    for i in 0..s.len() {
        let row = [s[i], x[i], y[i], psi[i], kappa[i], lap.v[i], lap.ax[i], lap.ay[i], lap.t[i]];
        let cells: Vec<String> = row.iter().map(|v| format!("{v:.9e}")).collect();
        out.push_str(&cells.join(","));
        out.push('\n');
    }
    out
}

/// The car's limits as JSON.
fn car_json(car: &LapCar) -> Value {
    let grip = match &car.grip {
        Grip::Friction { mu, g, downforce } => {
            json!({ "kind": "friction", "mu": mu, "g_mps2": g, "downforce_kg_per_m": downforce })
        }
        Grip::Table { ax, ay } => json!({
            "kind": "ggv",
            "v_mps": ax.times(),
            "ax_max_mps2": ax.values(),
            "ay_max_mps2": ay.values(),
        }),
    };
    json!({
        "mass_kg": car.mass,
        "grip": grip,
        "gg_exponent": car.exponent,
        "drag_kg_per_m": car.drag,
        "resistance_mps2": car.resistance,
        "drive_limit": { "v_mps": car.drive.times(), "ax_max_mps2": car.drive.values() },
        "P_max_W": car.power,
        "brake_max_mps2": car.brake,
        "v_max_mps": car.v_max,
    })
}

/// `raceline.json`: the method, the lap's time and length, the line's
/// speeds, the solve (programs, its convergence measure, seconds), the
/// settings and the car.
pub fn raceline_json(line: &Raceline, car: &LapCar, settings: &RacelineSettings, track: &Value, seconds: f64) -> Value {
    let v = &line.lap.v;
    let (v_min, v_max) = v.iter().fold((f64::INFINITY, 0.0f64), |(a, b), &x| (a.min(x), b.max(x)));
    json!({
        "method": line.method.name(),
        "lap_time_s": line.lap.lap_time,
        "length_m": line.path.length(),
        "v_min_mps": v_min,
        "v_max_mps": v_max,
        "solve_time_s": seconds,
        "iterations": line.iterations,
        "convergence": line.gap,
        "edge_clearance_m": line.clearance,
        "settings": {
            "width_opt_m": settings.width_opt,
            "station_spacing_m": settings.spacing,
            "sample_spacing_m": settings.output_spacing,
            "tolerance": settings.tolerance,
            "max_iterations": settings.max_iterations,
        },
        "track": track,
        "car": car_json(car),
    })
}
