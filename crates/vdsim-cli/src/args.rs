//! Command-line arguments (clap).

use clap::{Parser, Subcommand};
use std::path::PathBuf;

/// vdsim: a vehicle-dynamics simulator (bicycle model; linear and Fiala tires;
/// step, ramp, sine and tabulated steering; every signal of every step kept).
#[derive(Debug, Parser)]
#[command(
    name = "vdsim",
    version,
    about = "vdsim: a vehicle-dynamics simulator (the course handout's loop: steering, torques, slips, tireforces, derivs, integrate)",
    after_help = "Examples:\n  vdsim run                                  the built-in default (handout Simulation #1)\n  vdsim run examples/hw1-fiala.toml --out out/fiala\n  vdsim check my.toml\n  vdsim explain tireforces"
)]
pub struct Args {
    /// What to do.
    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Run a simulation: writes history.csv and summary.json, prints a summary.
    Run {
        /// Config file (TOML); without it, the built-in default (the handout's
        /// Simulation #1).
        config: Option<PathBuf>,
        /// Output folder [default: vdsim-out/<config file stem>, or
        /// vdsim-out/default for the built-in config].
        #[arg(long, short)]
        out: Option<PathBuf>,
    },
    /// Validate a config and print it resolved (defaults filled in, angles in
    /// rad); runs nothing.
    Check {
        /// Config file (TOML); without it, the built-in default.
        config: Option<PathBuf>,
    },
    /// Explain a block, model, tire model, steer mode or integrator: its call,
    /// equations, parameters and units. Without a name, list them all.
    Explain {
        /// e.g. tireforces, slips, bike, fiala, step.
        topic: Option<String>,
    },
}
