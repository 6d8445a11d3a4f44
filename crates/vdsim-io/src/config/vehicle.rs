//! `[vehicle]`: the handout's vehicle structure, and the `.tir` files its
//! tires read.

use super::reader::Section;
use super::{ConfigError, TireFile, keys, names};
use std::path::Path;
use std::sync::Arc;
use toml::Table;
use vdsim::tire::fiala_load::LoadSensitivity;
use vdsim::tire::pacejka::MagicFormula;
use vdsim::{PerWheel, RollParams, Vehicle};

/// Each wheel's Magic Formula.
type WheelFormulas = PerWheel<Arc<MagicFormula>>;

/// The Magic Formula of each wheel from `vehicle.tir` (every wheel) or
/// `tir_front` and `tir_rear`, files relative to `base_dir`.
fn read_tire_files(s: &mut Section, base_dir: &Path) -> Result<(Option<WheelFormulas>, Vec<TireFile>), ConfigError> {
    let (all, front, rear) = (s.opt_string("tir")?, s.opt_string("tir_front")?, s.opt_string("tir_rear")?);
    let read = |key: &str, file: &str| -> Result<(Arc<MagicFormula>, TireFile), ConfigError> {
        let path = base_dir.join(file);
        let tir = crate::tir::read_tir(&path)
            .map_err(|source| ConfigError::Tire { key: format!("vehicle.{key}"), source })?;
        let (formula, defaulted) =
            tir.magic_formula().map_err(|source| ConfigError::Tire { key: format!("vehicle.{key}"), source })?;
        Ok((Arc::new(formula), TireFile { key: format!("vehicle.{key}"), path, defaulted }))
    };
    match (all, front, rear) {
        (None, None, None) => Ok((None, Vec::new())),
        (Some(file), None, None) => {
            let (f, info) = read("tir", &file)?;
            Ok((Some(PerWheel([f.clone(), f.clone(), f.clone(), f])), vec![info]))
        }
        (None, Some(front), Some(rear)) => {
            let (f, fi) = read("tir_front", &front)?;
            let (r, ri) = read("tir_rear", &rear)?;
            Ok((Some(PerWheel([f.clone(), f, r.clone(), r])), vec![fi, ri]))
        }
        _ => Err(ConfigError::Missing {
            key: s.key("tir"),
            why: "give `tir` (every wheel) or both `tir_front` and `tir_rear`".into(),
        }),
    }
}

/// `drag` (kg/m), or `CdA` (m^2) with `rho_air` (kg/m^3): drag = rho_air
/// CdA / 2. Both is refused.
fn read_drag(s: &mut Section) -> Result<f64, ConfigError> {
    if s.has("drag") && s.has("CdA") {
        return Err(ConfigError::Conflict {
            first: s.key("drag"),
            second: s.key("CdA"),
            rule: "the drag is `drag` (kg/m) or `CdA` (m^2, with rho_air), not both".into(),
        });
    }
    let rho = s.f64_or("rho_air", 1.225)?;
    if !(rho.is_finite() && rho > 0.0) {
        return Err(ConfigError::Param(vdsim::ParamError::OutOfRange {
            key: s.key("rho_air"),
            value: rho,
            requirement: "finite and > 0 (kg/m^3)",
        }));
    }
    match s.opt_f64("CdA")? {
        Some(area) if area.is_finite() && area >= 0.0 => Ok(0.5 * rho * area),
        Some(area) => Err(ConfigError::Param(vdsim::ParamError::OutOfRange {
            key: s.key("CdA"),
            value: area,
            requirement: "finite and >= 0 (m^2)",
        })),
        None => s.f64_or("drag", 0.0),
    }
}

pub(super) fn read_vehicle(table: &Table, base_dir: &Path) -> Result<(Vehicle, Table, Vec<TireFile>), ConfigError> {
    let mut s = Section::new("vehicle", table);
    let (magic_formula, tire_files) = read_tire_files(&mut s, base_dir)?;
    let vehicle = Vehicle {
        m: s.f64("m", &keys::why("vehicle", "m"))?,
        ca: s.per_wheel("Ca", &keys::why("vehicle", "Ca"))?,
        cx: s.opt_per_wheel("Cx")?,
        izz: s.f64("Izz", &keys::why("vehicle", "Izz"))?,
        l: s.f64("L", &keys::why("vehicle", "L"))?,
        a: s.f64("a", &keys::why("vehicle", "a"))?,
        b: s.f64("b", &keys::why("vehicle", "b"))?,
        mu_peak: s.per_wheel("mu_peak", &keys::why("vehicle", "mu_peak"))?,
        mu_slide: s.per_wheel("mu_slide", &keys::why("vehicle", "mu_slide"))?,
        d: s.opt_pair("d")?,
        re: s.opt_f64("Re")?,
        jw: s.opt_per_wheel("Jw")?,
        drag: read_drag(&mut s)?,
        downforce: 0.5 * s.f64_or("rho_air", 1.225)? * s.f64_or("ClA", 0.0)?,
        aero_front: s.opt_f64("aero_front")?,
        rolling: s.f64_or("rolling", 0.0)?,
        h: s.opt_f64("h")?,
        roll_share_front: s.f64_or("roll_share_front", 0.5)?,
        width: s.opt_f64("width")?,
        length: s.opt_f64("length")?,
        front_overhang: s.opt_f64("front_overhang")?,
        steering_ratio: s.opt_f64("steering_ratio")?,
        magic_formula,
        sigma_alpha: s.opt_per_wheel("sigma_alpha")?,
        sigma_kappa: s.opt_per_wheel("sigma_kappa")?,
        roll: RollParams {
            k_phi: s.opt_pair("K_phi")?,
            h_rc: s.opt_pair("h_rc")?,
            m_s: s.opt_f64("m_s")?,
            c_phi: s.opt_pair("C_phi")?,
            ixx: s.opt_f64("Ixx")?,
            ixz: s.opt_f64("Ixz")?.unwrap_or(0.0),
            roll_steer: s.opt_pair("roll_steer")?.unwrap_or([0.0; 2]),
            k_theta: s.opt_f64("K_theta")?,
            c_theta: s.opt_f64("C_theta")?,
            iyy: s.opt_f64("Iyy")?,
            anti_dive: s.opt_f64("anti_dive")?.unwrap_or(0.0),
            anti_squat: s.opt_f64("anti_squat")?.unwrap_or(0.0),
        },
        load_sensitivity: LoadSensitivity { ca_k: s.opt_pair("Ca_load")?, mu_slope: s.opt_pair("mu_load")? },
        springs: vdsim::SpringParams {
            k_s: s.opt_pair("K_s")?,
            k_arb: s.opt_pair("K_arb")?.unwrap_or([0.0; 2]),
            c_s: s.opt_pair("C_s")?,
            k_t: s.opt_f64("K_t")?,
        },
    };
    Ok((vehicle, s.finish(&names(&keys::known("vehicle", &[])), &[], "")?, tire_files))
}
