//! Racing lines on a closed track: the shortest, the minimum-curvature and
//! the minimum-time line (programs on the offsets of the centre line's
//! stations, [`shortest`], [`min_curvature`], [`min_time`]), and the lap a
//! car drives on each (the quasi-steady lap simulation of [`crate::lap`]).
//!
//! The line keeps half of `width_opt` (m) from each edge: the car's width
//! plus a margin (TUM's optimiser uses 3.4 m for its 2 m car). Its stations
//! are the centre line's every `spacing` m (3 m, as the optimiser's
//! `stepsize_reg`); the line is the periodic cubic spline through the
//! offset points ([`ring`]), sampled every `output_spacing` m of its own
//! arc length for the lap.

pub mod min_curvature;
pub mod min_time;
pub mod qp;
pub mod reference;
pub mod ring;
pub mod shortest;

use crate::lap::{LapCar, LapProfile, lap_profile};
use reference::Reference;
use ring::Ring;
use thiserror::Error;
use vdsim::display::short;
use vdsim::path::track::Track;
use vdsim::{Path, PathError};

/// How the line is chosen.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Method {
    /// The shortest line inside the room.
    Shortest,
    /// The line of least integrated squared curvature.
    MinCurvature,
    /// The line of the quickest lap for the car (from the
    /// minimum-curvature line).
    MinTime,
}

impl Method {
    /// Names, as `--method` takes them.
    pub const CHOICES: [(&'static str, Method); 3] =
        [("shortest", Method::Shortest), ("min-curvature", Method::MinCurvature), ("min-time", Method::MinTime)];

    /// Its name.
    pub fn name(self) -> &'static str {
        match self {
            Method::Shortest => "shortest",
            Method::MinCurvature => "min-curvature",
            Method::MinTime => "min-time",
        }
    }
}

/// The settings of an optimisation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RacelineSettings {
    /// Width the line keeps clear, m: half of it from each edge.
    pub width_opt: f64,
    /// Spacing of the stations along the centre line, m.
    pub spacing: f64,
    /// Spacing of the line's samples for the lap and the output, m.
    pub output_spacing: f64,
    /// Most programs.
    pub max_iterations: usize,
    /// Stop when the line's curvature is within this of what the program
    /// minimised (min-curvature, 1/m), or its length changes by less
    /// (shortest, m).
    pub tolerance: f64,
    /// Stop the minimum-time steps when one gains less than this, s.
    pub time_tolerance: f64,
}

impl RacelineSettings {
    /// The settings for a car `width` m wide: width_opt = width + 1.4 m
    /// (TUM's 3.4 m for its 2 m car), stations every 3 m, samples every
    /// 1 m, at most 30 programs, tolerance 1e-4 (1/m or m), the
    /// minimum-time steps until one gains less than 1 ms.
    pub fn for_width(width: f64) -> RacelineSettings {
        RacelineSettings {
            width_opt: width + 1.4,
            spacing: 3.0,
            output_spacing: 1.0,
            max_iterations: 30,
            tolerance: 1e-4,
            time_tolerance: 1e-3,
        }
    }
}

/// A line that cannot be found.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum RacelineError {
    /// The track is narrower than the width the line keeps clear.
    #[error(
        "the track is {} m wide at s = {} m, narrower than width_opt = {} m (the car's width and its margin): \
         give a smaller --width-opt or a wider track",
        short(*.width), short(*.s), short(*.width_opt)
    )]
    Narrow {
        /// Where, m along the centre line.
        s: f64,
        /// Its width, m.
        width: f64,
        /// The width the line keeps clear, m.
        width_opt: f64,
    },
    /// The line is for closed tracks.
    #[error("a racing line needs a closed track (closed = true): this one is open")]
    Open,
    /// The solver did not solve a program.
    #[error("the {method} program was not solved: {status}")]
    Solver {
        /// The method.
        method: &'static str,
        /// What the solver said.
        status: String,
    },
    /// The line is not a path a car can follow.
    #[error("the line is not a path: {0}")]
    Path(#[from] PathError),
}

/// What a method's programs found: the offsets at the stations, how many
/// programs, and the last convergence measure (see
/// [`RacelineSettings::tolerance`]).
#[derive(Clone, Debug, PartialEq)]
pub struct Solved {
    /// Offsets, m (positive left of the centre line).
    pub alpha: Vec<f64>,
    /// Programs solved.
    pub iterations: usize,
    /// The last convergence measure.
    pub gap: f64,
}

/// A racing line and its lap.
#[derive(Clone, Debug)]
pub struct Raceline {
    /// The method.
    pub method: Method,
    /// The line as a path (what a driver follows).
    pub path: Path,
    /// The stations' arc lengths along the centre line, m, and the line's
    /// offsets there, m (positive left).
    pub stations: (Vec<f64>, Vec<f64>),
    /// The samples: s (m along the line), E, N (m), psi (rad), K (1/m).
    pub samples: [Vec<f64>; 5],
    /// The lap on the samples.
    pub lap: LapProfile,
    /// Programs solved.
    pub iterations: usize,
    /// The last convergence measure.
    pub gap: f64,
    /// The least distance from the line to an edge over its samples, m.
    pub clearance: f64,
}

/// The line of `method` on `track` and the lap `car` drives on it.
pub fn optimise(
    track: &Track,
    car: &LapCar,
    method: Method,
    settings: &RacelineSettings,
) -> Result<Raceline, RacelineError> {
    if !track.is_closed() {
        return Err(RacelineError::Open);
    }
    let rf = Reference::new(track, settings.spacing, settings.width_opt)?;
    let solved = match method {
        Method::Shortest => shortest::solve(&rf, settings.tolerance, settings.max_iterations)?,
        Method::MinCurvature => min_curvature::solve(&rf, settings.tolerance, settings.max_iterations)?,
        Method::MinTime => {
            let start = min_curvature::solve(&rf, settings.tolerance, settings.max_iterations)?;
            min_time::solve(&rf, car, start, settings.time_tolerance, 10 * settings.max_iterations)?
        }
    };
    let mut line = line_on(track, car, settings, &rf, &solved.alpha)?;
    line.method = method;
    line.iterations = solved.iterations;
    line.gap = solved.gap;
    Ok(line)
}

/// The line through the offsets `alpha` (m, positive left) at the
/// stations of `track` (as [`optimise`] places them for `settings`) and the
/// lap `car` drives on it: for perturbation tests and for lines made
/// elsewhere. Its method reads `MinCurvature` and its iterations 0.
pub fn evaluate(
    track: &Track,
    car: &LapCar,
    settings: &RacelineSettings,
    alpha: &[f64],
) -> Result<Raceline, RacelineError> {
    line_on(track, car, settings, &Reference::new(track, settings.spacing, settings.width_opt)?, alpha)
}

/// The line through the offsets `alpha` at the stations `rf` of `track`,
/// sampled every `settings.output_spacing` m, and its lap.
fn line_on(
    track: &Track,
    car: &LapCar,
    settings: &RacelineSettings,
    rf: &Reference,
    alpha: &[f64],
) -> Result<Raceline, RacelineError> {
    let ring = Ring::new(rf.xs(alpha), rf.ys(alpha), rf.h);
    let per_segment = ((rf.h / 0.25).ceil() as usize).max(1);
    let (dx, dy) = ring.dense(per_segment);
    let path = vdsim::path::spline::through_points(&dx, &dy, true)?;
    let count = ((path.length() / settings.output_spacing).round() as usize).max(8);
    let ds = path.length() / count as f64;
    let mut samples: [Vec<f64>; 5] = Default::default();
    let mut clearance = f64::INFINITY;
    let mut hint = 0.0;
    for k in 0..count {
        let p = path.at(k as f64 * ds);
        for (column, value) in samples.iter_mut().zip([p.s, p.east, p.north, p.psi, p.kappa]) {
            column.push(value);
        }
        let (s, _, room) = track.locate(p.east, p.north, hint);
        hint = s;
        clearance = clearance.min(room);
    }
    let lap = lap_profile(car, &samples[0], &samples[4], path.length(), true, None);
    Ok(Raceline {
        method: Method::MinCurvature,
        path,
        stations: (rf.s.clone(), alpha.to_vec()),
        samples,
        lap,
        iterations: 0,
        gap: 0.0,
        clearance,
    })
}
