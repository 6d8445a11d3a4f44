//! ISO 4138, steady-state circular driving (the constant-radius method):
//! the lanekeeping driver holds a circle of 100 m radius while the speed
//! rises slowly, in both directions.
//!
//! As the standard is commonly published: the steer angle against lateral
//! acceleration at constant radius R, delta = L/R + K ay/g, so the
//! understeer gradient is K = g d(delta)/d(ay), here the slope of a line
//! fitted to delta_lf against ay over 1 to 4 m/s^2 (the linear range). The
//! speed rises as a slow ramp (`ramp`, default 0.1 m/s^2: the lateral
//! acceleration grows by less than 0.1 m/s^2 per second up to 25 m/s on the
//! 100 m circle), so each point is quasi-steady. The run ends when the car
//! leaves the path or the lateral acceleration stops growing.

use super::regression;
use std::sync::Arc;
use vdsim::{
    Driver, Feedforward, History, Initial, Lanekeeping, ParamError, Path, Simulation, Simulator, Speed, Table1D,
    Vehicle,
};

/// Settings of the test.
#[derive(Clone, Debug, PartialEq)]
pub struct ConstantRadiusSettings {
    /// Circle radius, m. Default 100.
    pub radius: f64,
    /// Speed at the start, m/s. Default 5.
    pub v_start: f64,
    /// Speed ramp, m/s^2. Default 0.1.
    pub ramp: f64,
    /// Highest speed, m/s (the run stops there). Default 60.
    pub v_end: f64,
}

impl Default for ConstantRadiusSettings {
    fn default() -> Self {
        ConstantRadiusSettings { radius: 100.0, v_start: 5.0, ramp: 0.1, v_end: 60.0 }
    }
}

/// One direction's run.
#[derive(Clone, Debug)]
pub struct CircleRun {
    /// +1 counter-clockwise (left), -1 clockwise.
    pub direction: f64,
    /// Understeer gradient, rad per g, from the fit; None if too few points.
    pub understeer_gradient: Option<f64>,
    /// Largest |ay| reached, m/s^2.
    pub peak_ay: f64,
    /// Why the run stopped before `v_end`, if it did (typically leaving the
    /// path at the limit).
    pub stop: Option<String>,
    /// The history.
    pub history: History,
}

/// The quasi-steady part of a run: after the first 3 s (the start on the
/// circle's curvature from rest in yaw) and up to the peak |ay| (past it the
/// car slides off the circle). Indices into the history.
pub fn quasi_steady(history: &History) -> std::ops::Range<usize> {
    let (Some(t), Some(ay)) = (history.column("t"), history.column("ay")) else { return 0..0 };
    let start = t.partition_point(|&x| x < 3.0);
    let peak = (0..ay.len()).max_by(|&a, &b| ay[a].abs().total_cmp(&ay[b].abs())).unwrap_or(0);
    start..(peak + 1).max(start)
}

/// The understeer gradient (rad per g) from a run at constant radius:
/// |delta_lf| against |ay| over the quasi-steady part with 1 <= |ay| <= 4
/// m/s^2, the fitted slope times g.
pub fn understeer_gradient(history: &History, g: f64) -> Option<f64> {
    let (ay, delta) = (history.column("ay")?, history.column("delta_lf")?);
    let points: Vec<(f64, f64)> = quasi_steady(history)
        .filter(|&k| ay[k].abs() >= 1.0 && ay[k].abs() <= 4.0)
        .map(|k| (ay[k].abs(), delta[k].abs()))
        .collect();
    regression(&points).map(|(_, slope)| slope * g)
}

/// Both runs (left, right) of `vehicle` with the models of `base`.
pub fn constant_radius(
    vehicle: &Vehicle,
    base: &Simulation,
    s: &ConstantRadiusSettings,
) -> Result<Vec<CircleRun>, ParamError> {
    vdsim::params::positive("radius", s.radius, "finite and > 0 (m)")?;
    vdsim::params::positive("ramp", s.ramp, "finite and > 0 (m/s^2)")?;
    let t_end = (s.v_end - s.v_start) / s.ramp;
    let speed = Table1D::new(vec![0.0, t_end], vec![s.v_start, s.v_end])
        .map_err(|source| ParamError::Table { key: "speed ramp".into(), source })?;
    let mut runs = Vec::new();
    for direction in [1.0, -1.0] {
        let path = Path::circle(direction * s.radius).map_err(|e| ParamError::Controller(e.to_string()))?;
        let simulation = Simulation {
            // Quasi-steady: 2 ms steps are plenty (and keep a 500 s history small).
            dt: base.dt.max(0.002),
            path: Some(Arc::new(path)),
            ..base.experiment(Speed::Table(speed.clone()), t_end)
        };
        let law = Lanekeeping::new(Lanekeeping::K_LK, Lanekeeping::X_LA, Feedforward::Fiala);
        let sim = Simulator::new(vehicle.clone(), simulation, Driver::steering(law), Initial::default())?;
        let mut history = History::new();
        let stop = sim.run(&mut history).err().map(|e| e.to_string());
        let peak_ay = history.column("ay").map_or(0.0, |a| a.iter().fold(0.0f64, |m, x| m.max(x.abs())));
        runs.push(CircleRun {
            direction,
            understeer_gradient: understeer_gradient(&history, base.g),
            peak_ay,
            stop,
            history,
        });
    }
    Ok(runs)
}
