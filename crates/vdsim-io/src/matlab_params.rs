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
            let parts: Vec<&str> = target.split('.').collect();
            if let Some(bad) = parts.iter().find(|p| !is_name(p)) {
                return Err(fail(format!(
                    "`{}` is no name to assign to (`{}`): a name is a letter followed by letters, digits or _",
                    clip(target),
                    clip(bad)
                )));
            }
            if parts.len() > 2 {
                return Err(fail(format!(
                    "`{target}` is a field two structs deep: vdsim's config has sections of plain keys \
                     (`{}.{} = ...`)",
                    parts[0],
                    parts[parts.len() - 1]
                )));
            }
            let value = Expression { text: expression.trim().as_bytes(), at: 0, variables: &variables, depth: 0 }
                .value()
                .map_err(fail)?;
            variables.insert(target.to_string(), value.clone());
            if let [section, key] = parts[..] {
                // A TOML comment holds no control characters but tabs.
                let comment = comment
                    .map(|c| {
                        c.chars().map(|ch| if ch.is_control() && ch != '\t' { ' ' } else { ch }).collect::<String>()
                    })
                    .map(|c| c.trim().to_string())
                    .filter(|c| !c.is_empty());
                match params.fields.iter_mut().find(|f| f.section == section && f.key == key) {
                    Some(f) => {
                        f.value = value;
                        f.comment = comment.or(f.comment.take());
                        f.line = line;
                    }
                    None => params.fields.push(Field {
                        section: section.to_string(),
                        key: key.to_string(),
                        value,
                        comment,
                        line,
                    }),
                }
            }
        }
        Ok(params)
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

/// A recursive-descent reader of one right-hand side.
struct Expression<'a> {
    text: &'a [u8],
    at: usize,
    variables: &'a HashMap<String, MatlabValue>,
    depth: usize,
}

impl Expression<'_> {
    fn peek(&self) -> Option<u8> {
        self.text.get(self.at).copied()
    }

    fn skip_spaces(&mut self) {
        while matches!(self.peek(), Some(b' ' | b'\t')) {
            self.at += 1;
        }
    }

    fn rest(&self) -> String {
        clip(&String::from_utf8_lossy(&self.text[self.at.min(self.text.len())..]))
    }

    /// The whole right-hand side: a string, a cell of one string, a
    /// vector, or a number expression.
    fn value(mut self) -> Result<MatlabValue, String> {
        self.skip_spaces();
        let value = match self.peek() {
            Some(b'\'') => MatlabValue::Text(self.string()?),
            Some(b'{') => self.cell()?,
            None => return Err("nothing after `=`: give the value".into()),
            _ => {
                let start = self.at;
                if let Some(b) = self.boolean() {
                    b
                } else {
                    self.at = start;
                    match self.sum()? {
                        Operand::Number(x) => MatlabValue::Number(x),
                        Operand::Vector(v) => MatlabValue::Vector(v),
                    }
                }
            }
        };
        self.skip_spaces();
        if self.at < self.text.len() {
            return Err(format!(
                "`{}` after the value: one plain value a line (a number, 'text', [a b c] or arithmetic)",
                self.rest()
            ));
        }
        Ok(value)
    }

    fn boolean(&mut self) -> Option<MatlabValue> {
        let name = self.name()?;
        self.skip_spaces();
        if self.at < self.text.len() {
            return None;
        }
        match name.as_str() {
            "true" => Some(MatlabValue::Bool(true)),
            "false" => Some(MatlabValue::Bool(false)),
            _ => None,
        }
    }

    fn string(&mut self) -> Result<String, String> {
        self.at += 1; // the opening quote
        let mut out = Vec::new();
        loop {
            match self.peek() {
                None => return Err("a string is not closed: its closing ' is missing".into()),
                Some(b'\'') if self.text.get(self.at + 1) == Some(&b'\'') => {
                    out.push(b'\'');
                    self.at += 2;
                }
                Some(b'\'') => {
                    self.at += 1;
                    return Ok(String::from_utf8_lossy(&out).into_owned());
                }
                Some(c) => {
                    out.push(c);
                    self.at += 1;
                }
            }
        }
    }

    /// `{'name'}`: a cell of one string is that string (the course writes
    /// models so); a cell of several is a list of choices, refused.
    fn cell(&mut self) -> Result<MatlabValue, String> {
        self.at += 1;
        let mut names = Vec::new();
        loop {
            self.skip_spaces();
            match self.peek() {
                Some(b'\'') => names.push(self.string()?),
                Some(b'}') => {
                    self.at += 1;
                    break;
                }
                Some(b',' | b';') => self.at += 1,
                None => return Err("a cell `{...}` is not closed".into()),
                Some(_) => return Err(format!("`{}` in a cell: a cell here holds one quoted name", self.rest())),
            }
        }
        match names.len() {
            1 => Ok(MatlabValue::Text(names.remove(0))),
            0 => Err("an empty cell {}: give the name, as 'bike'".into()),
            n => Err(format!(
                "a cell of {n} names ({}): a vdsim config takes one; pick it, as '{}'",
                names.iter().map(|s| format!("'{s}'")).collect::<Vec<_>>().join(", "),
                names[0]
            )),
        }
    }

    /// `[a b c]`, `[a, b]`, `[a; b; c]`: a row or a column, not a matrix.
    fn bracket(&mut self) -> Result<Vec<f64>, String> {
        self.depth += 1;
        if self.depth > MAX_DEPTH {
            return Err(format!("more than {MAX_DEPTH} nested brackets"));
        }
        self.at += 1;
        let (mut values, mut rows, mut in_row) = (Vec::new(), 1usize, 0usize);
        let mut row_lengths = Vec::new();
        loop {
            self.skip_spaces();
            match self.peek() {
                Some(b']') => {
                    self.at += 1;
                    break;
                }
                Some(b',') => self.at += 1,
                Some(b';') => {
                    self.at += 1;
                    row_lengths.push(in_row);
                    in_row = 0;
                    rows += 1;
                }
                None => return Err("a vector [...] is not closed: its ] is missing".into()),
                Some(_) => {
                    // An element: a product with no spaces around its
                    // operators' sides decided as MATLAB does is beyond a
                    // parameter line; elements are unary expressions
                    // separated by spaces, commas or semicolons.
                    match self.sum_in_bracket()? {
                        Operand::Number(x) => values.push(x),
                        Operand::Vector(v) => values.extend(v),
                    }
                    in_row += 1;
                }
            }
        }
        row_lengths.push(in_row);
        let row_lengths: Vec<usize> = row_lengths.into_iter().filter(|&n| n > 0).collect();
        if rows > 1 && row_lengths.iter().any(|&n| n > 1) {
            return Err(format!(
                "a matrix ({} rows of {}): a parameter is a number or a vector, [a b c] or [a; b; c]",
                row_lengths.len(),
                row_lengths.iter().max().unwrap_or(&0)
            ));
        }
        self.depth -= 1;
        Ok(values)
    }

    fn sum(&mut self) -> Result<Operand, String> {
        self.sum_of(false)
    }

    /// An element of a vector: a sum whose `+` and `-` bind unless a space
    /// comes before them and none after (`[1 -2]` is two elements, `[1 - 2]`
    /// and `[1-2]` one), as MATLAB reads them.
    fn sum_in_bracket(&mut self) -> Result<Operand, String> {
        self.sum_of(true)
    }

    fn sum_of(&mut self, in_bracket: bool) -> Result<Operand, String> {
        let mut left = self.product()?;
        loop {
            let spaced = matches!(self.peek(), Some(b' ' | b'\t'));
            let save = self.at;
            self.skip_spaces();
            let Some(op @ (b'+' | b'-')) = self.peek() else {
                self.at = save;
                return Ok(left);
            };
            if in_bracket && spaced && !matches!(self.text.get(self.at + 1), Some(b' ' | b'\t')) {
                self.at = save; // the next element, with its sign
                return Ok(left);
            }
            self.at += 1;
            let right = self.product()?;
            left = combine(left, right, op)?;
        }
    }

    fn product(&mut self) -> Result<Operand, String> {
        let mut left = self.unary()?;
        loop {
            let save = self.at;
            self.skip_spaces();
            if self.peek() == Some(b'.') && matches!(self.text.get(self.at + 1), Some(b'*' | b'/')) {
                self.at += 1; // .* and ./ are * and / here
            }
            match self.peek() {
                Some(op @ (b'*' | b'/')) => {
                    self.at += 1;
                    let right = self.unary()?;
                    left = combine(left, right, op)?;
                }
                _ => {
                    self.at = save;
                    return Ok(left);
                }
            }
        }
    }

    /// A sign binds looser than `^`: -2^2 is -(2^2), as in MATLAB.
    fn unary(&mut self) -> Result<Operand, String> {
        self.signed(Self::power)
    }

    /// `a ^ b ^ c`, left to right (MATLAB: (a^b)^c); an exponent may carry
    /// signs (2^-1).
    fn power(&mut self) -> Result<Operand, String> {
        let mut base = self.atom()?;
        loop {
            let save = self.at;
            self.skip_spaces();
            if self.peek() == Some(b'.') && self.text.get(self.at + 1) == Some(&b'^') {
                self.at += 1;
            }
            if self.peek() != Some(b'^') {
                self.at = save;
                return Ok(base);
            }
            self.at += 1;
            let exponent = self.signed(Self::atom)?;
            base = combine(base, exponent, b'^')?;
        }
    }

    /// Signs, then `then`.
    fn signed(&mut self, then: fn(&mut Self) -> Result<Operand, String>) -> Result<Operand, String> {
        self.skip_spaces();
        match self.peek() {
            Some(sign @ (b'-' | b'+')) => {
                self.at += 1;
                self.depth_guard()?;
                let x = self.signed(then)?;
                self.depth -= 1;
                Ok(if sign == b'-' { x.map(|v| -v) } else { x })
            }
            _ => then(self),
        }
    }

    fn depth_guard(&mut self) -> Result<(), String> {
        self.depth += 1;
        if self.depth > MAX_DEPTH { Err(format!("more than {MAX_DEPTH} nested operators or brackets")) } else { Ok(()) }
    }

    fn atom(&mut self) -> Result<Operand, String> {
        self.skip_spaces();
        match self.peek() {
            Some(b'(') => self.parenthesized("the parenthesis"),
            Some(b'[') => Ok(Operand::Vector(self.bracket()?)),
            Some(c) if c.is_ascii_digit() || c == b'.' => self.number(),
            Some(c) if c.is_ascii_alphabetic() => {
                let name = self.dotted_name();
                self.skip_spaces();
                if self.peek() == Some(b'(') {
                    return self.call(&name);
                }
                match name.as_str() {
                    "pi" => Ok(Operand::Number(std::f64::consts::PI)),
                    "Inf" | "inf" => Ok(Operand::Number(f64::INFINITY)),
                    _ => match self.variables.get(&name) {
                        Some(MatlabValue::Number(x)) => Ok(Operand::Number(*x)),
                        Some(MatlabValue::Vector(v)) => Ok(Operand::Vector(v.clone())),
                        Some(_) => Err(format!("`{name}` is not a number and cannot be used in arithmetic")),
                        None => Err(format!(
                            "`{name}` is not set on an earlier line (a script may use pi, Inf, and the \
                             variables and fields it set before)"
                        )),
                    },
                }
            }
            Some(b'\'') => Err("a string in arithmetic: a string is a value of its own, as 'bike'".into()),
            None => Err("the expression ends where a value is needed".into()),
            Some(_) => {
                Err(format!("`{}` is not a value: numbers, pi, names set before, + - * / ^ and ( )", self.rest()))
            }
        }
    }

    fn name(&mut self) -> Option<String> {
        let start = self.at;
        while matches!(self.peek(), Some(c) if c.is_ascii_alphanumeric() || c == b'_') {
            self.at += 1;
        }
        (self.at > start).then(|| String::from_utf8_lossy(&self.text[start..self.at]).into_owned())
    }

    /// `name` or `struct.field` (a `.` followed by a letter).
    fn dotted_name(&mut self) -> String {
        let mut name = self.name().unwrap_or_default();
        while self.peek() == Some(b'.') && matches!(self.text.get(self.at + 1), Some(c) if c.is_ascii_alphabetic()) {
            self.at += 1;
            name.push('.');
            name.push_str(&self.name().unwrap_or_default());
        }
        name
    }

    fn call(&mut self, name: &str) -> Result<Operand, String> {
        let f: fn(f64) -> f64 = match name {
            "deg2rad" => f64::to_radians,
            "sqrt" => f64::sqrt,
            "abs" => f64::abs,
            _ => {
                return Err(format!(
                    "`{name}(...)` is a call this reader does not make: arithmetic may use deg2rad, sqrt and abs"
                ));
            }
        };
        Ok(self.parenthesized(&format!("{name}("))?.map(f))
    }

    /// `( sum )` from the `(` here; `what` names it in the message when the
    /// `)` is missing.
    fn parenthesized(&mut self, what: &str) -> Result<Operand, String> {
        self.at += 1;
        self.depth_guard()?;
        let x = self.sum()?;
        self.depth -= 1;
        self.skip_spaces();
        if self.peek() != Some(b')') {
            return Err(format!("`{}` where a `)` closes {what}", self.rest()));
        }
        self.at += 1;
        Ok(x)
    }

    fn number(&mut self) -> Result<Operand, String> {
        let start = self.at;
        while matches!(self.peek(), Some(c) if c.is_ascii_digit() || c == b'.') {
            self.at += 1;
        }
        if matches!(self.peek(), Some(b'e' | b'E')) {
            let save = self.at;
            self.at += 1;
            if matches!(self.peek(), Some(b'+' | b'-')) {
                self.at += 1;
            }
            if matches!(self.peek(), Some(c) if c.is_ascii_digit()) {
                while matches!(self.peek(), Some(c) if c.is_ascii_digit()) {
                    self.at += 1;
                }
            } else {
                self.at = save;
            }
        }
        let text = String::from_utf8_lossy(&self.text[start..self.at]).into_owned();
        text.parse::<f64>().map(Operand::Number).map_err(|_| format!("`{text}` is not a number"))
    }
}

/// A number or a vector in arithmetic.
#[derive(Debug, Clone, PartialEq)]
enum Operand {
    Number(f64),
    Vector(Vec<f64>),
}

impl Operand {
    fn map(self, f: impl Fn(f64) -> f64) -> Operand {
        match self {
            Operand::Number(x) => Operand::Number(f(x)),
            Operand::Vector(v) => Operand::Vector(v.into_iter().map(f).collect()),
        }
    }
}

/// `left op right`, element by element where one side is a vector (a
/// number with a vector, or two vectors of one length).
fn combine(left: Operand, right: Operand, op: u8) -> Result<Operand, String> {
    let f = |a: f64, b: f64| match op {
        b'+' => a + b,
        b'-' => a - b,
        b'*' => a * b,
        b'/' => a / b,
        _ => a.powf(b),
    };
    Ok(match (left, right) {
        (Operand::Number(a), Operand::Number(b)) => Operand::Number(f(a, b)),
        (Operand::Vector(v), Operand::Number(b)) => Operand::Vector(v.into_iter().map(|a| f(a, b)).collect()),
        (Operand::Number(a), Operand::Vector(v)) => Operand::Vector(v.into_iter().map(|b| f(a, b)).collect()),
        (Operand::Vector(a), Operand::Vector(b)) if a.len() == b.len() => {
            Operand::Vector(a.into_iter().zip(b).map(|(x, y)| f(x, y)).collect())
        }
        (Operand::Vector(a), Operand::Vector(b)) => {
            return Err(format!("vectors of {} and {} values in one operation", a.len(), b.len()));
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<MatlabParams, MatlabError> {
        MatlabParams::parse(text, "params.m")
    }

    fn value(text: &str) -> MatlabValue {
        parse(&format!("vehicle.x = {text};")).unwrap().fields.remove(0).value
    }

    #[test]
    fn the_handouts_lines_read_as_matlab_reads_them() {
        assert_eq!(value("1737"), MatlabValue::Number(1737.0));
        assert_eq!(value("2*pi/180"), MatlabValue::Number(2.0 * std::f64::consts::PI / 180.0));
        assert_eq!(value("[90000; 90000; 108000; 108000]"), MatlabValue::Vector(vec![9e4, 9e4, 1.08e5, 1.08e5]));
        assert_eq!(value("{'bike'}"), MatlabValue::Text("bike".into()));
        assert_eq!(value("'it''s'"), MatlabValue::Text("it's".into()));
        assert_eq!(value("-2^2"), MatlabValue::Number(-4.0)); // MATLAB: -(2^2)
        assert_eq!(value("2^-1"), MatlabValue::Number(0.5));
        assert_eq!(value("[1 -2]"), MatlabValue::Vector(vec![1.0, -2.0])); // two elements
        assert_eq!(value("[1 - 2]"), MatlabValue::Vector(vec![-1.0])); // one
        assert_eq!(value("[1-2, 3]"), MatlabValue::Vector(vec![-1.0, 3.0]));
        assert_eq!(value("[1 2 3]*2"), MatlabValue::Vector(vec![2.0, 4.0, 6.0]));
        assert_eq!(value("deg2rad(2)"), MatlabValue::Number(2f64.to_radians()));
        assert_eq!(value(".5e-1"), MatlabValue::Number(0.05));
        assert_eq!(value("true"), MatlabValue::Bool(true));
    }

    #[test]
    fn variables_and_earlier_fields_serve_later_lines() {
        let p = parse("deg = pi/180;\nvehicle.a = 1.168;\nvehicle.b = 1.541;\nvehicle.L = vehicle.a + vehicle.b;\ndriver.deltaf = 2*deg; % rad").unwrap();
        let names: Vec<String> = p.fields.iter().map(|f| format!("{}.{}", f.section, f.key)).collect();
        assert_eq!(names, ["vehicle.a", "vehicle.b", "vehicle.L", "driver.deltaf"]);
        assert_eq!(p.fields[2].value, MatlabValue::Number(1.168 + 1.541));
        assert_eq!(p.fields[3].comment.as_deref(), Some("rad"));
    }

    #[test]
    fn anything_else_is_refused_with_its_line() {
        for (text, line, says) in [
            ("vehicle.m = 1737;\nfor i = 1:3", 2, "`for i` is no name"),
            ("vehicle.m = 1737;\n\nplot(t, r)", 3, "is no assignment"),
            ("simulation.tmodel = {'linear', 'fiala_lat'}", 1, "a cell of 2 names ('linear', 'fiala_lat')"),
            ("vehicle.I = [1 2; 3 4]", 1, "a matrix (2 rows of 2)"),
            ("vehicle.tire.B = 10", 1, "two structs deep"),
            ("vehicle.m = mass", 1, "`mass` is not set on an earlier line"),
            ("vehicle.m = load('m.mat')", 1, "`load(...)` is a call"),
            ("vehicle.x = [1 2 3]'", 1, "a transpose"),
            ("vehicle.name = 'sedan", 1, "not closed"),
            ("vehicle.m = 1737 1800", 1, "`1800` after the value"),
            ("vehicle.m = ", 1, "nothing after `=`"),
            ("if vehicle.m == 3", 1, "is no assignment"),
        ] {
            let e = parse(text).unwrap_err();
            assert_eq!(e.line, line, "{text}: {e}");
            assert!(e.to_string().contains(says), "{text}: {e}");
            assert!(e.to_string().starts_with(&format!("params.m:{line}: ")), "{e}");
        }
    }

    #[test]
    fn the_toml_holds_the_values_as_written() {
        let p = parse(
            "vehicle.m = 1737; % kg\nsimulation.vmodel = {'bike'};\nvehicle.Ca = [1.5e5 2e5];\nvehicle.m = 1800;",
        )
        .unwrap();
        let text = p.to_toml("params.m");
        let table: toml::Table = text.parse().unwrap();
        assert_eq!(table["vehicle"]["m"].as_integer(), Some(1800));
        assert_eq!(table["simulation"]["vmodel"].as_str(), Some("bike"));
        assert_eq!(table["vehicle"]["Ca"].as_array().unwrap().len(), 2);
        assert!(text.contains("m = 1800  # kg"), "{text}");
        assert!(text.find("[vehicle]").unwrap() < text.find("[simulation]").unwrap());
    }

    use proptest::prelude::Strategy as _;

    proptest::proptest! {
        #[test]
        fn any_text_gives_fields_or_an_error_and_the_toml_parses(
            text in proptest::prop_oneof![
                "(?s).{0,200}",
                proptest::collection::vec("[a-z]{1,3}\\.[a-zA-Z_]{1,3} = [-+*/^()\\[\\];,{}' 0-9.a-z%\r\x01\t]{0,30}", 0..8)
                    .prop_map(|lines| lines.join("\n")),
                // Plain values with any comment (a control character in a
                // comment once made TOML no parser reads).
                proptest::collection::vec("[a-z]{1,3}\\.[a-z]{1,3} = [0-9]{1,3}; ?%(?s).{0,10}", 0..6)
                    .prop_map(|lines| lines.join("\n")),
            ]
        ) {
            if let Ok(p) = MatlabParams::parse(&text, "p.m") {
                let toml = p.to_toml("p.m");
                proptest::prop_assert!(toml.parse::<toml::Table>().is_ok(), "{}", toml);
            }
        }

        #[test]
        fn numbers_come_back_from_the_toml_to_15_digits(x in proptest::num::f64::NORMAL) {
            let p = MatlabParams::parse(&format!("vehicle.x = {x:e};"), "p.m").unwrap();
            let t: toml::Table = p.to_toml("p.m").parse().unwrap();
            let back = t["vehicle"]["x"].as_float().or(t["vehicle"]["x"].as_integer().map(|i| i as f64)).unwrap();
            // To the 15 significant digits the TOML keeps.
            proptest::prop_assert!((back - x).abs() <= 5e-15 * x.abs(), "{} for {}", back, x);
        }
    }
}
