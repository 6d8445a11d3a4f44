//! The parameters a fit varies: a config key (or one axle of a per-wheel
//! key), its bounds and its search coordinate.

use super::FitError;
use toml::Value;
use vdsim_io::{Config, Override};

/// How a parameter maps to config keys.
#[derive(Clone, Debug, PartialEq)]
enum Target {
    /// A scalar key.
    Scalar(String),
    /// Both wheels of one axle of a per-wheel key: the key, the indices
    /// (0, 1 front; 2, 3 rear) and the other wheels' values.
    Axle { key: String, wheels: [usize; 2], base: [f64; 4] },
}

/// A parameter to fit.
#[derive(Clone, Debug, PartialEq)]
pub struct FitParam {
    /// Its name as given (`vehicle.Ca.front`).
    pub name: String,
    /// The config's value, the fit's start.
    pub start: f64,
    /// Bounds (lo, hi), if given.
    pub bounds: Option<(f64, f64)>,
    /// Positive by nature (the config refuses it at -start: a stiffness, a
    /// mass, a length): an unbounded search is p = start exp(x), which
    /// cannot leave the domain.
    pub positive: bool,
    target: Target,
}

/// The config sections whose keys a fit may vary.
pub const FITTED_SECTIONS: [&str; 3] = ["vehicle", "driver", "initial"];

/// A number of a resolved config value.
fn as_number(v: &Value) -> Option<f64> {
    v.as_float().or_else(|| v.as_integer().map(|i| i as f64))
}

/// The resolved value at the dotted `key` of `config`.
fn resolved<'a>(config: &'a Config, key: &str) -> Option<&'a Value> {
    let mut parts = key.split('.');
    let mut v = config.resolved.get(parts.next()?)?;
    for p in parts {
        v = v.as_table()?.get(p)?;
    }
    Some(v)
}

impl FitParam {
    /// Parses `KEY` or `KEY=LO:HI` against the base `config`: a scalar key,
    /// or `KEY.front` / `KEY.rear` of a per-wheel key (both wheels of the
    /// axle, starting from the left wheel's value).
    pub fn parse(spec: &str, config: &Config) -> Result<FitParam, FitError> {
        let bad = |why: String| FitError::Param { spec: spec.to_string(), why };
        let section = spec.split('.').next().unwrap_or_default().trim();
        if !FITTED_SECTIONS.contains(&section) {
            return Err(bad(format!(
                "a fit finds parameters of the car, its driver or its start, keys of [{}]; `[{section}]` sets how the run is made or what it reads, not something a drive measures",
                FITTED_SECTIONS.join("], [")
            )));
        }
        let (name, bounds) = match spec.split_once('=') {
            None => (spec.trim().to_string(), None),
            Some((name, range)) => {
                let (lo, hi) = range
                    .split_once(':')
                    .ok_or_else(|| bad(format!("bounds are LO:HI (`{}=0.5:1.5`), not `{range}`", name.trim())))?;
                let parse = |s: &str| s.trim().parse::<f64>().ok().filter(|x| x.is_finite());
                let (Some(lo), Some(hi)) = (parse(lo), parse(hi)) else {
                    return Err(bad(format!("bounds must be finite numbers, not `{range}`")));
                };
                if lo >= hi {
                    return Err(bad(format!("the lower bound {lo} must be below the upper {hi}")));
                }
                (name.trim().to_string(), Some((lo, hi)))
            }
        };
        let (target, start) = if let Some(key) = name.strip_suffix(".front").or_else(|| name.strip_suffix(".rear")) {
            let wheels = if name.ends_with(".front") { [0, 1] } else { [2, 3] };
            let v = resolved(config, key).ok_or_else(|| bad(format!("the config has no key `{key}`")))?;
            let values: Vec<f64> = v.as_array().map(|a| a.iter().filter_map(as_number).collect()).unwrap_or_default();
            let base: [f64; 4] = values.try_into().map_err(|_| {
                bad(format!("`{key}` is not a per-wheel value [lf, rf, lr, rr]; `.front` and `.rear` are for those"))
            })?;
            (Target::Axle { key: key.to_string(), wheels, base }, base[wheels[0]])
        } else {
            let v = resolved(config, &name).ok_or_else(|| bad(format!("the config has no key `{name}`")))?;
            let start = match v {
                Value::Array(a) => {
                    return Err(bad(format!(
                        "`{name}` is per wheel ({} values): fit `{name}.front` and `{name}.rear`",
                        a.len()
                    )));
                }
                other => as_number(other).ok_or_else(|| bad(format!("`{name}` is not a number")))?,
            };
            (Target::Scalar(name.clone()), start)
        };
        if let Some((lo, hi)) = bounds {
            if !(start >= lo && start <= hi) {
                return Err(bad(format!("the start value {start} lies outside the bounds {lo}:{hi}")));
            }
        }
        Ok(FitParam { name, start, bounds, positive: false, target })
    }

    /// Whether the value sits on a bound (within 1e-6 of the range), where
    /// the data do not determine it and it has no standard error.
    pub fn at_bound(&self, value: f64) -> bool {
        self.bounds.is_some_and(|(lo, hi)| (value - lo).min(hi - value) <= 1e-6 * (hi - lo))
    }

    /// The value at search coordinate `x`, and dvalue/dx.
    pub(crate) fn value(&self, x: f64) -> (f64, f64) {
        match self.bounds {
            Some((lo, hi)) => (lo + (hi - lo) * (1.0 + x.sin()) / 2.0, (hi - lo) * x.cos() / 2.0),
            None if self.positive => {
                let p = self.start * x.exp();
                (p, p)
            }
            None => {
                let s = self.start.abs().max(1e-3);
                (self.start + s * x, s)
            }
        }
    }

    /// The search coordinate of the start value.
    pub(crate) fn x_start(&self) -> f64 {
        match self.bounds {
            Some((lo, hi)) => (2.0 * (self.start - lo) / (hi - lo) - 1.0).clamp(-1.0, 1.0).asin(),
            None => 0.0,
        }
    }
}

/// The overrides that set `params` to `values`: one per scalar key, and one
/// per per-wheel key holding every axle of it that is fitted (so that
/// `Ca.front` and `Ca.rear` make one `vehicle.Ca`).
pub fn overrides_for(params: &[FitParam], values: &[f64]) -> Vec<Override> {
    let mut out: Vec<Override> = Vec::new();
    let mut arrays: Vec<(String, [f64; 4])> = Vec::new();
    for (p, &value) in params.iter().zip(values) {
        match &p.target {
            Target::Scalar(key) => {
                out.push(Override { key: key.clone(), value: Value::Float(value), text: format!("{key}={value}") })
            }
            Target::Axle { key, wheels, base } => {
                let i = match arrays.iter().position(|(k, _)| k == key) {
                    Some(i) => i,
                    None => {
                        arrays.push((key.clone(), *base));
                        arrays.len() - 1
                    }
                };
                arrays[i].1[wheels[0]] = value;
                arrays[i].1[wheels[1]] = value;
            }
        }
    }
    for (key, v) in arrays {
        let text = format!("{key}=[{}, {}, {}, {}]", v[0], v[1], v[2], v[3]);
        out.push(Override { key, value: Value::Array(v.iter().map(|&x| Value::Float(x)).collect()), text });
    }
    out
}
