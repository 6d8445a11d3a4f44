//! The integration tests of `vdsim-cli`, a module per file: the `vdsim`
//! command as a user runs it (assert_cmd): runs, figures, formats, fits,
//! replays, reports, hostile input, signals, tires.
//!
//! One test binary, not one per file: each binary compiled and linked the
//! crate's generic code again. Building the three crates' integration tests
//! in the release profile took 125 s of CPU as 27 binaries and 33 s as three.

mod cli;
mod figures;
mod fit;
mod formats;
mod hostile;
mod path;
mod raceline;
mod replay;
mod report;
mod signals;
mod tire;
