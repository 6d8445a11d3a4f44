//! # vdsim: vehicle-dynamics simulation
//!
//! The core library: parameter structures, the handout's blocks, vehicle and
//! tire models, integrators and the recorder. No terminal, file or plotting
//! code lives here.
//!
//! A step of the simulation is the handout's loop, a sequence of block calls
//! (see [`Simulator`] and its [`Model::eval`]):
//!
//! ```text
//! delta = steering(simulation, driver, state, t)    // rad per wheel
//! T     = torques(simulation, driver, state, t)     // N m per wheel
//! alpha = slips(simulation, vehicle, state, delta)  // rad per wheel
//! Fz    = loads(simulation, vehicle)                // N per wheel
//! Fy    = tireforces(simulation, vehicle, alpha, Fz)// N per wheel
//! dxdt  = derivs(simulation, vehicle, state, Fy, delta)
//! x     = integrate(x, dxdt, dt)
//! ```
//!
//! ```
//! use vdsim::{Driver, History, Initial, Simulation, Simulator, SteerInput, StepSteer, Vehicle};
//! let driver = Driver::steering(SteerInput::Step(StepSteer { delta0: 0.0, deltaf: 0.0349066, steertime: 0.1 }));
//! let sim = Simulator::new(Vehicle::handout(), Simulation::default(), driver, Initial::default()).unwrap();
//! let mut history = History::new();
//! sim.run(&mut history).unwrap();
//! assert_eq!(history.len(), 3001);
//! let r = history.column("r").unwrap();
//! assert!(r[3000] > 0.2); // rad/s: a left turn
//! ```
//!
//! Units are SI and angles radians throughout. Sign convention: a positive slip
//! angle gives a negative lateral force, `Fy = -Ca alpha`.

#![warn(missing_docs)]

pub mod analysis;
mod derivs;
pub mod explain;
pub mod integrate;
pub mod loads;
pub mod model;
pub mod params;
mod quantity;
pub mod record;
pub mod run;
mod signals;
mod simulator;
mod slips;
pub mod stability;
pub mod steering;
mod table;
pub mod tire;
mod tireforces;
pub mod torques;
pub mod vehicle_model;
mod wheel;

pub use derivs::derivs;
pub use integrate::{Complex, Dopri5, Euler, Heun, Integrator, IntegratorKind, Rk4, StepCounts, Tolerances};
pub use loads::{LoadModel, loads};
pub use model::{Block, Fault, Model};
pub use params::{Driver, Initial, ParamError, Simulation, Speed, Vehicle};
pub use quantity::Quantity;
pub use record::{ColumnStats, History, Sink};
pub use run::{OutputMode, RunStats, SimError, TimeGrid, output_columns, simulate, simulate_adaptive};
pub use signals::{SignalField, Signals};
pub use simulator::{Envelope, Simulator};
pub use slips::slips;
pub use steering::{DataSteer, RampSteer, SineSteer, SteerInput, StepSteer, steering};
pub use table::{Table1D, TableError};
pub use tire::TireModel;
pub use tireforces::tireforces;
pub use torques::{TorqueInput, torques};
pub use vehicle_model::{Derivatives, Slip, State, TireForces, VehicleModel};
pub use wheel::{Axle, PerWheel, Wheel};
