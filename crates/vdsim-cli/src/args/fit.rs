//! The arguments of `vdsim fit`.

use super::{FigureArgs, PlotFormat, SetArgs};
use std::path::PathBuf;

/// The arguments of `vdsim fit`.
#[derive(Debug, Clone, clap::Args)]
pub struct FitArgs {
    /// Config file (TOML) with a [log] section (file, columns, compare).
    pub config: PathBuf,
    /// A log to fit on (a CSV with the [log] section's columns); repeatable
    /// [default: the config's log.file].
    #[arg(long = "log", value_name = "FILE")]
    pub logs: Vec<PathBuf>,
    /// A parameter: any scalar config key (`vehicle.Izz`), or `KEY.front` /
    /// `KEY.rear` of a per-wheel key (`vehicle.Ca.front`); `KEY=LO:HI` bounds
    /// it. Repeatable.
    #[arg(long = "param", value_name = "KEY[=LO:HI]", required_unless_present = "steady")]
    pub params: Vec<String>,
    /// A target channel: a history column the [log] compares (`r`, `ay`).
    /// Repeatable.
    #[arg(long = "target", value_name = "COLUMN", required_unless_present = "steady")]
    pub targets: Vec<String>,
    /// Steady-state identification instead (ISO 4138's constant-radius
    /// method): the logs' steady segments (speed and yaw rate nearly
    /// constant) and, regressed on them, the understeer gradient (and with a
    /// measured sideslip, `compare.beta`, each axle's cornering stiffness),
    /// with 95% confidence intervals. Needs `compare.r` and `compare.ay`.
    #[arg(long, conflicts_with_all = ["params", "targets", "holdout"])]
    pub steady: bool,
    /// A log to report on but not fit on (over-fitting shows there). Repeatable.
    #[arg(long, value_name = "FILE")]
    pub holdout: Vec<PathBuf>,
    /// Output folder [default: vdsim-out/<config stem>-fit].
    #[arg(long, short)]
    pub out: Option<PathBuf>,
    /// Figures to write into the output folder.
    #[arg(long, value_enum, default_value_t = PlotFormat::Png)]
    pub plot: PlotFormat,
    #[command(flatten)]
    pub figures: FigureArgs,
    #[command(flatten)]
    pub set: SetArgs,
}
