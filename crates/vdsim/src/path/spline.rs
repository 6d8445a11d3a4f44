//! A path through measured points (E_i, N_i): a cubic spline, then arc-length
//! samples of it.
//!
//! Method. Each coordinate is an interpolating cubic spline of the chord
//! length u (u_0 = 0, u_i+1 = u_i + |P_i+1 - P_i|): natural end conditions
//! (zero second derivative) for an open path, periodic for a closed one. The
//! spline is C2, so heading psi = atan2(N', E') and curvature
//! K = (E' N'' - N' E'') / (E'^2 + N'^2)^(3/2) are continuous; they come from
//! the spline's own derivatives, never from differences of the raw points.
//! Arc length is integrated by 5-point Gauss-Legendre quadrature on
//! sub-intervals of about 0.2 m, and the uniform arc-length samples found by
//! Newton's method on s(u).
//!
//! Error. For points on a circle of radius R spaced h apart, the spline's
//! curvature is within about 0.06 (h/R)^2 relative of 1/R and its points
//! within about 0.002 h^4/R^3 of the circle (a test checks a 60 m circle
//! from points 5 m apart: K within 0.1%, position within 1 mm).

use super::{Path, PathError, sample_count};
use crate::display::short;

/// A cubic spline y(u) through (u_i, y_i): the knots, values and second
/// derivatives.
struct Spline<'a> {
    u: &'a [f64],
    y: Vec<f64>,
    m: Vec<f64>,
}

impl Spline<'_> {
    /// y, y', y'' on segment `i` at `t` = u - u_i.
    fn eval(&self, i: usize, t: f64) -> (f64, f64, f64) {
        let h = self.u[i + 1] - self.u[i];
        let (m0, m1, y0, y1) = (self.m[i], self.m[i + 1], self.y[i], self.y[i + 1]);
        let (a, b) = (y0 / h - m0 * h / 6.0, y1 / h - m1 * h / 6.0);
        let r = h - t;
        let y = m0 * r.powi(3) / (6.0 * h) + m1 * t.powi(3) / (6.0 * h) + a * r + b * t;
        let dy = -m0 * r * r / (2.0 * h) + m1 * t * t / (2.0 * h) - a + b;
        let ddy = m0 * r / h + m1 * t / h;
        (y, dy, ddy)
    }
}

/// Second derivatives of the interpolating spline through (u_i, y_i):
/// natural (open) or periodic (closed; the last knot repeats the first).
fn second_derivatives(u: &[f64], y: &[f64], periodic: bool) -> Vec<f64> {
    let n = u.len();
    let h: Vec<f64> = u.windows(2).map(|w| w[1] - w[0]).collect();
    if !periodic {
        // h_{i-1} M_{i-1} + 2 (h_{i-1} + h_i) M_i + h_i M_{i+1} = rhs_i, M_0 = M_{n-1} = 0.
        let mut m = vec![0.0; n];
        let (mut c, mut d) = (vec![0.0; n], vec![0.0; n]);
        for i in 1..n - 1 {
            let rhs = 6.0 * ((y[i + 1] - y[i]) / h[i] - (y[i] - y[i - 1]) / h[i - 1]);
            let (a, b) = (h[i - 1], 2.0 * (h[i - 1] + h[i]));
            let denom = b - a * c[i - 1];
            c[i] = h[i] / denom;
            d[i] = (rhs - a * d[i - 1]) / denom;
        }
        for i in (1..n - 1).rev() {
            m[i] = d[i] - c[i] * m[i + 1];
        }
        return m;
    }
    // Periodic: unknowns M_0..M_{k-1} (k = n - 1 distinct knots), a cyclic
    // tridiagonal system solved by Sherman-Morrison.
    let k = n - 1;
    let hm = |i: usize| h[(i + k - 1) % k];
    let rhs: Vec<f64> = (0..k)
        .map(|i| {
            let (yp, yi, yn) = (y[(i + k - 1) % k], y[i], y[(i + 1) % k]);
            6.0 * ((yn - yi) / h[i] - (yi - yp) / hm(i))
        })
        .collect();
    let lower: Vec<f64> = (0..k).map(hm).collect();
    let diag: Vec<f64> = (0..k).map(|i| 2.0 * (hm(i) + h[i])).collect();
    let upper: Vec<f64> = h[..k].to_vec();
    let mut m = cyclic_solve(&lower, &diag, &upper, &rhs);
    m.push(m[0]);
    m
}

/// Solves the tridiagonal system a_i x_{i-1} + b_i x_i + c_i x_{i+1} = r_i.
fn thomas(a: &[f64], b: &[f64], c: &[f64], r: &[f64]) -> Vec<f64> {
    let n = b.len();
    let (mut cp, mut dp) = (vec![0.0; n], vec![0.0; n]);
    cp[0] = c[0] / b[0];
    dp[0] = r[0] / b[0];
    for i in 1..n {
        let denom = b[i] - a[i] * cp[i - 1];
        cp[i] = c[i] / denom;
        dp[i] = (r[i] - a[i] * dp[i - 1]) / denom;
    }
    let mut x = vec![0.0; n];
    x[n - 1] = dp[n - 1];
    for i in (0..n - 1).rev() {
        x[i] = dp[i] - cp[i] * x[i + 1];
    }
    x
}

/// Solves the cyclic tridiagonal system with corners a_0 (row 0, column
/// n-1) and c_{n-1} (row n-1, column 0), by Sherman-Morrison.
fn cyclic_solve(a: &[f64], b: &[f64], c: &[f64], r: &[f64]) -> Vec<f64> {
    let n = b.len();
    let gamma = -b[0];
    let mut bb = b.to_vec();
    bb[0] -= gamma;
    bb[n - 1] -= a[0] * c[n - 1] / gamma;
    let x = thomas(a, &bb, c, r);
    let mut u = vec![0.0; n];
    u[0] = gamma;
    u[n - 1] = c[n - 1];
    let z = thomas(a, &bb, c, &u);
    let fact = (x[0] + a[0] * x[n - 1] / gamma) / (1.0 + z[0] + a[0] * z[n - 1] / gamma);
    x.iter().zip(&z).map(|(xi, zi)| xi - fact * zi).collect()
}

/// Checks the points: at least 3, finite, no point equal to the one before.
fn check_points(east: &[f64], north: &[f64]) -> Result<(), PathError> {
    if east.len() != north.len() {
        return Err(PathError::LengthMismatch { first: east.len(), second: north.len() });
    }
    if east.len() < 3 {
        return Err(PathError::TooFewPoints { len: east.len() });
    }
    for (i, (&e, &n)) in east.iter().zip(north).enumerate() {
        for (what, value) in [("E", e), ("N", n)] {
            if !value.is_finite() {
                return Err(PathError::NonFinite { index: i, what, value });
            }
        }
        if i > 0 && (e - east[i - 1]).hypot(n - north[i - 1]) <= 1e-9 * (1.0 + e.abs() + n.abs()) {
            return Err(PathError::RepeatedPoint { index: i, east: e, north: n });
        }
    }
    Ok(())
}

/// A cusp among the points (the path doubling back, see
/// [`super::MAX_POINT_TURN_DEG`]), and for a closed path a closing chord
/// that is no chord of the track: more than 3 times the longest other.
fn check_shape(east: &[f64], north: &[f64], closed: bool) -> Result<(), PathError> {
    let n = east.len();
    let chord = |i: usize, j: usize| (east[j] - east[i], north[j] - north[i]);
    let turns = if closed { 0..n } else { 1..n - 1 };
    for i in turns {
        let (a, b) = (chord((i + n - 1) % n, i), chord(i, (i + 1) % n));
        let turn = (a.0 * b.1 - a.1 * b.0).atan2(a.0 * b.0 + a.1 * b.1).abs().to_degrees();
        if turn > super::MAX_POINT_TURN_DEG {
            return Err(PathError::Cusp { index: i, east: east[i], north: north[i], turn_deg: turn });
        }
    }
    if closed {
        let longest = (1..n).map(|i| chord(i - 1, i)).map(|(x, y)| x.hypot(y)).fold(0.0, f64::max);
        let closing = chord(n - 1, 0).0.hypot(chord(n - 1, 0).1);
        if closing > 3.0 * longest {
            let gap = format!(
                "closing it joins point {} back to point 0 across {} m, {} times the longest spacing of \
                 the others ({} m)",
                n - 1,
                short(closing),
                short(closing / longest),
                short(longest)
            );
            let (x, y) = chord(n - 2, n - 1);
            let psi = y.atan2(x).to_degrees();
            return Err(PathError::OpenEnds { east: east[n - 1], north: north[n - 1], psi_deg: psi, gap });
        }
    }
    Ok(())
}

/// 5-point Gauss-Legendre nodes and weights on [-1, 1].
const GAUSS: [(f64, f64); 5] = [
    (0.0, 0.568_888_888_888_888_9),
    (-0.538_469_310_105_683_1, 0.478_628_670_499_366_5),
    (0.538_469_310_105_683_1, 0.478_628_670_499_366_5),
    (-0.906_179_845_938_664, 0.236_926_885_056_189_1),
    (0.906_179_845_938_664, 0.236_926_885_056_189_1),
];

/// The path through the points (`east`, `north`) (m) by the spline above. A
/// closed path joins the last point back to the first (give each point once).
pub fn through_points(east: &[f64], north: &[f64], closed: bool) -> Result<Path, PathError> {
    check_points(east, north)?;
    check_shape(east, north, closed)?;
    let (mut ex, mut ny) = (east.to_vec(), north.to_vec());
    if closed {
        if (ex[0] - ex[ex.len() - 1]).hypot(ny[0] - ny[ny.len() - 1]) <= 1e-9 {
            return Err(PathError::RepeatedPoint { index: ex.len() - 1, east: ex[0], north: ny[0] });
        }
        ex.push(ex[0]);
        ny.push(ny[0]);
    }
    let mut u = vec![0.0];
    for i in 1..ex.len() {
        u.push(u[i - 1] + (ex[i] - ex[i - 1]).hypot(ny[i] - ny[i - 1]));
    }
    let sx = Spline { u: &u, m: second_derivatives(&u, &ex, closed), y: ex };
    let sy = Spline { u: &u, m: second_derivatives(&u, &ny, closed), y: ny };
    let speed = |i: usize, t: f64| sx.eval(i, t).1.hypot(sy.eval(i, t).1);
    let arc = |i: usize, t0: f64, t1: f64| {
        let (mid, half) = ((t0 + t1) / 2.0, (t1 - t0) / 2.0);
        GAUSS.iter().map(|(x, w)| w * speed(i, mid + half * x)).sum::<f64>() * half
    };
    // Fine table (segment, t, s) of knots every ~0.2 m of chord.
    let mut fine: Vec<(usize, f64, f64)> = vec![(0, 0.0, 0.0)];
    for i in 0..u.len() - 1 {
        let h = u[i + 1] - u[i];
        let parts = ((h / 0.2).ceil() as usize).clamp(1, 10_000);
        for j in 0..parts {
            let (t0, t1) = (h * j as f64 / parts as f64, h * (j + 1) as f64 / parts as f64);
            let s = fine[fine.len() - 1].2 + arc(i, t0, t1);
            fine.push((i, t1, s));
        }
    }
    resample(&sx, &sy, &fine, closed)
}

/// Uniform arc-length samples of the spline (sx, sy), from the fine table
/// `fine` of (segment, t, s): Newton on s(t) from a linear guess.
fn resample(sx: &Spline<'_>, sy: &Spline<'_>, fine: &[(usize, f64, f64)], closed: bool) -> Result<Path, PathError> {
    let speed = |i: usize, t: f64| sx.eval(i, t).1.hypot(sy.eval(i, t).1);
    let arc = |i: usize, t0: f64, t1: f64| {
        let (mid, half) = ((t0 + t1) / 2.0, (t1 - t0) / 2.0);
        GAUSS.iter().map(|(x, w)| w * speed(i, mid + half * x)).sum::<f64>() * half
    };
    let length = fine[fine.len() - 1].2;
    super::check_length(length)?;
    let n = sample_count(length);
    let ds = length / (n - 1) as f64;
    let mut path = Path::with_capacity(ds, n, closed);
    let mut j = 0;
    let mut psi_prev: Option<f64> = None;
    for k in 0..n {
        let s = (k as f64 * ds).min(length);
        while j + 2 < fine.len() && fine[j + 1].2 < s {
            j += 1;
        }
        // Between fine[j] and fine[j + 1]: same segment as fine[j + 1].
        let (seg, t_hi, s_hi) = fine[j + 1];
        let (t_lo, s_lo) = if fine[j].0 == seg { (fine[j].1, fine[j].2) } else { (0.0, fine[j].2) };
        let mut t = t_lo + (t_hi - t_lo) * ((s - s_lo) / (s_hi - s_lo).max(1e-300)).clamp(0.0, 1.0);
        for _ in 0..3 {
            t += (s - (s_lo + arc(seg, t_lo, t))) / speed(seg, t).max(1e-12);
        }
        let (x, dx, ddx) = sx.eval(seg, t);
        let (y, dy, ddy) = sy.eval(seg, t);
        let mut psi = dy.atan2(dx);
        if let Some(p) = psi_prev {
            psi = p + super::wrap_angle(psi - p);
        }
        psi_prev = Some(psi);
        let kappa = (dx * ddy - dy * ddx) / dx.hypot(dy).powi(3);
        path.push(x, y, psi, kappa);
    }
    Ok(path)
}
