//! Integrators against the closed form of the linear bicycle, against each
//! other, and their observed orders of convergence.

// Matrix and state formulas index several arrays at once.
#![allow(clippy::needless_range_loop)]

use vdsim::{
    Driver, History, Initial, IntegratorKind, OutputMode, Simulation, Simulator, SineSteer, StepSteer, TireModel,
    Tolerances, Vehicle, Wheel,
};

const DELTA: f64 = 0.0349066; // rad, 2 deg

fn step_driver() -> Driver {
    Driver::steering(StepSteer { delta0: 0.0, deltaf: DELTA, steertime: 0.1 })
}

fn sine_driver() -> Driver {
    Driver::steering(SineSteer { delta0: 0.0, amplitude: 0.05, frequency: 1.0, steertime: 0.0 })
}

fn run(simulation: Simulation, driver: Driver) -> History {
    let sim = Simulator::new(Vehicle::handout(), simulation, driver, Initial::default()).unwrap();
    let mut h = History::new();
    sim.run(&mut h).unwrap();
    h
}

fn value_at(h: &History, name: &str, t: f64) -> f64 {
    let times = h.column("t").unwrap();
    let k = times.iter().position(|&ti| (ti - t).abs() < 1e-9).unwrap_or_else(|| panic!("no row at t = {t}"));
    h.column(name).unwrap()[k]
}

/// The small-angle linear bicycle x' = A x + B delta, x = [Uy, r].
fn linear_system(ux: f64) -> ([[f64; 2]; 2], [f64; 2]) {
    let v = Vehicle::handout();
    let caf = v.ca[Wheel::Lf] + v.ca[Wheel::Rf];
    let car = v.ca[Wheel::Lr] + v.ca[Wheel::Rr];
    let (m, izz, a, b) = (v.m, v.izz, v.a, v.b);
    let a_mat = [
        [-(caf + car) / (m * ux), (b * car - a * caf) / (m * ux) - ux],
        [(b * car - a * caf) / (izz * ux), -(a * a * caf + b * b * car) / (izz * ux)],
    ];
    (a_mat, [caf / m, a * caf / izz])
}

/// Closed-form step response: x(t) = (I - e^{A (t - t0)}) x_ss for t >= t0,
/// x_ss = -A^{-1} B delta, with the 2x2 matrix exponential
/// e^{A s} = e^{sigma s} [c(s) I + g(s) (A - sigma I)].
fn closed_form(t: f64, t0: f64, ux: f64, delta: f64) -> [f64; 2] {
    if t < t0 {
        return [0.0, 0.0];
    }
    let (a, b) = linear_system(ux);
    let det = a[0][0] * a[1][1] - a[0][1] * a[1][0];
    let inv = [[a[1][1] / det, -a[0][1] / det], [-a[1][0] / det, a[0][0] / det]];
    let xss = [-(inv[0][0] * b[0] + inv[0][1] * b[1]) * delta, -(inv[1][0] * b[0] + inv[1][1] * b[1]) * delta];
    let s = t - t0;
    let sigma = (a[0][0] + a[1][1]) / 2.0;
    let disc = sigma * sigma - det;
    let (c, g) = if disc < 0.0 {
        let w = (-disc).sqrt();
        ((w * s).cos(), (w * s).sin() / w)
    } else {
        let q = disc.sqrt();
        ((q * s).cosh(), if q > 0.0 { (q * s).sinh() / q } else { s })
    };
    let e = (sigma * s).exp();
    let m = [[e * (c + g * (a[0][0] - sigma)), e * g * a[0][1]], [e * g * a[1][0], e * (c + g * (a[1][1] - sigma))]];
    [xss[0] - (m[0][0] * xss[0] + m[0][1] * xss[1]), xss[1] - (m[1][0] * xss[0] + m[1][1] * xss[1])]
}

fn linear_small_angle(integrator: IntegratorKind, dt: f64) -> Simulation {
    Simulation { integrator, dt, t_end: 2.0, small_angle: true, ..Simulation::default() }
}

/// Largest |eigenvalue| of the linear bicycle's A, 1/s.
fn spectral_radius(ux: f64) -> f64 {
    let (a, _) = linear_system(ux);
    let sigma = (a[0][0] + a[1][1]) / 2.0;
    let det = a[0][0] * a[1][1] - a[0][1] * a[1][0];
    let disc = sigma * sigma - det;
    if disc < 0.0 { det.sqrt() } else { sigma.abs() + disc.sqrt() }
}

/// The conformance suite over every method ([`IntegratorKind::ALL`]: a new
/// one enters it by being there): the closed-form step response of the
/// linear bicycle to the accuracy of the method's order (from its tableau)
/// or tolerance, with the step between grid points (t0 = 0.10037 s), so
/// that a method that does not end a step exactly on the breakpoint fails.
#[test]
fn every_method_follows_the_closed_form_step_response() {
    let tight = Tolerances { rtol: 1e-9, atol: 1e-12, ..Tolerances::default() };
    let rho = spectral_radius(20.0);
    let t0 = 0.10037;
    // A method of order p errs by about (h rho)^p / (p + 1)! relative to the
    // response; allow three times that. dopri5 stays within 100 rtol.
    let fixed = |p: i32, dt: f64| 3.0 * (dt * rho).powi(p) / (1..=p + 1).product::<i32>() as f64;
    for method in IntegratorKind::ALL {
        let (dt, tolerance) = match method.tableau() {
            Some(tab) if tab.order == 1 => (1e-4, fixed(1, 1e-4)),
            Some(tab) => (1e-3, fixed(tab.order as i32, 1e-3)),
            None => (1e-3, 100.0 * tight.rtol),
        };
        let sim = Simulation { tolerances: tight, ..linear_small_angle(method, dt) };
        let h = run(sim, Driver::steering(StepSteer { delta0: 0.0, deltaf: DELTA, steertime: t0 }));
        let (t, uy, r) = (h.column("t").unwrap(), h.column("Uy").unwrap(), h.column("r").unwrap());
        let scale = closed_form(2.0, t0, 20.0, DELTA);
        let mut worst: f64 = 0.0;
        for k in 0..t.len() {
            let exact = closed_form(t[k], t0, 20.0, DELTA);
            worst = worst.max((uy[k] - exact[0]).abs() / scale[0].abs()).max((r[k] - exact[1]).abs() / scale[1].abs());
        }
        eprintln!("{method:?} at dt {dt}: worst relative error {worst:e} (allowed {tolerance:e})");
        assert!(worst < tolerance, "{method:?} at dt {dt}: worst relative error {worst:e} > {tolerance:e}");
    }
}

/// Uy and r at t = 1 s: the sine steer with linear tires and full trigonometry
/// (smooth), with `method` at step `dt`.
fn smooth_at_one_second(method: IntegratorKind, dt: f64) -> [f64; 2] {
    let h = run(Simulation { integrator: method, dt, t_end: 1.0, ..Simulation::default() }, sine_driver());
    [value_at(&h, "Uy", 1.0), value_at(&h, "r", 1.0)]
}

#[test]
fn observed_orders_are_one_two_and_four() {
    let reference = smooth_at_one_second(IntegratorKind::Rk4, 1e-5);
    // Each method's order is its tableau's (one conformance run over every
    // fixed-step method); the literal says what the textbook gives.
    let cases = [(IntegratorKind::Euler, 4e-3, 1), (IntegratorKind::Heun, 2.5e-3, 2), (IntegratorKind::Rk4, 5e-3, 4)];
    for (method, dt0, order) in cases {
        assert_eq!(method.tableau().unwrap().order, order);
        let err = |dt: f64| {
            let x = smooth_at_one_second(method, dt);
            [(x[0] - reference[0]).abs(), (x[1] - reference[1]).abs()]
        };
        let mut prev = err(dt0);
        for halving in 1..=3 {
            let dt = dt0 / f64::from(1 << halving);
            let e = err(dt);
            for i in 0..2 {
                let observed = (prev[i] / e[i]).log2();
                eprintln!("{method:?} dt {dt}: state {i} error {:e}, observed order {observed:.3}", e[i]);
                assert!(
                    (observed - order as f64).abs() < 0.15,
                    "{method:?}: observed order {observed:.3} (state {i}) halving to dt {dt}, expected {order}"
                );
                assert!(e[i] > 1e-13, "{method:?}: error {:e} at round-off, the test says nothing", e[i]);
            }
            prev = e;
        }
    }
}

#[test]
fn dopri5_at_tight_tolerance_agrees_with_rk4_at_a_tiny_step() {
    let tol = Tolerances { rtol: 1e-10, atol: 1e-13, ..Tolerances::default() };
    for tmodel in [TireModel::Linear, TireModel::Fiala] {
        let base = Simulation { tmodel, t_end: 3.0, ..Simulation::default() };
        let adaptive =
            run(Simulation { integrator: IntegratorKind::Dopri5, tolerances: tol, ..base.clone() }, step_driver());
        let fine = run(Simulation { integrator: IntegratorKind::Rk4, dt: 1e-4, ..base }, step_driver());
        for name in ["Uy", "r", "ay", "Fy_lf"] {
            let a = adaptive.column(name).unwrap();
            let scale = a.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            for (k, &va) in a.iter().enumerate() {
                let t = k as f64 * 1e-3;
                let vf = fine.column(name).unwrap()[k * 10];
                assert!(
                    (va - vf).abs() <= 1e-8 * scale,
                    "{tmodel:?} {name} at t = {t}: dopri5 {va} vs rk4 {vf} (relative {:e})",
                    (va - vf).abs() / scale
                );
            }
        }
    }
}

#[test]
fn a_step_steer_is_resolved_the_same_whether_dt_divides_steertime_or_not() {
    for method in [IntegratorKind::Heun, IntegratorKind::Rk4, IntegratorKind::Dopri5] {
        let at = |dt: f64| {
            let sim = Simulation {
                integrator: method,
                dt,
                t_end: 0.7,
                tolerances: Tolerances { rtol: 1e-10, atol: 1e-13, ..Tolerances::default() },
                ..Simulation::default()
            };
            let h = run(sim, step_driver());
            [value_at(&h, "Uy", 0.7), value_at(&h, "r", 0.7)]
        };
        // 0.1 / 0.001 = 100 steps; 0.1 / 0.0007 = 142.86: the step lands between grid points.
        let (a, b) = (at(1e-3), at(7e-4));
        let tolerance = match method {
            IntegratorKind::Heun => 1e-5,
            _ => 1e-9,
        };
        for i in 0..2 {
            let rel = (a[i] - b[i]).abs() / a[i].abs();
            assert!(
                rel < tolerance,
                "{method:?}: state {i} differs by {rel:e} between dt that do and do not divide 0.1"
            );
        }
    }
}

#[test]
fn the_breakpoint_gets_a_step_of_its_own() {
    let sim = Simulation { integrator: IntegratorKind::Rk4, dt: 7e-4, t_end: 0.7, ..Simulation::default() };
    let s = Simulator::new(Vehicle::handout(), sim.clone(), step_driver(), Initial::default()).unwrap();
    let mut h = History::new();
    let stats = s.run(&mut h).unwrap();
    assert_eq!(stats.steps, 1000 + 1, "one extra step ends on t = 0.1");
    assert_eq!(h.len(), 1001, "but the history stays on the grid");
    let sim = Simulation { output: OutputMode::Steps, ..sim };
    let h = run(sim, step_driver());
    assert_eq!(h.len(), 1002);
    let t = h.column("t").unwrap();
    assert!(t.contains(&0.1));
    let hcol = h.column("h").unwrap();
    assert_eq!(hcol[0], 0.0);
    for k in 1..t.len() {
        assert!((t[k] - t[k - 1] - hcol[k]).abs() < 1e-15, "h is the step that ended at row {k}");
    }
}

#[test]
fn dopri5_takes_few_steps_and_reports_them() {
    let sim = Simulation {
        integrator: IntegratorKind::Dopri5,
        output: OutputMode::Steps,
        tmodel: TireModel::Fiala,
        ..Simulation::default()
    };
    let s = Simulator::new(Vehicle::handout(), sim, step_driver(), Initial::default()).unwrap();
    let mut h = History::new();
    let stats = s.run(&mut h).unwrap();
    assert!(stats.steps > 10 && stats.steps < 500, "{} accepted steps", stats.steps);
    assert_eq!(h.len(), stats.steps + 1);
    assert!(stats.evaluations >= 6 * (stats.steps + stats.rejected));
    // It lands on the step steer exactly.
    assert!(h.column("t").unwrap().contains(&0.1));
    let last = *h.column("t").unwrap().last().unwrap();
    assert_eq!(last, 3.0);
}

#[test]
fn the_linearisation_has_the_linear_bicycles_eigenvalues_and_predicts_euler_instability() {
    use vdsim::stability::{linearize, max_stable_step};
    let ux = 5.0;
    let sim = Simulation { small_angle: true, speed: vdsim::Speed::Constant(ux), ..Simulation::default() };
    let s = Simulator::new(Vehicle::handout(), sim.clone(), step_driver(), Initial::default()).unwrap();
    use vdsim::Model;
    let mut x0 = vec![0.0; s.states().len()];
    s.initial_state(&mut x0);
    let lin = linearize(&s, 0.0, &x0, &vdsim::Memory::default()).unwrap();
    let (a, _) = linear_system(ux);
    // The world-frame states E, N, psi do not feed back: three zero eigenvalues.
    assert_eq!(lin.eigenvalues.len(), 5);
    for e in &lin.eigenvalues[2..] {
        assert!(e.abs() < 1e-6, "{e:?}");
    }
    for i in 0..2 {
        for j in 0..2 {
            assert!((lin.jacobian[i][j] - a[i][j]).abs() < 1e-6 * a[i][j].abs().max(1.0), "J[{i}][{j}]");
        }
    }
    let sigma = (a[0][0] + a[1][1]) / 2.0;
    let det = a[0][0] * a[1][1] - a[0][1] * a[1][0];
    let disc = sigma * sigma - det;
    assert!(disc > 0.0, "two real modes at 5 m/s");
    let expected = [sigma - disc.sqrt(), sigma + disc.sqrt()];
    for (e, x) in lin.eigenvalues.iter().zip(expected) {
        assert!((e.re - x).abs() < 1e-6 * x.abs() && e.im.abs() < 1e-9, "{e:?} vs {x}");
    }
    // Euler: stable for dt <= 2/|lambda_max|; the run confirms it either side.
    let limit = (lin.eigenvalues.iter().filter_map(|&l| max_stable_step(IntegratorKind::Euler, l)))
        .fold(f64::INFINITY, f64::min);
    assert!((limit - 2.0 / expected[0].abs()).abs() < 1e-9);
    let grows = |dt: f64| {
        let sim = Simulation { dt, t_end: 400.0 * dt, ..sim.clone() };
        let s = Simulator::new(Vehicle::handout(), sim, step_driver(), Initial::default()).unwrap();
        let mut h = History::new();
        match s.run(&mut h) {
            Err(_) => true,
            Ok(_) => {
                let r = h.column("r").unwrap();
                let late = r[r.len() - 20..].iter().fold(0.0f64, |m, v| m.max(v.abs()));
                late > 10.0 * r[r.len() / 2].abs().max(1e-3)
            }
        }
    };
    assert!(!grows(0.95 * limit), "Euler at 0.95 of the limit should stay bounded");
    assert!(grows(1.05 * limit), "Euler at 1.05 of the limit should grow");
}

/// Every fixed-step method's tableau against Butcher's order conditions up
/// to its order (Hairer, Norsett and Wanner, *Solving Ordinary Differential
/// Equations I*, sec. II.2, the trees of order <= 4), the row-sum condition
/// c_i = sum_j a_ij, and its stability function against exp(z)'s Taylor
/// polynomial of degree s (an explicit method of s = p <= 4 stages has
/// exactly that one).
#[test]
fn every_tableau_meets_the_order_conditions_of_its_order() {
    for method in IntegratorKind::ALL.into_iter().filter(|m| m.tableau().is_some()) {
        let t = method.tableau().unwrap();
        let s = t.stages();
        assert_eq!(t.order, method.order());
        let close = |got: f64, want: f64, what: &str| {
            assert!((got - want).abs() < 1e-15, "{}: {what} = {got}, the condition wants {want}", t.name)
        };
        for i in 0..s {
            close((0..s).map(|j| t.a(i, j)).sum(), t.c[i], "row sum of A");
            for j in i..s {
                assert_eq!(t.a(i, j), 0.0, "{}: explicit, a_{i}{j} = 0", t.name);
            }
        }
        let b = |i: usize| t.b(i);
        let ac = |i: usize| (0..s).map(|j| t.a(i, j) * t.c[j]).sum::<f64>();
        let sum = |f: &dyn Fn(usize) -> f64| (0..s).map(f).sum::<f64>();
        let conditions: [(u32, f64, f64, &str); 8] = [
            (1, sum(&|i| b(i)), 1.0, "sum b"),
            (2, sum(&|i| b(i) * t.c[i]), 0.5, "sum b c"),
            (3, sum(&|i| b(i) * t.c[i] * t.c[i]), 1.0 / 3.0, "sum b c^2"),
            (3, sum(&|i| b(i) * ac(i)), 1.0 / 6.0, "sum b A c"),
            (4, sum(&|i| b(i) * t.c[i].powi(3)), 0.25, "sum b c^3"),
            (4, sum(&|i| b(i) * t.c[i] * ac(i)), 0.125, "sum b c A c"),
            (4, sum(&|i| b(i) * (0..s).map(|j| t.a(i, j) * t.c[j] * t.c[j]).sum::<f64>()), 1.0 / 12.0, "sum b A c^2"),
            (4, sum(&|i| b(i) * (0..s).map(|j| t.a(i, j) * ac(j)).sum::<f64>()), 1.0 / 24.0, "sum b A A c"),
        ];
        for &(order, got, want, what) in &conditions {
            if order <= t.order {
                close(got, want, what);
            }
        }
        // Of this order and not the next: a condition of the next fails.
        let next: Vec<_> = conditions.iter().filter(|c| c.0 == t.order + 1).collect();
        assert!(
            next.is_empty() || next.iter().any(|c| (c.1 - c.2).abs() > 1e-3),
            "{}: of order {} too",
            t.name,
            t.order + 1
        );
        let r = method.stability_function().unwrap();
        for z in [vdsim::Complex::new(-0.7, 0.0), vdsim::Complex::new(-1.3, 0.9), vdsim::Complex::new(0.2, -2.1)] {
            let (mut taylor, mut term) = (vdsim::Complex::ONE, vdsim::Complex::ONE);
            for k in 1..=s {
                term = (term * z).scale(1.0 / k as f64);
                taylor = taylor + term;
            }
            let got = r(z);
            assert!(
                (got.re - taylor.re).abs() < 1e-14 && (got.im - taylor.im).abs() < 1e-14,
                "{}: R({z:?}) = {got:?}, Taylor {taylor:?}",
                t.name
            );
        }
    }
}
