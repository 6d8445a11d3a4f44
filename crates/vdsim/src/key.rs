//! [`Key`]: one configuration key's definition (its section, name, kind,
//! unit, default, allowed values, doc, and the mode it belongs to), in
//! ripgrep's manner of one definition per flag. Plain data below every part
//! that defines keys; the parts' tables are gathered in [`crate::catalogue`].

/// What a key's value is, as the config writes it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    /// A number in the key's unit.
    Number,
    /// An angle in rad (or rad/s); `NAME_deg` gives it in degrees.
    Angle,
    /// A number for every wheel, `[front, rear]` per axle, or
    /// `[lf, rf, lr, rr]`.
    PerWheel,
    /// `[front, rear]`.
    Pair,
    /// A whole number.
    Count,
    /// `true` or `false`.
    Flag,
    /// One of the names listed.
    Choice(&'static [&'static str]),
    /// Text (a column's name).
    Text,
    /// A file, relative to the config's folder.
    File,
    /// An array of numbers.
    Numbers,
    /// An array of angles in rad; `NAME_deg` gives them in degrees.
    Angles,
    /// Anything else; its doc says what.
    Other,
}

impl Kind {
    /// Whether a value of this kind is a number (or numbers) with a unit.
    pub fn is_numeric(self) -> bool {
        matches!(self, Kind::Number | Kind::Angle | Kind::PerWheel | Kind::Pair | Kind::Numbers | Kind::Angles)
    }

    /// What the kind is, in words.
    pub fn describe(self) -> String {
        match self {
            Kind::Number => "a number".into(),
            Kind::Angle => "an angle (rad; NAME_deg in degrees)".into(),
            Kind::PerWheel => "a number, [front, rear] or [lf, rf, lr, rr]".into(),
            Kind::Pair => "[front, rear]".into(),
            Kind::Count => "a whole number".into(),
            Kind::Flag => "true or false".into(),
            Kind::Choice(names) => {
                format!("one of {}", names.iter().map(|n| format!("\"{n}\"")).collect::<Vec<_>>().join(", "))
            }
            Kind::Text => "text".into(),
            Kind::File => "a file, relative to the config".into(),
            Kind::Numbers => "an array of numbers".into(),
            Kind::Angles => "an array of angles (rad; NAME_deg in degrees)".into(),
            Kind::Other => "see the doc".into(),
        }
    }
}

/// A key's value when the config does not give it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Fallback {
    /// The config must give it (where it applies).
    Required,
    /// Absent unless given; the doc says what its absence means.
    None,
    /// This value, as TOML writes it.
    Value(&'static str),
}

/// One configuration key.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Key {
    /// Its section (`vehicle`, `simulation`, `initial`, `driver`, `path`,
    /// `log`).
    pub section: &'static str,
    /// Its name in the section (`Ca`).
    pub name: &'static str,
    /// What its value is.
    pub kind: Kind,
    /// Its unit in SI and radians (`1` for a pure number, empty for no
    /// number).
    pub unit: &'static str,
    /// Its value when not given.
    pub default: Fallback,
    /// The values allowed, in words (empty: any of its kind).
    pub range: &'static str,
    /// What it is, one line.
    pub doc: &'static str,
    /// The selections it belongs to (`("steer_mode", "step")`): the key is
    /// known only with one of them; none: always.
    pub with: &'static [(&'static str, &'static str)],
}

impl Key {
    /// The dotted name, `vehicle.Ca`.
    pub fn dotted(&self) -> String {
        format!("{}.{}", self.section, self.name)
    }

    /// The names the config accepts for it: its own, and `NAME_deg` for an
    /// angle.
    pub fn spellings(&self) -> Vec<String> {
        let mut names = vec![self.name.to_string()];
        if matches!(self.kind, Kind::Angle | Kind::Angles) {
            names.push(format!("{}_deg", self.name));
        }
        names
    }

    /// Whether the key is known with the selection `selector = mode`
    /// (`steer_mode`, `step`), or always.
    pub fn applies_with(&self, selector: &str, mode: &str) -> bool {
        self.with.iter().any(|&(s, m)| s == selector && m == mode)
    }

    /// The key's entry for `vdsim explain`: its name, kind, unit, default,
    /// allowed values, the selections it belongs to, and its doc.
    pub fn explain(&self) -> String {
        let mut out = format!("{}: {}\n\n", self.dotted(), self.doc);
        out.push_str(&format!("  value:    {}\n", self.kind.describe()));
        if !self.unit.is_empty() {
            out.push_str(&format!("  unit:     {}\n", self.unit));
        }
        let default = match self.default {
            Fallback::Required => "none: required".to_string(),
            Fallback::None => "none (absent unless given)".to_string(),
            Fallback::Value(v) => v.to_string(),
        };
        out.push_str(&format!("  default:  {default}\n"));
        if !self.range.is_empty() {
            out.push_str(&format!("  allowed:  {}\n", self.range));
        }
        if !self.with.is_empty() {
            let with: Vec<String> = self.with.iter().map(|(s, m)| format!("{s} = \"{m}\"")).collect();
            out.push_str(&format!("  used by:  {}\n", with.join(", ")));
        }
        out
    }
}

impl Key {
    /// A key of `section` known always (no selection).
    pub const fn new(
        section: &'static str,
        name: &'static str,
        kind: Kind,
        unit: &'static str,
        default: Fallback,
        range: &'static str,
        doc: &'static str,
    ) -> Key {
        Key { section, name, kind, unit, default, range, doc, with: &[] }
    }

    /// The same key, known only with one of the selections `with`.
    pub const fn with(self, with: &'static [(&'static str, &'static str)]) -> Key {
        Key { with, ..self }
    }
}
