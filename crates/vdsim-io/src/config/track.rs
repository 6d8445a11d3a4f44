//! The `[track]` section: a race track (its centre line and widths, the
//! race-track database's CSV format, see [`crate::track_csv`]).
//!
//! ```toml
//! [track]
//! file = "tracks/circuit.csv"   # x_m, y_m, w_tr_right_m, w_tr_left_m; relative to the config
//! closed = true                 # default
//! ```
//!
//! Without a `[path]`, a run follows the track's centre line; `vdsim
//! raceline` finds its lines on it.

use super::ConfigError;
use super::reader::Section;
use std::path::Path;
use toml::Table;
use vdsim::path::track::Track;

/// Reads `[track]`: the track and the section's resolved table.
pub(super) fn read_track(table: &Table, base_dir: &Path) -> Result<(Track, Table), ConfigError> {
    let mut s = Section::new("track", table);
    let file = s
        .opt_string("file")?
        .ok_or_else(|| s.missing("file", "[track] names its CSV file (x_m, y_m, w_tr_right_m, w_tr_left_m)"))?;
    let closed = s.bool_or("closed", true)?;
    let key = s.key("file");
    let track = crate::track_csv::read_track(&base_dir.join(&file), closed)
        .map_err(|source| ConfigError::Track { key, source })?;
    Ok((track, s.finish(&["file", "closed"], &[], "[track]")?))
}
