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
    let columns: Vec<&[f64]> = (0..names.len()).map(|i| history.column_at(i)).collect();
    write_rows(&columns, 0..history.len(), w)
}

/// Rows formatted into the buffer between writes.
const BLOCK_ROWS: usize = 4096;

/// Writes rows `rows` of `columns` (each indexed by row) to `w`, as
/// [`write_history_to`] does after its header: formatted block by block into
/// one reused buffer (zmij's shortest round-trip digits), each block one
/// write. One thread: on this project's 2-core machine, formatting blocks
/// on both cores took longer than on one (0.25 s against 0.16 s for the
/// whole standard run), the cores contending for the memory the rows stream
/// through.
pub fn write_rows(columns: &[&[f64]], rows: std::ops::Range<usize>, w: &mut dyn Write) -> std::io::Result<()> {
    write_rows_with(columns.len(), rows, |k, c| columns[c][k], w)
}

/// The rows `rows` of `width` columns, `value(k, c)` the value of row k
/// in column c, formatted block by block (see [`write_rows`]).
#[inline]
fn write_rows_with(
    width: usize,
    rows: std::ops::Range<usize>,
    value: impl Fn(usize, usize) -> f64,
    w: &mut dyn Write,
) -> std::io::Result<()> {
    let mut buffer = Vec::with_capacity(BLOCK_ROWS * width * 24);
    let mut start = rows.start;
    while start < rows.end {
        let end = (start + BLOCK_ROWS).min(rows.end);
        buffer.clear();
        format_rows_with(width, start..end, &value, &mut buffer);
        w.write_all(&buffer)?;
        start = end;
    }
    Ok(())
}

/// Appends the CSV lines of rows `rows` of `columns` to `out` (as
/// [`write_rows`] writes them).
pub(crate) fn format_rows(columns: &[&[f64]], rows: std::ops::Range<usize>, out: &mut Vec<u8>) {
    format_rows_with(columns.len(), rows, &|k, c| columns[c][k], out);
}

/// Appends the CSV lines of rows `rows` of a row-major block (`width`
/// values per row) to `out`.
pub(crate) fn format_row_major(values: &[f64], width: usize, rows: std::ops::Range<usize>, out: &mut Vec<u8>) {
    format_rows_with(width, rows, &|k, c| values[k * width + c], out);
}

/// Appends the CSV lines of rows `rows`, `value(k, c)` the value of row k in
/// column c, to `out`.
#[inline]
fn format_rows_with(
    width: usize,
    rows: std::ops::Range<usize>,
    value: &impl Fn(usize, usize) -> f64,
    out: &mut Vec<u8>,
) {
    let mut number = zmij::Buffer::new();
    // Each column's last value and its text: a value equal to the one above
    // it (a steady state, a constant load, a steer held) is copied, not
    // formatted again. In the standard run 74% of the values are.
    let mut last = vec![Formatted::default(); width];
    for k in rows {
        for (c, last) in last.iter_mut().enumerate() {
            if c > 0 {
                out.push(b',');
            }
            let x = value(k, c);
            if x.to_bits() != last.bits || last.len == 0 {
                last.bits = x.to_bits();
                last.len = format_number(&mut number, x, &mut last.text) as u8;
            }
            // All the room, then cut to the text: a copy of a fixed size is
            // a few moves, of a varying one a call to memcpy.
            out.extend_from_slice(&last.text);
            out.truncate(out.len() - (NUMBER_BYTES - usize::from(last.len)));
        }
        out.push(b'\n');
    }
}

/// A value and its shortest round-trip text ([`format_number`]); `len` 0
/// for none yet.
#[derive(Clone, Copy, Default)]
struct Formatted {
    bits: u64,
    len: u8,
    text: [u8; NUMBER_BYTES],
}

/// Room for the longest text of a float64 (24 bytes:
/// `-2.2250738585072014e-308`).
const NUMBER_BYTES: usize = 24;

/// Writes `x` into `text` in shortest round-trip form and returns its
/// length: `1` for 1.0, `1e17` (not `1e+17`), `NaN`, `inf`, `-inf`.
#[inline]
fn format_number(buf: &mut zmij::Buffer, x: f64, text: &mut [u8; NUMBER_BYTES]) -> usize {
    let mut put = |parts: &[&[u8]]| {
        let mut n = 0;
        for part in parts {
            text[n..n + part.len()].copy_from_slice(part);
            n += part.len();
        }
        n
    };
    if !x.is_finite() {
        return put(&[if x.is_nan() {
            b"NaN"
        } else if x > 0.0 {
            b"inf"
        } else {
            b"-inf"
        }]);
    }
    let s = buf.format_finite(x).as_bytes();
    // zmij writes a positive exponent (`1e+16`) only from 1e16 up; the `+`
    // goes, as it did with ryu. Searching every number for it would cost
    // more than formatting it.
    if x.abs() >= 1e16 {
        if let Some(e) = s.iter().position(|&c| c == b'+') {
            return put(&[&s[..e], &s[e + 1..]]);
        }
    }
    // "1.0" -> "1": shorter, and reads back the same.
    put(&[s.strip_suffix(b".0").unwrap_or(s)])
}

/// Appends `x` to `out` in shortest round-trip form ([`format_number`]).
#[cfg(test)]
fn push_number(buf: &mut zmij::Buffer, x: f64, out: &mut Vec<u8>) {
    let mut text = [0; NUMBER_BYTES];
    let n = format_number(buf, x, &mut text);
    out.extend_from_slice(&text[..n]);
}

/// Reads a `history.csv` (or any CSV of numeric columns with a header) back
/// into a [`History`]; a `.parquet` file through
/// [`read_history_parquet`](crate::read_history_parquet). Units come from the
/// models' column lists where the name is known, and are empty otherwise.
pub fn read_history(path: &Path) -> Result<History, CsvError> {
    if path.extension().is_some_and(|e| e.eq_ignore_ascii_case("parquet")) {
        return crate::history_parquet::read_history_parquet(path);
    }
    if crate::table_mat::is_mat(path) {
        let (names, data): (Vec<String>, Vec<Vec<f64>>) = crate::table_mat::read_mat_columns(path)?.into_iter().unzip();
        let columns = names.iter().map(|n| known_quantity(n).unwrap_or_else(|| Quantity::new(n, "", ""))).collect();
        return History::from_columns(columns, data).ok_or_else(|| CsvError::Malformed {
            path: path.to_path_buf(),
            line: 1,
            message: "its vectors have different lengths: a history's columns have one".into(),
        });
    }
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

    fn formatted(x: f64) -> String {
        let mut out = Vec::new();
        push_number(&mut zmij::Buffer::new(), x, &mut out);
        String::from_utf8(out).unwrap()
    }

    /// What the writer wrote before it formatted with zmij: ryu's shortest
    /// round-trip form without a trailing ".0".
    fn ryu_form(x: f64) -> String {
        let mut buf = ryu::Buffer::new();
        let s = buf.format_finite(x);
        s.strip_suffix(".0").unwrap_or(s).to_string()
    }

    proptest! {
        #[test]
        fn numbers_read_back_bit_for_bit_in_the_same_bytes_as_before(
            x in any::<f64>().prop_filter("finite", |x| x.is_finite())
        ) {
            let s = formatted(x);
            prop_assert_eq!(s.parse::<f64>().unwrap().to_bits(), x.to_bits());
            prop_assert_eq!(s, ryu_form(x));
        }
    }

    proptest! {
        #[test]
        fn repeated_values_come_out_as_each_alone(
            rows in proptest::collection::vec(
                proptest::collection::vec(
                    prop_oneof![
                        Just(0.0), Just(-0.0), Just(f64::NAN), Just(f64::INFINITY), Just(1e17), Just(0.1),
                        -1e3f64..1e3,
                    ],
                    3,
                ),
                1..40,
            )
        ) {
            // Few distinct values, so most equal the one above them.
            let row_major: Vec<f64> = rows.iter().flatten().copied().collect();
            let mut out = Vec::new();
            format_row_major(&row_major, 3, 0..rows.len(), &mut out);
            let expected: String = rows
                .iter()
                .map(|r| format!("{}\n", r.iter().map(|&x| formatted(x)).collect::<Vec<_>>().join(",")))
                .collect();
            prop_assert_eq!(String::from_utf8(out).unwrap(), expected);
        }
    }

    #[test]
    fn special_values_and_exponents() {
        for (x, text) in [
            (1.0, "1"),
            (-0.0, "-0"),
            (1e17, "1e17"),
            (1.2345678901234568e17, "1.2345678901234568e17"),
            (5e-324, "5e-324"),
            (f64::NAN, "NaN"),
            (f64::INFINITY, "inf"),
            (f64::NEG_INFINITY, "-inf"),
        ] {
            assert_eq!(formatted(x), text);
        }
    }

    #[test]
    fn rows_come_out_in_order_across_blocks() {
        let n = 3 * BLOCK_ROWS + 17;
        let a: Vec<f64> = (0..n).map(|k| k as f64 * 0.1).collect();
        let b: Vec<f64> = (0..n).map(|k| -(k as f64) / 3.0).collect();
        let mut out = Vec::new();
        write_rows(&[&a, &b], 0..n, &mut out).unwrap();
        let text = String::from_utf8(out).unwrap();
        let expected: String = (0..n).map(|k| format!("{},{}\n", ryu_form(a[k]), ryu_form(b[k]))).collect();
        assert_eq!(text, expected);
        let mut part = Vec::new();
        write_rows(&[&a, &b], 5..9, &mut part).unwrap();
        assert_eq!(String::from_utf8(part).unwrap().lines().count(), 4);
        let row_major: Vec<f64> = (0..n).flat_map(|k| [a[k], b[k]]).collect();
        let mut same = Vec::new();
        format_row_major(&row_major, 2, 0..n, &mut same);
        assert_eq!(String::from_utf8(same).unwrap(), expected, "row-major rows format as the columns do");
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
