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
        let value = value.trim();
        let parsed = if let Some(q) = value.strip_prefix('\'').or_else(|| value.strip_prefix('"')) {
            TirValue::Text(q.trim_end_matches(['\'', '"']).to_string())
        } else {
            match value.parse::<f64>() {
                Ok(x) => TirValue::Number(x),
                Err(_) => TirValue::Text(value.to_string()),
            }
        };
        if section == "UNITS" {
            if let TirValue::Text(unit) = &parsed {
                if let Some((_, allowed, expected)) = SI_UNITS.iter().find(|(k, _, _)| *k == key) {
                    if !allowed.contains(&unit.to_ascii_lowercase().as_str()) {
                        return Err(TirError::Units {
                            path: path.to_path_buf(),
                            line: line_no,
                            key,
                            value: clip(unit, 40),
                            expected,
                        });
                    }
                }
            }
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
mod tests {
    use super::*;

    const SAMPLE: &str = include_str!("../../../examples/tires/sedan-245-40R18.tir");

    fn sample() -> MagicFormula {
        parse_tir(SAMPLE, Path::new("sedan.tir")).unwrap().magic_formula().unwrap().0
    }

    /// The relaxation lengths of the PAC2002 equations (camber 0), computed
    /// separately in Python from the file's PTY1 = 2.1439, PTY2 = 1.9829,
    /// PTX1..3 = 2.3657, 1.4112, 0.56626, R0 = 0.344 m, FNOMIN = 4850 N:
    /// sigma_alpha = PTY1 sin(2 atan(Fz/(PTY2 Fz0))) R0,
    /// sigma_kappa = Fz (PTX1 + PTX2 dfz) exp(-PTX3 dfz) R0 / Fz0.
    #[test]
    fn the_sample_file_gives_its_relaxation_lengths() {
        let mf = sample();
        let close = |got: Option<f64>, want: f64| {
            let got = got.unwrap();
            assert!((got - want).abs() <= 1e-12 * want, "{got} against {want}");
        };
        for (fz, alpha, kappa) in [
            (4850.0, 0.5930348033038294, 0.8138008),
            (3000.0, 0.41931686935721335, 0.48259098077311013),
            (7000.0, 0.7018012425561774, 1.1554592794767418),
        ] {
            let (a, k) = mf.relaxation_lengths(fz);
            close(a, alpha);
            close(k, kappa);
        }
        // At no load, the lengths of a tenth of the nominal load.
        assert_eq!(mf.relaxation_lengths(0.0), mf.relaxation_lengths(485.0));
        // Without the coefficients (or the radius), none.
        let without = parse_tir(&SAMPLE.replace("PTY1 ", "XPTY1 ").replace("PTX1 ", "XPTX1 "), Path::new("x.tir"))
            .unwrap()
            .magic_formula()
            .unwrap()
            .0;
        assert_eq!(without.relaxation_lengths(4850.0), (None, None));
        let no_radius = parse_tir(&SAMPLE.replace("UNLOADED_RADIUS", "XRADIUS"), Path::new("x.tir"))
            .unwrap()
            .magic_formula()
            .unwrap()
            .0;
        assert_eq!(no_radius.relaxation_lengths(4850.0), (None, None));
    }

    /// The sample's coefficients as an MF 6.1 file (`FITTYP = 61`) with
    /// PKY4, inflation-pressure terms at 250 kPa against 220 kPa, friction
    /// scalings other than 1 and carcass stiffnesses.
    fn mf61_text() -> String {
        let text = SAMPLE
            .replace("FITTYP                   = 6", "FITTYP                   = 61")
            .replace("LMUX                     = 1 ", "LMUX                     = 1.1 ")
            .replace("LMUY                     = 1 ", "LMUY                     = 0.9 ");
        text + "[MF61_TERMS]\nPKY4 = 1.9\nNOMPRES = 220000\nINFLPRES = 250000\nPPX1 = -0.3\nPPX2 = 0.2\nPPX3 = -0.2\n\
                PPX4 = 0.1\nPPY1 = 0.3\nPPY2 = 0.5\nPPY3 = -0.1\nPPY4 = 0.05\nLATERAL_STIFFNESS = 150000\n\
                LONGITUDINAL_STIFFNESS = 300000\nPCFY1 = 0.1\nPCFX1 = 0.05\n"
    }

    /// Expected values from an independent evaluation of the MF 6.1
    /// equations at camber 0 (Pacejka 2012, sec. 4.3.2 with the pressure
    /// terms; LMU' = 10 LMU / (1 + 9 LMU) in SVx, SVy), written separately
    /// in Python from the file's text and the added keys.
    #[test]
    fn an_mf61_file_gives_the_hand_computed_forces() {
        let file = parse_tir(&mf61_text(), Path::new("mf61.tir")).unwrap();
        let (mf, defaulted) = file.magic_formula().unwrap();
        assert_eq!(mf.version, Version::Mf61);
        assert!(!defaulted.contains(&"PKY4") && !defaulted.contains(&"PPX1"), "{defaulted:?}");
        let close = |got: f64, want: f64| assert!((got - want).abs() <= 1e-9 * want.abs(), "{got} against {want}");
        close(mf.forces(0.05, 0.0, 4850.0).1, -3177.982445582658);
        close(mf.forces(-0.2, 0.0, 8000.0).1, 6865.865259275006);
        close(mf.fx0(0.05, 4850.0), 4280.962823362907);
        let (fx, fy) = mf.forces(0.08, 0.05, 4850.0);
        close(fx, 2805.637966837256);
        close(fy, -3723.6700892413523);
        let (fx, fy) = mf.forces(-0.05, -0.08, 6500.0);
        close(fx, -6324.184834691866);
        close(fy, 3240.5884772514873);
        close(mf.cornering_stiffness(4850.0), -81762.25595302596);
        close(mf.slip_stiffness(4850.0), 104146.71549586777);
        // Relaxation lengths from the carcass stiffnesses: |K| / Cf.
        for (fz, alpha, kappa) in
            [(4850.0, 0.5450817063535064, 0.3471557183195592), (3000.0, 0.3911612422363454, 0.20017610851304676)]
        {
            let (a, k) = mf.relaxation_lengths(fz);
            close(a.unwrap(), alpha);
            close(k.unwrap(), kappa);
        }
        // FITTYP 62 shares the force equations at camber 0.
        let mf62 =
            parse_tir(&mf61_text().replace("= 61", "= 62"), Path::new("mf62.tir")).unwrap().magic_formula().unwrap().0;
        assert_eq!(mf62.version, Version::Mf62);
        assert_eq!(mf62.forces(0.08, 0.05, 4850.0), mf.forces(0.08, 0.05, 4850.0));
    }

    #[test]
    fn an_mf61_file_at_its_nominal_pressure_with_neutral_terms_is_the_mf52_formula() {
        // PKY4 = 2, dpi = 0 and LMU = 1: the MF 6.1 equations reduce to MF 5.2's.
        let text = SAMPLE.replace("FITTYP                   = 6", "FITTYP                   = 61")
            + "[MF61_TERMS]\nPKY4 = 2\nNOMPRES = 220000\nINFLPRES = 220000\nPPY1 = 0.3\nPPX3 = 0.2\n";
        let mf61 = parse_tir(&text, Path::new("mf61.tir")).unwrap().magic_formula().unwrap().0;
        let mf52 = sample();
        for (alpha, kappa, fz) in [(0.05, 0.0, 4850.0), (0.1, -0.05, 3000.0), (-0.3, 0.2, 7000.0)] {
            assert_eq!(mf61.forces(alpha, kappa, fz), mf52.forces(alpha, kappa, fz));
        }
    }

    #[test]
    fn a_fittyp_vdsim_does_not_read_is_refused_with_its_line() {
        let text = SAMPLE.replace("FITTYP                   = 6", "FITTYP                   = 5");
        let err = parse_tir(&text, Path::new("old.tir")).unwrap().magic_formula().unwrap_err().to_string();
        assert_eq!(
            err,
            "old.tir line 18: FITTYP = 5: vdsim reads Magic Formula 5.2 / PAC2002 (FITTYP = 6), MF 6.1 (61) and MF 6.2 (62) files"
        );
        // Without FITTYP: MF 5.2, and said so.
        let text = SAMPLE.replace("FITTYP                   = 6", "");
        let (_, defaulted) = parse_tir(&text, Path::new("x.tir")).unwrap().magic_formula().unwrap();
        assert_eq!(defaulted.first(), Some(&"FITTYP"));
    }

    /// Expected values from an independent evaluation of the same equations
    /// (MF 5.2 / PAC2002, gamma = 0; `vdsim::tire::pacejka`'s module docs)
    /// written separately in Python from the file's text.
    #[test]
    fn the_sample_file_gives_the_hand_computed_forces() {
        let mf = sample();
        let close = |got: f64, want: f64| assert!((got - want).abs() <= 1e-9 * want.abs(), "{got} against {want}");
        close(mf.forces(0.05, 0.0, 4850.0).1, -3419.885905403496);
        close(mf.forces(0.1, 0.0, 2000.0).1, -2130.4372790797293);
        close(mf.forces(-0.2, 0.0, 8000.0).1, 7675.165215835902);
        close(mf.fx0(0.05, 4850.0), 4260.691763109181);
        close(mf.fx0(-0.1, 3000.0), -3477.5982078600236);
        let (fx, fy) = mf.forces(0.0, 0.05, 4850.0);
        close(fx, 4260.691763109181);
        close(fy, 70.49720312516817);
        let (fx, fy) = mf.forces(0.08, 0.05, 4850.0);
        close(fx, 2792.352811459237);
        close(fy, -4093.1972778507634);
        let (fx, fy) = mf.forces(-0.05, -0.08, 6500.0);
        close(fx, -6080.593577790872);
        close(fy, 3382.0213075313472);
        close(mf.cornering_stiffness(4850.0), -85018.98704696666);
    }

    proptest::proptest! {
        /// Without wheel spin the tire's lateral forces are its full forces'
        /// Fy, bit for bit (the block's shortcut changes no result).
        #[test]
        fn the_lateral_only_forces_are_the_full_ones(
            alphas in proptest::array::uniform4(-0.4..0.4f64),
            loads in proptest::array::uniform4(proptest::prop_oneof![proptest::strategy::Just(0.0), 200.0..9000.0f64]),
        ) {
            use vdsim::{PerWheel, Tire};
            let mf = std::sync::Arc::new(sample());
            let tire = vdsim::tire::pacejka::PacejkaTire { formula: PerWheel([mf.clone(), mf.clone(), mf.clone(), mf]) };
            let slip = vdsim::Slip { alpha: PerWheel(alphas), kappa: PerWheel::splat(0.0) };
            let fz = PerWheel(loads);
            let (full, lateral) = (tire.all_forces(&slip, &fz), tire.all_lateral_forces(&slip, &fz));
            for w in vdsim::Wheel::ALL {
                proptest::prop_assert_eq!(full.fy[w], lateral.fy[w], "{:?}", w);
            }
        }

        /// The formula is continuous at kappa = 0: no shortcut there (its
        /// shifts give Fx(0) = Fx0(0), the limit of Fx0 from either side).
        #[test]
        fn the_forces_are_continuous_at_zero_slip_ratio(alpha in -0.3..0.3f64, fz in 500.0..9000.0f64) {
            let mf = sample();
            let (fx0, fy0) = mf.forces(alpha, 0.0, fz);
            for tiny in [1e-15, -1e-15, 1e-12] {
                let (fx, fy) = mf.forces(alpha, tiny, fz);
                proptest::prop_assert!((fx - fx0).abs() < 1e-6 * fz, "Fx {fx0} at 0, {fx} at {tiny}");
                proptest::prop_assert!((fy - fy0).abs() < 1e-6 * fz, "Fy {fy0} at 0, {fy} at {tiny}");
            }
        }
    }

    #[test]
    fn coefficients_that_make_no_tire_are_refused_with_their_line() {
        let line = SAMPLE.lines().position(|l| l.starts_with("PKY1")).unwrap() + 1;
        for (value, says) in [("0", "gives no lateral force"), ("21.92", "diverges")] {
            let text = SAMPLE.replace("PKY1                     = -21.92", &format!("PKY1 = {value}"));
            let err = parse_tir(&text, Path::new("bad.tir")).unwrap().magic_formula().unwrap_err().to_string();
            assert!(err.contains(&format!("bad.tir line {line}: PKY1 = {value}")) && err.contains(says), "{err}");
        }
        let text = SAMPLE.replace("PKX1                     = 22.303", "PKX1 = 0");
        let err = parse_tir(&text, Path::new("bad.tir")).unwrap().magic_formula().unwrap_err().to_string();
        assert!(err.contains("PKX1 = 0") && err.contains("slip stiffness"), "{err}");
    }

    #[test]
    fn the_handouts_sign_convention_holds() {
        // PKY1 < 0: a small positive slip angle gives Fy = Ky alpha < 0,
        // i.e. Fy = -Ca alpha with Ca = -Ky > 0; with the shifts zeroed the
        // slope at alpha = 0 is Ky = PKY1 Fz0 sin(2 atan(Fz / (PKY2 Fz0))).
        let mut mf = sample();
        (mf.phy1, mf.phy2, mf.pvy1, mf.pvy2) = (0.0, 0.0, 0.0, 0.0);
        (mf.phx1, mf.phx2, mf.pvx1, mf.pvx2, mf.pey3, mf.pex4) = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
        for fz in [2000.0, 4850.0, 8000.0] {
            let ky = mf.cornering_stiffness(fz);
            let closed = -21.92 * 4850.0 * (2.0 * (fz / (2.0012 * 4850.0)).atan()).sin();
            assert!(ky < 0.0 && (ky - closed).abs() < 1e-9 * closed.abs());
            let alpha = 1e-6;
            let slope = (mf.fy0(alpha, fz) - mf.fy0(-alpha, fz)) / (2.0 * alpha);
            assert!((slope - ky).abs() < 1e-6 * ky.abs(), "{slope} against {ky}");
            assert!(mf.fy0(0.01, fz) < 0.0, "positive alpha, negative Fy");
            // Odd symmetry of the pure-slip forces.
            for x in [0.01, 0.1, 0.3, 1.0] {
                assert!((mf.fy0(x, fz) + mf.fy0(-x, fz)).abs() < 1e-9 * fz);
                assert!((mf.fx0(x, fz) + mf.fx0(-x, fz)).abs() < 1e-9 * fz);
            }
            // The peak lateral force is near PDY1 Fz (with its load dependence).
            // The grid's best point, then a ternary search around it.
            let best = (1..400)
                .max_by(|&i, &j| mf.fy0(-(i as f64) * 0.0025, fz).total_cmp(&mf.fy0(-(j as f64) * 0.0025, fz)))
                .unwrap();
            let (mut lo, mut hi) = ((best as f64 - 1.0) * 0.0025, (best as f64 + 1.0) * 0.0025);
            for _ in 0..200 {
                let (a, b) = (lo + (hi - lo) / 3.0, hi - (hi - lo) / 3.0);
                if mf.fy0(-a, fz) < mf.fy0(-b, fz) { lo = a } else { hi = b }
            }
            let peak = mf.fy0(-(lo + hi) / 2.0, fz);
            let dfz = (fz - 4850.0) / 4850.0;
            let d = (1.0489 - 0.18033 * dfz) * fz;
            assert!((peak - d).abs() < 1e-9 * d, "peak {peak} against D = {d}");
        }
        // No load, no force.
        assert_eq!(mf.forces(0.1, 0.1, 0.0), (0.0, 0.0));
        assert_eq!(mf.forces(0.1, 0.1, -5.0), (0.0, 0.0));
    }

    #[test]
    fn bad_files_name_the_file_and_line() {
        let p = Path::new("bad.tir");
        let err = |text: &str| parse_tir(text, p).and_then(|f| f.magic_formula().map(|_| ())).unwrap_err().to_string();
        assert!(err("[UNITS]\nLENGTH = 'mm'\n").contains("bad.tir line 2: [UNITS] LENGTH = 'mm'"));
        assert!(err("[MODEL]\nnonsense here\n").contains("bad.tir line 2"));
        assert!(
            err(&SAMPLE.replace("PKY1                     = -21.92", "PKY1 = abc"))
                .contains("`PKY1` = abc: not a number")
        );
        assert!(err(&SAMPLE.replace("PDY1                     = 1.0489", "")).contains("`PDY1` is missing"));
        assert!(err(&SAMPLE.replace("PDY1                     = 1.0489", "PDY1 = -1")).contains("peak force"));
        assert!(err("[VERTICAL]\nFNOMIN = 4000\n").contains("`PCX1` is missing"));
    }

    #[test]
    fn comments_tables_and_unknown_keys_are_taken_in_stride() {
        let text =
            format!("{SAMPLE}\n[SHAPE]\n{{radial width\n 1.0 0.0\n}}\nNEW_KEY = 3 ! a comment\nNAME = 'a $ b'\n");
        let f = parse_tir(&text, Path::new("x.tir")).unwrap();
        assert_eq!(f.number("NEW_KEY").unwrap(), Some(3.0));
        assert_eq!(f.entries["NAME"].0, TirValue::Text("a $ b".into()));
        assert!(f.magic_formula().is_ok());
    }

    #[test]
    fn a_written_file_reads_back_to_its_formula() {
        let path = Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/tires/sedan-245-40R18.tir"));
        let (mf, _) = read_tir(path).unwrap().magic_formula().unwrap();
        let text = tir_text(&mf, &["fitted by a test".to_string(), "two lines\nof header".to_string()]);
        assert!(text.starts_with("$ fitted by a test\n$ two lines\n$ of header\n[MDI_HEADER]"), "{text}");
        let (back, defaulted) = parse_tir(&text, Path::new("back.tir")).unwrap().magic_formula().unwrap();
        assert_eq!(back, mf);
        assert!(defaulted.is_empty(), "{defaulted:?}");
        let mut odd = mf.clone();
        odd.pdy1 = 1.0 / 3.0;
        odd.unloaded_radius = 0.0;
        let (back, _) = parse_tir(&tir_text(&odd, &[]), Path::new("odd.tir")).unwrap().magic_formula().unwrap();
        assert_eq!(back.pdy1.to_bits(), odd.pdy1.to_bits());
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(64))]
        /// Any finite coefficients written read back bit for bit (the
        /// fewest digits that round-trip), in every MF 5.2 key.
        #[test]
        fn any_written_coefficients_read_back_exactly(
            values in proptest::collection::vec(-1e6f64..1e6, 100),
            exponents in proptest::collection::vec(-300i32..300, 100),
        ) {
            let path = Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/tires/sedan-245-40R18.tir"));
            let (mut mf, _) = read_tir(path).unwrap().magic_formula().unwrap();
            let keys: Vec<&str> = MagicFormula::KEYS
                .iter()
                .copied()
                .filter(|k| !vdsim::tire::pacejka::MF6_ONLY.contains(k) && !matches!(*k, "FNOMIN" | "LFZO" | "PDX1" | "PDY1" | "PKY1" | "PKY2" | "PKX1" | "UNLOADED_RADIUS"))
                .collect();
            for (i, key) in keys.iter().enumerate() {
                let v = values[i % values.len()] * 10f64.powi(exponents[i % exponents.len()] / 20);
                *mf.coefficient_mut(key).unwrap() = v;
            }
            let text = tir_text(&mf, &[]);
            let file = parse_tir(&text, Path::new("p.tir")).unwrap();
            for key in keys {
                let back = file.number(key).unwrap().unwrap();
                proptest::prop_assert_eq!(back.to_bits(), mf.coefficient(key).unwrap().to_bits(), "{}", key);
            }
        }
    }
}
