//! The J-turn: a fast steer step at speed with load transfer, to see whether
//! and when a wheel lifts (NHTSA's rollover-resistance manoeuvre, as commonly
//! described: 1000 deg/s of handwheel to 8 times the angle of 0.3 g of steady
//! lateral acceleration, held).
//!
//! The angle for 0.3 g comes from a slowly increasing steer at the test
//! speed with the config's tires (13.5 deg/s of handwheel, ay regressed on
//! the handwheel angle over 0.1 g to 0.375 g, as FMVSS 126's S7.6 finds A);
//! a vehicle that never reaches 0.3 g cannot do the test
//! ([`TestError::Unreachable`]). The run uses the config's vehicle
//! and tire models with `loads = "transfer"` (needs `vehicle.h` and `d`).
//! Metrics: the time and wheel of the first lift (its normal load reaching
//! 0), the peak lateral acceleration and the peak sideslip.

use super::TestError;
use super::sine_dwell::{SineDwellSettings, find_a};
use vdsim::{
    DataSteer, Driver, History, Initial, LoadModel, ParamError, Simulation, Simulator, Speed, Table1D, Vehicle, Wheel,
};

/// Settings of the J-turn.
#[derive(Clone, Debug, PartialEq)]
pub struct JTurnSettings {
    /// Speed, m/s. Default 80 km/h.
    pub speed: f64,
    /// Handwheel rate, rad/s. Default 1000 deg/s.
    pub rate: f64,
    /// The step as a multiple of the 0.3 g angle. Default 8.
    pub multiple: f64,
    /// When the steer begins, s. Default 0.5.
    pub steertime: f64,
    /// How long after the steer begins the run goes on, s. Default 3.
    pub hold: f64,
}

impl Default for JTurnSettings {
    fn default() -> Self {
        JTurnSettings { speed: 80.0 / 3.6, rate: 1000f64.to_radians(), multiple: 8.0, steertime: 0.5, hold: 3.0 }
    }
}

/// The J-turn's result.
#[derive(Clone, Debug)]
pub struct JTurnResult {
    /// Road-wheel angle of 0.3 g (slowly increasing steer), rad.
    pub delta_03g: f64,
    /// Road-wheel step, rad.
    pub amplitude: f64,
    /// Time (s) and wheel of the first lift, if a wheel lifted.
    pub lift: Option<(f64, Wheel)>,
    /// Peak |ay|, m/s^2.
    pub peak_ay: f64,
    /// Peak |beta|, rad.
    pub peak_beta: f64,
    /// Why the run stopped early, if it did.
    pub error: Option<String>,
    /// The history.
    pub history: History,
    /// The settings used.
    pub settings: JTurnSettings,
}

/// The first time (s) a wheel's normal load reaches 0 in `history`, and the
/// wheel.
pub fn first_lift(history: &History) -> Option<(f64, Wheel)> {
    let t = history.column("t")?;
    Wheel::ALL
        .iter()
        .filter_map(|&w| {
            let fz = history.column(&format!("Fz_{}", w.name()))?;
            fz.iter().position(|&f| f <= 0.0).map(|k| (t[k], w))
        })
        .min_by(|a, b| a.0.total_cmp(&b.0))
}

/// The J-turn of `vehicle` with the models of `base` (handwheel rate through
/// `vehicle.steering_ratio`).
pub fn j_turn(vehicle: &Vehicle, base: &Simulation, s: &JTurnSettings) -> Result<JTurnResult, TestError> {
    let ratio = vehicle.steering_ratio_for("the J-turn")?;
    let ramp = SineDwellSettings { speed: s.speed, ..SineDwellSettings::default() };
    let (a, ramp_history) = find_a(vehicle, base, &ramp, 1.0)?;
    let Some(a) = a else {
        let reached = ramp_history.column("ay").map_or(0.0, |c| c.iter().fold(0.0f64, |m, x| m.max(*x)));
        return Err(TestError::Unreachable {
            test: "the J-turn",
            needed: format!("0.3 g ({:.3} m/s^2) of lateral acceleration at {:.1} km/h", 0.3 * base.g, s.speed * 3.6),
            reached: format!("{reached:.3} m/s^2 in the slowly increasing steer"),
        });
    };
    let delta_03g = a / ratio;
    let amplitude = s.multiple * delta_03g;
    let t1 = s.steertime + amplitude * ratio / s.rate;
    let t_end = s.steertime + s.hold;
    let table = Table1D::new(vec![0.0, s.steertime, t1, t_end.max(t1 + 0.1)], vec![0.0, 0.0, amplitude, amplitude])
        .map_err(|source| ParamError::Table { key: "J-turn steer".into(), source })?;
    let simulation = Simulation {
        loads: LoadModel::Transfer,
        longitudinal: base.longitudinal,
        ..base.experiment(Speed::Constant(s.speed), t_end.max(t1 + 0.1))
    };
    let initial = Initial { ux: Some(s.speed), ..Initial::default() };
    let sim = Simulator::new(vehicle.clone(), simulation, Driver::steering(DataSteer { table }), initial)?;
    let mut history = History::new();
    let error = sim.run(&mut history).err().map(|e| e.to_string());
    let peak = |name: &str| history.column(name).map_or(0.0, |c| c.iter().fold(0.0f64, |m, x| m.max(x.abs())));
    Ok(JTurnResult {
        delta_03g,
        amplitude,
        lift: first_lift(&history),
        peak_ay: peak("ay"),
        peak_beta: peak("beta"),
        error,
        history,
        settings: s.clone(),
    })
}
