//! The arguments of `vdsim track` and `vdsim raceline`.

use super::{FigureArgs, PlotFormat, SetArgs};
use clap::ValueEnum;
use std::path::PathBuf;

/// `vdsim track`.
#[derive(Debug, Clone, clap::Args)]
pub struct TrackArgs {
    /// The track: a CSV of x_m, y_m, w_tr_right_m, w_tr_left_m (the
    /// race-track database's format).
    pub file: PathBuf,
    /// The track is not a closed circuit.
    #[arg(long)]
    pub open: bool,
    /// Output folder for the figure [default: vdsim-out/<file stem>-track].
    #[arg(long, short)]
    pub out: Option<PathBuf>,
    /// Figure format.
    #[arg(long, value_enum, default_value_t = PlotFormat::Png)]
    pub plot: PlotFormat,
    #[command(flatten)]
    pub figures: FigureArgs,
}

/// `--method`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum LineMethod {
    /// The shortest line inside the track.
    Shortest,
    /// The line of least integrated squared curvature (iterated QPs).
    MinCurvature,
    /// The line of the quickest lap for the config's car (sequential
    /// quadratic programs from the minimum-curvature line).
    MinTime,
}

/// `vdsim raceline`.
#[derive(Debug, Clone, clap::Args)]
pub struct RacelineArgs {
    /// Config file (TOML): the car (its mass, tires, drag and the lap's
    /// limits, simulation.mu_profile .. P_max); without it, the built-in
    /// default.
    pub config: Option<PathBuf>,
    /// The track [default: the config's [track]].
    #[arg(long)]
    pub track: Option<PathBuf>,
    /// How the line is chosen.
    #[arg(long, value_enum, default_value_t = LineMethod::MinCurvature)]
    pub method: LineMethod,
    /// Width the line keeps clear, m: half of it from each edge [default:
    /// vehicle.width + 1.4 m, as TUM's optimiser's 3.4 m for a 2 m car].
    #[arg(long, value_name = "M")]
    pub width_opt: Option<f64>,
    /// Spacing of the optimisation's stations along the centre line, m.
    #[arg(long, value_name = "M", default_value_t = 3.0)]
    pub spacing: f64,
    /// Then drive the line with the config's vehicle model and driver
    /// (lanekeeping; speed control with longitudinal = true) at the lap's
    /// speeds for one lap: <out>/drive/ holds the run, raceline.json its
    /// lap time and path error beside the line's estimate.
    #[arg(long)]
    pub drive: bool,
    /// Output folder [default: vdsim-out/<config stem>-raceline].
    #[arg(long, short)]
    pub out: Option<PathBuf>,
    /// Figures to write into <out>/plots.
    #[arg(long, value_enum, default_value_t = PlotFormat::Png)]
    pub plot: PlotFormat,
    #[command(flatten)]
    pub figures: FigureArgs,
    #[command(flatten)]
    pub set: SetArgs,
    #[command(flatten)]
    pub guard: super::GuardArgs,
}
