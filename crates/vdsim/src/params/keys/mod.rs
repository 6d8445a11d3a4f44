//! The key definitions of the handout's structures and the config's other
//! sections ([`crate::catalogue`] gathers them with the tires' and the
//! laws'); the [`Key`] type is [`crate::key`]'s.

pub use crate::key::{Fallback, Key, Kind};

mod tables;
pub use tables::{DRIVER, INITIAL, LOG, PATH, SIMULATION, TRACK, VEHICLE};
