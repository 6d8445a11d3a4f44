//! `--set KEY=VALUE` overrides: a dotted key and a TOML value, applied to the
//! configuration before it is checked, so a bad key or value gets the same
//! error as in a file.

use super::ConfigError;
use toml::{Table, Value};
use vdsim::display::short;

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

/// The most values one `START:STEP:STOP` range may give.
pub const MAX_RANGE_VALUES: usize = 100_001;

/// A decimal number as written: mantissa * 10^exponent, exactly.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Decimal {
    mantissa: i128,
    exponent: i32,
}

impl Decimal {
    /// `text` (`-1.25`, `4e-3`, `1E300`) as an exact decimal, None if it is not
    /// one or has more digits than an i128 holds.
    fn parse(text: &str) -> Option<Decimal> {
        let (number, exponent) = match text.find(['e', 'E']) {
            Some(i) => (&text[..i], text[i + 1..].parse::<i32>().ok()?),
            None => (text, 0),
        };
        let (negative, digits) = match number.strip_prefix('-') {
            Some(rest) => (true, rest),
            None => (false, number.strip_prefix('+').unwrap_or(number)),
        };
        let (whole, fraction) = digits.split_once('.').unwrap_or((digits, ""));
        if whole.is_empty() && fraction.is_empty()
            || !(whole.chars().chain(fraction.chars()).all(|c| c.is_ascii_digit()))
        {
            return None;
        }
        let all = format!("{whole}{fraction}");
        let all = all.trim_start_matches('0');
        let mantissa: i128 = if all.is_empty() { 0 } else { all.parse().ok()? };
        let exponent = exponent.checked_sub(i32::try_from(fraction.len()).ok()?)?;
        Some(Decimal { mantissa: if negative { -mantissa } else { mantissa }, exponent })
    }

    /// The mantissa at the smaller exponent `exponent` (None on overflow).
    fn mantissa_at(self, exponent: i32) -> Option<i128> {
        let shift = u32::try_from(self.exponent.checked_sub(exponent)?).ok()?;
        self.mantissa.checked_mul(10i128.checked_pow(shift)?)
    }
}

/// `START:STEP:STOP` as its values (both ends included), None if `text` is not
/// three numbers separated by colons. The values are computed in decimal, as
/// written (`0.1:0.1:0.3` gives 0.3, `1e-12:1e-12:3e-12` gives 3e-12): each
/// is the number nearest the exact decimal START + i STEP, not a sum of
/// rounded binary fractions, and not rounded to a fixed number of decimals.
fn expand_range(text: &str) -> Option<Result<Vec<String>, String>> {
    let parts: Vec<&str> = text.split(':').map(str::trim).collect();
    let nums: Vec<f64> = parts.iter().map(|p| p.parse::<f64>()).collect::<Result<_, _>>().ok()?;
    let [start, step, stop] = nums[..] else { return None };
    let bad = || Some(Err(format!("`{text}` is not a range START:STEP:STOP that reaches STOP")));
    if !(start.is_finite() && step.is_finite() && stop.is_finite()) || step == 0.0 || (stop - start) / step < 0.0 {
        return bad();
    }
    let too_many = |n: f64| Some(Err(format!("`{text}` has {} values; at most {MAX_RANGE_VALUES}", short(n + 1.0))));
    let exact = (|| {
        let d: Vec<Decimal> = parts.iter().map(|p| Decimal::parse(p)).collect::<Option<_>>()?;
        let exponent = d.iter().map(|x| x.exponent).min()?;
        let m: Vec<i128> = d.iter().map(|x| x.mantissa_at(exponent)).collect::<Option<_>>()?;
        Some((m[0], m[1], m[2], exponent))
    })();
    match exact {
        Some((m_start, m_step, m_stop, exponent)) if m_step != 0 => {
            let n = (m_stop - m_start) / m_step; // exact, >= 0 (signs checked above)
            if n < 0 || n >= MAX_RANGE_VALUES as i128 {
                return if n < 0 { bad() } else { too_many(n as f64) };
            }
            let values = (0..=n)
                .map(|i| {
                    let m = m_start + i * m_step; // within [start, stop]: no overflow
                    let v: f64 = format!("{m}e{exponent}").parse().unwrap_or(f64::NAN);
                    format!("{v:?}")
                })
                .collect();
            Some(Ok(values))
        }
        _ => {
            // Too many digits for exact decimals: the binary values, unrounded.
            let n = ((stop - start) / step * (1.0 + 1e-12)).floor();
            if n.is_nan() || n >= MAX_RANGE_VALUES as f64 {
                return too_many(n);
            }
            Some(Ok((0..=n as usize).map(|i| format!("{:?}", start + step * i as f64)).collect()))
        }
    }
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
    fn range_values_are_the_decimals_as_written_at_any_scale() {
        // Once rounded to 9 decimals: all zeros, and inf for the huge range.
        let values = |t: &str| -> Vec<f64> {
            Override::parse_list(t).unwrap().iter().map(|o| o.value.as_float().unwrap()).collect()
        };
        assert_eq!(values("driver.deltaf_deg=1e-12:1e-12:5e-12"), [1e-12, 2e-12, 3e-12, 4e-12, 5e-12]);
        assert_eq!(values("simulation.t_end=1e300:1e300:3e300"), [1e300, 2e300, 3e300]);
        assert_eq!(values("simulation.speed=-0.3:0.15:0"), [-0.3, -0.15, 0.0]);
        assert_eq!(
            values("x.y=1.000000000001:0.000000000001:1.000000000003"),
            [1.000000000001, 1.000000000002, 1.000000000003]
        );
        assert!(Override::parse_list("x.y=0:1e-12:1").unwrap_err().to_string().contains("at most 100001"));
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
