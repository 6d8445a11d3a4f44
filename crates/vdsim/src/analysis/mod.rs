//! Analyses built on the models' runs: step-response metrics.

pub mod step_response;
