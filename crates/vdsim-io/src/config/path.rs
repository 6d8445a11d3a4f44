//! The `[path]` section: the path a run follows.
//!
//! ```toml
//! [path]
//! shape = "circle"   # "straight", "circle", "iso3888-1", "iso3888-2"; or file = "track.csv"
//! radius = 60.0      # m, for "circle"; positive turns left
//! length = 1000.0    # m, for "straight"
//! # line = "least_curvature"  # for "iso3888-1" and "-2": the test's driver line through the
//! #                  # lanes (vdsim explain test-lane-change), not the lanes' centre line ("centre")
//! # file = "track.csv": columns E, N (m), or s (m) and K (1/m); relative to the config
//! # closed = true    # for a file: a closed track (s wraps around)
//! ```

use super::ConfigError;
use super::reader::Section;
use crate::table_csv::{CsvError, read_columns};
use std::path::Path as FsPath;
use std::sync::Arc;
use toml::Table;
use vdsim::path::lane_change::LaneChange;
use vdsim::{Path, PathError, Simulation, Speed, Vehicle};

/// The shapes, with the keys each uses.
const SHAPES: [(&str, &[&str]); 4] =
    [("straight", &["length"]), ("circle", &["radius"]), ("iso3888-1", &["line"]), ("iso3888-2", &["line"])];

/// The lines through a lane change's lanes.
const LINES: [(&str, bool); 2] = [("centre", false), ("least_curvature", true)];

fn path_error(key: String) -> impl FnOnce(PathError) -> ConfigError {
    move |source| ConfigError::Path { key, source }
}

/// A path from a CSV file: columns E and N (a spline through them), or x
/// and y (a `vdsim raceline` line), or else s and K (the pose integrated from the origin heading along E).
fn from_file(s: &mut Section, file: &str, base_dir: &FsPath) -> Result<Path, ConfigError> {
    let closed = s.bool_or("closed", false)?;
    let full = base_dir.join(file);
    let key = s.key("file");
    let located = format!("{key} ({})", full.display());
    let points = match read_columns(&full, &["E", "N"]) {
        // Not E, N: then x, y (a raceline.csv), or else the first complaint.
        Err(first @ CsvError::MissingColumn { .. }) => read_columns(&full, &["x", "y"]).map_err(|_| first),
        other => other,
    };
    match points {
        Ok(cols) => vdsim::path::spline::through_points(&cols[0], &cols[1], closed).map_err(path_error(located)),
        Err(first @ CsvError::MissingColumn { .. }) => {
            // Not E, N: then s and K, or else the first complaint (E, N are the usual form).
            let cols = match read_columns(&full, &["s", "K"]) {
                Ok(cols) => cols,
                Err(CsvError::MissingColumn { .. }) => return Err(ConfigError::Csv { key, source: first }),
                Err(source) => return Err(ConfigError::Csv { key, source }),
            };
            let table = vdsim::Table1D::new(cols[0].clone(), cols[1].clone())
                .map_err(|source| ConfigError::Table { key: key.clone(), source })?;
            let (s0, s1) = (cols[0][0], cols[0][cols[0].len() - 1]);
            Path::from_curvature(s1 - s0, |x| table.at(s0 + x), (0.0, 0.0, 0.0), closed).map_err(path_error(located))
        }
        Err(source) => Err(ConfigError::Csv { key, source }),
    }
}

/// Keys of the other shapes (and of files) with the shape that owns each,
/// for "not used by" messages.
fn other_owners(chosen: &str) -> Vec<(&'static str, String)> {
    let mut owners: Vec<(&'static str, String)> = SHAPES
        .iter()
        .filter(|(n, _)| *n != chosen)
        .flat_map(|(n, keys)| keys.iter().map(move |k| (*k, format!("shape = \"{n}\""))))
        .collect();
    if chosen != "file" {
        owners.push(("closed", "a path `file`".into()));
    }
    owners
}

/// The built-in shape `[path]` names, with its resolved keys.
fn from_shape(mut s: Section, vehicle: &Vehicle, simulation: &Simulation) -> Result<(Path, Table), ConfigError> {
    let choices: Vec<(&'static str, usize)> = SHAPES.iter().enumerate().map(|(i, (n, _))| (*n, i)).collect();
    let index = s.choice("shape", "path shape", &choices, None, |i| SHAPES[i].0)?;
    let chosen = SHAPES[index].0;
    let path = match index {
        0 => Path::straight(s.f64_or("length", 1000.0)?).map_err(path_error(s.key("length")))?,
        1 => {
            let radius = s.f64("radius", "shape = \"circle\" needs its radius (m; positive turns left)")?;
            Path::circle(radius).map_err(path_error(s.key("radius")))?
        }
        _ => {
            let course = if index == 2 { LaneChange::Iso3888Part1 } else { LaneChange::Iso3888Part2 };
            let width = vehicle.width.ok_or_else(|| ConfigError::Missing {
                key: "vehicle.width".into(),
                why: format!("shape = \"{chosen}\" builds its lanes from the vehicle's width (m)"),
            })?;
            if s.choice("line", "lane-change line", &LINES, Some("centre"), |optimal| {
                if optimal { "least_curvature" } else { "centre" }
            })? {
                // The standard test's driver line; its body turned by the
                // steady sideslip at a constant speed, none otherwise.
                let settings = vdsim_analysis::standard::lane_change::LaneChangeSettings::default();
                let speed = match simulation.speed {
                    Speed::Constant(v) => v,
                    _ => 0.0,
                };
                let model = vdsim_analysis::linear::LinearBicycle::of(vehicle, simulation)?;
                vdsim_analysis::standard::lane_change::driver_line(vehicle, &model, course, &settings, speed)?.0
            } else {
                course.path(width).map_err(path_error("vehicle.width".into()))?
            }
        }
    };
    let mut known = vec!["shape"];
    known.extend_from_slice(SHAPES[index].1);
    let owners = other_owners(chosen);
    let owners: Vec<(&str, &str)> = owners.iter().map(|(k, o)| (*k, o.as_str())).collect();
    let resolved = s.finish(&known, &owners, &format!("path.shape = \"{chosen}\""))?;
    Ok((path, resolved))
}

/// Reads `[path]` for `vehicle` in `simulation` (the lane changes need
/// `vehicle.width`, and their driver's line the car's linear bicycle on its
/// tires at a constant speed).
pub(crate) fn read_path(
    table: &Table,
    base_dir: &FsPath,
    vehicle: &Vehicle,
    simulation: &Simulation,
) -> Result<(Arc<Path>, Table), ConfigError> {
    let mut s = Section::new("path", table);
    if s.has("file") && s.has("shape") {
        return Err(ConfigError::Conflict {
            first: s.key("file"),
            second: s.key("shape"),
            rule: "a path is a built-in `shape` or a `file`, not both".into(),
        });
    }
    let (path, resolved) = match s.opt_string("file")? {
        Some(file) => {
            let path = from_file(&mut s, &file, base_dir)?;
            let owners = other_owners("file");
            let owners: Vec<(&str, &str)> = owners.iter().map(|(k, o)| (*k, o.as_str())).collect();
            (path, s.finish(&["file", "closed"], &owners, "path.file")?)
        }
        None => from_shape(s, vehicle, simulation)?,
    };
    Ok((Arc::new(path), resolved))
}
