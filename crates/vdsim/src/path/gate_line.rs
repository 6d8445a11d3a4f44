//! The reference line through a course of lanes (the cones of ISO 3888):
//! the path N(E) of the least peak curvature that keeps a vehicle's body,
//! a rectangle, inside every lane with a margin, found by a quadratic
//! program (the `clarabel` interior-point solver).
//!
//! The line is sampled at a uniform spacing h in E: unknowns N_0 .. N_n and
//! the peak curvature z. With small slopes the curvature at sample j is the
//! second difference kappa_j = (N_{j+1} - 2 N_j + N_{j-1}) / h^2, and the
//! program is
//!
//! ```text
//! minimise   z + lambda h sum_j kappa_j^2            (lambda small: it only picks the
//!                                                     smoothest of the least-peak lines)
//! subject to -z <= kappa_j <= z                       every j
//!            |kappa_{j+1} - kappa_j| <= 2 z h / l     (a full reversal takes at least
//!                                                     the transition length l)
//!            N_0 = N_1 = centre of the first lane      (enters centred and straight)
//!            N_n = N_{n-1}                             (leaves straight)
//!            lo + c_j + margin <= N_j + (E - E_j)(sigma_j - c_beta kappa_j) <= hi - c_j - margin
//!                for every lane [E_a, E_b] x [lo, hi] and CG sample j whose body
//!                reaches into it, at both ends E of the overlap
//! ```
//!
//! with sigma_j = (N_{j+1} - N_{j-1}) / 2h the line's slope at j. The body's
//! axis is turned from the line's tangent by the sideslip beta = c_beta
//! kappa (the heading is the direction of travel less beta; for the linear
//! bicycle in a steady turn c_beta = b - m a Ux^2 / (L C_r), see
//! [`LineSettings::sideslip`]), so N_j + (E - E_j)(sigma_j - c_beta kappa_j) is
//! the axis at E, and c_j = (w/2) sqrt(1 + sigma_j^2) the half-width of the
//! body's cross-section at a fixed E. The body reaches from E_j + rear -
//! (w/2)|sigma_j| to E_j + front + (w/2)|sigma_j|: a parallelogram that holds
//! the rotated rectangle, so the constraints are conservative. c_j and the
//! reach depend on the slopes; the program is solved three times, each with
//! the slopes of the last.
//!
//! The least peak curvature with no margin, no transition and no sideslip
//! gives the course's quasi-steady speed bound for a point mass with the
//! body's size: v = sqrt(a_y,max / kappa_max).

use super::PathError;
use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettingsBuilder, DefaultSolver, IPSolver, NonnegativeConeT, SolverStatus, SupportedConeT, ZeroConeT,
};

/// A lane of a course: the rectangle the body must stay in while any of it
/// is between `east.0` and `east.1`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LaneBox {
    /// The lane's start and end along E, m.
    pub east: (f64, f64),
    /// Its right and left edges (least and largest N), m.
    pub north: (f64, f64),
}

/// A vehicle's body seen from above: a rectangle on its x axis.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Body {
    /// The rear end's x from the CG, m (negative).
    pub rear: f64,
    /// The front end's x from the CG, m.
    pub front: f64,
    /// Width, m.
    pub width: f64,
}

/// What the line is asked for besides the lanes and the body.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LineSettings {
    /// Clearance between the body and every lane edge, m.
    pub margin: f64,
    /// Spacing of the samples along E, m.
    pub spacing: f64,
    /// The least length over which the curvature may reverse fully (from
    /// +kappa_max to -kappa_max), m; 0 for no limit.
    pub transition: f64,
    /// c_beta, m: the sideslip (rad) per curvature (1/m) that turns the body
    /// from the line's tangent; 0 for a body aligned with its path.
    pub sideslip: f64,
}

impl LineSettings {
    /// The pure geometry: no margin, no transition, no sideslip, 0.25 m samples.
    pub const GEOMETRY: LineSettings = LineSettings { margin: 0.0, spacing: 0.25, transition: 0.0, sideslip: 0.0 };
}

/// The least-curvature line through a course.
#[derive(Clone, Debug, PartialEq)]
pub struct GateLine {
    /// E of the samples, m (uniform spacing).
    pub east: Vec<f64>,
    /// N of the samples, m.
    pub north: Vec<f64>,
    /// The peak |curvature|, 1/m (the second differences').
    pub peak_curvature: f64,
    /// What it was asked for.
    pub settings: LineSettings,
}

/// Passes of the program, each with the slopes of the one before.
const PASSES: usize = 3;

/// The least-peak-curvature line through `lanes` (in order along E, the
/// first where the line begins, the last where it ends) for `body`, as
/// `settings` ask (see the module).
pub fn least_curvature_line(lanes: &[LaneBox], body: &Body, settings: &LineSettings) -> Result<GateLine, PathError> {
    check(lanes, body, settings)?;
    let (e0, e1) = (lanes[0].east.0, lanes[lanes.len() - 1].east.1);
    let n = ((e1 - e0) / settings.spacing).ceil() as usize;
    let h = (e1 - e0) / n as f64;
    let east: Vec<f64> = (0..=n).map(|j| e0 + j as f64 * h).collect();
    let start = 0.5 * (lanes[0].north.0 + lanes[0].north.1);
    let mut slopes = vec![0.0; n + 1];
    let mut north = Vec::new();
    for _ in 0..PASSES {
        north = solve(&Problem { lanes, body, settings, east: &east, h, start }, &slopes)?;
        slopes = slope(&north, h);
    }
    let peak_curvature =
        (1..n).map(|j| ((north[j + 1] - 2.0 * north[j] + north[j - 1]) / (h * h)).abs()).fold(0.0, f64::max);
    Ok(GateLine { east, north, peak_curvature, settings: *settings })
}

fn check(lanes: &[LaneBox], body: &Body, s: &LineSettings) -> Result<(), PathError> {
    let bad = |what: &'static str, value: f64, requirement: &'static str| {
        Err(PathError::OutOfRange { what, value, requirement })
    };
    if lanes.is_empty() {
        return bad("lanes", 0.0, "at least one lane");
    }
    if !(s.spacing.is_finite() && s.spacing > 0.0) {
        return bad("spacing", s.spacing, "finite and > 0 (m)");
    }
    if !(s.margin.is_finite() && s.margin >= 0.0) {
        return bad("margin", s.margin, "finite and >= 0 (m)");
    }
    if !(s.transition.is_finite() && s.transition >= 0.0) {
        return bad("transition", s.transition, "finite and >= 0 (m)");
    }
    if !s.sideslip.is_finite() {
        return bad("sideslip per curvature", s.sideslip, "finite (m)");
    }
    if !(body.width.is_finite() && body.width > 0.0 && body.rear <= 0.0 && body.front >= 0.0) {
        return bad("body width", body.width, "finite and > 0 (m), with the rear behind and the front ahead of the CG");
    }
    let span = lanes[lanes.len() - 1].east.1 - lanes[0].east.0;
    if !(span.is_finite() && span > 4.0 * s.spacing) || span / s.spacing > 1e5 {
        return bad("course length", span, "longer than four samples and at most 1e5 samples");
    }
    for lane in lanes {
        let room = lane.north.1 - lane.north.0 - body.width - 2.0 * s.margin;
        if !(lane.east.1 > lane.east.0 && room >= 0.0) {
            return bad(
                "lane width less the body and margins",
                room,
                ">= 0 (m): the body, with its margin on each side, must fit every lane",
            );
        }
    }
    Ok(())
}

/// The slope at every sample: central differences, one-sided at the ends.
fn slope(north: &[f64], h: f64) -> Vec<f64> {
    let n = north.len() - 1;
    (0..=n)
        .map(|j| match j {
            0 => (north[1] - north[0]) / h,
            j if j == n => (north[n] - north[n - 1]) / h,
            j => (north[j + 1] - north[j - 1]) / (2.0 * h),
        })
        .collect()
}

/// Rows of a sparse matrix, built as triplets.
#[derive(Default)]
struct Rows {
    i: Vec<usize>,
    j: Vec<usize>,
    v: Vec<f64>,
    b: Vec<f64>,
}

impl Rows {
    /// Adds the row sum(coef x) + s = rhs.
    fn push(&mut self, terms: &[(usize, f64)], rhs: f64) {
        let row = self.b.len();
        for &(j, v) in terms {
            self.i.push(row);
            self.j.push(j);
            self.v.push(v);
        }
        self.b.push(rhs);
    }
}

/// The data of one program.
struct Problem<'a> {
    lanes: &'a [LaneBox],
    body: &'a Body,
    settings: &'a LineSettings,
    east: &'a [f64],
    h: f64,
    start: f64,
}

/// The second difference around sample `c` (1 <= c <= n - 1) at spacing
/// `h`: the curvature kappa_c = (N_{c+1} - 2 N_c + N_{c-1}) / h^2.
fn second(c: usize, h: f64) -> [(usize, f64); 3] {
    let h2 = h * h;
    [(c + 1, 1.0 / h2), (c, -2.0 / h2), (c - 1, 1.0 / h2)]
}

/// The program's rows without the lanes: the equalities (the start and the
/// straight ends) and the curvature bounds |kappa_j| <= z, with, over a
/// transition, |kappa_{j+1} - kappa_j| <= 2 z h / l (third differences).
fn curvature_rows(pb: &Problem) -> (Rows, Rows) {
    let (n, h, s) = (pb.east.len() - 1, pb.h, pb.settings);
    let z = n + 1; // the index of z
    let mut eq = Rows::default();
    eq.push(&[(0, 1.0)], pb.start);
    eq.push(&[(1, 1.0), (0, -1.0)], 0.0);
    eq.push(&[(n, 1.0), (n - 1, -1.0)], 0.0);
    let mut le = Rows::default();
    for j in 1..n {
        let k = second(j, h);
        le.push(&[k[0], k[1], k[2], (z, -1.0)], 0.0);
        le.push(&[(k[0].0, -k[0].1), (k[1].0, -k[1].1), (k[2].0, -k[2].1), (z, -1.0)], 0.0);
    }
    if s.transition > 0.0 {
        let (rate, h2) = (2.0 * h / s.transition, h * h);
        for j in 1..n - 1 {
            let third = [(j + 2, 1.0 / h2), (j + 1, -3.0 / h2), (j, 3.0 / h2), (j - 1, -1.0 / h2)];
            let neg = third.map(|(k, v)| (k, -v));
            le.push(&[third[0], third[1], third[2], third[3], (z, -rate)], 0.0);
            le.push(&[neg[0], neg[1], neg[2], neg[3], (z, -rate)], 0.0);
        }
    }
    (eq, le)
}

/// The lanes' rows: the body's edges, turned by the line's slope and the
/// sideslip, inside every lane it overlaps, with the margin; `slopes` the
/// last pass's (for the half-widths and the body's reach).
fn lane_rows(pb: &Problem, slopes: &[f64], le: &mut Rows) {
    let (east, h, s, body) = (pb.east, pb.h, pb.settings, pb.body);
    let n = east.len() - 1;
    for (j, (&ej, &sigma)) in east.iter().zip(slopes).enumerate() {
        let half = 0.5 * body.width * (1.0 + sigma * sigma).sqrt();
        let reach = 0.5 * body.width * sigma.abs();
        let (from, to) = (ej + body.rear - reach, ej + body.front + reach);
        // The axis at E: N_j + (E - E_j)(sigma_j - c_beta kappa_j), sigma_j
        // from the neighbours, kappa_j the second difference (the nearest
        // inner one at the ends).
        let (back, ahead, width) = match j {
            0 => (0, 1, h),
            j if j == n => (n - 1, n, h),
            j => (j - 1, j + 1, 2.0 * h),
        };
        let curvature = second(j.clamp(1, n - 1), h);
        for lane in pb.lanes {
            let (a, b) = (from.max(lane.east.0), to.min(lane.east.1));
            if a > b {
                continue;
            }
            for e in [a, b] {
                let d = e - ej;
                let mut axis = vec![(j, 1.0), (ahead, d / width), (back, -d / width)];
                axis.extend(curvature.iter().map(|&(k, v)| (k, -d * s.sideslip * v)));
                let neg: Vec<(usize, f64)> = axis.iter().map(|&(k, v)| (k, -v)).collect();
                le.push(&axis, lane.north.1 - half - s.margin);
                le.push(&neg, -(lane.north.0 + half + s.margin));
            }
        }
    }
}

/// The objective's quadratic part: lambda h sum kappa^2 = 1/2 x' P x, P =
/// 2 lambda h D'D (its upper triangle), lambda = 1e-2 / the course's length.
fn smoothing(pb: &Problem, vars: usize) -> CscMatrix<f64> {
    let (east, h) = (pb.east, pb.h);
    let n = east.len() - 1;
    let weight = 2.0 * (1e-2 / (east[n] - east[0])) * h;
    let mut p = std::collections::BTreeMap::<(usize, usize), f64>::new();
    for j in 1..n {
        let row = second(j, h);
        for &(r, vr) in &row {
            for &(c, vc) in &row {
                if r <= c {
                    *p.entry((c, r)).or_default() += weight * vr * vc;
                }
            }
        }
    }
    let (pc, pr): (Vec<usize>, Vec<usize>) = p.keys().copied().unzip();
    let pv: Vec<f64> = p.values().copied().collect();
    CscMatrix::new_from_triplets(vars, vars, pr, pc, pv)
}

/// One pass: the program with the slopes (for the half-widths and the
/// body's reach) of the last pass. Returns N.
fn solve(pb: &Problem, slopes: &[f64]) -> Result<Vec<f64>, PathError> {
    let n = pb.east.len() - 1;
    let vars = n + 2; // N_0..N_n, then z
    // Equalities first (the zero cone), then the inequalities.
    let (eq, mut le) = curvature_rows(pb);
    lane_rows(pb, slopes, &mut le);
    let m_eq = eq.b.len();
    let m = m_eq + le.b.len();
    let (mut ri, mut rj, mut rv, mut b) = (eq.i, eq.j, eq.v, eq.b);
    ri.extend(le.i.iter().map(|r| r + m_eq));
    rj.extend(le.j);
    rv.extend(le.v);
    b.extend(le.b);
    let a = CscMatrix::new_from_triplets(m, vars, ri, rj, rv);
    let p = smoothing(pb, vars);
    let mut q = vec![0.0; vars];
    q[n + 1] = 1.0;
    let cones: [SupportedConeT<f64>; 2] = [ZeroConeT(m_eq), NonnegativeConeT(m - m_eq)];
    let options = DefaultSettingsBuilder::default().verbose(false).max_iter(200).build().expect("valid settings");
    let infeasible = || PathError::OutOfRange {
        what: "lanes",
        value: pb.lanes.len() as f64,
        requirement: "a course some line can drive with the body inside every lane",
    };
    let mut solver = DefaultSolver::new(&p, &q, &a, &b, &cones, options).map_err(|_| infeasible())?;
    solver.solve();
    match solver.solution.status {
        SolverStatus::Solved | SolverStatus::AlmostSolved => Ok(solver.solution.x[..=n].to_vec()),
        _ => Err(infeasible()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two long lanes of equal width W, the second's centre D to the left of
    /// the first's, a gap G between them; a body of width w and no length.
    /// Each lane leaves s = (W - w)/2 - margin of room each side. The least
    /// peak-curvature line (small slopes: N'' = +-kappa) is the S of two
    /// parabolic arcs from N = -s (level) to N = D + s (level), inflecting at
    /// the gap's middle: kappa H^2 = D + 2 s over each half H, and the lane
    /// edges touched at the gap's ends, N(-G/2 from the middle) = s, which
    /// gives D/2 - s = (D + 2s)(q/2 - q^2/8) with q = G/H. With s = 0:
    /// kappa = 4 D / G^2.
    fn single_offset(d: f64, g: f64, lane: f64, w: f64, margin: f64) -> (f64, f64) {
        let lanes = [
            LaneBox { east: (0.0, 60.0), north: (-lane / 2.0, lane / 2.0) },
            LaneBox { east: (60.0 + g, 120.0 + g), north: (d - lane / 2.0, d + lane / 2.0) },
        ];
        let body = Body { rear: 0.0, front: 0.0, width: w };
        let line =
            least_curvature_line(&lanes, &body, &LineSettings { margin, spacing: 0.1, ..LineSettings::GEOMETRY })
                .unwrap();
        let s = (lane - w) / 2.0 - margin;
        // q from (D + 2s) q^2 / 8 - (D + 2s) q / 2 + (D/2 - s) = 0, the smaller root.
        let (qa, qb, qc) = ((d + 2.0 * s) / 8.0, -(d + 2.0 * s) / 2.0, d / 2.0 - s);
        let q = (-qb - (qb * qb - 4.0 * qa * qc).sqrt()) / (2.0 * qa);
        let half = g / q;
        ((d + 2.0 * s) / (half * half), line.peak_curvature)
    }

    #[test]
    fn a_single_offset_has_the_hand_solved_curvature() {
        // Hardly any room in the lanes (1 cm each side). Even that lets the
        // arcs reach well into the lanes (q = 2 - 4 sqrt(s/D) for small s):
        // kappa is 35% below the no-room 4 D / G^2.
        let (want, got) = single_offset(1.0, 30.0, 2.0, 1.98, 0.0);
        assert!(want < 0.7 * 4.0 / 900.0, "{want}");
        assert!((got - want).abs() < 0.01 * want, "{got} against {want}");
        // Room in the lanes, and a margin that takes some of it back.
        let (want, got) = single_offset(1.5, 25.0, 2.6, 2.0, 0.1);
        assert!((got - want).abs() < 0.01 * want, "{got} against {want}");
        let (wider, _) = single_offset(1.5, 25.0, 2.6, 2.0, 0.0);
        assert!(wider < want, "a margin costs curvature");
    }

    #[test]
    fn the_body_stays_in_every_lane_with_its_margin() {
        // A length: the body's ends, not only its CG, must stay in.
        let lanes = [
            LaneBox { east: (0.0, 15.0), north: (-1.2, 1.2) },
            LaneBox { east: (45.0, 70.0), north: (1.0, 4.0) },
            LaneBox { east: (95.0, 110.0), north: (-1.2, 1.8) },
        ];
        let body = Body { rear: -2.2, front: 2.4, width: 1.8 };
        let line = least_curvature_line(
            &lanes,
            &body,
            &LineSettings { margin: 0.05, transition: 8.0, ..LineSettings::GEOMETRY },
        )
        .unwrap();
        let slopes = slope(&line.north, line.east[1] - line.east[0]);
        for (j, (&e, &n)) in line.east.iter().zip(&line.north).enumerate() {
            let psi = slopes[j].atan();
            // The rectangle's corners, rotated.
            for (x, y) in [(body.rear, -0.9), (body.rear, 0.9), (body.front, -0.9), (body.front, 0.9)] {
                let (ce, cn) = (e + x * psi.cos() - y * psi.sin(), n + x * psi.sin() + y * psi.cos());
                for lane in &lanes {
                    if ce >= lane.east.0 && ce <= lane.east.1 {
                        assert!(
                            cn >= lane.north.0 + 0.05 - 1e-6 && cn <= lane.north.1 - 0.05 + 1e-6,
                            "corner ({ce}, {cn}) of the body at E = {e} leaves lane {lane:?}"
                        );
                    }
                }
            }
        }
        assert!(line.north[0].abs() < 1e-6 && line.peak_curvature > 0.0);
    }

    #[test]
    fn a_body_wider_than_a_lane_is_refused() {
        let lanes = [LaneBox { east: (0.0, 10.0), north: (-1.0, 1.0) }];
        let body = Body { rear: -1.0, front: 1.0, width: 2.1 };
        let err = least_curvature_line(&lanes, &body, &LineSettings::GEOMETRY).unwrap_err();
        assert!(err.to_string().contains("must fit every lane"), "{err}");
    }
}
