//! Equilibria of the fixed-steer lateral model (issue 12): lines of
//! equilibria reported as lines, mirror images complete.

use vdsim::{Simulation, TireModel, Vehicle, Wheel};
use vdsim_analysis::equilibria::{EquilibriumStudy, EquilibriumType, LineKind};

fn study(small_angle: bool, delta_deg: f64) -> EquilibriumStudy {
    let sim = Simulation { tmodel: TireModel::Fiala, small_angle, ..Simulation::default() };
    EquilibriumStudy::new(&Vehicle::handout(), &sim, delta_deg.to_radians()).unwrap()
}

#[test]
fn where_both_axles_slide_the_equilibria_are_a_line_not_points() {
    // Before: 9 "equilibria" at delta = 0, four of them "degenerate" samples
    // of this line, one without its mirror image.
    let s = study(false, 0.0);
    let v = Vehicle::handout();
    let (g, ux) = (9.81, 20.0);
    assert_eq!(s.equilibria.len(), 3, "{:?}", s.equilibria);
    assert!(s.equilibria.iter().all(|e| e.kind != EquilibriumType::Degenerate));
    assert_eq!(s.continua.len(), 2, "{:?}", s.continua);
    // Both axles sliding: r* = mu_slide g / Ux, from where the front axle's
    // slip angle reaches its sliding angle, tan(alpha_sl) = 3 mu_peak Fz / Ca.
    let r_star = v.mu_slide[Wheel::Lf] * g / ux;
    let fz_front = v.m * g * v.b / v.l / 2.0;
    let uy_end = ux * 3.0 * v.mu_peak[Wheel::Lf] * fz_front / v.ca[Wheel::Lf] + v.a * r_star;
    let line = s.continua.iter().find(|c| c.from[1] < 0.0).unwrap();
    assert!((line.from[1] + r_star).abs() < 1e-9 && (line.to[1] + r_star).abs() < 1e-9, "{line:?}");
    assert!((line.from[0] - uy_end).abs() < 1e-4, "starts at {} against {uy_end}", line.from[0]);
    assert!(line.reaches_window_edge && (line.to[0] - 0.6 * ux).abs() < 1e-9);
    assert_eq!(line.kind, LineKind::Neutral);
}

#[test]
fn every_equilibrium_of_the_symmetric_problem_has_its_mirror_image() {
    for small_angle in [false, true] {
        let s = study(small_angle, 0.0);
        for e in &s.equilibria {
            let mirrored = s.equilibria.iter().any(|m| (m.uy + e.uy).abs() < 1e-6 && (m.r + e.r).abs() < 1e-6);
            assert!(mirrored, "no image of {e:?}");
        }
        for c in &s.continua {
            let image = s.continua.iter().any(|m| {
                (m.from[0] + c.to[0]).abs() < 1e-6
                    && (m.to[0] + c.from[0]).abs() < 1e-6
                    && (m.from[1] + c.from[1]).abs() < 1e-9
            });
            assert!(image, "no image of {c:?}");
        }
    }
}

#[test]
fn with_the_front_force_projected_a_steered_car_has_no_line() {
    // a mu Wf cos(delta) != b mu Wr: both axles sliding is no equilibrium.
    let s = study(false, -10.0);
    assert!(s.continua.is_empty(), "{:?}", s.continua);
    assert!(s.equilibria.iter().all(|e| e.kind != EquilibriumType::Degenerate));
}
