//! The stations a line is optimised on: the track's centre line at a
//! uniform spacing, with its normals and the room for the line at each.

use super::RacelineError;
use vdsim::path::track::Track;

/// Stations at a uniform spacing along a closed track's centre line: the
/// centre points R_i, the left normals n_i and the offsets lo_i <= alpha_i
/// <= hi_i (m, positive left) that keep `width_opt` / 2 from each edge.
#[derive(Clone, Debug, PartialEq)]
pub struct Reference {
    /// The spacing along the centre line (the spline's parameter step), m.
    pub h: f64,
    /// Arc length of each station along the centre line, m.
    pub s: Vec<f64>,
    /// Centre points, m.
    pub x: Vec<f64>,
    /// Centre points, m.
    pub y: Vec<f64>,
    /// Left normals.
    pub nx: Vec<f64>,
    /// Left normals.
    pub ny: Vec<f64>,
    /// Least offset (to the right: negative), m.
    pub lo: Vec<f64>,
    /// Largest offset (to the left), m.
    pub hi: Vec<f64>,
    /// Halfway between each station and the next: the centre point, the
    /// left normal and the room (lo, hi), m.
    pub mid: Vec<Mid>,
}

/// The centre line halfway between two stations.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Mid {
    /// Centre point, m.
    pub x: f64,
    /// Centre point, m.
    pub y: f64,
    /// Left normal.
    pub nx: f64,
    /// Left normal.
    pub ny: f64,
    /// Least offset, m.
    pub lo: f64,
    /// Largest offset, m.
    pub hi: f64,
}

impl Reference {
    /// The stations of `track`, about `spacing` m apart, with room at
    /// `width_opt` / 2 from each edge. Refused: a track narrower than
    /// `width_opt` at a station.
    pub fn new(track: &Track, spacing: f64, width_opt: f64) -> Result<Reference, RacelineError> {
        let count = ((track.length() / spacing).round() as usize).max(8);
        let stations = track.stations(count);
        let h = track.length() / count as f64;
        let mut rf = Reference {
            h,
            s: vec![],
            x: vec![],
            y: vec![],
            nx: vec![],
            ny: vec![],
            lo: vec![],
            hi: vec![],
            mid: vec![],
        };
        for st in &stations {
            let (nx, ny) = st.normal();
            let (lo, hi) = (-(st.w_right - width_opt / 2.0), st.w_left - width_opt / 2.0);
            if lo > hi {
                return Err(RacelineError::Narrow { s: st.s, width: st.w_left + st.w_right, width_opt });
            }
            rf.s.push(st.s);
            rf.x.push(st.east);
            rf.y.push(st.north);
            rf.nx.push(nx);
            rf.ny.push(ny);
            rf.lo.push(lo);
            rf.hi.push(hi);
            let m = track.station(st.s + h / 2.0);
            let (nx, ny) = m.normal();
            let (lo, hi) = (-(m.w_right - width_opt / 2.0), m.w_left - width_opt / 2.0);
            if lo > hi {
                return Err(RacelineError::Narrow { s: m.s, width: m.w_left + m.w_right, width_opt });
            }
            rf.mid.push(Mid { x: m.east, y: m.north, nx, ny, lo, hi });
        }
        Ok(rf)
    }

    /// Stations.
    pub fn len(&self) -> usize {
        self.x.len()
    }

    /// Whether there are none (never, once built).
    pub fn is_empty(&self) -> bool {
        self.x.is_empty()
    }

    /// The line's x at offsets `alpha`: R_x + alpha n_x.
    pub fn xs(&self, alpha: &[f64]) -> Vec<f64> {
        self.x.iter().zip(&self.nx).zip(alpha).map(|((x, n), a)| x + a * n).collect()
    }

    /// The line's y at offsets `alpha`: R_y + alpha n_y.
    pub fn ys(&self, alpha: &[f64]) -> Vec<f64> {
        self.y.iter().zip(&self.ny).zip(alpha).map(|((y, n), a)| y + a * n).collect()
    }
}
