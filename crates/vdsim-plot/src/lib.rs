//! vdsim's figures: the standard figures of a run, overlays of several runs,
//! tire curves, the analyses' figures, and plots of chosen history columns. PNG or SVG, rendered with
//! plotters and an embedded font.

#![warn(missing_docs)]

pub mod analysis_figures;
pub mod columns;
pub mod figure;
pub mod figure_set;
pub mod fit_figures;
pub mod font;
pub mod path_figures;
pub mod run_figures;
pub mod standard_figures;
pub mod style;
pub mod sweep_figures;
pub mod tire_curves;
pub mod track_figures;

pub use columns::columns_figure;
pub use figure::{Figure, Note, Panel, Series, Stroke};
pub use run_figures::{FigureOptions, NamedFigure, Run, overlay_figures, run_figures};

use thiserror::Error;

/// A figure that could not be made.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum PlotError {
    /// Drawing failed.
    #[error("cannot draw the figure: {0}")]
    Draw(String),
    /// PNG encoding failed.
    #[error("cannot encode the PNG: {0}")]
    Encode(String),
    /// The embedded font did not load.
    #[error("the embedded font could not be loaded")]
    Font,
}

/// Output format of a figure.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// Portable Network Graphics (bitmap).
    Png,
    /// Scalable Vector Graphics (text stays text).
    Svg,
}

impl Format {
    /// The file extension, without the dot.
    pub fn extension(self) -> &'static str {
        match self {
            Format::Png => "png",
            Format::Svg => "svg",
        }
    }
}

/// Figure size in pixels. Default 1200 x 800.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Size {
    /// Width, px.
    pub width: u32,
    /// Height, px.
    pub height: u32,
}

impl Default for Size {
    fn default() -> Self {
        Size { width: 1200, height: 800 }
    }
}
