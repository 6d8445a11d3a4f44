//! `simulation.record_every` and `simulation.record`: fewer points or
//! columns recorded, the same integration, the statistics over every point.

use vdsim::{
    Driver, History, Initial, IntegratorKind, ParamError, Simulation, Simulator, StepSteer, TireModel, Vehicle,
};

fn run(simulation: Simulation) -> History {
    let driver = Driver::steering(StepSteer { delta0: 0.0, deltaf: 0.07, steertime: 0.1 });
    let sim = Simulator::new(Vehicle::handout(), simulation, driver, Initial::default()).unwrap();
    let mut h = History::new();
    sim.run(&mut h).unwrap();
    h
}

fn base(integrator: IntegratorKind) -> Simulation {
    Simulation { tmodel: TireModel::Fiala, integrator, dt: 1e-3, t_end: 2.0005, ..Simulation::default() }
}

fn bits(values: &[f64]) -> Vec<u64> {
    values.iter().map(|x| x.to_bits()).collect()
}

#[test]
fn every_nth_point_and_the_last_with_the_statistics_of_every_point() {
    for integrator in [IntegratorKind::Euler, IntegratorKind::Rk4, IntegratorKind::Dopri5] {
        let full = run(base(integrator));
        let thinned = run(Simulation { record_every: 7, ..base(integrator) });
        let n = full.len();
        assert_eq!(n, 2002);
        let kept: Vec<usize> = (0..n).filter(|k| k % 7 == 0).chain(std::iter::once(n - 1)).collect();
        assert_eq!(thinned.len(), kept.len(), "{integrator:?}");
        for (i, q) in full.columns().iter().enumerate() {
            let expected: Vec<f64> = kept.iter().map(|&k| full.column_at(i)[k]).collect();
            assert_eq!(bits(thinned.column_at(i)), bits(&expected), "{integrator:?} {}", q.name);
        }
        // The peak of ay falls between recorded points; the summary still has it.
        let (all, few) = (full.stats().unwrap(), thinned.stats().unwrap());
        assert_eq!(all, few, "{integrator:?}");
        let ay = full.column("ay").unwrap();
        let k_peak = (0..n).max_by(|&a, &b| ay[a].total_cmp(&ay[b])).unwrap();
        assert!(!kept.contains(&k_peak), "the test needs a peak between recorded points");
    }
}

#[test]
fn chosen_columns_in_the_models_order_with_their_statistics() {
    let full = run(base(IntegratorKind::Euler));
    let chosen = run(Simulation {
        record: Some(vec!["ay".into(), "r".into(), "t".into(), "r".into()]),
        record_every: 3,
        ..base(IntegratorKind::Euler)
    });
    let names: Vec<&str> = chosen.columns().iter().map(|q| q.name.as_str()).collect();
    assert_eq!(names, ["t", "r", "ay"]);
    let stats = chosen.stats().unwrap();
    let full_stats = full.stats().unwrap();
    for (q, s) in stats {
        let (_, want) = full_stats.iter().find(|(f, _)| f.name == q.name).unwrap();
        assert_eq!(s, *want, "{}", q.name);
    }
    let r = full.column("r").unwrap();
    assert_eq!(chosen.column("r").unwrap()[5].to_bits(), r[15].to_bits());
}

#[test]
fn a_column_the_model_does_not_have_is_refused_by_name() {
    let driver = || Driver::steering(StepSteer { delta0: 0.0, deltaf: 0.07, steertime: 0.1 });
    let sim = |simulation| Simulator::new(Vehicle::handout(), simulation, driver(), Initial::default());
    let err = sim(Simulation { record: Some(vec!["Fy".into()]), ..Simulation::default() }).unwrap_err();
    assert!(matches!(&err, ParamError::UnknownColumn { name, .. } if name == "Fy"), "{err}");
    assert!(err.to_string().contains("did you mean `Fy_lf`?"), "{err}");
    let err = sim(Simulation { record_every: 0, ..Simulation::default() }).unwrap_err();
    assert!(err.to_string().contains("simulation.record_every"), "{err}");
}
