//! A steering law written outside vdsim, run through vdsim's loop.
//!
//! A yaw-rate controller with integral action: it steers the front wheels so
//! that the yaw rate r follows r_ref = 0.25 rad/s from t = 0.5 s,
//!
//! ```text
//! e     = r_ref(t) - r                          (rad/s, recorded as `r_error`)
//! dz/dt = e                                     (z: the integral, rad, a state `r_error_int`)
//! delta = delta_ss + kp e + ki z                (rad, both front wheels)
//! ```
//!
//! with delta_ss the linear bicycle's steady-state steer for r_ref. The
//! integral is the controller's own continuous state: the integrator
//! integrates it with the vehicle's, and it is recorded like any other.
//!
//! `cargo run -p vdsim --example custom_steering`

use vdsim::{
    ControlInput, Driver, History, Initial, Law, Own, Part, PerWheel, Quantity, Simulation, Simulator, TireModel,
    Vehicle, Wheel, front_wheels,
};

/// Yaw-rate tracking with proportional and integral gains.
#[derive(Debug)]
struct YawRateControl {
    /// Target yaw rate after `t_on`, rad/s.
    r_ref: f64,
    /// When the target switches on, s.
    t_on: f64,
    /// Steady-state steer per unit yaw rate of the linear bicycle, rad per rad/s.
    feedforward: f64,
    /// Proportional gain, rad per rad/s.
    kp: f64,
    /// Integral gain, rad per rad.
    ki: f64,
}

impl YawRateControl {
    fn target(&self, t: f64) -> f64 {
        if t < self.t_on { 0.0 } else { self.r_ref }
    }
}

impl Part for YawRateControl {
    fn name(&self) -> &str {
        "yaw_rate_pi"
    }

    fn breakpoints(&self) -> Vec<f64> {
        vec![self.t_on]
    }

    fn states(&self) -> Vec<Quantity> {
        vec![Quantity::new("r_error_int", "rad", "integral of the yaw-rate error")]
    }

    fn signals(&self) -> Vec<Quantity> {
        vec![Quantity::new("r_error", "rad/s", "yaw-rate target minus yaw rate")]
    }
}

impl Law for YawRateControl {
    fn output(&self, input: &ControlInput<'_>, own: Own<'_>) -> PerWheel<f64> {
        let r_ref = self.target(input.t);
        let error = r_ref - input.state.r;
        own.dxdt[0] = error; // dz/dt
        own.signals[0] = error;
        front_wheels(self.feedforward * r_ref + self.kp * error + self.ki * own.x[0])
    }
}

fn main() -> Result<(), vdsim::Error> {
    let vehicle = Vehicle::handout();
    let simulation = Simulation { tmodel: TireModel::Fiala, t_end: 4.0, ..Simulation::default() };
    let ux = simulation.speed.initial();
    // The linear bicycle's steady yaw-rate gain r/delta = Ux / (L + K Ux^2)
    // (1/s), K = m (b / Caf - a / Car) / L the understeer gradient (rad per
    // m/s^2) from the axles' cornering stiffnesses (N/rad).
    let axle = |l: Wheel, r: Wheel| vehicle.ca[l] + vehicle.ca[r];
    let (caf, car) = (axle(Wheel::Lf, Wheel::Rf), axle(Wheel::Lr, Wheel::Rr));
    let k = vehicle.m * (vehicle.b / caf - vehicle.a / car) / vehicle.l;
    let gain = ux / (vehicle.l + k * ux * ux);
    let law = YawRateControl { r_ref: 0.25, t_on: 0.5, feedforward: 1.0 / gain, kp: 0.05, ki: 0.5 };
    let sim = Simulator::new(vehicle, simulation, Driver::steering(law), Initial::default())?;
    let mut history = History::new();
    sim.run(&mut history)?;
    let col = |name: &str| history.column(name).expect("recorded");
    let (t, r, e, z, delta) = (col("t"), col("r"), col("r_error"), col("r_error_int"), col("delta_lf"));
    println!("yaw-rate PI steering (Fiala tires, Ux = {ux} m/s), target 0.25 rad/s from t = 0.5 s:");
    println!("{:>6} {:>10} {:>12} {:>14} {:>12}", "t [s]", "r [rad/s]", "r_error", "r_error_int", "delta [deg]");
    for k in [0, 500, 600, 1000, 2000, 4000] {
        println!("{:>6.2} {:>10.5} {:>12.5} {:>14.6} {:>12.4}", t[k], r[k], e[k], z[k], delta[k].to_degrees());
    }
    let last = t.len() - 1;
    println!("columns of its own: r_error_int (a state, integrated), r_error (a signal)");
    println!("final |r - r_ref| = {:.2e} rad/s", e[last].abs());
    assert!(e[last].abs() < 1e-3, "the integral action removes the steady-state error");
    Ok(())
}
