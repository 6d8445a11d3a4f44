//! [`Section`]: reads one TOML table key by key, remembering which keys it
//! used and the value each resolved to, so that unknown keys are caught and
//! the resolved configuration can be printed.

use super::ConfigError;
use toml::{Table, Value};
use vdsim::PerWheel;

/// One section of the configuration being read.
pub(crate) struct Section<'a> {
    /// Dotted path of the section (`vehicle`, `simulation.speed`).
    path: String,
    table: &'a Table,
    used: Vec<String>,
    /// Every key read, with its resolved value (defaults filled, angles in rad).
    pub resolved: Table,
}

fn describe(v: &Value) -> String {
    match v {
        Value::String(s) => format!("a string (\"{}\")", vdsim::display::clip(s, 60)),
        Value::Integer(i) => format!("an integer ({i})"),
        Value::Float(f) => format!("a number ({})", vdsim::display::short(*f)),
        Value::Boolean(b) => format!("a boolean ({b})"),
        Value::Datetime(d) => format!("a date ({d})"),
        Value::Array(a) => format!("an array of {} values", a.len()),
        Value::Table(_) => "a table".to_string(),
    }
}

/// The closest of `known` to `key`, if it is close enough to be a likely typo.
pub(crate) fn closest<'k>(key: &str, known: impl IntoIterator<Item = &'k str>) -> Option<&'k str> {
    let known: Vec<&'k str> = known.into_iter().collect();
    let best = *vdsim::display::closest_names(key, &known, 1).first()?;
    (strsim::jaro_winkler(&key.to_ascii_lowercase(), &best.to_ascii_lowercase()) >= 0.8).then_some(best)
}

/// The hint of an unknown-key error: a suggestion and the allowed keys.
pub(crate) fn unknown_hint(path: &str, key: &str, known: &[&str]) -> String {
    let prefix = if path.is_empty() { String::new() } else { format!("{path}.") };
    let mut hint = String::new();
    if let Some(best) = closest(key, known.iter().copied()) {
        hint.push_str(&format!("; did you mean `{prefix}{best}`?"));
    }
    let where_ = if path.is_empty() { "at the top level".to_string() } else { format!("in [{path}]") };
    hint.push_str(&format!(" (known keys {where_}: {})", known.join(", ")));
    hint
}

fn number(key: &str, v: &Value) -> Result<f64, ConfigError> {
    match v {
        // TOML writes nan and inf; no parameter is either.
        Value::Float(f) if !f.is_finite() => Err(ConfigError::NotFinite { key: key.to_string(), value: *f }),
        Value::Float(f) => Ok(*f),
        Value::Integer(i) => Ok(*i as f64),
        other => Err(ConfigError::Type { key: key.to_string(), expected: "a number", found: describe(other) }),
    }
}

fn numbers(key: &str, v: &Value) -> Result<Vec<f64>, ConfigError> {
    match v {
        Value::Array(items) => items.iter().enumerate().map(|(i, item)| number(&format!("{key}[{i}]"), item)).collect(),
        other => {
            Err(ConfigError::Type { key: key.to_string(), expected: "an array of numbers", found: describe(other) })
        }
    }
}

impl<'a> Section<'a> {
    pub(crate) fn new(path: impl Into<String>, table: &'a Table) -> Self {
        Section { path: path.into(), table, used: Vec::new(), resolved: Table::new() }
    }

    /// The dotted key of `key` in this section.
    pub(crate) fn key(&self, key: &str) -> String {
        format!("{}.{key}", self.path)
    }

    fn take(&mut self, key: &str) -> Option<&'a Value> {
        let v = self.table.get(key);
        if v.is_some() {
            self.used.push(key.to_string());
        }
        v
    }

    /// The value of `key`, if present, without using it.
    pub(crate) fn peek(&self, key: &str) -> Option<&'a Value> {
        self.table.get(key)
    }

    /// Whether `key` is present (without using it).
    pub(crate) fn has(&self, key: &str) -> bool {
        self.table.contains_key(key)
    }

    /// A required number.
    pub(crate) fn f64(&mut self, key: &str, why: &str) -> Result<f64, ConfigError> {
        self.opt_f64(key)?.ok_or_else(|| self.missing(key, why))
    }

    /// An optional number.
    pub(crate) fn opt_f64(&mut self, key: &str) -> Result<Option<f64>, ConfigError> {
        let Some(v) = self.take(key) else {
            return Ok(None);
        };
        let x = number(&self.key(key), v)?;
        self.resolved.insert(key.to_string(), Value::Float(x));
        Ok(Some(x))
    }

    /// A number with a default.
    pub(crate) fn f64_or(&mut self, key: &str, default: f64) -> Result<f64, ConfigError> {
        let x = self.opt_f64(key)?.unwrap_or(default);
        self.resolved.insert(key.to_string(), Value::Float(x));
        Ok(x)
    }

    /// An optional angle (or angular rate): `key` in rad (rad/s), or `key_deg` in
    /// degrees (deg/s), not both. Resolves to radians under `key`.
    pub(crate) fn opt_angle(&mut self, key: &str) -> Result<Option<f64>, ConfigError> {
        let deg_key = format!("{key}_deg");
        match (self.has(key), self.has(&deg_key)) {
            (true, true) => Err(ConfigError::BothAngleUnits { key: self.key(key) }),
            (false, true) => {
                let v = self.take(&deg_key).expect("present");
                let rad = number(&self.key(&deg_key), v)?.to_radians();
                self.resolved.insert(key.to_string(), Value::Float(rad));
                Ok(Some(rad))
            }
            _ => self.opt_f64(key),
        }
    }

    /// A required angle, rad (see [`Section::opt_angle`]).
    pub(crate) fn angle(&mut self, key: &str, why: &str) -> Result<f64, ConfigError> {
        self.opt_angle(key)?.ok_or_else(|| self.missing(key, why))
    }

    /// An angle with a default, rad.
    pub(crate) fn angle_or(&mut self, key: &str, default: f64) -> Result<f64, ConfigError> {
        let x = self.opt_angle(key)?.unwrap_or(default);
        self.resolved.insert(key.to_string(), Value::Float(x));
        Ok(x)
    }

    /// An optional array of numbers.
    pub(crate) fn opt_numbers(&mut self, key: &str) -> Result<Option<Vec<f64>>, ConfigError> {
        let Some(v) = self.take(key) else {
            return Ok(None);
        };
        let xs = numbers(&self.key(key), v)?;
        self.resolved.insert(key.to_string(), Value::Array(xs.iter().map(|&x| Value::Float(x)).collect()));
        Ok(Some(xs))
    }

    /// An optional array of angles, `key` in rad or `key_deg` in degrees.
    pub(crate) fn opt_angles(&mut self, key: &str) -> Result<Option<Vec<f64>>, ConfigError> {
        let deg_key = format!("{key}_deg");
        match (self.has(key), self.has(&deg_key)) {
            (true, true) => Err(ConfigError::BothAngleUnits { key: self.key(key) }),
            (false, true) => {
                let v = self.take(&deg_key).expect("present");
                let rad: Vec<f64> = numbers(&self.key(&deg_key), v)?.iter().map(|d| d.to_radians()).collect();
                self.resolved.insert(key.to_string(), Value::Array(rad.iter().map(|&x| Value::Float(x)).collect()));
                Ok(Some(rad))
            }
            _ => self.opt_numbers(key),
        }
    }

    /// A required per-wheel value: one number for all wheels, or 4 numbers
    /// `[lf, rf, lr, rr]`.
    pub(crate) fn per_wheel(&mut self, key: &str, why: &str) -> Result<PerWheel<f64>, ConfigError> {
        self.opt_per_wheel(key)?.ok_or_else(|| self.missing(key, why))
    }

    /// An optional per-wheel value (see [`Section::per_wheel`]).
    pub(crate) fn opt_per_wheel(&mut self, key: &str) -> Result<Option<PerWheel<f64>>, ConfigError> {
        let Some(v) = self.take(key) else {
            return Ok(None);
        };
        let dotted = self.key(key);
        let values = match v {
            Value::Array(_) => {
                let xs = numbers(&dotted, v)?;
                let arr: [f64; 4] =
                    xs.as_slice().try_into().map_err(|_| ConfigError::PerWheelLength { key: dotted, len: xs.len() })?;
                PerWheel(arr)
            }
            Value::Float(_) | Value::Integer(_) => PerWheel::splat(number(&dotted, v)?),
            other => {
                return Err(ConfigError::Type {
                    key: dotted,
                    expected: "a number or 4 numbers [lf, rf, lr, rr]",
                    found: describe(other),
                });
            }
        };
        self.resolved.insert(key.to_string(), Value::Array(values.0.iter().map(|&x| Value::Float(x)).collect()));
        Ok(Some(values))
    }

    /// An optional front/rear pair: one number for both, or `[front, rear]`.
    pub(crate) fn opt_pair(&mut self, key: &str) -> Result<Option<[f64; 2]>, ConfigError> {
        let Some(v) = self.take(key) else { return Ok(None) };
        let dotted = self.key(key);
        let pair = match v {
            Value::Array(_) => {
                let xs = numbers(&dotted, v)?;
                <[f64; 2]>::try_from(xs.as_slice()).map_err(|_| ConfigError::Type {
                    key: dotted.clone(),
                    expected: "a number or 2 numbers [front, rear]",
                    found: format!("{} values", xs.len()),
                })?
            }
            _ => [number(&dotted, v)?; 2],
        };
        self.resolved.insert(key.to_string(), Value::Array(pair.iter().map(|&x| Value::Float(x)).collect()));
        Ok(Some(pair))
    }

    /// An optional list of rows of 4 numbers `[[lf, rf, lr, rr], ...]`, as 4
    /// columns.
    pub(crate) fn opt_rows4(&mut self, key: &str) -> Result<Option<[Vec<f64>; 4]>, ConfigError> {
        let Some(v) = self.take(key) else { return Ok(None) };
        let dotted = self.key(key);
        let Value::Array(rows) = v else {
            return Err(ConfigError::Type {
                key: dotted,
                expected: "a list of [lf, rf, lr, rr] rows",
                found: describe(v),
            });
        };
        let mut cols: [Vec<f64>; 4] = Default::default();
        for (i, row) in rows.iter().enumerate() {
            let key_i = format!("{dotted}[{i}]");
            let xs = numbers(&key_i, row)?;
            if xs.len() != 4 {
                return Err(ConfigError::PerWheelLength { key: key_i, len: xs.len() });
            }
            for (c, x) in cols.iter_mut().zip(xs) {
                c.push(x);
            }
        }
        self.resolved.insert(key.to_string(), v.clone());
        Ok(Some(cols))
    }

    /// A boolean with a default.
    pub(crate) fn bool_or(&mut self, key: &str, default: bool) -> Result<bool, ConfigError> {
        let b = match self.take(key) {
            None => default,
            Some(Value::Boolean(b)) => *b,
            Some(other) => {
                return Err(ConfigError::Type {
                    key: self.key(key),
                    expected: "true or false",
                    found: describe(other),
                });
            }
        };
        self.resolved.insert(key.to_string(), Value::Boolean(b));
        Ok(b)
    }

    /// An optional string.
    pub(crate) fn opt_string(&mut self, key: &str) -> Result<Option<String>, ConfigError> {
        match self.take(key) {
            None => Ok(None),
            Some(Value::String(s)) => {
                self.resolved.insert(key.to_string(), Value::String(s.clone()));
                Ok(Some(s.clone()))
            }
            Some(other) => Err(ConfigError::Type { key: self.key(key), expected: "a string", found: describe(other) }),
        }
    }

    /// A whole number >= 1 with a default.
    pub(crate) fn count_or(&mut self, key: &str, default: usize) -> Result<usize, ConfigError> {
        let n = match self.take(key) {
            None => default,
            Some(Value::Integer(n)) if *n >= 1 => *n as usize,
            Some(other) => {
                return Err(ConfigError::Type {
                    key: self.key(key),
                    expected: "a whole number >= 1",
                    found: describe(other),
                });
            }
        };
        self.resolved.insert(key.to_string(), Value::Integer(n as i64));
        Ok(n)
    }

    /// An optional list of strings.
    pub(crate) fn opt_strings(&mut self, key: &str) -> Result<Option<Vec<String>>, ConfigError> {
        let Some(v) = self.take(key) else { return Ok(None) };
        let err = |found| ConfigError::Type { key: self.key(key), expected: "a list of column names", found };
        let Value::Array(items) = v else { return Err(err(describe(v))) };
        let mut names = Vec::new();
        for item in items {
            match item {
                Value::String(s) => names.push(s.clone()),
                other => return Err(err(describe(other))),
            }
        }
        self.resolved.insert(key.to_string(), Value::Array(names.iter().cloned().map(Value::String).collect()));
        Ok(Some(names))
    }

    /// A string with a default.
    pub(crate) fn string_or(&mut self, key: &str, default: &str) -> Result<String, ConfigError> {
        let s = self.opt_string(key)?.unwrap_or_else(|| default.to_string());
        self.resolved.insert(key.to_string(), Value::String(s.clone()));
        Ok(s)
    }

    /// A name chosen from `choices` (case-insensitive), or `default` if absent.
    /// Resolves to the canonical name given by `canonical`.
    pub(crate) fn choice<T: Copy>(
        &mut self,
        key: &str,
        what: &'static str,
        choices: &[(&'static str, T)],
        default: Option<&str>,
        canonical: impl Fn(T) -> &'static str,
    ) -> Result<T, ConfigError> {
        let given = match (self.opt_string(key)?, default) {
            (Some(s), _) => s,
            (None, Some(d)) => d.to_string(),
            (None, None) => {
                let names: Vec<_> = choices.iter().map(|c| c.0).collect();
                return Err(self.missing(key, &format!("choose one of {}", names.join(", "))));
            }
        };
        let lower = given.to_ascii_lowercase();
        match choices.iter().find(|(n, _)| *n == lower) {
            Some(&(_, value)) => {
                self.resolved.insert(key.to_string(), Value::String(canonical(value).to_string()));
                Ok(value)
            }
            None => Err(ConfigError::UnknownName {
                key: self.key(key),
                value: given,
                what,
                allowed: choices.iter().map(|c| c.0).collect::<Vec<_>>().join(", "),
            }),
        }
    }

    /// An optional sub-table, as a raw value (numbers and tables both allowed).
    pub(crate) fn raw(&mut self, key: &str) -> Option<&'a Value> {
        self.take(key)
    }

    /// Records `value` as the resolved value of `key`.
    pub(crate) fn resolve(&mut self, key: &str, value: Value) {
        self.resolved.insert(key.to_string(), value);
    }

    /// The error for a required key that is absent; if an unread key looks like
    /// a typo of it, that key is reported as unknown, with the suggestion.
    pub(crate) fn missing(&self, key: &str, why: &str) -> ConfigError {
        let unread = self.table.keys().filter(|k| !self.used.contains(k));
        for typo in unread {
            if closest(typo, [key]).is_some() {
                return ConfigError::UnknownKey {
                    key: self.key(typo),
                    hint: format!("; did you mean `{}`? (it is required: {why})", self.key(key)),
                };
            }
        }
        ConfigError::Missing { key: self.key(key), why: why.to_string() }
    }

    /// Fails on the first key that was not read. `known` lists every key this
    /// section accepts in the chosen mode; `other_modes` maps keys of other modes
    /// to the modes that use them, and `mode` names the chosen one.
    pub(crate) fn finish(self, known: &[&str], other_modes: &[(&str, &str)], mode: &str) -> Result<Table, ConfigError> {
        for key in self.table.keys() {
            if self.used.iter().any(|u| u == key) {
                continue;
            }
            let owners: Vec<&str> = other_modes.iter().filter(|(k, _)| *k == key).map(|(_, m)| *m).collect();
            if !owners.is_empty() {
                return Err(ConfigError::WrongMode {
                    key: self.key(key),
                    mode: mode.to_string(),
                    owner: owners.join(", "),
                });
            }
            return Err(ConfigError::UnknownKey { key: self.key(key), hint: unknown_hint(&self.path, key, known) });
        }
        Ok(self.resolved)
    }
}
