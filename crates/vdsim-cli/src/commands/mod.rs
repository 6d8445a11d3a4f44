//! One module per subcommand.

mod check;
mod explain;
mod run;

use crate::Failure;
use crate::args::Command;
use anyhow::Context;
use std::path::Path;
use vdsim_io::Config;

/// Runs `command`.
pub fn dispatch(command: Command) -> Result<(), Failure> {
    match command {
        Command::Run { config, out } => run::run(config.as_deref(), out.as_deref()),
        Command::Check { config } => check::check(config.as_deref()),
        Command::Explain { topic } => explain::explain(topic.as_deref()),
    }
}

/// The config at `path`, or the built-in one; errors are bad input.
pub fn load_config(path: Option<&Path>) -> Result<Config, Failure> {
    match path {
        Some(p) => Config::load(p).with_context(|| format!("{}", p.display())).map_err(Failure::input),
        None => Config::builtin().context("the built-in config").map_err(Failure::input),
    }
}
