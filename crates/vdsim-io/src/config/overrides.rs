//! `--set KEY=VALUE` overrides: a dotted key and a TOML value, applied to the
//! configuration before it is checked, so a bad key or value gets the same
//! error as in a file.

use super::ConfigError;
use toml::{Table, Value};

/// One override: `section.key = value`.
#[derive(Clone, Debug, PartialEq)]
pub struct Override {
    /// Dotted key, e.g. `simulation.tmodel` or `simulation.speed.Ux`.
    pub key: String,
    /// The value (TOML syntax; a bare word is taken as a string).
    pub value: Value,
    /// The text as given, `KEY=VALUE`.
    pub text: String,
}

impl Override {
    /// Parses `KEY=VALUE`. VALUE is TOML (`20`, `true`, `[1, 2, 3, 4]`,
    /// `"fiala"`); anything that is not valid TOML is taken as a string, so
    /// `simulation.tmodel=fiala` works.
    pub fn parse(text: &str) -> Result<Override, ConfigError> {
        let bad = |why: &str| ConfigError::Override { text: text.to_string(), why: why.to_string() };
        let (key, value) =
            text.split_once('=').ok_or_else(|| bad("expected KEY=VALUE, e.g. simulation.tmodel=fiala"))?;
        let key = key.trim();
        if key.split('.').count() < 2 || key.split('.').any(str::is_empty) {
            return Err(bad("the key must be a dotted path section.key, e.g. driver.deltaf_deg"));
        }
        Ok(Override { key: key.to_string(), value: parse_value(value.trim()), text: text.to_string() })
    }

    /// `KEY=V1,V2,...` as one override per value (commas inside brackets,
    /// braces or quotes do not split). A value `START:STEP:STOP` is a range in
    /// MATLAB's order, both ends included: `10:5:40` is 10, 15, ..., 40.
    pub fn parse_list(text: &str) -> Result<Vec<Override>, ConfigError> {
        let bad = |why: &str| ConfigError::Override { text: text.to_string(), why: why.to_string() };
        let (key, values) = text.split_once('=').ok_or_else(|| bad("expected KEY=V1,V2,..."))?;
        let mut parts = Vec::new();
        for part in split_top_level(values) {
            match expand_range(part.trim()) {
                Some(Ok(values)) => parts.extend(values),
                Some(Err(why)) => return Err(bad(&why)),
                None => parts.push(part),
            }
        }
        if parts.iter().all(|p| p.trim().is_empty()) {
            return Err(bad("give at least one value after `=`"));
        }
        parts.iter().map(|v| Override::parse(&format!("{}={}", key.trim(), v.trim()))).collect()
    }

    /// The last component of the key (`tmodel` for `simulation.tmodel`).
    pub fn leaf(&self) -> &str {
        self.key.rsplit('.').next().unwrap_or(&self.key)
    }

    /// The value as written (strings without quotes), for labels.
    pub fn value_text(&self) -> String {
        match &self.value {
            Value::String(s) => s.clone(),
            other => other.to_string(),
        }
    }
}

/// `START:STEP:STOP` as its values (both ends included), None if `text` is not
/// three numbers separated by colons.
fn expand_range(text: &str) -> Option<Result<Vec<String>, String>> {
    let nums: Vec<f64> = text.split(':').map(|p| p.trim().parse::<f64>()).collect::<Result<_, _>>().ok()?;
    let [start, step, stop] = nums[..] else { return None };
    if !(start.is_finite() && step.is_finite() && stop.is_finite()) || step == 0.0 || (stop - start) / step < 0.0 {
        return Some(Err(format!("`{text}` is not a range START:STEP:STOP that reaches STOP")));
    }
    let n = ((stop - start) / step + 1e-9).floor() as usize;
    if n > 100_000 {
        return Some(Err(format!("`{text}` has {} values; at most 100001", n + 1)));
    }
    // Round to the step's decimals, so 0.1:0.1:0.3 gives 0.3, not 0.30000000000000004.
    let values = (0..=n)
        .map(|i| {
            let v = start + step * i as f64;
            let r = (v * 1e9).round() / 1e9;
            format!("{r:?}")
        })
        .collect();
    Some(Ok(values))
}

fn parse_value(text: &str) -> Value {
    format!("v = {text}")
        .parse::<Table>()
        .ok()
        .and_then(|mut t| t.remove("v"))
        .unwrap_or_else(|| Value::String(text.to_string()))
}

fn split_top_level(text: &str) -> Vec<String> {
    let (mut parts, mut current, mut depth, mut quote) = (Vec::new(), String::new(), 0i32, None);
    for c in text.chars() {
        match (quote, c) {
            (Some(q), c) if c == q => quote = None,
            (Some(_), _) => {}
            (None, '"' | '\'') => quote = Some(c),
            (None, '[' | '{') => depth += 1,
            (None, ']' | '}') => depth -= 1,
            (None, ',') if depth == 0 => {
                parts.push(std::mem::take(&mut current));
                continue;
            }
            _ => {}
        }
        current.push(c);
    }
    parts.push(current);
    parts
}

/// Applies `overrides` to the parsed configuration `root`, in order. Setting an
/// angle in one unit removes it in the other (`deltaf_deg` replaces `deltaf`).
pub fn apply(root: &mut Table, overrides: &[Override]) -> Result<(), ConfigError> {
    for o in overrides {
        let parts: Vec<&str> = o.key.split('.').collect();
        let (leaf, path) = parts.split_last().expect("at least two parts");
        let mut table = &mut *root;
        for (i, part) in path.iter().enumerate() {
            let entry = table.entry(part.to_string()).or_insert_with(|| Value::Table(Table::new()));
            table = match entry {
                Value::Table(t) => t,
                other => {
                    return Err(ConfigError::Override {
                        text: o.text.clone(),
                        why: format!("`{}` is {}, not a table", parts[..=i].join("."), other.type_str()),
                    });
                }
            };
        }
        match leaf.strip_suffix("_deg") {
            Some(base) => {
                table.remove(base);
            }
            None => {
                table.remove(&format!("{leaf}_deg"));
            }
        }
        table.insert(leaf.to_string(), o.value.clone());
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn values_are_toml_or_bare_strings() {
        assert_eq!(Override::parse("simulation.tmodel=fiala").unwrap().value, Value::String("fiala".into()));
        assert_eq!(Override::parse("simulation.dt=1e-4").unwrap().value, Value::Float(1e-4));
        assert_eq!(Override::parse("simulation.small_angle=true").unwrap().value, Value::Boolean(true));
        let v = Override::parse("vehicle.Ca=[1, 2, 3, 4]").unwrap().value;
        assert_eq!(v.as_array().map(Vec::len), Some(4));
        assert!(Override::parse("nokey").is_err());
        assert!(Override::parse("tmodel=fiala").is_err());
    }

    #[test]
    fn lists_split_at_top_level_commas_only() {
        let os = Override::parse_list("vehicle.Ca=[1,2,3,4],5,\"a,b\"").unwrap();
        let texts: Vec<String> = os.iter().map(Override::value_text).collect();
        assert_eq!(texts, ["[1, 2, 3, 4]", "5", "a,b"]);
        assert_eq!(os[0].leaf(), "Ca");
    }

    #[test]
    fn ranges_in_matlab_order_include_both_ends() {
        let os = Override::parse_list("simulation.speed=10:5:40").unwrap();
        let texts: Vec<String> = os.iter().map(Override::value_text).collect();
        assert_eq!(texts, ["10.0", "15.0", "20.0", "25.0", "30.0", "35.0", "40.0"]);
        let os = Override::parse_list("driver.deltaf_deg=0.1:0.1:0.3,5").unwrap();
        let texts: Vec<String> = os.iter().map(Override::value_text).collect();
        assert_eq!(texts, ["0.1", "0.2", "0.3", "5"]);
        assert!(Override::parse_list("simulation.speed=40:5:10").is_err());
    }

    #[test]
    fn an_angle_in_degrees_replaces_it_in_radians() {
        let mut root: Table = "[driver]\ndeltaf = 0.1\n".parse().unwrap();
        apply(&mut root, &[Override::parse("driver.deltaf_deg=4").unwrap()]).unwrap();
        let d = root["driver"].as_table().unwrap();
        assert!(!d.contains_key("deltaf"));
        assert_eq!(d["deltaf_deg"].as_integer(), Some(4));
    }
}
