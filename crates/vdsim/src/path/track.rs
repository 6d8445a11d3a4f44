//! [`Track`]: a race track as its centre line and the widths to each side,
//! the form of the public race-track database and of TUM's global
//! race-trajectory optimiser (rows `x_m, y_m, w_tr_right_m, w_tr_left_m`).
//!
//! The centre line is the cubic spline through the points
//! ([`super::spline::through_points`], periodic for a closed track); the
//! widths are given at the points and linear in arc length between them. The
//! track's edges are the centre line offset along its unit normal n = (-sin
//! psi, cos psi) (left) by w_left, and by -w_right. World frame: x is E, y
//! is N.

use super::{Path, PathError};
use crate::display::short;

/// A track: its centre line and the widths (m) from it to the right and to
/// the left edge, at each point.
#[derive(Clone, Debug, PartialEq)]
pub struct Track {
    centre: Path,
    /// Arc length of each given point along the centre line, m.
    s_points: Vec<f64>,
    w_right: Vec<f64>,
    w_left: Vec<f64>,
    points: (Vec<f64>, Vec<f64>),
}

/// A station of a track: the centre line's point, heading and curvature at
/// arc length `s`, and the widths there.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Station {
    /// Arc length along the centre line, m.
    pub s: f64,
    /// East (x), m.
    pub east: f64,
    /// North (y), m.
    pub north: f64,
    /// Heading of the centre line, rad, counter-clockwise from E.
    pub psi: f64,
    /// The centre line's curvature, 1/m (positive turning left).
    pub kappa: f64,
    /// Width from the centre line to the right edge, m.
    pub w_right: f64,
    /// Width from the centre line to the left edge, m.
    pub w_left: f64,
}

impl Station {
    /// The unit normal to the left of the centre line, (-sin psi, cos psi).
    pub fn normal(&self) -> (f64, f64) {
        let (sn, cs) = self.psi.sin_cos();
        (-sn, cs)
    }

    /// The point `offset` m to the left of the centre line (negative: to
    /// the right), (E, N) in m.
    pub fn offset(&self, offset: f64) -> (f64, f64) {
        let (nx, ny) = self.normal();
        (self.east + offset * nx, self.north + offset * ny)
    }
}

impl Track {
    /// The track through the points (`east`, `north`) (m) with the widths
    /// `w_right`, `w_left` (m, each > 0) at each; `closed` joins the last
    /// point to the first (give each point once). Refused: fewer than 3
    /// points, lengths that differ, values that are not finite, widths not
    /// above 0, and every shape [`super::spline::through_points`] refuses.
    pub fn new(east: &[f64], north: &[f64], w_right: &[f64], w_left: &[f64], closed: bool) -> Result<Track, PathError> {
        for (what, other) in [("w_right", w_right.len()), ("w_left", w_left.len()), ("y", north.len())] {
            if other != east.len() {
                return Err(PathError::Lengths { what, first: east.len(), second: other });
            }
        }
        for (what, widths) in [("w_right", w_right), ("w_left", w_left)] {
            if let Some((index, &w)) = widths.iter().enumerate().find(|(_, w)| !(w.is_finite() && **w > 0.0)) {
                return Err(PathError::Width { index, what, value: w });
            }
        }
        let centre = super::spline::through_points(east, north, closed)?;
        // Each point's arc length: the spline passes through the points in
        // order, so a projection seeded by the last one's s finds it.
        let mut s_points = Vec::with_capacity(east.len());
        let mut s = 0.0;
        for (i, (&e, &n)) in east.iter().zip(north).enumerate() {
            if i > 0 {
                let chord = (e - east[i - 1]).hypot(n - north[i - 1]);
                s = centre.nearest(e, n, s + chord);
            }
            s_points.push(s);
        }
        Ok(Track {
            centre,
            s_points,
            w_right: w_right.to_vec(),
            w_left: w_left.to_vec(),
            points: (east.to_vec(), north.to_vec()),
        })
    }

    /// The centre line.
    pub fn centre(&self) -> &Path {
        &self.centre
    }

    /// Whether the track is closed.
    pub fn is_closed(&self) -> bool {
        self.centre.is_closed()
    }

    /// The centre line's length, m.
    pub fn length(&self) -> f64 {
        self.centre.length()
    }

    /// The points as given: (E, N, w_right, w_left), m.
    pub fn points(&self) -> (&[f64], &[f64], &[f64], &[f64]) {
        (&self.points.0, &self.points.1, &self.w_right, &self.w_left)
    }

    /// The widths (right, left) at arc length `s`, m: linear in s between the
    /// points (a closed track wraps from its last point to its first).
    pub fn widths(&self, s: f64) -> (f64, f64) {
        let s = self.centre.wrap(s);
        let n = self.s_points.len();
        let k = self.s_points.partition_point(|&x| x <= s).max(1) - 1;
        let (s0, j, s1) = if k + 1 < n {
            (self.s_points[k], k + 1, self.s_points[k + 1])
        } else if self.is_closed() {
            (self.s_points[k], 0, self.length())
        } else {
            return (self.w_right[n - 1], self.w_left[n - 1]);
        };
        let u = ((s - s0) / (s1 - s0).max(1e-12)).clamp(0.0, 1.0);
        let lerp = |w: &[f64]| w[k] + u * (w[j] - w[k]);
        (lerp(&self.w_right), lerp(&self.w_left))
    }

    /// The station at arc length `s` (m).
    pub fn station(&self, s: f64) -> Station {
        let p = self.centre.at(s);
        let (w_right, w_left) = self.widths(p.s);
        Station { s: p.s, east: p.east, north: p.north, psi: p.psi, kappa: p.kappa, w_right, w_left }
    }

    /// `count` stations at a uniform spacing along the centre line, from s = 0
    /// (a closed track's last station is one spacing before its end; an open
    /// one's is its end).
    pub fn stations(&self, count: usize) -> Vec<Station> {
        let count = count.max(2);
        let parts = if self.is_closed() { count } else { count - 1 };
        let ds = self.length() / parts as f64;
        (0..count).map(|i| self.station(i as f64 * ds)).collect()
    }

    /// The lateral position of (`east`, `north`) on the track: (s, e, room)
    /// with s the centre line's arc length (m), e the distance to its left
    /// (m) and room the least distance inside the edges there, min(w_left -
    /// e, w_right + e) (m; negative off the track). Projection seeded by
    /// `s_hint` (m).
    pub fn locate(&self, east: f64, north: f64, s_hint: f64) -> (f64, f64, f64) {
        let c = self.centre.coordinates(east, north, 0.0, s_hint);
        let (w_right, w_left) = self.widths(c.s);
        (c.s, c.e, (w_left - c.e).min(w_right + c.e))
    }

    /// The track mirrored in its start line (N -> -N about the first point;
    /// the right and left widths swap): for mirror tests. The first point's
    /// centre line must head along E for the mirror to keep its start.
    pub fn mirrored(&self) -> Result<Track, PathError> {
        let n0 = self.points.1[0];
        let north: Vec<f64> = self.points.1.iter().map(|n| 2.0 * n0 - n).collect();
        Track::new(&self.points.0, &north, &self.w_left, &self.w_right, self.is_closed())
    }
}

/// The curvature range of a track's centre line: (least, largest) K in 1/m.
pub fn curvature_range(track: &Track) -> (f64, f64) {
    let (_, _, _, kappa) = track.centre().samples();
    kappa.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &k| (lo.min(k), hi.max(k)))
}

/// A one-line description of a track for messages: its length and points.
pub fn describe(track: &Track) -> String {
    format!(
        "{} m centre line through {} points{}",
        short((track.length() * 10.0).round() / 10.0),
        track.points.0.len(),
        if track.is_closed() { ", closed" } else { "" }
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::TAU;

    fn ring(radius: f64, points: usize, w_right: f64, w_left: f64) -> Track {
        let (mut e, mut n) = (vec![], vec![]);
        for i in 0..points {
            let a = TAU * i as f64 / points as f64;
            e.push(radius * a.sin());
            n.push(radius * (1.0 - a.cos()));
        }
        Track::new(&e, &n, &vec![w_right; points], &vec![w_left; points], true).unwrap()
    }

    #[test]
    fn a_ring_has_its_circumference_and_its_widths() {
        let track = ring(50.0, 60, 4.0, 6.0);
        assert!((track.length() - TAU * 50.0).abs() < 1e-3 * TAU * 50.0, "{}", track.length());
        let st = track.station(40.0);
        assert!((st.w_right - 4.0).abs() < 1e-12 && (st.w_left - 6.0).abs() < 1e-12);
        // The left edge of a left-turning ring is on the inside: radius 44 m.
        let (e, n) = st.offset(st.w_left);
        assert!((e.hypot(n - 50.0) - 44.0).abs() < 1e-3, "{}", e.hypot(n - 50.0));
        let (lo, hi) = curvature_range(&track);
        assert!((lo - 0.02).abs() < 1e-4 && (hi - 0.02).abs() < 1e-4, "{lo} {hi}");
    }

    #[test]
    fn widths_are_linear_between_points_and_wrap() {
        let mut track = ring(30.0, 40, 5.0, 5.0);
        track.w_right[1] = 7.0;
        let (s0, s1) = (track.s_points[0], track.s_points[1]);
        let (wr, _) = track.widths(0.25 * s0 + 0.75 * s1);
        assert!((wr - 6.5).abs() < 1e-9, "{wr}");
        track.w_left[0] = 3.0;
        let (_, wl) = track.widths(track.length() - 0.5 * (track.length() - track.s_points[39]));
        assert!((wl - 4.0).abs() < 1e-9, "{wl}");
    }

    #[test]
    fn locate_measures_the_room_inside_the_edges() {
        let track = ring(50.0, 60, 4.0, 6.0);
        let st = track.station(100.0);
        let (e, n) = st.offset(-3.0);
        let (s, off, room) = track.locate(e, n, 95.0);
        assert!((s - 100.0).abs() < 1e-6 && (off + 3.0).abs() < 1e-6 && (room - 1.0).abs() < 1e-6);
        let (e, n) = st.offset(6.5);
        assert!((track.locate(e, n, 100.0).2 + 0.5).abs() < 1e-6);
    }

    #[test]
    fn bad_widths_are_refused_with_the_point() {
        let e = [0.0, 10.0, 10.0, 0.0];
        let n = [0.0, 0.0, 10.0, 10.0];
        let err = Track::new(&e, &n, &[1.0, 1.0, -1.0, 1.0], &[1.0; 4], true).unwrap_err();
        assert!(err.to_string().contains("point 2") && err.to_string().contains("w_right"), "{err}");
        let err = Track::new(&e, &n, &[1.0; 3], &[1.0; 4], true).unwrap_err();
        assert!(err.to_string().contains("w_right"), "{err}");
    }
}
