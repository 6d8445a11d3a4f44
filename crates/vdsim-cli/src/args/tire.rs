//! The arguments of `vdsim tire` other than the file: the fit and its data's columns, convention and angles.

use super::{FigureArgs, PlotFormat};
use clap::{Subcommand, ValueEnum};
use std::path::PathBuf;

/// What `vdsim tire` does other than draw a `.tir` file.
#[derive(Subcommand, Debug)]
pub enum TireAction {
    /// Fit Magic Formula 5.2 coefficients to tyre test data (rows of Fz,
    /// alpha, kappa, Fx and/or Fy from a CSV or `.mat` file; sweeps at 3
    /// loads at least): pure lateral, pure longitudinal and combined-slip
    /// stages by Levenberg-Marquardt with bounds, then all together; writes
    /// the `.tir` file, tire_fit.json (each coefficient, its standard
    /// error, the RMS error per load and sweep) and figures of data and fit
    /// beside it.
    Fit(TireFitArgs),
}

/// `vdsim tire fit`'s arguments.
#[derive(clap::Args, Debug)]
pub struct TireFitArgs {
    /// The test data: CSV (a header row) or MATLAB `.mat` (a vector per
    /// column).
    pub data: PathBuf,
    /// The `.tir` file to write; tire_fit.json and the figures go beside it.
    #[arg(long, short)]
    pub out: PathBuf,
    /// The formula fitted.
    #[arg(long, value_enum, default_value_t = TireFitModel::Mf52)]
    pub model: TireFitModel,
    /// A property file to start from (its FNOMIN, scaling factors and the
    /// coefficients the data cannot fit are kept) [default: a start read off
    /// the data].
    #[arg(long)]
    pub start: Option<PathBuf>,
    /// The data's column of each quantity, ROLE=COLUMN comma separated
    /// (roles Fz, alpha, kappa, Fx, Fy) [default: the roles' own names;
    /// kappa absent reads as 0, Fx or Fy absent is not fitted].
    #[arg(long, value_delimiter = ',')]
    pub columns: Vec<String>,
    /// The data's sign convention: iso (the .tir's ISO-W: Fz > 0, Fy = Ky
    /// alpha with Ky < 0) or sae (SAE J670, z down, y right: alpha, Fy and
    /// Fz change sign; Fx and kappa keep theirs).
    #[arg(long, value_enum, default_value_t = TireConvention::Iso)]
    pub convention: TireConvention,
    /// The unit of the data's slip angles.
    #[arg(long, value_enum, default_value_t = AngleUnit::Rad)]
    pub angles: AngleUnit,
    /// The nominal load FNOMIN of the fitted file, N [default: the start
    /// file's, or the data's middle load].
    #[arg(long)]
    pub fnomin: Option<f64>,
    /// Figures to write beside the file.
    #[arg(long, value_enum, default_value_t = PlotFormat::Png)]
    pub plot: PlotFormat,
    #[command(flatten)]
    pub figures: FigureArgs,
}

/// The formulas `vdsim tire fit` fits.
#[derive(ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum TireFitModel {
    /// Magic Formula 5.2 (PAC2002, `FITTYP = 6`).
    Mf52,
}

/// The sign conventions of tyre test data.
#[derive(ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum TireConvention {
    /// ISO 8855 / TYDEX W, as `.tir` files.
    Iso,
    /// SAE J670.
    Sae,
}

/// The unit of angles in data.
#[derive(ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum AngleUnit {
    /// Radians.
    Rad,
    /// Degrees.
    Deg,
}
