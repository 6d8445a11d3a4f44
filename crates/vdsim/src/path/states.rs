//! [`PathStates`]: the path coordinates s, e, dpsi as states
//! (`simulation.path_states = true`), a part of the loop.
//!
//! Without them the `path` block projects the pose onto the path at every
//! evaluation; with them the integrator carries the coordinates along with
//! the body, by the curvilinear kinematics [`PathCoords::rates`]:
//! s' = (Ux cos dpsi - Uy sin dpsi) / (1 - K e), e' = Ux sin dpsi + Uy cos dpsi,
//! dpsi' = r - K s'.

use super::{Path, PathCoords};
use crate::part::Part;
use crate::quantity::Quantity;

/// s (m, unwrapped), e (m) and dpsi (rad) as states.
#[derive(Clone, Debug, PartialEq)]
pub struct PathStates {
    /// The coordinates at the start.
    x0: [f64; 3],
}

impl PathStates {
    /// The path states of a run on `path` starting at the pose `(east,
    /// north, psi)` (m, m, rad): the pose's coordinates, its projection
    /// searched over the whole path.
    pub fn new(path: &Path, (east, north, psi): (f64, f64, f64)) -> Self {
        let c = path.coordinates(east, north, psi, path.nearest_global(east, north));
        PathStates { x0: [c.s, c.e, c.dpsi] }
    }

    /// The coordinates the states `x` hold on `path`, with the curvature at s.
    #[inline(always)]
    pub fn coordinates(&self, path: &Path, x: &[f64]) -> PathCoords {
        let (s, e, dpsi) = (x[0], x[1], x[2]);
        PathCoords { s: path.wrap(s), e, dpsi, kappa: path.at(s).kappa }
    }

    /// Writes the rates (s', e', dpsi') into the states' slice of dx/dt.
    #[inline(always)]
    pub fn write_rates(&self, (ds, de, ddpsi): (f64, f64, f64), dxdt: &mut [f64]) {
        dxdt[0] = ds;
        dxdt[1] = de;
        dxdt[2] = ddpsi;
    }
}

impl Part for PathStates {
    fn name(&self) -> &str {
        "path_states"
    }

    fn states(&self) -> Vec<Quantity> {
        vec![
            Quantity::new("s", "m", "arc length along the path"),
            Quantity::new("e", "m", "lateral error from the path, positive left of it"),
            Quantity::new("dpsi", "rad", "heading error, psi - psi_path"),
        ]
    }

    fn initial_state(&self, x: &mut [f64]) {
        x.copy_from_slice(&self.x0);
    }
}
