//! Racing lines against closed forms, symmetry and the track's edges.

use std::f64::consts::TAU;
use vdsim::Table1D;
use vdsim::path::track::Track;
use vdsim_analysis::lap::{Grip, LapCar};
use vdsim_analysis::raceline::{Method, Raceline, RacelineSettings, optimise};

/// A point mass with friction `mu` on the ellipse, no drag, drive and
/// braking only limited by the tires.
fn point_mass(mu: f64) -> LapCar {
    LapCar {
        mass: 1000.0,
        grip: Grip::Friction { mu, g: 9.81, downforce: 0.0 },
        exponent: 2.0,
        drag: 0.0,
        resistance: 0.0,
        drive: Table1D::constant(1e3),
        power: None,
        brake: 1e3,
        v_max: 200.0,
    }
}

/// A ring of centre-line radius `r` turning left, `w` wide each side,
/// points `h` m apart.
fn ring(r: f64, w: f64, h: f64) -> Track {
    let n = (TAU * r / h).round() as usize;
    let (e, nn): (Vec<f64>, Vec<f64>) = (0..n)
        .map(|i| {
            let a = TAU * i as f64 / n as f64;
            (r * a.sin(), r * (1.0 - a.cos()))
        })
        .unzip();
    Track::new(&e, &nn, &vec![w; n], &vec![w; n], true).unwrap()
}

fn settings(width_opt: f64) -> RacelineSettings {
    RacelineSettings { width_opt, ..RacelineSettings::for_width(0.0) }
}

#[test]
fn on_a_ring_the_line_hugs_the_outside_and_laps_at_the_closed_form() {
    // The least-curvature closed line inside an annulus is the outer
    // circle: R_line = R + W - width_opt / 2, and at constant curvature the
    // lap is 2 pi R_line / sqrt(mu g R_line) (friction ellipse, no drag).
    let (r, w, width_opt, mu) = (60.0, 6.0, 3.0, 1.0);
    let line = optimise(&ring(r, w, 2.0), &point_mass(mu), Method::MinCurvature, &settings(width_opt)).unwrap();
    let r_line = r + w - width_opt / 2.0;
    for (e, n) in line.samples[1].iter().zip(&line.samples[2]) {
        let radius = e.hypot(n - r);
        assert!((radius - r_line).abs() < 0.01, "a sample at radius {radius} m, not {r_line}");
    }
    let want = TAU * r_line / (mu * 9.81 * r_line).sqrt();
    assert!((line.lap.lap_time - want).abs() < 1e-3 * want, "{} s against {want} s", line.lap.lap_time);
    // The shortest line is the inner circle.
    let short = optimise(&ring(r, w, 2.0), &point_mass(mu), Method::Shortest, &settings(width_opt)).unwrap();
    let r_in = r - w + width_opt / 2.0;
    assert!((short.path.length() - TAU * r_in).abs() < 1e-3 * TAU * r_in, "{}", short.path.length());
}

/// The least room inside the edges over `line`'s samples, m.
fn least_room(track: &Track, line: &Raceline) -> f64 {
    let mut hint = 0.0;
    let mut least = f64::INFINITY;
    for (e, n) in line.samples[1].iter().zip(&line.samples[2]) {
        let (s, _, room) = track.locate(*e, *n, hint);
        hint = s;
        least = least.min(room);
    }
    least
}

/// A closed circuit: a 250 m straight, a 180 deg left of 40 m, 80 m, a
/// chicane (45 deg right, 90 deg left, 45 deg right, 30 m radii), the rest
/// of the back straight and a 180 deg left onto the start; its widths
/// varying between 4 and 6 m each side (points every 2 m).
fn closed_circuit() -> Track {
    let (mut e, mut n) = (vec![], vec![]);
    let (mut x, mut y, mut psi) = (0.0f64, 0.0f64, 0.0f64);
    let q = TAU / 8.0;
    let pieces = [
        (250.0, 0.0),
        (TAU / 2.0 * 40.0, 1.0 / 40.0),
        (80.0, 0.0),
        (q * 30.0, -1.0 / 30.0),
        (2.0 * q * 30.0, 1.0 / 30.0),
        (q * 30.0, -1.0 / 30.0),
        (250.0 - 80.0 - 120.0 * q.sin(), 0.0),
        (TAU / 2.0 * 40.0, 1.0 / 40.0),
    ];
    for (length, kappa) in pieces {
        let steps = (length / 0.25).round() as usize;
        for k in 0..steps {
            if k % 8 == 0 {
                e.push(x);
                n.push(y);
            }
            let ds = length / steps as f64;
            psi += kappa * ds / 2.0;
            x += ds * psi.cos();
            y += ds * psi.sin();
            psi += kappa * ds / 2.0;
        }
    }
    assert!(x.hypot(y) < 0.01, "the circuit closes: ends at ({x}, {y})");
    let count = e.len();
    let w_right: Vec<f64> = (0..count).map(|i| 5.0 + (i as f64 / 40.0).sin()).collect();
    let w_left: Vec<f64> = (0..count).map(|i| 5.0 + (i as f64 / 55.0).cos()).collect();
    Track::new(&e, &n, &w_right, &w_left, true).unwrap()
}

#[test]
fn every_line_stays_inside_the_track_at_every_sample() {
    let track = closed_circuit();
    for method in [Method::MinCurvature, Method::Shortest] {
        let line = optimise(&track, &point_mass(1.0), method, &settings(3.0)).unwrap();
        let room = least_room(&track, &line);
        // Inside the edges everywhere; the min-curvature line also keeps
        // (nearly) half of width_opt clear between its stations.
        assert!(room > 0.0, "{}: {room} m", method.name());
        if method == Method::MinCurvature {
            assert!(room > 1.5 - 0.05, "{}: {room} m", method.name());
        }
        assert!((room - line.clearance).abs() < 1e-9);
    }
}

#[test]
fn the_minimum_curvature_line_is_smoother_and_the_shortest_shorter() {
    let track = closed_circuit();
    let car = point_mass(1.0);
    let curvy = optimise(&track, &car, Method::MinCurvature, &settings(3.0)).unwrap();
    let short = optimise(&track, &car, Method::Shortest, &settings(3.0)).unwrap();
    let integral = |l: &Raceline| l.samples[4].iter().map(|k| k * k).sum::<f64>() * (l.samples[0][1] - l.samples[0][0]);
    let (_, _, _, k_centre) = track.centre().samples();
    let centre = k_centre.iter().map(|k| k * k).sum::<f64>() * track.centre().spacing();
    assert!(
        integral(&curvy) < integral(&short) && integral(&curvy) < centre,
        "{} {} {centre}",
        integral(&curvy),
        integral(&short)
    );
    assert!(short.path.length() < curvy.path.length() && short.path.length() < track.length());
    // The smoother line is the quicker here (corners dominate).
    assert!(curvy.lap.lap_time < short.lap.lap_time);
    // Converged: the linearised curvature is the line's own.
    assert!(curvy.gap < 1e-4 && curvy.iterations < 30, "{} after {}", curvy.gap, curvy.iterations);
}

#[test]
fn a_mirrored_track_gives_the_mirrored_line() {
    let track = closed_circuit();
    let mirror = track.mirrored().unwrap();
    for method in [Method::MinCurvature, Method::Shortest] {
        let a = optimise(&track, &point_mass(1.0), method, &settings(3.0)).unwrap();
        let b = optimise(&mirror, &point_mass(1.0), method, &settings(3.0)).unwrap();
        // Offsets along the normal flip sign with the mirror (left is right).
        for (x, y) in a.stations.1.iter().zip(&b.stations.1) {
            assert!((x + y).abs() < 1e-5, "{}: {x} against {y}", method.name());
        }
        assert!((a.lap.lap_time - b.lap.lap_time).abs() < 1e-6 * a.lap.lap_time);
    }
}

#[test]
fn a_track_narrower_than_the_car_is_refused_with_where() {
    let err = optimise(&ring(60.0, 2.0, 2.0), &point_mass(1.0), Method::MinCurvature, &settings(4.5)).unwrap_err();
    assert!(err.to_string().contains("4 m wide") && err.to_string().contains("width_opt = 4.5"), "{err}");
}

/// The largest lap-time gain (s) of smooth bumps (0.15 m high, about 20 m
/// long, either way, at 24 places) on `line`'s offsets, inside the room.
fn best_bump_gain(track: &Track, car: &LapCar, settings: &RacelineSettings, line: &Raceline) -> f64 {
    let (s, alpha) = &line.stations;
    let length = track.length();
    let mut best = 0.0f64;
    for k in 0..24 {
        let centre = length * (k as f64 + 0.5) / 24.0;
        for sign in [-1.0, 1.0] {
            let bumped: Vec<f64> = s
                .iter()
                .zip(alpha)
                .map(|(&si, &a)| {
                    let d = (si - centre + length / 2.0).rem_euclid(length) - length / 2.0;
                    let (wr, wl) = track.widths(si);
                    let (lo, hi) = (-(wr - settings.width_opt / 2.0), wl - settings.width_opt / 2.0);
                    (a + sign * 0.15 * (-(d / 10.0).powi(2)).exp()).clamp(lo, hi)
                })
                .collect();
            let lap = vdsim_analysis::raceline::evaluate(track, car, settings, &bumped).unwrap().lap.lap_time;
            best = best.max(line.lap.lap_time - lap);
        }
    }
    best
}

#[test]
fn the_minimum_time_line_is_quicker_and_no_bump_makes_it_quicker_still() {
    // Drag and a power limit, a diamond: the optimiser's kind of car.
    let car = LapCar {
        drag: 0.5,
        power: Some(120e3),
        drive: Table1D::constant(6.0),
        brake: 10.0,
        exponent: 1.0,
        v_max: 60.0,
        ..point_mass(1.1)
    };
    let track = closed_circuit();
    let s = settings(3.0);
    let curvy = optimise(&track, &car, Method::MinCurvature, &s).unwrap();
    let quick = optimise(&track, &car, Method::MinTime, &s).unwrap();
    assert!(quick.lap.lap_time < curvy.lap.lap_time - 0.5, "{} against {}", quick.lap.lap_time, curvy.lap.lap_time);
    assert!(least_room(&track, &quick) > 1.5 - 0.05);
    // First-order optimality by perturbation: bumps that gain on the
    // minimum-curvature line gain (next to) nothing on the minimum-time one.
    let gain_curvy = best_bump_gain(&track, &car, &s, &curvy);
    let gain_quick = best_bump_gain(&track, &car, &s, &quick);
    assert!(gain_curvy > 0.02, "the test's bumps find {gain_curvy} s on the min-curvature line");
    assert!(gain_quick < 0.1 * gain_curvy && gain_quick < 0.005, "a bump gains {gain_quick} s on the min-time line");
}
