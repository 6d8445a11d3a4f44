//! Studies of the models, in a crate of their own above the core: the
//! analyses (step-response metrics of a run, the linear bicycle's handling
//! numbers, the handling ramp, equilibria, the lanekeeping closed loop, path
//! tracking, the speed profile, the tires' grip, how well a run replays a
//! measured drive) and the field's standard tests ([`standard`]). Each
//! returns plain data; the CLI and Python call the same functions, figures
//! are `vdsim-plot`'s and files `vdsim-io`'s.

#![warn(missing_docs)]

pub mod equilibria;
pub mod grip;
pub mod handling;
pub mod key_figures;
pub mod lanekeeping;
pub mod lap;
pub mod linear;
pub mod linear_roll;
pub mod path_tracking;
pub mod raceline;
pub mod replay;
pub mod speed_profile;
pub mod stability;
pub mod standard;
pub mod steady_state;
pub mod step_response;
