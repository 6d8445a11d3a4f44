//! The `vdsim` binary: parse arguments, run one command, print errors with
//! their causes, return an exit code (0 ok, 1 the run failed, 2 bad input, 3 a standard
//! test's criteria not met).

mod args;
mod commands;
mod interrupt;

use clap::Parser;
use std::process::ExitCode;

/// An error and the exit code it deserves.
pub struct Failure {
    /// The error, with its context chain.
    pub error: anyhow::Error,
    /// 1: the simulation or the output failed; 2: bad input; 3: a standard
    /// test ran and its criteria were not met.
    pub code: u8,
}

impl Failure {
    /// Bad input (config, names, files): exit code 2.
    pub fn input(error: impl Into<anyhow::Error>) -> Self {
        Failure { error: error.into(), code: 2 }
    }

    /// A run or output failure: exit code 1.
    pub fn run(error: impl Into<anyhow::Error>) -> Self {
        Failure { error: error.into(), code: 1 }
    }

    /// A standard test that ran and did not meet its criteria: exit code 3.
    pub fn criteria(error: impl Into<anyhow::Error>) -> Self {
        Failure { error: error.into(), code: 3 }
    }
}

/// The error and its causes on one line, skipping causes already quoted by
/// the message before them (and context that a cause repeats).
fn chain(error: &anyhow::Error) -> String {
    let mut out = String::new();
    for cause in error.chain() {
        let text = cause.to_string();
        if out.contains(&text) {
            continue;
        }
        if !out.is_empty() && text.contains(&out) {
            out = text;
            continue;
        }
        if !out.is_empty() {
            out.push_str(": ");
        }
        out.push_str(&text);
    }
    out
}

/// Restores the default SIGPIPE action, so `vdsim ... | head` ends quietly
/// when the reader goes away instead of failing on the next print.
fn reset_sigpipe() {
    #[cfg(unix)]
    // SAFETY: setting a signal's disposition to SIG_DFL at start-up, before any
    // other thread exists, has no memory-safety preconditions.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
}

fn main() -> ExitCode {
    reset_sigpipe();
    interrupt::install();
    let args = args::Args::parse();
    match commands::dispatch(args.command) {
        Ok(()) => ExitCode::SUCCESS,
        Err(failure) => {
            while interrupt::signalled() {
                std::thread::park(); // the signal thread exits with 128 + the signal
            }
            eprintln!("error: {}", chain(&failure.error));
            ExitCode::from(failure.code)
        }
    }
}
