//! ISO 3888-1 and ISO 3888-2, the double lane change: the lanekeeping driver
//! through the cones (`path::lane_change`) at a given entry speed: pass if
//! no cone is hit and the course is completed; then the fastest entry speed
//! that passes, by bisection to 1 km/h.
//!
//! With the constant-speed bicycle the speed holds through the course; with
//! `simulation.longitudinal = true` and no torques the car is released at
//! the entry and coasts, as ISO 3888-2 drives it.

use crate::analysis::path_tracking::PathTracking;
use crate::path::lane_change::LaneChange;
use crate::{Driver, Feedforward, History, Initial, Lanekeeping, ParamError, Simulation, Simulator, Speed, Vehicle};
use std::sync::Arc;

/// One run through the course.
#[derive(Clone, Debug)]
pub struct CourseRun {
    /// Entry speed, m/s.
    pub speed: f64,
    /// Cones the body touched.
    pub cones_hit: usize,
    /// Largest |e| from the centre line, m.
    pub max_abs_e: f64,
    /// The course's end reached.
    pub completed: bool,
    /// Why the run stopped early, if it did.
    pub error: Option<String>,
    /// The history.
    pub history: History,
}

impl CourseRun {
    /// No cone hit, the end reached, no failure.
    pub fn pass(&self) -> bool {
        self.cones_hit == 0 && self.completed && self.error.is_none()
    }
}

/// The test's result.
#[derive(Clone, Debug)]
pub struct LaneChangeResult {
    /// Which course.
    pub course: LaneChange,
    /// The run at the test speed.
    pub at_speed: CourseRun,
    /// The fastest entry speed that passes, m/s (None if none from 10 km/h).
    pub fastest_pass: Option<f64>,
    /// Every run of the search, by speed.
    pub search: Vec<CourseRun>,
}

/// One run of `vehicle` through `course` entering at `speed` (m/s), driven
/// by `driver`'s law if it is lanekeeping, else default lanekeeping.
pub fn run_course(
    vehicle: &Vehicle,
    base: &Simulation,
    driver: &Driver,
    course: LaneChange,
    speed: f64,
) -> Result<CourseRun, ParamError> {
    let width = vehicle.width.ok_or(ParamError::Missing {
        key: "vehicle.width",
        needed_by: format!("the {} course", course.name()),
        what: "the body width the lanes are built from, m",
    })?;
    let path = Arc::new(course.path(width).map_err(|e| ParamError::Controller(e.to_string()))?);
    // Released at the entry in a longitudinal run: Ux a state, no torque.
    let simulation = Simulation {
        longitudinal: base.longitudinal,
        path: Some(path.clone()),
        path_states: base.path_states,
        ..base.experiment(Speed::Constant(speed), path.length() / speed + 1.0)
    };
    let law = driver.steer_as::<Lanekeeping>().map_or_else(
        || Lanekeeping::new(Lanekeeping::K_LK, Lanekeeping::X_LA, Feedforward::Fiala),
        |l| Lanekeeping::new(l.k_lk, l.x_la, l.feedforward).with_limits(l.delta_max, l.delta_rate_max),
    );
    let initial = Initial { ux: Some(speed), ..Initial::default() };
    let sim = Simulator::new(vehicle.clone(), simulation, Driver::steering(law), initial)?;
    let mut history = History::new();
    let error = sim.run(&mut history).err().map(|e| e.to_string());
    let tracking = PathTracking::of(&history, &path, vehicle, error.is_none());
    Ok(CourseRun {
        speed,
        cones_hit: tracking.as_ref().and_then(|p| p.cones_hit).unwrap_or(0),
        max_abs_e: tracking.as_ref().map_or(f64::NAN, |p| p.max_abs_e),
        completed: tracking.is_some_and(|p| p.completed),
        error,
        history,
    })
}

/// The test at `speed` (m/s) and the fastest passing entry speed: bisection
/// between 10 km/h (or the last pass) and the first failure found doubling
/// up from the test speed, to 1 km/h.
pub fn lane_change(
    vehicle: &Vehicle,
    base: &Simulation,
    driver: &Driver,
    course: LaneChange,
    speed: f64,
) -> Result<LaneChangeResult, ParamError> {
    let at_speed = run_course(vehicle, base, driver, course, speed)?;
    let mut search = Vec::new();
    let (mut lo, mut hi) = if at_speed.pass() { (Some(speed), None) } else { (None, Some(speed)) };
    while hi.is_none() {
        let v = lo.unwrap_or(speed) * 1.5;
        let run = run_course(vehicle, base, driver, course, v)?;
        if run.pass() && v < 100.0 {
            lo = Some(v)
        } else {
            hi = Some(v)
        }
        search.push(run);
    }
    if lo.is_none() {
        let slow = run_course(vehicle, base, driver, course, 10.0 / 3.6)?;
        let pass = slow.pass();
        search.push(slow);
        if !pass {
            return Ok(LaneChangeResult { course, at_speed, fastest_pass: None, search });
        }
        lo = Some(10.0 / 3.6);
    }
    let (mut lo, mut hi) = (lo.unwrap_or(0.0), hi.unwrap_or(0.0));
    while hi - lo > 1.0 / 3.6 {
        let mid = 0.5 * (lo + hi);
        let run = run_course(vehicle, base, driver, course, mid)?;
        if run.pass() {
            lo = mid
        } else {
            hi = mid
        }
        search.push(run);
    }
    search.sort_by(|a, b| a.speed.total_cmp(&b.speed));
    Ok(LaneChangeResult { course, at_speed, fastest_pass: Some(lo), search })
}
