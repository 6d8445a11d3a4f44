//! Paths and the lanekeeping driver: geometry, closed forms, mirror images,
//! and the closed loop's eigenvalues against the simulated decay.

use std::sync::Arc;
use vdsim::path::spline::through_points;
use vdsim::{
    Driver, Feedforward, History, Initial, Lanekeeping, Path, PathError, Simulation, Simulator, Speed, TireModel,
    Vehicle,
};
use vdsim_analysis::lanekeeping::ClosedLoop;
use vdsim_analysis::linear::LinearBicycle;

fn run(simulation: Simulation, law: Lanekeeping, initial: Initial) -> History {
    let sim = Simulator::new(Vehicle::handout(), simulation, Driver::steering(law), initial).unwrap();
    let mut h = History::new();
    sim.run(&mut h).unwrap();
    h
}

fn last(h: &History, name: &str) -> f64 {
    let c = h.column(name).unwrap();
    c[c.len() - 1]
}

#[test]
fn a_spline_through_circle_points_has_the_circles_curvature() {
    let (r, n) = (60.0, 76); // points about 5 m apart
    let phi: Vec<f64> = (0..n).map(|i| std::f64::consts::TAU * i as f64 / n as f64).collect();
    let east: Vec<f64> = phi.iter().map(|p| r * p.sin()).collect();
    let north: Vec<f64> = phi.iter().map(|p| r * (1.0 - p.cos())).collect();
    let path = through_points(&east, &north, true).unwrap();
    assert!((path.length() - std::f64::consts::TAU * r).abs() < 1e-3 * r, "{}", path.length());
    for k in 0..200 {
        let p = path.at(path.length() * k as f64 / 200.0);
        assert!((p.kappa * r - 1.0).abs() < 1e-3, "K = {} at s = {}", p.kappa, p.s);
        let radius = p.east.hypot(p.north - r);
        assert!((radius - r).abs() < 1e-3, "off the circle by {} m at s = {}", radius - r, p.s);
    }
}

#[test]
fn a_paths_curvature_integrates_back_to_its_points() {
    // An S-shaped spline path; its own curvature, integrated from its start
    // pose, must retrace it.
    let east: Vec<f64> = (0..41).map(|i| 5.0 * i as f64).collect();
    let north: Vec<f64> = east.iter().map(|e| 8.0 * (e / 40.0).sin()).collect();
    let path = through_points(&east, &north, false).unwrap();
    let again = Path::from_curvature(path.length(), |s| path.at(s).kappa, path.start(), false).unwrap();
    for k in 0..=50 {
        let s = path.length() * k as f64 / 50.0;
        let (p, q) = (path.at(s), again.at(s));
        let err = (p.east - q.east).hypot(p.north - q.north);
        assert!(err < 1e-6 * path.length(), "s = {s}: {err} m apart");
    }
}

#[test]
fn projection_recovers_a_known_offset() {
    let path = Path::circle(50.0).unwrap();
    for k in 0..40 {
        let s = path.length() * k as f64 / 40.0;
        let p = path.at(s);
        let (sn, cs) = p.psi.sin_cos();
        let offset = 0.7; // m, to the left (towards the centre)
        let c = path.coordinates(p.east - offset * sn, p.north + offset * cs, p.psi + 0.1, s + 3.0);
        assert!((c.e - offset).abs() < 1e-6, "{c:?}");
        assert!((path.wrap(c.s - s + 1.0) - 1.0).abs() < 1e-6, "{c:?} vs s = {s}");
        assert!((c.dpsi - 0.1).abs() < 1e-9, "{c:?}");
    }
}

fn circle_run(feedforward: Feedforward, radius: f64) -> History {
    let path = Path::circle(radius).unwrap();
    let simulation =
        Simulation { speed: Speed::Constant(15.0), t_end: 25.0, path: Some(Arc::new(path)), ..Simulation::default() };
    run(simulation, Lanekeeping::new(Lanekeeping::K_LK, Lanekeeping::X_LA, feedforward), Initial::default())
}

#[test]
fn the_linear_feedforward_holds_a_circle_within_a_centimetre() {
    let h = circle_run(Feedforward::Linear, 60.0);
    assert!(last(&h, "e").abs() < 0.01, "e = {}", last(&h, "e"));
    // The Fiala feedforward on linear tires is the linear one.
    let f = circle_run(Feedforward::Fiala, 60.0);
    assert!((last(&f, "delta_FFW") - last(&h, "delta_FFW")).abs() < 1e-4 * last(&h, "delta_FFW"));
}

#[test]
fn without_feedforward_the_steady_error_is_the_closed_form() {
    // Steady state on the circle: delta_ss = -k_LK (e + x_LA sin(dpsi)), with
    // dpsi = -beta (the velocity follows the path) and delta_ss, beta_ss of the
    // linear bicycle turning at r = Ux / (R - e).
    let (radius, ux) = (60.0, 15.0);
    let h = circle_run(Feedforward::None, radius);
    let lin = LinearBicycle::of(&Vehicle::handout(), &vdsim::Simulation::default()).unwrap();
    let gains = lin.steady_gains(ux);
    let mut e: f64 = 0.0;
    for _ in 0..50 {
        let r = ux / (radius - e);
        let delta = r / gains.yaw_rate;
        let beta = (delta * gains.lateral_velocity / ux).atan();
        e = -delta / Lanekeeping::K_LK + Lanekeeping::X_LA * beta.sin();
    }
    let sim = last(&h, "e");
    assert!((sim - e).abs() < 0.02 * e.abs(), "simulated e = {sim}, closed form {e}");
}

#[test]
fn a_mirrored_path_gives_a_mirrored_run() {
    let left = circle_run(Feedforward::Fiala, 60.0);
    let right = circle_run(Feedforward::Fiala, -60.0);
    for name in ["e", "dpsi", "delta_lf", "r", "Uy", "delta_FFW", "delta_FB"] {
        let (a, b) = (left.column(name).unwrap(), right.column(name).unwrap());
        let scale = a.iter().fold(1e-12f64, |m, v| m.max(v.abs()));
        let worst = a.iter().zip(b).map(|(x, y)| (x + y).abs()).fold(0.0, f64::max);
        assert!(worst <= 1e-9 * scale, "{name}: {worst} of {scale}");
    }
    assert_eq!(left.column("s"), right.column("s"));
}

#[test]
fn an_offset_start_decays_at_the_closed_loop_rate() {
    // A straight path, started 1 m to its left; linear tires, small angles.
    let ux = 20.0;
    let path = Path::straight(2000.0).unwrap();
    let simulation = Simulation {
        speed: Speed::Constant(ux),
        t_end: 12.0,
        small_angle: true,
        path: Some(Arc::new(path)),
        ..Simulation::default()
    };
    let initial = Initial { north: Some(1.0), ..Initial::default() };
    let law = Lanekeeping::new(Lanekeeping::K_LK, Lanekeeping::X_LA, Feedforward::Linear);
    let h = run(simulation, law, initial);
    let (t, e) = (h.column("t").unwrap(), h.column("e").unwrap());
    let lin = LinearBicycle::of(&Vehicle::handout(), &vdsim::Simulation::default()).unwrap();
    let cl = ClosedLoop::new(&lin, ux, Lanekeeping::K_LK, Lanekeeping::X_LA);
    assert!(cl.is_stable());
    // The decay of |e| between its extrema after the transient: the envelope
    // falls as exp(-sigma t), sigma the slowest decay rate.
    let window =
        |t0: f64, t1: f64| (0..t.len()).filter(|&k| t[k] >= t0 && t[k] < t1).map(|k| e[k].abs()).fold(0.0f64, f64::max);
    let (a, b) = (window(3.0, 6.0), window(6.0, 9.0));
    let measured = (a / b).ln() / 3.0;
    let predicted = cl.decay_rate();
    assert!((measured - predicted).abs() < 0.05 * predicted, "measured {measured} 1/s, predicted {predicted} 1/s");
    assert!(e[e.len() - 1].abs() < 1e-3 * e[0].abs() || predicted < 0.6, "e = {}", e[e.len() - 1]);
}

#[test]
fn leaving_the_path_stops_the_run_naming_s_and_e() {
    let path = Path::circle(30.0).unwrap();
    let simulation = Simulation { t_end: 10.0, path: Some(Arc::new(path)), ..Simulation::default() };
    let law = Lanekeeping::new(0.0, 0.0, Feedforward::None); // never steers
    let sim = Simulator::new(Vehicle::handout(), simulation, Driver::steering(law), Initial::default()).unwrap();
    let err = sim.run(&mut History::new()).unwrap_err().to_string();
    assert!(
        err.contains("lateral error from the path at s =") && err.contains("beyond driver.e_abort = 10 m"),
        "{err}"
    );
}

#[test]
fn lanekeeping_without_a_path_is_refused() {
    let law = Lanekeeping::new(0.05, 10.0, Feedforward::Fiala);
    let err = Simulator::new(Vehicle::handout(), Simulation::default(), Driver::steering(law), Initial::default())
        .unwrap_err()
        .to_string();
    assert!(err.contains("[path]") && err.contains("lanekeeping"), "{err}");
}

#[test]
fn the_fiala_feedforward_inverts_the_tire() {
    // On Fiala tires near the limit the Fiala feedforward keeps e small where
    // the linear one does not.
    let path = Path::circle(40.0).unwrap();
    let simulation = || Simulation {
        tmodel: TireModel::Fiala,
        speed: Speed::Constant(17.0), // ay = 7.2 m/s^2
        t_end: 15.0,
        path: Some(Arc::new(path.clone())),
        ..Simulation::default()
    };
    let fiala = run(
        simulation(),
        Lanekeeping::new(Lanekeeping::K_LK, Lanekeeping::X_LA, Feedforward::Fiala),
        Initial::default(),
    );
    let linear = run(
        simulation(),
        Lanekeeping::new(Lanekeeping::K_LK, Lanekeeping::X_LA, Feedforward::Linear),
        Initial::default(),
    );
    let (ef, el) = (last(&fiala, "e").abs(), last(&linear, "e").abs());
    assert!(ef < 0.05 && el > 3.0 * ef, "fiala {ef} m, linear {el} m");
}

#[test]
fn the_speed_profile_stays_within_the_friction_circle() {
    use vdsim_analysis::speed_profile::{ProfileLimits, speed_profile};
    // A closed track of straights and clothoid corners, and an open S-curve.
    let track = Path::from_curvature(
        731.3,
        |s| {
            let s = s % 365.66;
            let k0 = 1.0 / 40.0;
            if s < 200.0 {
                0.0
            } else if s < 240.0 {
                k0 * (s - 200.0) / 40.0
            } else if s < 325.66 {
                k0
            } else {
                k0 * (1.0 - (s - 325.66) / 40.0)
            }
        },
        (0.0, 0.0, 0.0),
        true,
    )
    .unwrap();
    let s_curve = Path::from_curvature(400.0, |s| 0.03 * (s / 40.0).sin(), (0.0, 0.0, 0.0), false).unwrap();
    let limits = ProfileLimits { mu_profile: 0.8, v_max: 45.0, ax_max: 4.0, ax_min: -9.0, ..Default::default() };
    let (mu_peak, g) = (1.2, 9.81);
    let mu_g = limits.mu_profile * mu_peak * g;
    let car = limits.lap_car(&vdsim::Vehicle::handout(), mu_peak, g);
    for path in [&track, &s_curve] {
        let profile = speed_profile(path, &car);
        let (s, v) = (profile.times(), profile.values());
        let ay = |i: usize| v[i] * v[i] * path.at(s[i]).kappa.abs();
        let (mut braked, mut accelerated) = (false, false);
        for i in 0..s.len() - 1 {
            let ax = (v[i + 1] * v[i + 1] - v[i] * v[i]) / (2.0 * (s[i + 1] - s[i]));
            // Accelerating from node i, braking into node i + 1.
            let lateral = if ax >= 0.0 { ay(i) } else { ay(i + 1) };
            let combined = ax.hypot(lateral);
            assert!(combined <= mu_g * (1.0 + 1e-9), "at s = {}: {combined} > {mu_g}", s[i]);
            assert!(ax <= limits.ax_max * (1.0 + 1e-9) && ax >= limits.ax_min * (1.0 + 1e-9), "ax = {ax}");
            assert!(v[i] <= limits.v_max);
            braked |= ax < -0.5 * -limits.ax_min && lateral > 0.1;
            accelerated |= ax > 0.5;
        }
        assert!(accelerated, "the profile accelerates somewhere");
        if path.is_closed() {
            // Trail braking: braking while already turning, into each corner.
            assert!(braked, "no braking in a corner entry");
            assert!((v[0] - v[v.len() - 1]).abs() < 1e-9, "the lap joins up: {} vs {}", v[0], v[v.len() - 1]);
        }
    }
}

#[test]
fn speed_control_follows_a_speed_table_along_the_path() {
    use vdsim::{Drive, SpeedControl, Table1D, VehicleModel};
    let path = Path::straight(800.0).unwrap();
    let target = Table1D::new(vec![0.0, 200.0, 400.0, 800.0], vec![15.0, 25.0, 20.0, 20.0]).unwrap();
    let simulation = Simulation {
        vmodel: VehicleModel::Bike,
        tmodel: TireModel::Fiala,
        longitudinal: true,
        speed: Speed::AlongPath(target.clone()),
        dt: 1e-3,
        t_end: 30.0,
        integrator: vdsim::IntegratorKind::Rk4,
        path: Some(Arc::new(path)),
        ..Simulation::default()
    };
    let law = Lanekeeping::new(Lanekeeping::K_LK, Lanekeeping::X_LA, Feedforward::Fiala);
    let control = SpeedControl { k_speed: 3000.0, drive: Drive::Rear, brake_front: 0.6 };
    let sim =
        Simulator::new(Vehicle::handout_full(), simulation, Driver::new(law, control), Initial::default()).unwrap();
    let mut h = History::new();
    sim.run(&mut h).unwrap();
    let (s, ux) = (h.column("s").unwrap(), h.column("Ux").unwrap());
    for k in (0..s.len()).step_by(500) {
        if s[k] > 800.0 {
            break;
        }
        let want = target.at(s[k]);
        assert!((ux[k] - want).abs() < 0.15, "s = {}: Ux = {} against {want}", s[k], ux[k]);
    }
}

#[test]
fn path_states_agree_with_projection() {
    // The same lanekeeping run around a circle, with s, e, dpsi projected
    // each step or integrated as states: they agree to RK4's accuracy.
    let path = Arc::new(Path::circle(60.0).unwrap());
    let simulation = |path_states| Simulation {
        tmodel: TireModel::Fiala,
        speed: Speed::Constant(15.0),
        t_end: 10.0,
        integrator: vdsim::IntegratorKind::Rk4,
        path: Some(path.clone()),
        path_states,
        ..Simulation::default()
    };
    let initial = Initial { north: Some(-0.5), ..Initial::default() }; // start 0.5 m outside
    let law = || Lanekeeping::new(Lanekeeping::K_LK, Lanekeeping::X_LA, Feedforward::Fiala);
    let projected = run(simulation(false), law(), initial);
    let integrated = run(simulation(true), law(), initial);
    for name in ["e", "dpsi", "s", "r", "delta_lf"] {
        let (a, b) = (projected.column(name).unwrap(), integrated.column(name).unwrap());
        let scale = a.iter().fold(1e-3f64, |m, v| m.max(v.abs()));
        let worst = a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max);
        assert!(worst < 1e-6 * scale, "{name}: differ by {worst} of {scale}");
    }
}

#[test]
fn an_out_and_back_path_is_refused_at_its_cusp() {
    // Out along E to 20 m and back: the turn at point 2 is 180 deg.
    let east = [0.0, 10.0, 20.0, 10.0, 0.0];
    let north = [0.0, 0.0, 0.0, 0.5, 0.5];
    match through_points(&east, &north, false) {
        Err(PathError::Cusp { index, turn_deg, .. }) => {
            assert_eq!(index, 2);
            assert!(turn_deg > 170.0, "{turn_deg}");
        }
        other => panic!("expected a cusp at point 2, got {other:?}"),
    }
    // A square's 90-degree corners are no cusp.
    assert!(through_points(&[0.0, 50.0, 50.0, 0.0], &[0.0, 0.0, 50.0, 50.0], true).is_ok());
}

#[test]
fn closed_is_refused_on_a_path_whose_ends_do_not_meet() {
    // A straight from curvature: its end is 100 m from its start.
    match Path::from_curvature(100.0, |_| 0.0, (0.0, 0.0, 0.0), true) {
        Err(e @ PathError::OpenEnds { .. }) => {
            let text = e.to_string();
            assert!(text.contains("E = 100") && text.contains("100 m from it"), "{text}");
        }
        other => panic!("expected open ends, got {other:?}"),
    }
    // Half a circle of radius 50 m: the heading closes a turn short of
    // nothing, the position 100 m away.
    assert!(matches!(
        Path::from_curvature(std::f64::consts::PI * 50.0, |_| 0.02, (0.0, 0.0, 0.0), true),
        Err(PathError::OpenEnds { .. })
    ));
    // A whole circle closes.
    assert!(Path::from_curvature(std::f64::consts::TAU * 50.0, |_| 0.02, (0.0, 0.0, 0.0), true).is_ok());
    // Points along half a circle, closed: the closing chord is 100 m
    // against 5 m spacings.
    let phi: Vec<f64> = (0..=31).map(|i| std::f64::consts::PI * i as f64 / 31.0).collect();
    let east: Vec<f64> = phi.iter().map(|p| 50.0 * p.sin()).collect();
    let north: Vec<f64> = phi.iter().map(|p| 50.0 * (1.0 - p.cos())).collect();
    match through_points(&east, &north, true) {
        Err(e @ PathError::OpenEnds { .. }) => assert!(e.to_string().contains("point 31 back to point 0"), "{e}"),
        other => panic!("expected open ends, got {other:?}"),
    }
}
