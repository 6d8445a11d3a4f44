//! What a set of figures is drawn from and saved as: the options, a run
//! (history, simulator, label) and a named figure. Below every module that
//! draws a set (a run's, the tire curves, the path's).

use crate::figure::Figure;
use vdsim::{History, Simulator};

/// Figure options. Default: angles in radians.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct FigureOptions {
    /// Show angles (and angular rates) in degrees.
    pub degrees: bool,
}

/// A figure and the file stem it is saved under (`states` -> `states.png`).
#[derive(Clone, Debug)]
pub struct NamedFigure {
    /// File stem.
    pub name: String,
    /// The figure.
    pub figure: Figure,
}

/// One run as the figures see it: its history, its simulator (for the tire
/// curves) and its legend label.
#[derive(Clone, Copy, Debug)]
pub struct Run<'a> {
    /// Legend label (`tmodel=fiala`, a file name).
    pub label: &'a str,
    /// The recorded history.
    pub history: &'a History,
    /// The simulator that produced it.
    pub simulator: &'a Simulator,
}
