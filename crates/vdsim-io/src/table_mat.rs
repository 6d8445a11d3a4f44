//! Reading named numeric columns from a MATLAB MAT-file: a logged drive as
//! the course keeps it, one vector variable per channel (`save drive.mat t
//! delta vx r ay`).
//!
//! Level 5 files (MATLAB's `-v6` and its default `-v7`, each data element
//! compressed or not) are read by the `matrw` crate. The columns are the
//! real numeric vectors (1 x N or N x 1, any numeric class, converted to
//! f64) at the top level, by variable name, and those in the fields of a
//! top-level scalar struct, as `STRUCT.FIELD`; scalars, matrices, strings,
//! cells and complex arrays are not columns. A Level 7.3 file (`-v7.3`,
//! which is HDF5) is refused with a message saying how to save it instead.

use crate::table_error::{CsvError, NamedColumns};
use std::io::Read;
use std::path::Path;

/// Whether `path` names a MAT-file (by its extension, `.mat`).
pub fn is_mat(path: &Path) -> bool {
    path.extension().is_some_and(|e| e.eq_ignore_ascii_case("mat"))
}

/// The columns of the MAT-file at `path`, in file order (see the module
/// docs).
pub fn read_mat_columns(path: &Path) -> Result<NamedColumns, CsvError> {
    parse_mat_columns(&crate::input::read_bytes(path)?, path)
}

/// The largest a MAT-file's data may become once its compressed elements
/// are expanded: [`crate::input::MAX_INPUT_BYTES`], as for any input.
const MAX_EXPANDED_BYTES: u64 = crate::input::MAX_INPUT_BYTES;

/// The columns of a MAT-file's `bytes` (see [`read_mat_columns`]); `path`
/// names it in messages.
pub fn parse_mat_columns(bytes: &[u8], path: &Path) -> Result<NamedColumns, CsvError> {
    let bad = |message: String| CsvError::Mat { path: path.to_path_buf(), message };
    if bytes.len() < 128 {
        return Err(bad("not a MATLAB MAT-file: shorter than its 128-byte header".into()));
    }
    let text = String::from_utf8_lossy(&bytes[..116]);
    if text.starts_with("MATLAB 7.3 MAT-file") {
        return Err(bad("a MATLAB 7.3 MAT-file (HDF5), which vdsim does not read: save it as Level 5 with \
             save(FILE, VARIABLES, '-v7') in MATLAB (or savemat in SciPy), or as CSV"
            .into()));
    }
    if !text.starts_with("MATLAB 5.0 MAT-file") {
        return Err(bad("not a MATLAB MAT-file (its header does not start `MATLAB 5.0 MAT-file`)".into()));
    }
    let little = match &bytes[126..128] {
        b"IM" => true,
        b"MI" => false,
        other => return Err(bad(format!("its header's endian mark is {other:?}, neither IM nor MI"))),
    };
    expanded_size(&bytes[128..], little).map_err(bad)?;
    let file = crate::input::without_reader_panics(|| matrw::load_matfile_from_u8(bytes))
        .ok_or_else(|| bad("malformed MAT-file data (the reader gave up)".into()))?
        .map_err(|e| bad(format!("malformed MAT-file data: {}", vdsim::display::clip(&e.to_string(), 200))))?;
    let mut columns = Vec::new();
    for (name, variable) in file.iter() {
        match variable {
            matrw::MatVariable::Structure(s) => {
                for (field, value) in s.value.iter() {
                    if let Some(v) = vector(value) {
                        columns.push((format!("{name}.{field}"), v));
                    }
                }
            }
            other => {
                if let Some(v) = vector(other) {
                    columns.push((name.clone(), v));
                }
            }
        }
    }
    if columns.is_empty() {
        let names: Vec<&str> = file.iter().map(|(n, _)| n.as_str()).collect();
        return Err(bad(format!(
            "no numeric vector to read as a column (its variables: {})",
            if names.is_empty() { "none".to_string() } else { vdsim::display::clip(&names.join(", "), 300) }
        )));
    }
    Ok(columns)
}

/// The real values of a numeric vector variable as f64, if it is one.
fn vector(variable: &matrw::MatVariable) -> Option<Vec<f64>> {
    let matrw::MatVariable::NumericArray(array) = variable else {
        return match variable {
            matrw::MatVariable::Compressed(c) => vector(&c.value),
            _ => None,
        };
    };
    let dims = &array.dim;
    let vector_shape = dims.len() == 2 && (dims[0] == 1 || dims[1] == 1) && dims[0] * dims[1] > 1;
    if !vector_shape || array.value_cmp.is_some() {
        return None;
    }
    use matrw::MatlabType as T;
    Some(match &array.value {
        T::F64(v) => v.clone(),
        T::F32(v) => v.iter().map(|&x| f64::from(x)).collect(),
        T::I8(v) => v.iter().map(|&x| f64::from(x)).collect(),
        T::U8(v) => v.iter().map(|&x| f64::from(x)).collect(),
        T::I16(v) => v.iter().map(|&x| f64::from(x)).collect(),
        T::U16(v) => v.iter().map(|&x| f64::from(x)).collect(),
        T::I32(v) => v.iter().map(|&x| f64::from(x)).collect(),
        T::U32(v) => v.iter().map(|&x| f64::from(x)).collect(),
        T::I64(v) => v.iter().map(|&x| x as f64).collect(),
        T::U64(v) => v.iter().map(|&x| x as f64).collect(),
        T::BOOL(v) => v.iter().map(|&x| f64::from(u8::from(x))).collect(),
        T::UTF8(_) | T::UTF16(_) => return None,
    })
}

/// Walks the top-level data elements after the header (each an 8-byte tag,
/// type and size, then its data padded to 8 bytes) and adds up what they
/// hold once expanded (a compressed element, type 15, is inflated here with
/// a limit, so that a small file cannot expand into more memory than any
/// input may take). Fails on a truncated element or past the limit.
fn expanded_size(mut data: &[u8], little: bool) -> Result<u64, String> {
    let word = |b: &[u8]| {
        let a = [b[0], b[1], b[2], b[3]];
        if little { u32::from_le_bytes(a) } else { u32::from_be_bytes(a) }
    };
    let mut total: u64 = 0;
    while data.len() >= 8 {
        let (kind, size) = (word(&data[..4]), word(&data[4..8]) as usize);
        if kind != 14 && kind != 15 {
            return Err(format!(
                "malformed: a top-level data element of type {kind}, where a MAT-file has only matrices (14) and compressed elements (15)"
            ));
        }
        let body = data.get(8..8 + size).ok_or("truncated: a data element runs past the end of the file")?;
        total += if kind == 15 {
            let mut inflated = Vec::new();
            flate2::read::ZlibDecoder::new(body)
                .take(MAX_EXPANDED_BYTES + 1)
                .read_to_end(&mut inflated)
                .map_err(|e| format!("a compressed element: {e}"))?;
            if inflated.len() as u64 <= MAX_EXPANDED_BYTES {
                // What it holds: elements as at the top level.
                check_elements(&inflated, little, 0)?;
            }
            inflated.len() as u64
        } else {
            if kind == 14 {
                check_elements(body, little, 1)?;
            }
            size as u64
        };
        if total > MAX_EXPANDED_BYTES {
            return Err(format!(
                "its data expand to more than {} MiB, the most an input file may hold",
                MAX_EXPANDED_BYTES >> 20
            ));
        }
        // Compressed elements are not padded; the others to 8 bytes.
        let step = if kind == 15 { 8 + size } else { 8 + size.div_ceil(8) * 8 };
        data = data.get(step..).unwrap_or(&[]);
    }
    Ok(total)
}

/// Checks that every data element in `data` (and, inside a matrix,
/// miMATRIX = 14, every sub-element, to any depth) fits in what holds it:
/// a size field that claims more than the file has would have the reader
/// allocate it (found by fuzzing: a 4 GiB array name). The small format
/// (size in the type word's upper half, data in the tag's second word)
/// takes 8 bytes.
fn check_elements(mut data: &[u8], little: bool, depth: usize) -> Result<(), String> {
    if depth > 32 {
        return Err("data elements nested more than 32 deep".into());
    }
    let word = |b: &[u8]| {
        let a = [b[0], b[1], b[2], b[3]];
        if little { u32::from_le_bytes(a) } else { u32::from_be_bytes(a) }
    };
    while data.len() >= 8 {
        let first = word(&data[..4]);
        // The data types of the format: miINT8 (1) to miUTF32 (18).
        let known = |kind: u32| (1..=18).contains(&kind);
        if first >> 16 != 0 {
            if (first >> 16) > 4 || !known(first & 0xffff) {
                return Err("malformed: a small data element of unknown type or more than 4 bytes".into());
            }
            data = &data[8..];
            continue;
        }
        if !known(first) || (depth == 0 && first != 14) {
            return Err(format!("malformed: a data element of type {first}, which the format does not have there"));
        }
        let size = word(&data[4..8]) as usize;
        let body =
            data.get(8..8 + size).ok_or("truncated or malformed: a data element claims more bytes than hold it")?;
        if first == 14 {
            check_elements(body, little, depth + 1)?;
        }
        data = data.get(8 + size.div_ceil(8) * 8..).unwrap_or(&[]);
    }
    Ok(())
}

/// Writes `columns` as a Level 5 MAT-file (one double vector variable per
/// column, N x 1), compressed or not: for tests and for making example logs.
pub fn write_mat_columns(path: &Path, columns: &[(&str, &[f64])], compress: bool) -> Result<(), String> {
    let mut file = matrw::MatFile::new();
    for (name, values) in columns {
        let array = matrw::NumericArray {
            dim: vec![values.len(), 1],
            value: matrw::MatlabType::F64(values.to_vec()),
            value_cmp: None,
        };
        file.insert(name, matrw::MatVariable::NumericArray(array));
    }
    let path = path.to_str().ok_or("the path is not UTF-8")?;
    matrw::save_matfile_v7(path, file, compress).map_err(|e| e.to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn vectors_come_back_compressed_or_not_and_other_files_are_refused() {
        let dir = tempfile::tempdir().unwrap();
        let t: Vec<f64> = (0..500).map(|k| k as f64 * 0.005).collect();
        let r: Vec<f64> = t.iter().map(|t| (2.0 * t).sin()).collect();
        for compress in [false, true] {
            let path = dir.path().join(format!("drive-{compress}.mat"));
            write_mat_columns(&path, &[("t", &t), ("r", &r)], compress).unwrap();
            let columns = read_mat_columns(&path).unwrap();
            assert_eq!(
                columns,
                vec![("t".to_string(), t.clone()), ("r".to_string(), r.clone())],
                "compress {compress}"
            );
        }
        let v73 = dir.path().join("v73.mat");
        let mut header =
            b"MATLAB 7.3 MAT-file, Platform: GLNXA64, Created on: Mon Dec 21 2026 HDF5 schema 1.00 .".to_vec();
        header.resize(512, b' ');
        std::fs::write(&v73, &header).unwrap();
        let e = read_mat_columns(&v73).unwrap_err().to_string();
        assert!(e.contains("7.3") && e.contains("-v7"), "{e}");
        let text = dir.path().join("text.mat");
        std::fs::write(&text, "t,r\n0,1\n".repeat(20)).unwrap();
        assert!(read_mat_columns(&text).unwrap_err().to_string().contains("not a MATLAB MAT-file"));
    }

    #[test]
    fn files_written_by_hand_from_the_format_read_back() {
        // fuzz/corpus/mat: two double vectors as miMATRIX elements, laid out
        // by hand from MathWorks' "MAT-File Format" (Level 5), plain and
        // each element zlib-compressed (miCOMPRESSED).
        let corpus = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fuzz/corpus/mat");
        let t: Vec<f64> = (0..8).map(|i| i as f64 * 0.01).collect();
        let r: Vec<f64> = (0..8).map(|i| 0.1 * i as f64).collect();
        for file in ["plain.mat", "compressed.mat"] {
            let columns = read_mat_columns(&corpus.join(file)).unwrap();
            assert_eq!(columns, vec![("t".to_string(), t.clone()), ("r".to_string(), r.clone())], "{file}");
        }
    }

    #[test]
    fn a_compressed_element_that_expands_past_the_limit_is_refused_before_it_is_read() {
        // 300 MiB of zeros compress to about 300 KiB.
        use std::io::Write;
        let mut z = flate2::write::ZlibEncoder::new(Vec::new(), flate2::Compression::best());
        let chunk = vec![0u8; 1 << 20];
        for _ in 0..300 {
            z.write_all(&chunk).unwrap();
        }
        let body = z.finish().unwrap();
        let mut bytes = b"MATLAB 5.0 MAT-file, Platform: x86_64".to_vec();
        bytes.resize(124, b' ');
        bytes.extend_from_slice(&[0x00, 0x01]);
        bytes.extend_from_slice(b"IM");
        bytes.extend_from_slice(&15u32.to_le_bytes());
        bytes.extend_from_slice(&(body.len() as u32).to_le_bytes());
        bytes.extend_from_slice(&body);
        let e = parse_mat_columns(&bytes, Path::new("bomb.mat")).unwrap_err().to_string();
        assert!(e.contains("expand to more than 256 MiB"), "{e}");
    }

    #[test]
    fn what_fuzzing_found_is_refused_before_the_reader_allocates() {
        // Each made the reader ask for about 4 GiB: an array name whose size
        // field claims 0xffff0001 bytes; a top-level element of no known type.
        let corpus = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fuzz/corpus/mat");
        for file in ["name-claims-4GiB.mat", "unknown-top-level-type.mat"] {
            let e = read_mat_columns(&corpus.join(file)).unwrap_err().to_string();
            assert!(e.contains("malformed"), "{file}: {e}");
        }
    }

    #[test]
    fn truncated_or_random_bytes_are_errors_not_panics() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("d.mat");
        let t: Vec<f64> = (0..50).map(f64::from).collect();
        write_mat_columns(&path, &[("t", &t)], true).unwrap();
        let bytes = std::fs::read(&path).unwrap();
        for cut in [130, 140, bytes.len() / 2, bytes.len() - 1] {
            let _ = parse_mat_columns(&bytes[..cut], &path);
        }
        let mut flipped = bytes.clone();
        for i in (136..flipped.len()).step_by(7) {
            flipped[i] ^= 0x5a;
        }
        let _ = parse_mat_columns(&flipped, &path);
    }
}
