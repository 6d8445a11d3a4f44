//! Reading named numeric columns from a CSV file (steer data, speed logs),
//! or from the same columns in a MATLAB MAT-file (`.mat`, see
//! [`crate::table_mat`]) or a vdsim history in Parquet (`.parquet`).

use std::path::Path;
use vdsim::display::clip;

pub use crate::table_error::{CsvError, NamedColumns};

/// A CSV reader of `text`: a header line, `#` comments, cells trimmed.
pub(crate) fn reader(text: &str) -> csv::Reader<&[u8]> {
    csv::ReaderBuilder::new().trim(csv::Trim::All).comment(Some(b'#')).from_reader(text.as_bytes())
}

/// The error of a malformed CSV record of the file `path`.
pub(crate) fn malformed(path: &Path, e: csv::Error) -> CsvError {
    let line = e.position().map_or(1, |p| p.line());
    let message = match e.kind() {
        csv::ErrorKind::UnequalLengths { expected_len, len, .. } => {
            format!("{len} fields where the header has {expected_len}")
        }
        _ => clip(&e.to_string(), 200),
    };
    CsvError::Malformed { path: path.to_path_buf(), line, message }
}

/// Every column of a file that is not CSV, by its extension: a MAT-file's
/// vectors, a Parquet history's columns. None for a CSV file.
fn binary_columns(path: &Path) -> Option<Result<NamedColumns, CsvError>> {
    if crate::table_mat::is_mat(path) {
        return Some(crate::table_mat::read_mat_columns(path));
    }
    if path.extension().is_some_and(|e| e.eq_ignore_ascii_case("parquet")) {
        return Some(crate::history_parquet::read_history_parquet(path).map(|h| {
            h.columns().iter().enumerate().map(|(j, q)| (q.name.clone(), h.column_at(j).to_vec())).collect()
        }));
    }
    None
}

/// The columns `names` of `all` (a binary file's, see [`binary_columns`]),
/// which must have one length.
fn pick(all: NamedColumns, path: &Path, names: &[&str]) -> Result<Vec<Vec<f64>>, CsvError> {
    let available = || clip(&all.iter().map(|(n, _)| n.as_str()).collect::<Vec<_>>().join(", "), 400);
    let mut out: Vec<Vec<f64>> = Vec::with_capacity(names.len());
    for name in names {
        let (_, values) = all.iter().find(|(n, _)| n == name).ok_or_else(|| CsvError::MissingColumn {
            path: path.to_path_buf(),
            column: clip(name, 60),
            available: available(),
        })?;
        if let Some(first) = out.first() {
            if first.len() != values.len() {
                return Err(CsvError::Malformed {
                    path: path.to_path_buf(),
                    line: 1,
                    message: format!(
                        "`{name}` has {} values where `{}` has {}: the columns of one table must have one length",
                        values.len(),
                        names[0],
                        first.len()
                    ),
                });
            }
        }
        out.push(values.clone());
    }
    Ok(out)
}

/// Reads the columns named `names` from the CSV file at `path` (first line a
/// header; `#` starts a comment line; cells trimmed), each as numbers, in the
/// order of `names`; or from a `.mat` or `.parquet` file's columns.
pub fn read_columns(path: &Path, names: &[&str]) -> Result<Vec<Vec<f64>>, CsvError> {
    if let Some(all) = binary_columns(path) {
        return pick(all?, path, names);
    }
    parse_columns(&crate::input::read_text(path)?, path, names)
}

/// The column names of the CSV file at `path` (its header), or of a `.mat`
/// or `.parquet` file.
pub fn read_header(path: &Path) -> Result<Vec<String>, CsvError> {
    if let Some(all) = binary_columns(path) {
        return Ok(all?.into_iter().map(|(n, _)| n).collect());
    }
    let text = crate::input::read_text(path)?;
    let mut reader = reader(&text);
    let headers = reader.headers().map_err(|e| malformed(path, e))?;
    Ok(headers.iter().map(str::to_string).collect())
}

/// `text` with its header taken out of a comment where the first line
/// that is not one lacks `names` and the last `#` line before it has them
/// all: the form of TUM's optimiser's tables (`# v_mps,ax_max_mps2`). Line
/// numbers are kept.
fn uncomment_header<'a>(text: &'a str, names: &[&str]) -> std::borrow::Cow<'a, str> {
    let has_all = |line: &str| {
        let cells: Vec<&str> = line.split(',').map(str::trim).collect();
        names.iter().all(|n| cells.contains(n))
    };
    let mut header_comment = None;
    for (i, line) in text.lines().enumerate() {
        let trimmed = line.trim();
        if let Some(comment) = trimmed.strip_prefix('#') {
            header_comment = has_all(comment).then_some(i);
        } else if !trimmed.is_empty() {
            if has_all(trimmed) {
                return text.into();
            }
            break;
        }
    }
    let Some(at) = header_comment else { return text.into() };
    let lines: Vec<&str> = text.lines().collect();
    let mut out = String::with_capacity(text.len());
    for (i, line) in lines.iter().enumerate() {
        out.push_str(if i == at { line.trim().trim_start_matches('#') } else { line });
        out.push('\n');
    }
    out.into()
}

/// The columns named `names` of the CSV `text` (see [`read_columns`]);
/// `path` names it in messages. A header on a `#` line is read where the
/// first line is data (the form of TUM's optimiser's tables).
pub fn parse_columns(text: &str, path: &Path, names: &[&str]) -> Result<Vec<Vec<f64>>, CsvError> {
    let text = uncomment_header(text, names);
    let mut reader = reader(&text);
    let headers = reader.headers().map_err(|e| malformed(path, e))?.clone();
    let indices = names
        .iter()
        .map(|name| {
            headers.iter().position(|h| h == *name).ok_or_else(|| CsvError::MissingColumn {
                path: path.to_path_buf(),
                column: clip(name, 60),
                available: clip(&headers.iter().collect::<Vec<_>>().join(", "), 400),
            })
        })
        .collect::<Result<Vec<_>, _>>()?;
    let mut columns = vec![Vec::new(); names.len()];
    for record in reader.records() {
        let record = record.map_err(|e| malformed(path, e))?;
        let line = record.position().map_or(0, |p| p.line());
        for ((&i, name), column) in indices.iter().zip(names).zip(&mut columns) {
            let cell = record.get(i).unwrap_or("");
            let value = cell.parse::<f64>().map_err(|_| CsvError::NotNumber {
                path: path.to_path_buf(),
                line,
                column: name.to_string(),
                value: clip(cell, 60),
            })?;
            column.push(value);
        }
    }
    Ok(columns)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::io::Write;

    fn file(text: &str) -> tempfile::NamedTempFile {
        let mut f = tempfile::NamedTempFile::new().unwrap();
        f.write_all(text.as_bytes()).unwrap();
        f
    }

    #[test]
    fn reads_named_columns_in_order() {
        let f = file("# a comment\ntime, delta ,x\n0, 0.1, 9\n1, 0.2, 9\n");
        let cols = read_columns(f.path(), &["delta", "time"]).unwrap();
        assert_eq!(cols, vec![vec![0.1, 0.2], vec![0.0, 1.0]]);
    }

    #[test]
    fn a_header_in_a_comment_is_read_where_the_first_line_is_data() {
        let f = file("# made by hand\n# v_mps,ax_max_mps2\n0.0,5.3\n40,5.1\n");
        assert_eq!(read_columns(f.path(), &["v_mps", "ax_max_mps2"]).unwrap(), vec![vec![0.0, 40.0], vec![5.3, 5.1]]);
        let e = read_columns(f.path(), &["v_mps", "ax"]).unwrap_err().to_string();
        assert!(e.contains("no column `v_mps`"), "{e}");
        let f = file("# v_mps,ax_max_mps2\n0.0,5.3\n40,x\n");
        let e = read_columns(f.path(), &["v_mps", "ax_max_mps2"]).unwrap_err().to_string();
        assert!(e.contains("line 3"), "{e}");
    }

    #[test]
    fn names_missing_columns_and_bad_lines() {
        let f = file("t,delta\n0,0\n1,abc\n");
        let e = read_columns(f.path(), &["t", "delta"]).unwrap_err().to_string();
        assert!(e.contains("line 3") && e.contains("`abc` is not a number"), "{e}");
        let e = read_columns(f.path(), &["t", "steer"]).unwrap_err().to_string();
        assert!(e.contains("no column `steer`") && e.contains("t, delta"), "{e}");
        let f = file("t,delta\n0,0\n1,2,3\n");
        let e = read_columns(f.path(), &["t", "delta"]).unwrap_err().to_string();
        assert!(e.contains("line 3") && e.contains("malformed"), "{e}");
        let e = read_columns(Path::new("/nonexistent/x.csv"), &["t"]).unwrap_err().to_string();
        assert!(e.contains("cannot read /nonexistent/x.csv"), "{e}");
    }
}
