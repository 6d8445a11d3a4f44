//! How well a run followed its path: `summary.json`'s `path_tracking`.

use vdsim::History;
use vdsim::params::Vehicle;
use vdsim::path::Path;

/// Spacing of the cones along a lane edge, m (at most; the ends always have
/// one).
pub const CONE_SPACING: f64 = 2.5;

/// Tracking figures of a run with a path.
#[derive(Clone, Debug, PartialEq)]
pub struct PathTracking {
    /// Largest |e|, m.
    pub max_abs_e: f64,
    /// Root mean square of e over the recorded points, m.
    pub rms_e: f64,
    /// Largest |dpsi|, rad.
    pub max_abs_dpsi: f64,
    /// The path's end reached (open path), or the run's end (closed path).
    pub completed: bool,
    /// Time of the first completed lap, s (closed paths that were lapped).
    pub lap_time: Option<f64>,
    /// Cones the body touched (courses with lane edges).
    pub cones_hit: Option<usize>,
    /// On an open path, when the CG's projection reached the path's end
    /// while the run went on, s: the figures above are measured up to
    /// there (beyond, the car follows no path).
    pub end_reached_at: Option<f64>,
}

/// The lap time the speed target `speed` gives a closed `path`, s: the
/// integral of ds / Ux(s) once around (trapezoids on the path's samples),
/// for a speed along the path (a line's own speeds, or `speed =
/// "profile"`); None for an open path or another speed.
pub fn target_lap_time(path: &Path, speed: &vdsim::Speed) -> Option<f64> {
    let vdsim::Speed::AlongPath(table) = speed else { return None };
    if !path.is_closed() {
        return None;
    }
    let n = ((path.length() / 0.5).ceil() as usize).max(2);
    let ds = path.length() / n as f64;
    let slowness = |k: usize| 1.0 / table.at(k as f64 * ds).max(1e-6);
    Some((0..n).map(|k| 0.5 * (slowness(k) + slowness(k + 1)) * ds).sum())
}

/// The cones of `path`'s lane edges: (E, N), m, every [`CONE_SPACING`] at most.
pub fn cones(path: &Path) -> Vec<(f64, f64)> {
    let mut out = Vec::new();
    for edge in path.edges() {
        let (e0, e1) = edge.east;
        let n = ((e1 - e0) / CONE_SPACING).ceil().max(1.0) as usize;
        out.extend((0..=n).map(|i| (e0 + (e1 - e0) * i as f64 / n as f64, edge.north)));
    }
    out
}

/// The body's extent along its own x axis from the CG, m: (rear, front).
/// Length `vehicle.length` (default L + 1.5 m); the front `front_overhang`
/// ahead of the front axle if given, else the body centred on the CG.
pub fn body_extent(vehicle: &Vehicle) -> (f64, f64) {
    let length = vehicle.length.unwrap_or(vehicle.l + 1.5);
    match vehicle.front_overhang {
        Some(f) => (vehicle.a + f - length, vehicle.a + f),
        None => (-length / 2.0, length / 2.0),
    }
}

/// The cones inside the body (width `vehicle.width`) at any recorded point.
fn cones_hit(history: &History, path: &Path, vehicle: &Vehicle) -> Option<usize> {
    let width = vehicle.width?;
    let cones = cones(path);
    if cones.is_empty() {
        return None;
    }
    let (e, n, psi) = (history.column("E")?, history.column("N")?, history.column("psi")?);
    let (rear, front) = body_extent(vehicle);
    let mut hit = vec![false; cones.len()];
    for k in 0..e.len() {
        let (sn, cs) = psi[k].sin_cos();
        for (c, &(ce, cn)) in cones.iter().enumerate() {
            let (dx, dy) = (ce - e[k], cn - n[k]);
            let (x, y) = (dx * cs + dy * sn, -dx * sn + dy * cs);
            if x >= rear && x <= front && y.abs() <= width / 2.0 {
                hit[c] = true;
            }
        }
    }
    Some(hit.iter().filter(|&&h| h).count())
}

impl PathTracking {
    /// The figures of `history` (columns t, s, e, dpsi) on `path` for
    /// `vehicle`; `finished` tells whether the run reached its end. None
    /// without those columns.
    pub fn of(history: &History, path: &Path, vehicle: &Vehicle, finished: bool) -> Option<PathTracking> {
        let (t, s, e, dpsi) =
            (history.column("t")?, history.column("s")?, history.column("e")?, history.column("dpsi")?);
        if t.is_empty() {
            return None;
        }
        // An open path ends: the rows after the projection first reaches its
        // end are no tracking of it.
        let end_row = (!path.is_closed())
            .then(|| s.iter().position(|&x| x >= path.length() - 1e-9 * (1.0 + path.length())))
            .flatten();
        let end_reached_at = end_row.filter(|&k| k + 1 < t.len()).map(|k| t[k]);
        let rows = end_row.map_or(t.len(), |k| k + 1);
        let (t, s, e, dpsi) = (&t[..rows], &s[..rows], &e[..rows], &dpsi[..rows]);
        let max_abs = |v: &[f64]| v.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        let rms_e = (e.iter().map(|x| x * x).sum::<f64>() / e.len() as f64).sqrt();
        let lap_time = if path.is_closed() {
            (1..s.len()).find(|&k| s[k] < s[k - 1] - 0.5 * path.length()).map(|k| t[k])
        } else {
            None
        };
        let completed = if path.is_closed() {
            finished
        } else {
            s.iter().fold(f64::NEG_INFINITY, |m, &x| m.max(x)) >= path.length()
        };
        Some(PathTracking {
            max_abs_e: max_abs(e),
            rms_e,
            max_abs_dpsi: max_abs(dpsi),
            completed,
            lap_time,
            cones_hit: cones_hit(history, path, vehicle),
            end_reached_at,
        })
    }
}
