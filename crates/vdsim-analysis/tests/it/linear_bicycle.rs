//! The linear bicycle of a car takes its axles' cornering stiffness from the
//! tire the car runs on: a Magic Formula car's model has its file's Kya at
//! the static loads, and predicts that car's small-steer response.

use vdsim::tire::pacejka::MagicFormula;
use vdsim::{Driver, History, Initial, PerWheel, Simulation, Simulator, StepSteer, TireModel, Vehicle, Wheel};
use vdsim_analysis::linear::LinearBicycle;

include!("../../../vdsim/tests/support/sample_formula.rs");

/// MF 5.2's Kya = PKY1 Fz0 sin(2 atan(Fz / (PKY2 Fz0))) LKY at load `fz`
/// (N), zero camber (Pacejka, *Tire and Vehicle Dynamics*, 3rd ed., eq.
/// 4.E25 with PKY4 = 2 as MF 5.2 fixes it), N/rad, from the coefficients.
fn kya(mf: &MagicFormula, fz: f64) -> f64 {
    let c = |k: &str| mf.coefficient(k).expect("a key of the table");
    let fz0 = c("LFZO") * c("FNOMIN");
    c("PKY1") * fz0 * (2.0 * (fz / (c("PKY2") * fz0)).atan()).sin() * c("LKY")
}

fn pacejka_car() -> (Vehicle, Simulation) {
    let mf = std::sync::Arc::new(sample_formula());
    let vehicle =
        Vehicle { magic_formula: Some(PerWheel([mf.clone(), mf.clone(), mf.clone(), mf])), ..Vehicle::handout() };
    (vehicle, Simulation { tmodel: TireModel::Pacejka, ..Simulation::default() })
}

#[test]
fn a_magic_formula_cars_axles_have_the_files_stiffness() {
    let (vehicle, simulation) = pacejka_car();
    let model = LinearBicycle::of(&vehicle, &simulation).unwrap();
    let mf = sample_formula();
    let (g, l) = (simulation.g, vehicle.a + vehicle.b);
    let (fzf, fzr) = (vehicle.m * g * vehicle.b / l / 2.0, vehicle.m * g * vehicle.a / l / 2.0);
    let (caf, car) = (-2.0 * kya(&mf, fzf), -2.0 * kya(&mf, fzr));
    assert!((model.caf / caf - 1.0).abs() < 1e-12 && (model.car / car - 1.0).abs() < 1e-12, "{model:?}: {caf} {car}");
    // Not the handout's Ca, which the vehicle still carries.
    assert!((model.caf / (vehicle.ca[Wheel::Lf] + vehicle.ca[Wheel::Rf]) - 1.0).abs() > 0.05, "{model:?}");
}

#[test]
fn the_linear_bicycle_predicts_a_small_steps_yaw_rate_on_its_tires() {
    // A 0.2 degree step at 20 m/s stays in the tires' linear range: the
    // steady yaw rate is the linear bicycle's gain times the step.
    let (vehicle, base) = pacejka_car();
    let delta = 0.2f64.to_radians();
    let simulation = Simulation { t_end: 6.0, ..base.clone() };
    let driver = Driver::steering(StepSteer { delta0: 0.0, deltaf: delta, steertime: 0.5 });
    let sim = Simulator::new(vehicle.clone(), simulation, driver, Initial::default()).unwrap();
    let mut history = History::new();
    sim.run(&mut history).unwrap();
    let r = *history.column("r").unwrap().last().unwrap();
    let ux = base.speed.initial();
    let predicted = LinearBicycle::of(&vehicle, &base).unwrap().steady_gains(ux).yaw_rate * delta;
    // The file's shifts (PHY, PVY) move the curve by a little at zero slip
    // (measured 0.9%); the handout's Ca, which the car also carries, would
    // predict 7.5% less.
    assert!((r / predicted - 1.0).abs() < 0.02, "steady r {r}, linear bicycle {predicted}");
}
