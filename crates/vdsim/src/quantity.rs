//! Named quantities: a state or signal's column name, unit and meaning.
//!
//! Models publish their states and signals as lists of [`Quantity`], so output
//! columns (and `vdsim explain`) come from the model, never from hand-written
//! lists in a writer.

use crate::wheel::Wheel;

/// A named, unit-carrying quantity: one column of the history.
#[derive(Clone, Debug, PartialEq)]
pub struct Quantity {
    /// Column name, e.g. `Uy` or `alpha_lf`.
    pub name: String,
    /// SI unit, e.g. `m/s`, `rad`, `N`; `1` for dimensionless.
    pub unit: &'static str,
    /// What the quantity is, in a few words.
    pub description: String,
}

impl Quantity {
    /// A scalar quantity.
    pub fn new(name: &str, unit: &'static str, description: &str) -> Self {
        Quantity { name: name.to_string(), unit, description: description.to_string() }
    }

    /// The four per-wheel quantities `<base>_lf ... <base>_rr`, in wheel order.
    pub fn per_wheel(base: &str, unit: &'static str, description: &str) -> [Quantity; 4] {
        Wheel::ALL.map(|w| Quantity {
            name: format!("{base}_{}", w.name()),
            unit,
            description: format!("{description}, {} wheel", w.name()),
        })
    }
}

/// The value named `name` in `choices`, compared case-insensitively (the
/// handout lower-cases model names before its `switch`).
pub(crate) fn by_name<T: Copy>(choices: &[(&'static str, T)], name: &str) -> Option<T> {
    choices.iter().find(|(n, _)| n.eq_ignore_ascii_case(name)).map(|&(_, value)| value)
}
