//! The whole FMVSS 126 series (the slowly increasing steer and every
//! sine-with-dwell run, both directions) against one of its runs alone: the
//! ratio is what the series costs in runs' worth of time.
//!
//! `cargo bench -p vdsim --bench standard`

use divan::{Bencher, black_box};
use vdsim::{Driver, History, Initial, Simulation, Simulator, SineDwell, Speed, TireModel, Vehicle};
use vdsim_analysis::standard::sine_dwell::{SineDwellSettings, amplitudes, sine_dwell};

fn vehicle() -> Vehicle {
    Vehicle { steering_ratio: Some(16.0), ..Vehicle::handout() }
}

fn simulation() -> Simulation {
    Simulation { tmodel: TireModel::Fiala, ..Simulation::default() }
}

fn main() {
    let result = sine_dwell(&vehicle(), &simulation(), &SineDwellSettings::default()).unwrap();
    assert_eq!(result.runs.len(), 2 * amplitudes(result.a).len());
    eprintln!("sine with dwell: A = {:.2} deg, {} runs", result.a.to_degrees(), result.runs.len());
    divan::main();
}

#[divan::bench(sample_count = 20)]
fn whole_series(bencher: Bencher) {
    let (v, s, settings) = (vehicle(), simulation(), SineDwellSettings::default());
    bencher.bench_local(|| black_box(sine_dwell(black_box(&v), &s, &settings).unwrap()));
}

#[divan::bench(sample_count = 20)]
fn one_run(bencher: Bencher) {
    let settings = SineDwellSettings::default();
    let steer = SineDwell {
        amplitude: 0.1,
        frequency: settings.frequency,
        dwell: settings.dwell,
        steertime: settings.steertime,
    };
    let simulation = Simulation {
        speed: Speed::Constant(settings.speed),
        t_end: settings.steertime + steer.duration() + 2.0,
        ..simulation()
    };
    let sim = Simulator::new(vehicle(), simulation, Driver::steering(steer), Initial::default()).unwrap();
    bencher.bench_local(|| {
        let mut h = History::new();
        black_box(sim.run(&mut h).unwrap());
        h
    });
}
