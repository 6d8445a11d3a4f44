//! Track files: the CSV format of the public race-track database and of
//! TUM's global race-trajectory optimiser, one row per centre-line point,
//! `x_m, y_m, w_tr_right_m, w_tr_left_m` (m: the point, then the widths to
//! the right and to the left edge), the header on a `#` line:
//!
//! ```text
//! # x_m,y_m,w_tr_right_m,w_tr_left_m
//! 216.01,5.1944,5.6174,4.2348
//! ```
//!
//! A header is also read without its `#`, and the columns by name in any
//! order (`x_m` or `x` or `E`, `y_m` or `y` or `N`, `w_tr_right_m` or
//! `w_right`, `w_tr_left_m` or `w_left`); with no header the four columns
//! are in that order. Other `#` lines are comments. A closed track's last
//! row is not its first again (give each point once; a repeated closing
//! point is dropped).

use crate::table_csv::CsvError;
use std::path::{Path, PathBuf};
use thiserror::Error;
use vdsim::PathError;
use vdsim::path::track::Track;

/// The four columns and the names each is known by.
const COLUMNS: [(&str, &[&str]); 4] = [
    ("x_m", &["x_m", "x", "e"]),
    ("y_m", &["y_m", "y", "n"]),
    ("w_tr_right_m", &["w_tr_right_m", "w_right", "w_right_m"]),
    ("w_tr_left_m", &["w_tr_left_m", "w_left", "w_left_m"]),
];

/// A track file that cannot be read as one.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum TrackFileError {
    /// The file cannot be read, or a row is not numbers.
    #[error(transparent)]
    Csv(#[from] CsvError),
    /// The points are not a track.
    #[error("{}: {source}", path.display())]
    Track {
        /// The file.
        path: PathBuf,
        /// What is wrong with the points.
        source: PathError,
    },
}

/// The cells of a header line, lower case, if it names the columns.
fn header(line: &str) -> Option<Vec<String>> {
    let cells: Vec<String> = line.split(',').map(|c| c.trim().to_ascii_lowercase()).collect();
    let named = cells.iter().any(|c| COLUMNS.iter().any(|(_, names)| names.contains(&c.as_str())));
    named.then_some(cells)
}

/// Each column's index in a header's cells.
fn indices(cells: &[String], path: &Path, line: u64) -> Result<[usize; 4], CsvError> {
    let mut out = [0; 4];
    for (k, (name, names)) in COLUMNS.iter().enumerate() {
        out[k] = cells.iter().position(|c| names.contains(&c.as_str())).ok_or_else(|| CsvError::MissingColumn {
            path: path.to_path_buf(),
            column: (*name).into(),
            available: format!("{} (line {line})", cells.join(", ")),
        })?;
    }
    Ok(out)
}

/// The track in `text` (the contents of `path`, for messages).
pub fn parse_track(text: &str, path: &Path, closed: bool) -> Result<Track, TrackFileError> {
    let mut columns: Option<[usize; 4]> = None;
    let mut rows: [Vec<f64>; 4] = Default::default();
    let bad =
        |line: usize, message: String| CsvError::Malformed { path: path.to_path_buf(), line: line as u64, message };
    for (index, raw) in text.lines().enumerate() {
        let line = index + 1;
        let trimmed = raw.trim();
        if trimmed.is_empty() {
            continue;
        }
        if let Some(comment) = trimmed.strip_prefix('#') {
            if columns.is_none() && rows[0].is_empty() {
                if let Some(cells) = header(comment) {
                    columns = Some(indices(&cells, path, line as u64)?);
                }
            }
            continue;
        }
        if columns.is_none() && rows[0].is_empty() {
            if let Some(cells) = header(trimmed) {
                columns = Some(indices(&cells, path, line as u64)?);
                continue;
            }
        }
        let at = columns.unwrap_or([0, 1, 2, 3]);
        let cells: Vec<&str> = trimmed.split(',').map(str::trim).collect();
        for (k, &c) in at.iter().enumerate() {
            let cell = cells.get(c).ok_or_else(|| {
                bad(line, format!("{} fields where column `{}` is field {}", cells.len(), COLUMNS[k].0, c + 1))
            })?;
            let value: f64 = cell.parse().map_err(|_| {
                bad(line, format!("`{}` = {:?} is not a number", COLUMNS[k].0, vdsim::display::clip(cell, 40)))
            })?;
            if !value.is_finite() {
                return Err(bad(line, format!("`{}` = {value} is not finite", COLUMNS[k].0)).into());
            }
            rows[k].push(value);
        }
    }
    let [x, y, wr, wl] = &mut rows;
    let n = x.len();
    if closed && n > 3 && (x[0] - x[n - 1]).hypot(y[0] - y[n - 1]) <= 1e-6 {
        for column in [&mut *x, &mut *y, &mut *wr, &mut *wl] {
            column.pop();
        }
    }
    Track::new(x, y, wr, wl, closed).map_err(|source| TrackFileError::Track { path: path.to_path_buf(), source })
}

/// The track in the file `path`.
pub fn read_track(path: &Path, closed: bool) -> Result<Track, TrackFileError> {
    let text = crate::input::read_text(path).map_err(CsvError::Input)?;
    parse_track(&text, path, closed)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn square(header: &str) -> String {
        let mut text = format!("{header}\n");
        for i in 0..40 {
            let a = std::f64::consts::TAU * i as f64 / 40.0;
            text.push_str(&format!("{},{},{},{}\n", 60.0 * a.sin(), 60.0 * (1.0 - a.cos()), 5.0, 4.0));
        }
        text
    }

    #[test]
    fn the_database_format_reads_with_its_header_in_a_comment() {
        let track = parse_track(&square("# x_m,y_m,w_tr_right_m,w_tr_left_m"), Path::new("t.csv"), true).unwrap();
        assert!((track.length() - std::f64::consts::TAU * 60.0).abs() < 0.1, "{}", track.length());
        assert_eq!(track.widths(10.0), (5.0, 4.0));
        // Named columns in another order, and no header at all.
        let named = square("x,y,w_right,w_left");
        assert_eq!(parse_track(&named, Path::new("t.csv"), true).unwrap(), track);
        let swapped = "# y_m,x_m,w_tr_left_m,w_tr_right_m\n0,0,4,5\n0,100,4,5\n80,50,4,5\n";
        let other = parse_track(swapped, Path::new("t.csv"), true).unwrap();
        assert_eq!((other.points().0, other.points().1), (&[0.0, 100.0, 50.0][..], &[0.0, 0.0, 80.0][..]));
        assert_eq!(other.widths(1.0), (5.0, 4.0));
        assert_eq!(parse_track(&square(""), Path::new("t.csv"), true).unwrap(), track);
    }

    proptest::proptest! {
        /// Any ring written in the format reads back as its points and
        /// widths; any text gives a track or an error, never a panic.
        #[test]
        fn a_written_track_reads_back(
            radius in 20.0f64..500.0,
            count in 8usize..120,
            widths in proptest::collection::vec((0.5f64..20.0, 0.5f64..20.0), 120),
            header in 0usize..3,
        ) {
            let mut text = ["# x_m,y_m,w_tr_right_m,w_tr_left_m\n", "x_m,y_m,w_tr_right_m,w_tr_left_m\n", ""][header].to_string();
            let (mut e, mut n) = (vec![], vec![]);
            for (i, (wr, wl)) in widths.iter().take(count).enumerate() {
                let a = std::f64::consts::TAU * i as f64 / count as f64;
                e.push(radius * a.sin());
                n.push(radius * (1.0 - a.cos()));
                text.push_str(&format!("{:e},{:e},{wr:e},{wl:e}\n", e[i], n[i]));
            }
            let track = parse_track(&text, Path::new("p.csv"), true).unwrap();
            let (x, y, wr, wl) = track.points();
            proptest::prop_assert_eq!((x, y), (&e[..], &n[..]));
            let given: (Vec<f64>, Vec<f64>) = widths.iter().take(count).copied().unzip();
            proptest::prop_assert_eq!((wr, wl), (&given.0[..], &given.1[..]));
        }

        #[test]
        fn any_text_reads_or_is_refused(text in "[-0-9.,e#xyw_mrightlf \n]{0,400}") {
            let _ = parse_track(&text, Path::new("p.csv"), true);
        }
    }

    #[test]
    fn a_bad_row_is_named_by_its_line() {
        let text = square("# x_m,y_m,w_tr_right_m,w_tr_left_m").replacen(",5,4\n", ",five,4\n", 3);
        let err = parse_track(&text, Path::new("t.csv"), true).unwrap_err().to_string();
        assert!(err.contains("t.csv line 2") && err.contains("w_tr_right_m"), "{err}");
        let text = "# x_m,y_m,w_tr_right_m,w_tr_left_m\n0,0,1\n";
        let err = parse_track(text, Path::new("t.csv"), true).unwrap_err().to_string();
        assert!(err.contains("line 2") && err.contains("3 fields"), "{err}");
        let err = parse_track("# x_m,y_m,width\n", Path::new("t.csv"), true).unwrap_err().to_string();
        assert!(err.contains("w_tr_right_m"), "{err}");
    }
}
