//! The course's MATLAB parameter scripts (`params.m`), read as data and
//! written as a vdsim config: `vdsim convert params.m > cfg.toml`.
//!
//! A script is a list of plain assignments, one a line, each ending in an
//! optional `;` and an optional `%` comment:
//!
//! ```matlab
//! vehicle.m  = 1737;                        % kg
//! vehicle.Ca = [180000; 180000; 216000; 216000];
//! simulation.vmodel = 'bike';               % or {'bike'}, a cell of one name
//! deg = pi/180;                             % a plain variable, for later lines
//! driver.deltaf = 2*deg;
//! vehicle.L = vehicle.a + vehicle.b;        % fields already set may be used
//! ```
//!
//! Values: numbers (`1737`, `1.2e5`, `.5`), `true`/`false`, single-quoted
//! strings (`'it''s'`), a cell of one string, vectors `[a b c]`, `[a, b]` or
//! `[a; b; c]` of expressions, and arithmetic with `+ - * / ^`, parentheses,
//! `pi`, `Inf`, `deg2rad`, `sqrt`, `abs`, and the variables and fields set on
//! earlier lines. Anything else (statements, matrices, calls to other
//! functions, struct fields two deep) is refused with the line and what
//! was found. `struct.field` lines become `field = value` under `[struct]`
//! in the order of first appearance (a field set twice keeps its last
//! value), with the line's comment; plain variables only serve later lines.

mod expression;

use expression::Expression;
use std::collections::HashMap;
use std::fmt::Write as _;
use thiserror::Error;

/// A script line that is not a plain assignment this reader knows.
#[derive(Debug, Clone, PartialEq, Error)]
#[error("{file}:{line}: {message}")]
pub struct MatlabError {
    /// The script's name, for messages.
    pub file: String,
    /// 1-based line number.
    pub line: usize,
    /// What is wrong, and what is allowed.
    pub message: String,
}

/// A value of an assignment.
#[derive(Debug, Clone, PartialEq)]
pub enum MatlabValue {
    /// A number (MATLAB's double).
    Number(f64),
    /// `true` or `false`.
    Bool(bool),
    /// A single-quoted string (or a cell of one).
    Text(String),
    /// A row or column vector of numbers.
    Vector(Vec<f64>),
}

/// One `struct.field = value` of a script.
#[derive(Debug, Clone, PartialEq)]
pub struct Field {
    /// The struct (`vehicle`), which becomes the TOML section.
    pub section: String,
    /// The field (`m`).
    pub key: String,
    /// Its value.
    pub value: MatlabValue,
    /// The line's `%` comment, if any (without the `%`).
    pub comment: Option<String>,
    /// 1-based line of its last assignment.
    pub line: usize,
}

/// The struct fields a script sets, in order of first appearance.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct MatlabParams {
    /// The fields.
    pub fields: Vec<Field>,
}

/// Lines longer than this are refused (no parameter line is so long).
const MAX_LINE: usize = 100_000;
/// Nesting of parentheses and vectors an expression may have.
const MAX_DEPTH: usize = 64;

impl MatlabParams {
    /// Reads the script `text`; `file` names it in messages.
    pub fn parse(text: &str, file: &str) -> Result<MatlabParams, MatlabError> {
        let mut params = MatlabParams::default();
        let mut variables: HashMap<String, MatlabValue> = HashMap::new();
        for (i, raw) in text.lines().enumerate() {
            let line = i + 1;
            let fail = |message: String| MatlabError { file: file.to_string(), line, message };
            if raw.len() > MAX_LINE {
                return Err(fail(format!("the line is {} characters long, more than {MAX_LINE}", raw.len())));
            }
            let (code, comment) = split_comment(raw).map_err(fail)?;
            let code = code.trim();
            if code.is_empty() {
                continue;
            }
            let code = code.strip_suffix(';').unwrap_or(code).trim_end();
            let Some((target, expression)) = split_assignment(code) else {
                return Err(fail(format!(
                    "`{}` is no assignment: a parameter script has lines `struct.field = value;` \
                     (and plain `name = value;` for later lines), comments and blank lines only",
                    clip(code)
                )));
            };
            let target = target.trim();
            let parts = target_parts(target).map_err(fail)?;
            let value = Expression { text: expression.trim().as_bytes(), at: 0, variables: &variables, depth: 0 }
                .value()
                .map_err(fail)?;
            variables.insert(target.to_string(), value.clone());
            if let [section, key] = parts[..] {
                params.set(section, key, value, comment, line);
            }
        }
        Ok(params)
    }

    /// Sets `section.key` to `value` from line `line` with its comment (a
    /// field set again keeps its place, and its comment if the new line has
    /// none).
    fn set(&mut self, section: &str, key: &str, value: MatlabValue, comment: Option<&str>, line: usize) {
        // A TOML comment holds no control characters but tabs.
        let comment = comment
            .map(|c| c.chars().map(|ch| if ch.is_control() && ch != '\t' { ' ' } else { ch }).collect::<String>())
            .map(|c| c.trim().to_string())
            .filter(|c| !c.is_empty());
        match self.fields.iter_mut().find(|f| f.section == section && f.key == key) {
            Some(f) => {
                f.value = value;
                f.comment = comment.or(f.comment.take());
                f.line = line;
            }
            None => {
                self.fields.push(Field { section: section.to_string(), key: key.to_string(), value, comment, line })
            }
        }
    }

    /// The fields as TOML: a `[section]` per struct in order of first
    /// appearance, `key = value  # comment` lines under it.
    pub fn to_toml(&self, source: &str) -> String {
        let mut out = format!("# Converted from {source} by vdsim convert.\n");
        let mut sections: Vec<&str> = Vec::new();
        for f in &self.fields {
            if !sections.contains(&f.section.as_str()) {
                sections.push(&f.section);
            }
        }
        for section in sections {
            let _ = writeln!(out, "\n[{section}]");
            for f in self.fields.iter().filter(|f| f.section == section) {
                let value = toml_value(&f.value);
                match &f.comment {
                    Some(c) => {
                        let _ = writeln!(out, "{} = {value}  # {c}", f.key);
                    }
                    None => {
                        let _ = writeln!(out, "{} = {value}", f.key);
                    }
                }
            }
        }
        out
    }
}

/// A number as TOML writes it: integral values below 2^53 without a
/// fraction, others to 15 significant digits (as MATLAB's `format long`
/// shows them: a + b = 2.709, not 2.7089999999999996) in their shortest
/// form; inf as `inf`.
fn toml_number(x: f64) -> String {
    if x.is_infinite() {
        return if x > 0.0 { "inf".into() } else { "-inf".into() };
    }
    if x.is_nan() {
        return "nan".into();
    }
    if x.fract() == 0.0 && x.abs() < 9.007_199_254_740_992e15 {
        format!("{}", x as i64)
    } else {
        let rounded: f64 = format!("{x:.14e}").parse().unwrap_or(x);
        format!("{rounded:?}")
    }
}

fn toml_value(v: &MatlabValue) -> String {
    match v {
        MatlabValue::Number(x) => toml_number(*x),
        MatlabValue::Bool(b) => b.to_string(),
        MatlabValue::Text(s) => toml::Value::String(s.clone()).to_string(),
        MatlabValue::Vector(xs) => format!("[{}]", xs.iter().map(|x| toml_number(*x)).collect::<Vec<_>>().join(", ")),
    }
}

/// The first 60 characters of `s`, for messages.
fn clip(s: &str) -> String {
    if s.chars().count() <= 60 { s.to_string() } else { format!("{}...", s.chars().take(60).collect::<String>()) }
}

/// The names of an assignment's `target` (`struct.field` or `name`), each
/// a name, at most two deep.
fn target_parts(target: &str) -> Result<Vec<&str>, String> {
    let parts: Vec<&str> = target.split('.').collect();
    if let Some(bad) = parts.iter().find(|p| !is_name(p)) {
        return Err(format!(
            "`{}` is no name to assign to (`{}`): a name is a letter followed by letters, digits or _",
            clip(target),
            clip(bad)
        ));
    }
    if parts.len() > 2 {
        return Err(format!(
            "`{target}` is a field two structs deep: vdsim's config has sections of plain keys (`{}.{} = ...`)",
            parts[0],
            parts[parts.len() - 1]
        ));
    }
    Ok(parts)
}

fn is_name(s: &str) -> bool {
    let mut chars = s.chars();
    matches!(chars.next(), Some(c) if c.is_ascii_alphabetic()) && chars.all(|c| c.is_ascii_alphanumeric() || c == '_')
}

/// The line's code and its `%` comment, outside single-quoted strings. A
/// quote after a name, digit, `)` or `]` is MATLAB's transpose: refused.
fn split_comment(line: &str) -> Result<(&str, Option<&str>), String> {
    let bytes = line.as_bytes();
    let mut in_string = false;
    let mut i = 0;
    while i < bytes.len() {
        match (bytes[i], in_string) {
            (b'\'', false) => {
                let before = line[..i].trim_end().bytes().last();
                if matches!(before, Some(c) if c.is_ascii_alphanumeric() || c == b')' || c == b']' || c == b'_' || c == b'.')
                {
                    return Err(
                        "a transpose (') is not a value a parameter script sets: write the vector as [a; b; c]".into(),
                    );
                }
                in_string = true;
            }
            (b'\'', true) => {
                if bytes.get(i + 1) == Some(&b'\'') {
                    i += 1; // '' is a quote inside the string
                } else {
                    in_string = false;
                }
            }
            (b'%', false) => return Ok((&line[..i], Some(&line[i + 1..]))),
            _ => {}
        }
        i += 1;
    }
    if in_string {
        return Err("a string is not closed: its closing ' is missing".into());
    }
    Ok((line, None))
}

/// `target = expression` at the first `=` that is not part of `==`, `<=`,
/// `>=` or `~=` (and outside strings).
fn split_assignment(code: &str) -> Option<(&str, &str)> {
    let bytes = code.as_bytes();
    let mut in_string = false;
    for (i, &b) in bytes.iter().enumerate() {
        match b {
            b'\'' => in_string = !in_string,
            b'=' if !in_string => {
                let prev = i.checked_sub(1).map(|j| bytes[j]);
                if matches!(prev, Some(b'=' | b'<' | b'>' | b'~')) || bytes.get(i + 1) == Some(&b'=') {
                    return None;
                }
                return Some((&code[..i], &code[i + 1..]));
            }
            _ => {}
        }
    }
    None
}

#[cfg(test)]
mod tests;
