//! The integration tests of `vdsim-analysis`, a module per file: the
//! analyses and the standard tests on the core's models, through their
//! public API. One test binary (see `vdsim`'s tests for why).

mod equilibria;
mod linear_bicycle;
mod path_following;
mod raceline;
mod rollover;
mod stability_guard;
mod standard;
