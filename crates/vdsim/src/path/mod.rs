//! [`Path`]: a curve in the world frame parameterised by arc length, what a
//! driver follows.
//!
//! A path is stored as samples at a uniform arc-length spacing `ds` of the
//! pose (E, N, psi) and the curvature K; between samples the position is the
//! cubic Hermite curve through the two poses (tangents from psi), psi and K
//! are linear. Lookup is O(1) (the sample index is s / ds), and projecting a
//! point onto the path is Newton's method seeded by the last s, so the cost
//! per step does not depend on the path's length.
//!
//! Paths come from curvature (`from_curvature`: the pose integrated from a
//! start pose, psi' = K, E' = cos psi, N' = sin psi, by RK4), from points
//! (`from_points`: a cubic spline through E, N, see [`spline`]) or from the
//! built-in shapes (`straight`, `circle`, the ISO 3888 lane changes in
//! [`lane_change`]). World frame: E east, N north, psi counter-clockwise from
//! the E axis; K > 0 turns left.

pub mod gate_line;
pub mod lane_change;
pub mod spline;
pub mod states;
pub mod track;

use crate::display::short;
use std::f64::consts::{PI, TAU};
use thiserror::Error;
use zerocopy::{FromBytes, Immutable, IntoBytes, KnownLayout};

/// Target sample spacing of a path, m.
pub const SAMPLE_SPACING: f64 = 0.05;
/// Most samples a path may have (a 50 km path at the target spacing).
pub const MAX_SAMPLES: usize = 1_000_001;

/// The largest turn between a point's chords in and out, deg: more is a
/// cusp (the path goes back the way it came).
pub const MAX_POINT_TURN_DEG: f64 = 135.0;

/// How far a closed path's end may miss its start: the larger of 1 m and
/// 0.5% of its length, and 5 deg in heading.
pub const CLOSURE_TOLERANCE: (f64, f64, f64) = (1.0, 0.005, 5.0);

/// A path that cannot be built.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum PathError {
    /// Too few points to fit a curve through.
    #[error("a path needs at least 3 points, has {len}")]
    TooFewPoints {
        /// Points given.
        len: usize,
    },
    /// Two consecutive points coincide.
    #[error("point {index} (0-based) repeats the point before it (E = {}, N = {} m)", short(*.east), short(*.north))]
    RepeatedPoint {
        /// 0-based index of the repeated point.
        index: usize,
        /// Its east position, m.
        east: f64,
        /// Its north position, m.
        north: f64,
    },
    /// A coordinate is NaN or infinite.
    #[error("point {index} (0-based) is not finite: {what} = {}", short(*.value))]
    NonFinite {
        /// 0-based index of the point.
        index: usize,
        /// Which coordinate.
        what: &'static str,
        /// The value.
        value: f64,
    },
    /// A length, radius or curvature the path cannot have.
    #[error("{what} = {}: must be {requirement}", short(*.value))]
    OutOfRange {
        /// Which quantity (`radius`, `length`, ...).
        what: &'static str,
        /// The value.
        value: f64,
        /// What is allowed.
        requirement: &'static str,
    },
    /// The points turn back on themselves: out and back, a cusp no car can
    /// drive.
    #[error(
        "point {index} (0-based, E = {}, N = {} m) turns the path back on itself by {} deg \
         (more than {} deg between the chords before and after it): a car cannot drive a cusp; \
         give the points of the way it turns, or split the out and back into two paths",
        short(*.east), short(*.north), (*.turn_deg * 10.0).round() / 10.0, short(MAX_POINT_TURN_DEG)
    )]
    Cusp {
        /// 0-based index of the point.
        index: usize,
        /// Its east position, m.
        east: f64,
        /// Its north position, m.
        north: f64,
        /// The angle between the chords into and out of it, deg.
        turn_deg: f64,
    },
    /// `closed = true` on a path whose end does not come back to its start.
    #[error(
        "closed = true, but the path's end (E = {}, N = {} m, heading {} deg) does not meet its start \
         ({}: a closed path wraps around, so a car would jump there); make the path come back to its \
         start or set closed = false",
        short(*.east), short(*.north), short(*.psi_deg), .gap
    )]
    OpenEnds {
        /// The end's east position, m.
        east: f64,
        /// The end's north position, m.
        north: f64,
        /// The end's heading, deg.
        psi_deg: f64,
        /// How the ends miss each other, in words.
        gap: String,
    },
    /// A track's width that is not above 0.
    #[error("point {index} (0-based): {what} = {} m: a track's widths must be finite and > 0", short(*.value))]
    Width {
        /// 0-based index of the point.
        index: usize,
        /// Which width (`w_right`, `w_left`).
        what: &'static str,
        /// The value, m.
        value: f64,
    },
    /// A track's column that is not as long as its x column.
    #[error("{what} has {second} values where x has {first}: a track's columns must have one length")]
    Lengths {
        /// Which column.
        what: &'static str,
        /// Length of x.
        first: usize,
        /// Length of the other.
        second: usize,
    },
    /// The columns have different lengths.
    #[error("the columns have different lengths: {first} and {second}")]
    LengthMismatch {
        /// Length of the first column.
        first: usize,
        /// Length of the other.
        second: usize,
    },
}

/// A pose and curvature on the path at arc length `s`.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct PathPoint {
    /// Arc length from the path's start, m.
    pub s: f64,
    /// East position, m.
    pub east: f64,
    /// North position, m.
    pub north: f64,
    /// Heading of the path, rad, counter-clockwise from the E axis.
    pub psi: f64,
    /// Curvature, 1/m (positive turning left).
    pub kappa: f64,
}

/// The vehicle's coordinates relative to the path: what the `path` block
/// computes each evaluation. `#[repr(C)]`, f64 only (part of the signals).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Default, IntoBytes, FromBytes, Immutable, KnownLayout)]
pub struct PathCoords {
    /// Arc length of the CG's projection onto the path, m (in [0, length)
    /// for a closed path).
    pub s: f64,
    /// Lateral error, m: the CG's distance from the path, positive left of it.
    pub e: f64,
    /// Heading error psi - psi_path, rad, in (-pi, pi].
    pub dpsi: f64,
    /// The path's curvature at s, 1/m.
    pub kappa: f64,
}

impl PathCoords {
    /// The curvilinear kinematics of a vehicle moving at body velocities
    /// `ux`, `uy` (m/s) with yaw rate `r` (rad/s) at these coordinates:
    /// (s', e', dpsi') = ((Ux cos dpsi - Uy sin dpsi) / (1 - K e),
    /// Ux sin dpsi + Uy cos dpsi, r - K s'), in m/s, m/s, rad/s.
    #[inline]
    pub fn rates(&self, ux: f64, uy: f64, r: f64) -> (f64, f64, f64) {
        let (sn, cs) = self.dpsi.sin_cos();
        let ds = (ux * cs - uy * sn) / (1.0 - self.kappa * self.e);
        (ds, ux * sn + uy * cs, r - self.kappa * ds)
    }
}

/// A lane edge of a lane-change course: a boundary the vehicle's body must
/// not cross (a row of cones), over an E range.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LaneEdge {
    /// Where the edge starts and ends along E, m.
    pub east: (f64, f64),
    /// Its N position, m.
    pub north: f64,
    /// Which side of the lane it bounds: +1 the left (the body must stay
    /// below it), -1 the right (the body must stay above it).
    pub side: f64,
}

/// A path: uniform arc-length samples of its pose and curvature.
#[derive(Clone, Debug, PartialEq)]
pub struct Path {
    ds: f64,
    east: Vec<f64>,
    north: Vec<f64>,
    psi: Vec<f64>,
    kappa: Vec<f64>,
    /// cos psi and sin psi of each sample (the unit tangents).
    tangent: Vec<(f64, f64)>,
    closed: bool,
    edges: Vec<LaneEdge>,
}

/// An angle wrapped into (-pi, pi], rad.
#[inline]
pub fn wrap_angle(a: f64) -> f64 {
    if a > -PI && a <= PI {
        return a;
    }
    let w = (a + PI).rem_euclid(TAU) - PI;
    if w == -PI { PI } else { w }
}

/// The number of samples for a path `length` m long: about one every
/// [`SAMPLE_SPACING`], at least 11, at most [`MAX_SAMPLES`].
fn sample_count(length: f64) -> usize {
    ((length / SAMPLE_SPACING).ceil() as usize + 1).clamp(11, MAX_SAMPLES)
}

fn check_length(length: f64) -> Result<(), PathError> {
    if length.is_finite() && length > 0.0 && length <= 1e7 {
        Ok(())
    } else {
        Err(PathError::OutOfRange { what: "length", value: length, requirement: "finite, > 0 and at most 1e7 (m)" })
    }
}

impl Path {
    /// The path of curvature `kappa(s)` (1/m) from the start pose
    /// `(E, N, psi)` (m, m, rad), `length` m long: psi' = K, E' = cos psi,
    /// N' = sin psi integrated by RK4 at the sample spacing (four substeps).
    pub fn from_curvature(
        length: f64,
        kappa: impl Fn(f64) -> f64,
        start: (f64, f64, f64),
        closed: bool,
    ) -> Result<Path, PathError> {
        check_length(length)?;
        let n = sample_count(length);
        let ds = length / (n - 1) as f64;
        let mut path = Path::with_capacity(ds, n, closed);
        let (mut e, mut nn, mut psi) = start;
        let f = |s: f64, psi: f64| (psi.cos(), psi.sin(), kappa(s));
        path.push(e, nn, psi, kappa(0.0));
        let sub = 4;
        let h = ds / sub as f64;
        for i in 1..n {
            for j in 0..sub {
                let s = (i - 1) as f64 * ds + j as f64 * h;
                let k1 = f(s, psi);
                let k2 = f(s + h / 2.0, psi + h / 2.0 * k1.2);
                let k3 = f(s + h / 2.0, psi + h / 2.0 * k2.2);
                let k4 = f(s + h, psi + h * k3.2);
                e += h / 6.0 * (k1.0 + 2.0 * k2.0 + 2.0 * k3.0 + k4.0);
                nn += h / 6.0 * (k1.1 + 2.0 * k2.1 + 2.0 * k3.1 + k4.1);
                psi += h / 6.0 * (k1.2 + 2.0 * k2.2 + 2.0 * k3.2 + k4.2);
            }
            path.push(e, nn, psi, kappa(i as f64 * ds));
        }
        if closed {
            path.check_closure()?;
        }
        Ok(path)
    }

    /// For a closed path: that its end meets its start within
    /// [`CLOSURE_TOLERANCE`] in position and heading (modulo a turn).
    fn check_closure(&self) -> Result<(), PathError> {
        let last = self.east.len() - 1;
        let (e, n, psi) = (self.east[last], self.north[last], self.psi[last]);
        let gap = (e - self.east[0]).hypot(n - self.north[0]);
        let heading = wrap_angle(psi - self.psi[0]).abs().to_degrees();
        let (metres, share, degrees) = CLOSURE_TOLERANCE;
        let allowed = metres.max(share * self.length());
        if gap <= allowed && heading <= degrees {
            return Ok(());
        }
        let gap = format!(
            "{} m from it and {} deg off its heading; at most {} m and {} deg",
            short(gap),
            short(heading),
            short(allowed),
            short(degrees)
        );
        Err(PathError::OpenEnds { east: e, north: n, psi_deg: psi.to_degrees(), gap })
    }

    /// A straight path `length` m long from the origin along the E axis.
    pub fn straight(length: f64) -> Result<Path, PathError> {
        Path::from_curvature(length, |_| 0.0, (0.0, 0.0, 0.0), false)
    }

    /// A closed circle of `radius` m from the origin heading along E, its
    /// centre at (0, radius): positive turns left (counter-clockwise).
    pub fn circle(radius: f64) -> Result<Path, PathError> {
        if !(radius.is_finite() && radius.abs() >= 0.1 && radius.abs() <= 1e6) {
            return Err(PathError::OutOfRange {
                what: "radius",
                value: radius,
                requirement: "finite, with 0.1 <= |radius| <= 1e6 (m; positive turns left)",
            });
        }
        // Exact samples: the circle in closed form.
        let length = TAU * radius.abs();
        let n = sample_count(length);
        let ds = length / (n - 1) as f64;
        let mut path = Path::with_capacity(ds, n, true);
        for i in 0..n {
            let phi = i as f64 * ds / radius;
            path.push(radius * phi.sin(), radius * (1.0 - phi.cos()), phi, 1.0 / radius);
        }
        Ok(path)
    }

    fn with_capacity(ds: f64, n: usize, closed: bool) -> Path {
        Path {
            ds,
            east: Vec::with_capacity(n),
            north: Vec::with_capacity(n),
            psi: Vec::with_capacity(n),
            kappa: Vec::with_capacity(n),
            tangent: Vec::with_capacity(n),
            closed,
            edges: Vec::new(),
        }
    }

    fn push(&mut self, east: f64, north: f64, psi: f64, kappa: f64) {
        self.east.push(east);
        self.north.push(north);
        self.psi.push(psi);
        self.kappa.push(kappa);
        let (sn, cs) = psi.sin_cos();
        self.tangent.push((cs, sn));
    }

    /// The same path with the lane edges `edges` (cones), for courses.
    pub fn with_edges(mut self, edges: Vec<LaneEdge>) -> Path {
        self.edges = edges;
        self
    }

    /// The lane edges (cones) of a course; empty for other paths.
    pub fn edges(&self) -> &[LaneEdge] {
        &self.edges
    }

    /// Length, m.
    pub fn length(&self) -> f64 {
        self.ds * (self.east.len() - 1) as f64
    }

    /// Whether the path is closed (s wraps around).
    pub fn is_closed(&self) -> bool {
        self.closed
    }

    /// The arc-length spacing of the samples, m.
    pub fn spacing(&self) -> f64 {
        self.ds
    }

    /// The samples (E, N in m; psi in rad, unwrapped; K in 1/m), for figures.
    pub fn samples(&self) -> (&[f64], &[f64], &[f64], &[f64]) {
        (&self.east, &self.north, &self.psi, &self.kappa)
    }

    /// The start pose (E, N, psi), m, m, rad.
    pub fn start(&self) -> (f64, f64, f64) {
        (self.east[0], self.north[0], self.psi[0])
    }

    /// `s` in the path's range: wrapped into [0, length) if closed.
    #[inline]
    pub fn wrap(&self, s: f64) -> f64 {
        let length = self.length();
        if !self.closed || (0.0..length).contains(&s) { s } else { s.rem_euclid(length) }
    }

    /// The pose and curvature at arc length `s` (m). A closed path wraps;
    /// an open path continues straight along its end tangents beyond its
    /// ends (with K = 0 there).
    #[inline]
    pub fn at(&self, s: f64) -> PathPoint {
        self.frame(s).0
    }

    /// The point at `s` and the path's unit tangent (cos psi, sin psi) there
    /// (the samples' tangents interpolated and normalised: no trigonometry).
    #[inline]
    fn frame(&self, s: f64) -> (PathPoint, (f64, f64)) {
        let length = self.length();
        let s = self.wrap(s);
        let last = self.east.len() - 1;
        if s < 0.0 || s > length {
            let (i, ds) = if s < 0.0 { (0, s) } else { (last, s - length) };
            let (cs, sn) = self.tangent[i];
            let p = PathPoint {
                s,
                east: self.east[i] + ds * cs,
                north: self.north[i] + ds * sn,
                psi: self.psi[i],
                kappa: 0.0,
            };
            return (p, (cs, sn));
        }
        let i = ((s / self.ds) as usize).min(last - 1);
        let u = (s - i as f64 * self.ds) / self.ds;
        let (u2, u3) = (u * u, u * u * u);
        let (h00, h10, h01, h11) = (2.0 * u3 - 3.0 * u2 + 1.0, u3 - 2.0 * u2 + u, -2.0 * u3 + 3.0 * u2, u3 - u2);
        let (t0, t1) = (self.tangent[i], self.tangent[i + 1]);
        let east = h00 * self.east[i] + h10 * self.ds * t0.0 + h01 * self.east[i + 1] + h11 * self.ds * t1.0;
        let north = h00 * self.north[i] + h10 * self.ds * t0.1 + h01 * self.north[i + 1] + h11 * self.ds * t1.1;
        let psi = self.psi[i] + u * (self.psi[i + 1] - self.psi[i]);
        let kappa = self.kappa[i] + u * (self.kappa[i + 1] - self.kappa[i]);
        let (tx, ty) = (t0.0 + u * (t1.0 - t0.0), t0.1 + u * (t1.1 - t0.1));
        let norm = (tx * tx + ty * ty).sqrt();
        (PathPoint { s, east, north, psi, kappa }, (tx / norm, ty / norm))
    }

    /// The arc length (m) of the point of the path nearest to (`east`,
    /// `north`) (m), by Newton's method from `s_hint`:
    /// s <- s + t . (P - C(s)) / (1 - K e), with t the path's tangent and e
    /// the signed distance; at most 20 iterations, each step at most 20 m.
    pub fn nearest(&self, east: f64, north: f64, s_hint: f64) -> f64 {
        self.project(east, north, s_hint).0
    }

    /// [`Path::nearest`], with the signed distance e (m, positive left) of
    /// the point from the path there.
    #[inline]
    fn project(&self, east: f64, north: f64, s_hint: f64) -> (f64, PathPoint, f64) {
        let mut s = s_hint;
        let mut last = (PathPoint::default(), 0.0);
        for _ in 0..20 {
            let (p, (cs, sn)) = self.frame(s);
            let (dx, dy) = (east - p.east, north - p.north);
            let along = dx * cs + dy * sn;
            let e = -dx * sn + dy * cs;
            let step = (along / (1.0 - p.kappa * e).max(0.2)).clamp(-20.0, 20.0);
            last = (p, e);
            s = p.s + step;
            if step.abs() <= 1e-9 * (1.0 + self.ds) {
                break;
            }
        }
        (self.wrap(s), last.0, last.1)
    }

    /// The nearest point to (`east`, `north`) over the whole path: the
    /// closest sample, refined by [`Path::nearest`]. O(length); for a start.
    pub fn nearest_global(&self, east: f64, north: f64) -> f64 {
        let best = (0..self.east.len())
            .min_by(|&a, &b| {
                let d = |i: usize| (self.east[i] - east).powi(2) + (self.north[i] - north).powi(2);
                d(a).total_cmp(&d(b))
            })
            .unwrap_or(0);
        self.nearest(east, north, best as f64 * self.ds)
    }

    /// The vehicle's path coordinates at position (`east`, `north`) (m) and
    /// heading `psi` (rad), with the projection seeded by `s_hint` (m).
    #[inline]
    pub fn coordinates(&self, east: f64, north: f64, psi: f64, s_hint: f64) -> PathCoords {
        // The last Newton point is within 1e-9 m of the projection: its
        // distance and heading are the coordinates.
        let (s, p, e) = self.project(east, north, s_hint);
        PathCoords { s, e, dpsi: wrap_angle(psi - p.psi), kappa: p.kappa }
    }

    /// The same path mirrored in its start line (N -> -N about the start,
    /// psi -> -psi, K -> -K): for mirror tests. The start must head along E.
    pub fn mirrored(&self) -> Path {
        let n0 = self.north[0];
        Path {
            ds: self.ds,
            east: self.east.clone(),
            north: self.north.iter().map(|n| 2.0 * n0 - n).collect(),
            psi: self.psi.iter().map(|p| -p).collect(),
            kappa: self.kappa.iter().map(|k| -k).collect(),
            tangent: self.tangent.iter().map(|&(c, s)| (c, -s)).collect(),
            closed: self.closed,
            edges: self.edges.iter().map(|e| LaneEdge { north: 2.0 * n0 - e.north, side: -e.side, ..*e }).collect(),
        }
    }
}
