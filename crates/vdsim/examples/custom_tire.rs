//! A tire model written outside vdsim, run through vdsim's loop.
//!
//! A saturating tire in one line: Fy = -mu Fz tanh(Ca alpha / (mu Fz)),
//! Fx = mu Fz tanh(Cx kappa / (mu Fz)) (N). At small slip it is the linear
//! tire (slope -Ca), at large slip it tends to -mu Fz. Handed to the
//! simulator with `Simulator::with_tire`, it runs through the same blocks,
//! integrators, history and checks as the built-in models.
//!
//! `cargo run -p vdsim --example custom_tire`

use std::sync::Arc;
use vdsim::{
    Driver, History, Initial, PerWheel, Simulation, Simulator, StepSteer, Tire, TireModel, TireParams, Vehicle, Wheel,
};

/// The tanh tire, with each wheel's parameters from the vehicle.
#[derive(Debug)]
struct TanhTire {
    params: PerWheel<TireParams>,
}

impl Tire for TanhTire {
    fn name(&self) -> &str {
        "tanh"
    }

    fn forces(&self, wheel: Wheel, alpha: f64, kappa: f64, fz: f64) -> (f64, f64) {
        let p = &self.params[wheel];
        let limit = p.mu_peak * fz.max(0.0); // N
        if limit == 0.0 {
            return (0.0, 0.0);
        }
        (limit * (p.cx * kappa / limit).tanh(), -limit * (p.ca * alpha / limit).tanh())
    }
}

/// Final yaw rate (rad/s) and peak lateral acceleration (m/s^2) of a step
/// steer of `deg` degrees with `tire`, or with the built-in `model`.
fn step(deg: f64, tire: Option<Arc<dyn Tire>>, model: TireModel) -> Result<(f64, f64), vdsim::Error> {
    let driver = Driver::steering(StepSteer { delta0: 0.0, deltaf: deg.to_radians(), steertime: 0.1 });
    let simulation = Simulation { tmodel: model, ..Simulation::default() };
    let mut sim = Simulator::new(Vehicle::handout(), simulation, driver, Initial::default())?;
    if let Some(tire) = tire {
        sim = sim.with_tire(tire)?;
    }
    let mut history = History::new();
    sim.run(&mut history)?;
    let r = history.column("r").expect("r");
    let ay = history.column("ay").expect("ay");
    Ok((r[r.len() - 1], ay.iter().fold(0.0f64, |m, a| m.max(a.abs()))))
}

fn main() -> Result<(), vdsim::Error> {
    let tanh: Arc<dyn Tire> = Arc::new(TanhTire { params: TireParams::per_wheel(&Vehicle::handout()) });
    println!("step steer at 20 m/s: final yaw rate r [rad/s] and peak |ay| [m/s^2]");
    println!("{:>8} {:>20} {:>20} {:>20}", "steer", "linear", "fiala", "tanh (this example)");
    for deg in [0.5, 2.0, 4.0, 6.0] {
        let lin = step(deg, None, TireModel::Linear)?;
        let fia = step(deg, None, TireModel::Fiala)?;
        let own = step(deg, Some(tanh.clone()), TireModel::Linear)?;
        let cell = |(r, ay): (f64, f64)| format!("{r:>9.5} {ay:>9.3}");
        println!("{:>6} deg {:>20} {:>20} {:>20}", deg, cell(lin), cell(fia), cell(own));
        if deg == 0.5 {
            // Small slip: the tanh tire is the linear tire.
            assert!((own.0 - lin.0).abs() < 1e-2 * lin.0.abs(), "{own:?} vs {lin:?}");
        }
    }
    Ok(())
}
