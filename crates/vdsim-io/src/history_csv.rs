//! `history.csv`: one row per recorded point, one column per quantity, every
//! value in shortest round-trip form so it reads back bit for bit.

use crate::atomic_file::{WriteError, write_atomic};
use crate::table_csv::{CsvError, parse_columns};
use std::io::Write;
use std::path::Path;
use vdsim::known_quantity;
use vdsim::{History, Quantity};

/// Writes `history` as CSV to `w`: a header of column names, then one row per
/// point. Numbers are shortest round-trip decimals (`0.1`, `1e-7`); NaN and
/// infinities as `NaN`, `inf`, `-inf`.
pub fn write_history_to(history: &History, w: &mut dyn Write) -> std::io::Result<()> {
    let names: Vec<&str> = history.columns().iter().map(|q| q.name.as_str()).collect();
    writeln!(w, "{}", names.join(","))?;
    let mut buf = ryu::Buffer::new();
    let columns: Vec<&[f64]> = (0..names.len()).map(|i| history.column_at(i)).collect();
    for k in 0..history.len() {
        for (i, col) in columns.iter().enumerate() {
            if i > 0 {
                w.write_all(b",")?;
            }
            w.write_all(format_number(&mut buf, col[k]).as_bytes())?;
        }
        w.write_all(b"\n")?;
    }
    Ok(())
}

fn format_number(buf: &mut ryu::Buffer, x: f64) -> &str {
    if x.is_nan() {
        "NaN"
    } else if x.is_infinite() {
        if x > 0.0 { "inf" } else { "-inf" }
    } else {
        let s = buf.format_finite(x);
        // "1.0" -> "1": shorter, and reads back the same.
        s.strip_suffix(".0").unwrap_or(s)
    }
}

/// Reads a `history.csv` (or any CSV of numeric columns with a header) back
/// into a [`History`]. Units come from the models' column lists where the name
/// is known, and are empty otherwise.
pub fn read_history(path: &Path) -> Result<History, CsvError> {
    parse_history(&crate::input::read_text(path)?, path)
}

/// The [`History`] of the CSV `text` (see [`read_history`]); `path` names it
/// in messages.
pub fn parse_history(text: &str, path: &Path) -> Result<History, CsvError> {
    let names = header(text, path)?;
    let refs: Vec<&str> = names.iter().map(String::as_str).collect();
    let data = parse_columns(text, path, &refs)?;
    let columns = names.iter().map(|n| known_quantity(n).unwrap_or_else(|| Quantity::new(n, "", ""))).collect();
    History::from_columns(columns, data).ok_or_else(|| CsvError::Malformed {
        path: path.to_path_buf(),
        line: 1,
        message: "columns of different lengths".into(),
    })
}

fn header(text: &str, path: &Path) -> Result<Vec<String>, CsvError> {
    let mut reader = crate::table_csv::reader(text);
    let headers = reader.headers().map_err(|e| crate::table_csv::malformed(path, e))?;
    Ok(headers.iter().map(str::to_string).collect())
}

/// Writes `history` to the file `path`, atomically.
pub fn write_history(history: &History, path: &Path) -> Result<(), WriteError> {
    write_atomic(path, |w| write_history_to(history, w))
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;
    use vdsim::Sink;

    proptest! {
        #[test]
        fn numbers_read_back_bit_for_bit(x in any::<f64>().prop_filter("finite", |x| x.is_finite())) {
            let mut buf = ryu::Buffer::new();
            let s = format_number(&mut buf, x).to_string();
            prop_assert_eq!(s.parse::<f64>().unwrap().to_bits(), x.to_bits());
        }
    }

    #[test]
    fn writes_header_and_rows() {
        let mut h = History::new();
        h.begin(&[Quantity::new("t", "s", "time"), Quantity::new("x", "m", "x")], 2);
        h.record(&[0.0, 0.1]);
        h.record(&[0.001, 1e-300]);
        let mut out = Vec::new();
        write_history_to(&h, &mut out).unwrap();
        assert_eq!(String::from_utf8(out.clone()).unwrap(), "t,x\n0,0.1\n0.001,1e-300\n");
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("h.csv");
        std::fs::write(&path, out).unwrap();
        let back = read_history(&path).unwrap();
        assert_eq!(back.column("x"), h.column("x"));
        assert_eq!(back.columns()[0].unit, "s");
    }
}
