//! Command-line arguments (clap).

mod analysis;
mod fit;
mod raceline;
mod standard_test;
mod tire;

pub use analysis::*;
pub use fit::*;
pub use raceline::*;
pub use standard_test::*;
pub use tire::*;

use clap::{Parser, Subcommand, ValueEnum};
use std::path::PathBuf;
use vdsim_plot::Size;

/// The command line.
#[derive(Debug, Parser)]
#[command(
    name = "vdsim",
    version,
    about = "vdsim: a vehicle-dynamics simulator (the course handout's loop: steering, torques, slips, tireforces, derivs, integrate)",
    after_help = "Examples:\n  vdsim run                                  the built-in default (handout Simulation #1)\n  vdsim run examples/hw1-fiala.toml --out out/fiala\n  vdsim run examples/hw1-linear.toml --set simulation.tmodel=fiala --set driver.deltaf_deg=4\n  vdsim compare examples/hw1-linear.toml examples/hw1-fiala.toml --out out/cmp\n  vdsim compare examples/hw1-linear.toml --vary simulation.tmodel=linear,fiala\n  vdsim plot vdsim-out/default/history.csv --y r,ay --out r_ay.png\n  vdsim sweep examples/hw1-fiala.toml --vary simulation.speed=10:5:40 --vary driver.deltaf_deg=1,2,4\n  vdsim analyze linear examples/hw1-linear.toml --speeds 1:40\n  vdsim analyze handling examples/hw1-fiala.toml\n  vdsim analyze equilibria examples/hw1-fiala.toml --delta-deg -10\n  vdsim check examples/hw1-fiala.toml\n  vdsim convert examples/hw1-params.m\n  vdsim explain tireforces"
)]
pub struct Args {
    /// What to do.
    #[command(subcommand)]
    pub command: Command,
}

/// Figure format of `run` and `compare`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum PlotFormat {
    /// PNG bitmaps.
    Png,
    /// SVG vector files.
    Svg,
    /// No figures.
    None,
}

/// How figures look.
#[derive(Debug, Clone, clap::Args)]
pub struct FigureArgs {
    /// Figure size in pixels, WIDTHxHEIGHT.
    #[arg(long, value_parser = parse_size, default_value = "1200x800")]
    pub size: Size,
    /// Show angles (and angular rates) in degrees; the axes say so [default
    /// for `analyze` figures].
    #[arg(long, conflicts_with = "rad")]
    pub deg: bool,
    /// Show angles (and angular rates) in radians [default for run figures].
    #[arg(long)]
    pub rad: bool,
}

impl FigureArgs {
    /// Whether figures show degrees: `--deg`, `--rad`, or else `default`.
    pub fn degrees(&self, default: bool) -> bool {
        if self.deg {
            true
        } else if self.rad {
            false
        } else {
            default
        }
    }
}

/// `--set` overrides.
#[derive(Debug, Clone, clap::Args)]
pub struct SetArgs {
    /// Override a config key, e.g. `--set simulation.tmodel=fiala` or
    /// `--set driver.deltaf_deg=4` (TOML value syntax; bare words are strings).
    /// Repeatable.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
}

/// The history's file format.
#[derive(Debug, Clone, clap::Args)]
pub struct OutputArgs {
    /// The history's file format: history.csv, history.parquet (float64
    /// columns with units in their metadata) or both [default: the config's
    /// simulation.output_format, else csv]. Same as
    /// `--set simulation.output_format=FORMAT`.
    #[arg(long, value_enum)]
    pub format: Option<HistoryFormat>,
}

/// `--format`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum HistoryFormat {
    /// history.csv
    Csv,
    /// history.parquet
    Parquet,
    /// both
    Both,
}

impl OutputArgs {
    /// The `--set` overrides with `--format` as the override it stands for.
    pub fn overrides(&self, set: &[String]) -> Vec<String> {
        let mut all = set.to_vec();
        if let Some(f) = self.format {
            let name = match f {
                HistoryFormat::Csv => "csv",
                HistoryFormat::Parquet => "parquet",
                HistoryFormat::Both => "both",
            };
            all.push(format!("simulation.output_format={name}"));
        }
        all
    }
}

/// The stability guard of runs.
#[derive(Debug, Clone, clap::Args)]
pub struct GuardArgs {
    /// Run even where simulation.dt lies outside the fixed-step method's
    /// stability region (at the initial state or at a later check point):
    /// a warning instead of exit 1. What such a run computes is no solution
    /// of the model.
    #[arg(long)]
    pub allow_unstable: bool,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Run a simulation: writes history.csv, summary.json and plots/, prints a summary.
    Run {
        /// Config file (TOML); without it, the built-in default (the handout's
        /// Simulation #1).
        config: Option<PathBuf>,
        /// Output folder [default: vdsim-out/<config file stem>, or
        /// vdsim-out/default for the built-in config].
        #[arg(long, short)]
        out: Option<PathBuf>,
        /// Figures to write into <out>/plots.
        #[arg(long, value_enum, default_value_t = PlotFormat::Png)]
        plot: PlotFormat,
        /// Print every block's inputs and outputs, in the loop's order, for each
        /// recorded point with T0 <= t <= T1 (s).
        #[arg(long, value_name = "T0:T1", value_parser = parse_window)]
        trace: Option<(f64, f64)>,
        /// With --plot none: write the rows to the history file(s) in blocks
        /// as the run goes, keeping one block in memory (automatic when the
        /// whole history would take more than 256 MB).
        #[arg(long)]
        stream: bool,
        #[command(flatten)]
        figures: FigureArgs,
        #[command(flatten)]
        output: OutputArgs,
        #[command(flatten)]
        set: SetArgs,
        #[command(flatten)]
        guard: GuardArgs,
    },
    /// Run several configs (or one config with --vary) and overlay their figures.
    Compare {
        /// Config files (TOML); none means the built-in default.
        configs: Vec<PathBuf>,
        /// Run each config once per value: `--vary simulation.tmodel=linear,fiala`.
        /// Several --vary give every combination.
        #[arg(long, value_name = "KEY=V1,V2,...")]
        vary: Vec<String>,
        /// Output folder [default: vdsim-out/compare].
        #[arg(long, short)]
        out: Option<PathBuf>,
        /// Figures to write into <out>/plots.
        #[arg(long, value_enum, default_value_t = PlotFormat::Png)]
        plot: PlotFormat,
        #[command(flatten)]
        figures: FigureArgs,
        #[command(flatten)]
        output: OutputArgs,
        #[command(flatten)]
        set: SetArgs,
        #[command(flatten)]
        guard: GuardArgs,
    },
    /// Run a config for every combination of the --vary values, in parallel;
    /// writes sweep.csv (one row per run: the values and the run's figures).
    Sweep {
        /// Config file (TOML); without it, the built-in default.
        config: Option<PathBuf>,
        /// A key and its values: `--vary simulation.speed=10:5:40` (START:STEP:STOP,
        /// both ends included) or `--vary driver.deltaf_deg=1,2,4`. Repeatable:
        /// every combination runs.
        #[arg(long, value_name = "KEY=VALUES", required = true)]
        vary: Vec<String>,
        /// Output folder [default: vdsim-out/<config stem>-sweep].
        #[arg(long, short)]
        out: Option<PathBuf>,
        /// Also write each run's history.csv, in runs/<number>/.
        #[arg(long)]
        keep_histories: bool,
        /// Worker threads [default: all cores].
        #[arg(long)]
        threads: Option<usize>,
        /// Figures (each key figure against each varied key, plots/sweep_<metric>).
        #[arg(long, value_enum, default_value_t = PlotFormat::Png)]
        plot: PlotFormat,
        #[command(flatten)]
        figures: FigureArgs,
        #[command(flatten)]
        set: SetArgs,
        #[command(flatten)]
        guard: GuardArgs,
    },
    /// Plot chosen columns of one or more history.csv files (several overlay).
    Plot {
        /// History or log files: CSV, history.parquet, or a MATLAB .mat log (by the extension).
        #[arg(required = true)]
        files: Vec<PathBuf>,
        /// Columns to plot, comma separated (columns with the same unit share a panel).
        #[arg(long, required = true, value_delimiter = ',')]
        y: Vec<String>,
        /// Column for the x axis.
        #[arg(long, default_value = "t")]
        x: String,
        /// Output file; .png or .svg chooses the format.
        #[arg(long, short, required = true)]
        out: PathBuf,
        #[command(flatten)]
        figures: FigureArgs,
    },
    /// The standard tests of the field, each one command: the whole procedure,
    /// the standard's metrics and criteria, `test.json`, figures and a
    /// self-contained `report.html`.
    #[command(after_help = "Exit codes: 0 the test ran and met its criteria (or, for a test without pass limits, was \
                      measured); 1 a run failed or the test cannot be done (a target the vehicle cannot reach); \
                      2 bad input; 3 the test ran and its criteria were not met.")]
    Test {
        /// Which test.
        #[command(subcommand)]
        test: StandardTest,
    },
    /// A race track (CSV x_m, y_m, w_tr_right_m, w_tr_left_m): its length,
    /// widths and curvature range, and a figure of it.
    Track(TrackArgs),
    /// A racing line on a closed track (shortest, minimum curvature or
    /// minimum time, by quadratic programs) and the lap the config's car
    /// drives on it:
    /// raceline.csv (s, x, y, psi, kappa, v, ax, ay, t), raceline.json and
    /// figures.
    Raceline(RacelineArgs),
    /// Analyses of a config's vehicle.
    Analyze {
        /// Which analysis.
        #[command(subcommand)]
        analysis: Analysis,
    },
    /// Validate a config and print it resolved (defaults filled in, angles in
    /// rad); runs nothing.
    Check {
        /// Config file (TOML); without it, the built-in default.
        config: Option<PathBuf>,
        #[command(flatten)]
        set: SetArgs,
    },
    /// A tire property file (`.tir`, Magic Formula 5.2): its curves Fy(alpha)
    /// and Fx(kappa) at chosen loads with figures and curves.csv, or its
    /// forces at given points.
    #[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
    Tire {
        /// `vdsim tire fit DATA --out FITTED.tir`: Magic Formula
        /// coefficients fitted to tyre test data.
        #[command(subcommand)]
        action: Option<TireAction>,
        /// The `.tir` file.
        #[arg(required = true)]
        file: Option<PathBuf>,
        /// Normal loads of the curves, N, comma separated [default: 0.5, 1
        /// and 1.5 times the file's FNOMIN].
        #[arg(long, value_delimiter = ',')]
        fz: Vec<f64>,
        /// Evaluate at the rows of this CSV (columns alpha in rad, kappa, Fz in N)
        /// instead; `--out` is then the CSV written, with Fx and Fy (N) added.
        #[arg(long)]
        points: Option<PathBuf>,
        /// Fit the Fiala tire (Ca, mu_peak, mu_slide) to the file's pure-slip
        /// Fy(alpha) at each load, alpha from -0.5 to 0.5 rad: prints the
        /// table, writes fiala_fit.csv and the figure fiala_fit (both curves).
        #[arg(long, conflicts_with = "points")]
        fit_fiala: bool,
        /// Output folder (curves) or file (points) [default: vdsim-out/<file stem>-tire].
        #[arg(long, short)]
        out: Option<PathBuf>,
        /// Figures to write into the output folder.
        #[arg(long, value_enum, default_value_t = PlotFormat::Png)]
        plot: PlotFormat,
        #[command(flatten)]
        figures: FigureArgs,
    },
    /// Fit config parameters to measured drives: Levenberg-Marquardt on the
    /// weighted errors of the target channels (the config's [log] maps the
    /// log's columns), the Jacobian's runs in parallel; fit.json with the
    /// values, standard errors, correlations and the RMS errors before and
    /// after, and figures.
    Fit(FitArgs),
    /// Convert the course's MATLAB parameter script (plain struct assignments,
    /// `vehicle.m = 1737;`, numbers, 'strings', vectors [a b c] and arithmetic
    /// such as 2*pi/180) into a config, printed: `vdsim convert params.m >
    /// cfg.toml`. Any other line is refused with its number.
    Convert {
        /// The .m script.
        script: PathBuf,
    },
    /// Print a shell completion script, from the same definitions as the
    /// parsing and --help: `vdsim completions bash > ~/.local/share/bash-completion/completions/vdsim`.
    Completions {
        /// The shell.
        shell: clap_complete::Shell,
    },
    /// Print the man page (roff), from the same definitions as --help:
    /// `vdsim man > vdsim.1 && man ./vdsim.1`.
    Man,
    /// Explain a block, model, tire model, steer mode, integrator, analysis or
    /// standard test: its call, equations, parameters, units, an example and
    /// related topics. Without a name, list them all.
    Explain {
        /// e.g. tireforces, slips, bike, fiala, step, dopri5, handling,
        /// test-step-steer (other names such as ode45 or iso7401 work too).
        topic: Option<String>,
        /// Print the topic's Markdown source instead of text for a terminal.
        #[arg(long)]
        markdown: bool,
    },
}

/// Parses `T0:T1`, two times in s with T0 <= T1.
fn parse_window(text: &str) -> Result<(f64, f64), String> {
    let bad = || format!("`{text}` is not a time window; use T0:T1 in seconds, e.g. 0.09:0.12");
    let (a, b) = text.split_once(':').ok_or_else(bad)?;
    let (t0, t1): (f64, f64) = (a.trim().parse().map_err(|_| bad())?, b.trim().parse().map_err(|_| bad())?);
    if !(t0.is_finite() && t1.is_finite() && t0 <= t1) {
        return Err(format!("`{text}`: T0 and T1 must be finite with T0 <= T1"));
    }
    Ok((t0, t1))
}

/// Parses `WIDTHxHEIGHT`, each 100..=10000 pixels.
fn parse_size(text: &str) -> Result<Size, String> {
    let bad = || format!("`{text}` is not a size; use WIDTHxHEIGHT in pixels, e.g. 1200x800");
    let (w, h) = text.split_once(['x', 'X']).ok_or_else(bad)?;
    let (width, height): (u32, u32) = (w.trim().parse().map_err(|_| bad())?, h.trim().parse().map_err(|_| bad())?);
    if !(100..=10000).contains(&width) || !(100..=10000).contains(&height) {
        return Err(format!("`{text}`: width and height must be between 100 and 10000 pixels"));
    }
    Ok(Size { width, height })
}
