//! Command-line arguments (clap).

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

/// The standard tests.
#[derive(Debug, Subcommand)]
pub enum StandardTest {
    /// FMVSS 126 electronic-stability test: the slowly increasing steer finds
    /// A (handwheel angle at 0.3 g), then sine-with-dwell runs of 1.5 A, 2 A,
    /// ... up to 6.5 A or 270 deg (at most 300 deg), both directions, judged
    /// by the yaw-rate ratios 1.00 s and 1.75 s after completion of steer and
    /// the lateral displacement 1.07 s after its beginning. Needs
    /// `vehicle.steering_ratio`.
    SineDwell(SineDwellArgs),
    /// ISO 7401 step steer: at 80 km/h, the step that gives 4 m/s^2 of steady
    /// lateral acceleration (found by the test), steered in 0.15 s; response
    /// time, peak response time, overshoot and steady gains of yaw rate and
    /// lateral acceleration.
    StepSteer(StepSteerArgs),
    /// ISO 7401 frequency response: one swept-sine steer (0.05 to 4 Hz over
    /// 40 s, amplitude for 4 m/s^2 of steady lateral acceleration) at 80 km/h;
    /// gain and phase of r/delta and ay/delta from 0.1 to 3.5 Hz, the steady
    /// gains, the yaw-rate resonance and the phase lags at 1 Hz.
    FrequencyResponse(StepSteerArgs),
    /// ISO 4138 steady-state circular driving: the lanekeeping driver on a
    /// 100 m circle (--radius) while the speed rises slowly, both directions;
    /// the steer angle against lateral acceleration and the understeer
    /// gradient from it, beside `analyze handling`'s constant-speed result.
    ConstantRadius(ConstantRadiusArgs),
    /// ISO 3888 double lane change (-1 by default, --standard 3888-2): the
    /// lanekeeping driver through the cones at --speed-kph, pass if no cone
    /// is hit; then the fastest passing entry speed by bisection to 1 km/h.
    /// Needs `vehicle.width`.
    LaneChange(LaneChangeArgs),
    /// J-turn: 1000 deg/s of handwheel to 8 x the angle of 0.3 g, held, at
    /// --speed-kph with load transfer; the time and wheel of the first wheel
    /// lift, peak lateral acceleration and sideslip. Needs
    /// `vehicle.steering_ratio`, `h` and `d`.
    JTurn(SineDwellArgs),
}

/// The arguments of `test lane-change`.
#[derive(Debug, Clone, clap::Args)]
pub struct LaneChangeArgs {
    #[command(flatten)]
    pub test: TestArgs,
    /// Which course: `3888-1` (double lane change) or `3888-2` (obstacle avoidance).
    #[arg(long, default_value = "3888-1", value_parser = ["3888-1", "3888-2"])]
    pub standard: String,
}

/// The arguments of `test constant-radius`.
#[derive(Debug, Clone, clap::Args)]
pub struct ConstantRadiusArgs {
    #[command(flatten)]
    pub test: TestArgs,
    /// Circle radius, m.
    #[arg(long, default_value_t = 100.0)]
    pub radius: f64,
}

/// The arguments every standard test takes.
#[derive(Debug, Clone, clap::Args)]
pub struct TestArgs {
    /// Config file (TOML); without it, the built-in default.
    pub config: Option<PathBuf>,
    /// Test speed, km/h.
    #[arg(long, default_value_t = 80.0)]
    pub speed_kph: f64,
    /// Output folder [default: vdsim-out/<config stem>-<test>].
    #[arg(long, short)]
    pub out: Option<PathBuf>,
    /// Figure files to write beside report.html (the report always inlines SVG).
    #[arg(long, value_enum, default_value_t = PlotFormat::Png)]
    pub plot: PlotFormat,
    #[command(flatten)]
    pub figures: FigureArgs,
    #[command(flatten)]
    pub set: SetArgs,
}

/// The arguments of `test sine-dwell`.
#[derive(Debug, Clone, clap::Args)]
pub struct SineDwellArgs {
    #[command(flatten)]
    pub test: TestArgs,
}

/// The arguments of `test step-steer`.
#[derive(Debug, Clone, clap::Args)]
pub struct StepSteerArgs {
    #[command(flatten)]
    pub test: TestArgs,
    /// Steady lateral acceleration the steer amplitude is found (step steer)
    /// or sized (frequency response) for, m/s^2.
    #[arg(long, default_value_t = 4.0)]
    pub ay: f64,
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

/// Parses `A:B` (200 speeds from A to B) or `A:STEP:B` (MATLAB's order, both
/// ends included), speeds > 0.
/// The most speeds a `--speeds` range may give.
const MAX_SPEEDS: usize = 10_000;

fn parse_speeds(text: &str) -> Result<SpeedRange, String> {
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
