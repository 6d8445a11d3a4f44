//! The right-hand side of one assignment: a recursive-descent reader of
//! numbers, strings, cells, vectors and arithmetic over the earlier lines'
//! values.

use super::{MAX_DEPTH, MatlabValue, clip};
use std::collections::HashMap;

/// A recursive-descent reader of one right-hand side.
pub(super) struct Expression<'a> {
    pub(super) text: &'a [u8],
    pub(super) at: usize,
    pub(super) variables: &'a HashMap<String, MatlabValue>,
    pub(super) depth: usize,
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
    pub(super) fn value(mut self) -> Result<MatlabValue, String> {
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
