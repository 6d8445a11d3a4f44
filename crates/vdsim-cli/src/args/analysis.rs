//! The arguments of `vdsim analyze` and its analyses.

use super::{FigureArgs, PlotFormat, SetArgs};
use clap::Subcommand;
use std::path::PathBuf;

/// The analyses.
#[derive(Debug, Subcommand)]
pub enum Analysis {
    /// The linear bicycle's handling numbers: understeer gradient,
    /// characteristic or critical speed, steady-state gains, eigenvalues,
    /// natural frequency and damping; root locus, yaw-rate gain against speed
    /// and Bode figures.
    Linear {
        /// Config file (TOML); without it, the built-in default.
        config: Option<PathBuf>,
        /// Speed range of the root locus and the gain figure, m/s: `A:B`, or
        /// `A:STEP:B` (both ends included).
        #[arg(long, default_value = "1:40", value_parser = parse_speeds)]
        speeds: SpeedRange,
        /// Output folder [default: vdsim-out/<config stem>-linear].
        #[arg(long, short)]
        out: Option<PathBuf>,
        /// Figures to write into the output folder.
        #[arg(long, value_enum, default_value_t = PlotFormat::Png)]
        plot: PlotFormat,
        #[command(flatten)]
        figures: FigureArgs,
        #[command(flatten)]
        set: SetArgs,
    },
    /// The handling diagram from a slow steer ramp at constant speed (any tire
    /// model): steer angle against lateral acceleration beside the linear
    /// model's L/R + K ay/g, the understeer gradient fitted on the linear part
    /// and the peak lateral acceleration.
    Handling(HandlingArgs),
    /// Every equilibrium of the nonlinear [Uy, r] model for a fixed steer angle
    /// and speed (Newton from a grid of starting points), classified by its
    /// eigenvalues, and the phase portrait.
    Equilibria(EquilibriaArgs),
    /// The closed loop of the linear bicycle with path states and the
    /// lookahead lanekeeping controller on a straight path (the config's k_LK
    /// and x_LA, or the defaults): its eigenvalues, decay rate and damping
    /// against speed, its stability region, and the lookahead distance that
    /// gives a damping ratio of --damping.
    Lanekeeping(LanekeepingArgs),
}

/// The arguments of `analyze lanekeeping`.
#[derive(Debug, Clone, clap::Args)]
pub struct LanekeepingArgs {
    /// Config file (TOML); without it, the built-in default.
    pub config: Option<PathBuf>,
    /// Speeds, m/s: `A:B`, or `A:STEP:B` (both ends included).
    #[arg(long, default_value = "5:40", value_parser = parse_speeds)]
    pub speeds: SpeedRange,
    /// The damping ratio the lookahead distance is sized for.
    #[arg(long, default_value_t = 0.7)]
    pub damping: f64,
    /// Output folder [default: vdsim-out/<config stem>-lanekeeping].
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

/// The arguments of `analyze equilibria`.
#[derive(Debug, Clone, clap::Args)]
pub struct EquilibriaArgs {
    /// Config file (TOML); without it, the built-in default.
    pub config: Option<PathBuf>,
    /// The fixed front steer angle, deg.
    #[arg(long, allow_hyphen_values = true, default_value_t = 0.0)]
    pub delta_deg: f64,
    /// Output folder [default: vdsim-out/<config stem>-equilibria].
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

/// The arguments of `analyze handling`.
#[derive(Debug, Clone, clap::Args)]
pub struct HandlingArgs {
    /// Config file (TOML); without it, the built-in default.
    pub config: Option<PathBuf>,
    /// Steer rate of the ramp, deg/s (slow enough to be quasi-steady).
    #[arg(long, default_value_t = 1.0)]
    pub steer_rate_deg: f64,
    /// Output folder [default: vdsim-out/<config stem>-handling].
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

/// A range of speeds, m/s.
#[derive(Debug, Clone)]
pub struct SpeedRange(pub Vec<f64>);

/// The most speeds a `--speeds` range may give.
const MAX_SPEEDS: usize = 10_000;

/// Parses `A:B` (200 speeds from A to B) or `A:STEP:B` (MATLAB's order, both
/// ends included), speeds > 0.
pub(super) fn parse_speeds(text: &str) -> Result<SpeedRange, String> {
    let bad = || format!("`{text}` is not a speed range; use A:B or A:STEP:B in m/s, e.g. 1:40 or 5:5:40");
    let parts: Vec<f64> =
        text.split(':').map(|p| p.trim().parse::<f64>()).collect::<Result<_, _>>().map_err(|_| bad())?;
    let speeds: Vec<f64> = match parts[..] {
        [a, b] if a < b => (0..200).map(|i| a + (b - a) * i as f64 / 199.0).collect(),
        [a, step, b] if step > 0.0 && a <= b => {
            // Checked before anything is allocated: 1:1e-12:40 would be 4e13 speeds.
            let n = ((b - a) / step + 1e-9).floor();
            if n.is_nan() || n >= MAX_SPEEDS as f64 {
                return Err(format!(
                    "`{text}` gives {} speeds; at most {MAX_SPEEDS} (choose a larger STEP)",
                    vdsim::display::short(n + 1.0)
                ));
            }
            (0..=n as usize).map(|i| a + step * i as f64).collect()
        }
        _ => return Err(bad()),
    };
    if speeds.iter().any(|u| !(u.is_finite() && *u > 0.0)) {
        return Err(format!("`{text}`: speeds must be finite and > 0 m/s"));
    }
    Ok(SpeedRange(speeds))
}
