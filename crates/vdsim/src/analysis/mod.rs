//! Analyses built on the models: step-response metrics of a run, and the
//! linear bicycle's handling numbers.

pub mod equilibria;
pub mod handling;
pub mod key_figures;
pub mod lanekeeping;
pub mod linear;
pub mod path_tracking;
pub mod speed_profile;
pub mod step_response;
