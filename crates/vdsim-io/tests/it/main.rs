//! The integration tests of `vdsim-io`, a module per file: the file formats:
//! configurations and their every bad input, the examples' regression
//! references, the help texts' examples, random configurations.
//!
//! One test binary, not one per file: each binary compiled and linked the
//! crate's generic code again. Building the three crates' integration tests
//! in the release profile took 125 s of CPU as 27 binaries and 33 s as three.

mod at_rest;
mod config;
mod examples_regression;
mod help_examples;
mod keys;
mod random_configs;
mod tire_fit;
