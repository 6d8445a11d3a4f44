//! `.tir` tire property files (the TNO/Adams format that CarSim, Adams, the
//! Vehicle Dynamics Blockset and Project Chrono read): `[SECTION]` headers,
//! `KEY = value` lines with `$` and `!` comments, quoted strings, `{...}`
//! tables (skipped). Unknown keys are kept and ignored; units must be SI.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use thiserror::Error;
use vdsim::display::clip;
use vdsim::tire::pacejka::{MagicFormula, MagicFormulaError, Version};

/// A property file that cannot be used.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum TirError {
    /// The file cannot be read.
    #[error(transparent)]
    Input(#[from] crate::input::InputError),
    /// A line that is not a header, a `KEY = value` or a comment.
    #[error("{} line {line}: {message}", path.display())]
    Syntax {
        /// The file.
        path: PathBuf,
        /// 1-based line.
        line: usize,
        /// What is wrong.
        message: String,
    },
    /// Units other than SI.
    #[error("{} line {line}: [UNITS] {key} = '{value}': vdsim reads property files in SI units only ({expected})", path.display())]
    Units {
        /// The file.
        path: PathBuf,
        /// 1-based line.
        line: usize,
        /// The unit key (`LENGTH`, ...).
        key: String,
        /// Its value.
        value: String,
        /// What is accepted.
        expected: &'static str,
    },
    /// The Magic Formula cannot be built from the file's coefficients.
    #[error("{}: {source}", path.display())]
    Formula {
        /// The file.
        path: PathBuf,
        /// What is missing or wrong.
        #[source]
        source: MagicFormulaError,
    },
    /// A `FITTYP` vdsim does not read.
    #[error(
        "{} line {line}: FITTYP = {value}: vdsim reads Magic Formula 5.2 / PAC2002 (FITTYP = 6), MF 6.1 (61) and MF 6.2 (62) files",
        path.display()
    )]
    Version {
        /// The file.
        path: PathBuf,
        /// 1-based line.
        line: usize,
        /// The file's FITTYP.
        value: String,
    },
    /// A coefficient that is not a number.
    #[error("{} line {line}: `{key}` = {value}: not a number", path.display())]
    NotNumber {
        /// The file.
        path: PathBuf,
        /// 1-based line.
        line: usize,
        /// The key.
        key: String,
        /// Its text.
        value: String,
    },
}

/// One value of a property file.
#[derive(Clone, Debug, PartialEq)]
pub enum TirValue {
    /// A number.
    Number(f64),
    /// A string (quoted, or a bare word).
    Text(String),
}

/// A parsed property file: every `KEY = value` by key (upper case), with
/// its section and line.
#[derive(Clone, Debug, PartialEq)]
pub struct TirFile {
    /// The file (for messages).
    pub path: PathBuf,
    /// Each key's value, section and 1-based line.
    pub entries: BTreeMap<String, (TirValue, String, usize)>,
}

/// SI units a property file may declare, per `[UNITS]` key.
const SI_UNITS: [(&str, &[&str], &str); 5] = [
    ("LENGTH", &["meter", "metre", "m"], "'meter'"),
    ("FORCE", &["newton", "n"], "'newton'"),
    ("ANGLE", &["radian", "radians", "rad"], "'radian'"),
    ("MASS", &["kg", "kilogram"], "'kg'"),
    ("TIME", &["second", "sec", "s"], "'second'"),
];

/// Reads the property file at `path` ([`parse_tir`]).
pub fn read_tir(path: &Path) -> Result<TirFile, TirError> {
    parse_tir(&crate::input::read_text(path)?, path)
}

/// Removes a `$` or `!` comment that is not inside quotes.
fn strip_comment(line: &str) -> &str {
    let mut quoted = false;
    for (i, c) in line.char_indices() {
        match c {
            '\'' | '"' => quoted = !quoted,
            '$' | '!' if !quoted => return &line[..i],
            _ => {}
        }
    }
    line
}

/// A value as the file writes it: a quoted text, a number, or other text.
fn tir_value(value: &str) -> TirValue {
    if let Some(q) = value.strip_prefix('\'').or_else(|| value.strip_prefix('"')) {
        TirValue::Text(q.trim_end_matches(['\'', '"']).to_string())
    } else {
        match value.parse::<f64>() {
            Ok(x) => TirValue::Number(x),
            Err(_) => TirValue::Text(value.to_string()),
        }
    }
}

/// A `[UNITS]` entry `key = value` on line `line` of `path`: one of the SI
/// units vdsim reads the coefficients in, where it names one.
fn check_unit(path: &Path, line: usize, key: &str, value: &TirValue) -> Result<(), TirError> {
    let TirValue::Text(unit) = value else { return Ok(()) };
    match SI_UNITS.iter().find(|(k, _, _)| *k == key) {
        Some((_, allowed, expected)) if !allowed.contains(&unit.to_ascii_lowercase().as_str()) => {
            Err(TirError::Units {
                path: path.to_path_buf(),
                line,
                key: key.to_string(),
                value: clip(unit, 40),
                expected,
            })
        }
        _ => Ok(()),
    }
}

/// Parses property-file `text`; `path` names it in messages.
pub fn parse_tir(text: &str, path: &Path) -> Result<TirFile, TirError> {
    let syntax = |line: usize, message: String| TirError::Syntax { path: path.to_path_buf(), line, message };
    let mut entries = BTreeMap::new();
    let mut section = String::new();
    let mut in_table = false;
    for (i, raw) in text.lines().enumerate() {
        let line_no = i + 1;
        let line = strip_comment(raw).trim();
        if line.is_empty() {
            continue;
        }
        if in_table {
            in_table = !line.contains('}');
            continue;
        }
        if line.starts_with('{') {
            in_table = !line.contains('}');
            continue;
        }
        if let Some(rest) = line.strip_prefix('[') {
            let name = rest
                .strip_suffix(']')
                .ok_or_else(|| syntax(line_no, format!("`{}`: a section header needs its `]`", clip(line, 60))))?;
            section = name.trim().to_ascii_uppercase();
            continue;
        }
        let (key, value) = line.split_once('=').ok_or_else(|| {
            syntax(line_no, format!("`{}`: expected KEY = value, a [SECTION] or a comment", clip(line, 60)))
        })?;
        let key = key.trim().to_ascii_uppercase();
        if key.is_empty() || !key.chars().all(|c| c.is_ascii_alphanumeric() || c == '_') {
            return Err(syntax(line_no, format!("`{}` is not a key", clip(&key, 60))));
        }
        let parsed = tir_value(value.trim());
        if section == "UNITS" {
            check_unit(path, line_no, &key, &parsed)?;
        }
        entries.insert(key, (parsed, section.clone(), line_no));
    }
    Ok(TirFile { path: path.to_path_buf(), entries })
}

impl TirFile {
    /// The number under `key`, if the file has it; an error if it is text.
    pub fn number(&self, key: &str) -> Result<Option<f64>, TirError> {
        match self.entries.get(key) {
            None => Ok(None),
            Some((TirValue::Number(x), _, line)) if !x.is_finite() => Err(TirError::NotNumber {
                path: self.path.clone(),
                line: *line,
                key: key.to_string(),
                value: vdsim::display::short(*x),
            }),
            Some((TirValue::Number(x), _, _)) => Ok(Some(*x)),
            Some((TirValue::Text(t), _, line)) => Err(TirError::NotNumber {
                path: self.path.clone(),
                line: *line,
                key: key.to_string(),
                value: clip(t, 40),
            }),
        }
    }

    /// The formula the file is for: its `FITTYP` (6: MF 5.2 / PAC2002, 61:
    /// MF 6.1, 62: MF 6.2), and whether it was absent (then MF 5.2).
    pub fn version(&self) -> Result<(Version, bool), TirError> {
        let Some(fittyp) = self.number("FITTYP")? else { return Ok((Version::Mf52, true)) };
        let line = self.entries.get("FITTYP").map_or(0, |(_, _, line)| *line);
        Version::from_fittyp(fittyp).map(|v| (v, false)).ok_or_else(|| TirError::Version {
            path: self.path.clone(),
            line,
            value: vdsim::display::short(fittyp),
        })
    }

    /// The Magic Formula of the file's coefficients (MF 5.2 or 6.x by its
    /// `FITTYP`), and the optional keys it did not have (taken at their
    /// neutral value; `FITTYP` itself when absent).
    pub fn magic_formula(&self) -> Result<(MagicFormula, Vec<&'static str>), TirError> {
        let (version, no_fittyp) = self.version()?;
        // A coefficient the formula reads that is not a number is an error
        // naming its line (not a missing key, nor a silent default).
        let bad = std::cell::RefCell::new(None);
        let get = |key: &str| match self.number(key) {
            Ok(value) => value,
            Err(e) => {
                bad.borrow_mut().get_or_insert(e);
                None
            }
        };
        let formula = MagicFormula::from_keys(&get, version);
        if let Some(e) = bad.into_inner() {
            return Err(e);
        }
        let (formula, mut defaulted) =
            formula.map_err(|source| TirError::Formula { path: self.path.clone(), source })?;
        self.makes_a_tire(&formula)?;
        if no_fittyp {
            defaulted.insert(0, "FITTYP");
        }
        Ok((formula, defaulted))
    }

    /// Whether the coefficients make a tire at the nominal load: a finite
    /// cornering stiffness Ky < 0 (Fy = Ky alpha, the handout's Fy = -Ca
    /// alpha with Ca = -Ky; Ky = 0 gives no lateral force, Ky > 0 pushes into
    /// the slip and a run diverges), a slip stiffness Kx > 0, and a lateral
    /// force that saturates (a peak |Fy0| above 0). Else the coefficient that
    /// sets it, with its line.
    fn makes_a_tire(&self, mf: &MagicFormula) -> Result<(), TirError> {
        let fz = mf.fz0();
        let at = |key: &str, message: String| {
            let line = self.entries.get(key).map_or(0, |e| e.2);
            let shown = self.number(key).ok().flatten().map_or("absent".to_string(), |v| format!("{v}"));
            TirError::Syntax { path: self.path.clone(), line, message: format!("{key} = {shown}: {message}") }
        };
        let ky = mf.cornering_stiffness(fz);
        if !(ky.is_finite() && ky < 0.0) {
            let why = if ky > 0.0 {
                "pushes the tire into its slip (Fy = Ky alpha with Ky > 0): a run with it diverges"
            } else {
                "gives no lateral force"
            };
            return Err(at(
                "PKY1",
                format!(
                    "the cornering stiffness at FNOMIN is {} N/rad, which {why}; it must be negative (Fy = -Ca alpha, Ca = -Ky > 0)",
                    vdsim::display::short(ky)
                ),
            ));
        }
        let kx = mf.slip_stiffness(fz);
        if !(kx.is_finite() && kx > 0.0) {
            return Err(at(
                "PKX1",
                format!(
                    "the slip stiffness at FNOMIN is {} N: it must be positive (Fx = Kx kappa)",
                    vdsim::display::short(kx)
                ),
            ));
        }
        let peak = (1..=600).map(|k| mf.fy0(k as f64 * 1e-3, fz).abs()).fold(0.0, f64::max);
        if !(peak.is_finite() && peak > 0.0) {
            return Err(at(
                "PDY1",
                "the lateral force has no peak at FNOMIN: the friction coefficient must be nonzero".into(),
            ));
        }
        Ok(())
    }
}

/// The `.tir` section a Magic Formula 5.2 coefficient belongs to.
fn section_of(key: &str) -> &'static str {
    if key == "FNOMIN" {
        "VERTICAL"
    } else if key == "UNLOADED_RADIUS" {
        "DIMENSION"
    } else if key.starts_with('L') {
        "SCALING_COEFFICIENTS"
    } else if key.as_bytes().get(2) == Some(&b'X') {
        "LONGITUDINAL_COEFFICIENTS"
    } else {
        "LATERAL_COEFFICIENTS"
    }
}

/// A complete Magic Formula 5.2 property file (`FITTYP = 6`,
/// `PROPERTY_FILE_FORMAT = 'PAC2002'`, SI units) of `mf`: every MF 5.2
/// coefficient vdsim reads, each in its section, written with the fewest
/// digits that read back to the same number; `header` as `$` comment lines
/// at the top. [`parse_tir`] reads it back to `mf` (its MF 5.2 part).
pub fn tir_text(mf: &MagicFormula, header: &[String]) -> String {
    let mut text = String::new();
    for line in header {
        for part in line.lines() {
            text.push_str("$ ");
            text.push_str(part);
            text.push('\n');
        }
    }
    text.push_str(concat!(
        "[MDI_HEADER]\nFILE_TYPE = 'tir'\nFILE_VERSION = 3.0\nFILE_FORMAT = 'ASCII'\n",
        "[UNITS]\nLENGTH = 'meter'\nFORCE = 'newton'\nANGLE = 'radian'\nMASS = 'kg'\nTIME = 'second'\n",
        "[MODEL]\nPROPERTY_FILE_FORMAT = 'PAC2002'\nFITTYP = 6\n",
    ));
    let sections =
        ["DIMENSION", "VERTICAL", "SCALING_COEFFICIENTS", "LONGITUDINAL_COEFFICIENTS", "LATERAL_COEFFICIENTS"];
    for section in sections {
        let keys: Vec<&str> = MagicFormula::KEYS
            .iter()
            .copied()
            .filter(|k| !vdsim::tire::pacejka::MF6_ONLY.contains(k) && section_of(k) == section)
            .collect();
        if section == "DIMENSION" && mf.unloaded_radius <= 0.0 {
            continue;
        }
        text.push_str(&format!("[{section}]\n"));
        for key in keys {
            let value = mf.coefficient(key).expect("a key of the table");
            // Shortest round-trip digits; an exponent outside 1e-4..1e7.
            let shown = if value == 0.0 || (1e-4..1e7).contains(&value.abs()) {
                format!("{value}")
            } else {
                format!("{value:e}")
            };
            text.push_str(&format!("{key:<24} = {shown}\n"));
        }
    }
    text
}

#[cfg(test)]
mod tests;
