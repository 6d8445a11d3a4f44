//! The unit tests of `analysis_figures`.

use super::*;
use vdsim::Vehicle;
use vdsim_analysis::lanekeeping::LanekeepingStudy;
use vdsim_analysis::linear::LinearBicycle;

/// The handout's car on its linear tires.
fn handout() -> LinearBicycle {
    LinearBicycle::of(&Vehicle::handout(), &vdsim::Simulation::default()).unwrap()
}

fn linear() -> LinearStudy {
    let speeds: Vec<f64> = (1..=40).map(f64::from).collect();
    LinearStudy::new(handout(), 20.0, &speeds)
}

#[test]
fn the_bode_magnitudes_are_in_decibels() {
    let study = linear();
    let figure = bode(&study);
    assert_eq!(figure.panels[0].y_label, "|r/delta| [dB re 1 1/s]");
    // At the first frequency, the closed-form |r/delta| in dB.
    let (r, _) = study.model.frequency_response(20.0, study.frequencies[0]);
    let want = 20.0 * r.abs().log10();
    assert!((figure.panels[0].series[0].y[0] - want).abs() < 1e-12, "{want}");
    // At 0.01 Hz, the textbook steady gain U / (L + K U^2 / g) in dB.
    let m = &study.model;
    let steady = 20.0 / (m.wheelbase() + m.understeer_gradient() * 400.0 / 9.81);
    assert!((want - 20.0 * steady.log10()).abs() < 0.05, "{want} dB against {steady} 1/s");
}

#[test]
fn both_branches_of_the_root_locus_pass_through_one_breakaway_point() {
    let study = linear();
    let (u, lambda) = study.breakaway.unwrap();
    assert!(u > 1.0 && u < 40.0 && study.speeds.iter().all(|&v| v != u), "between two speeds: {u}");
    let figure = root_locus(&study);
    let [one, two] = [&figure.panels[0].series[0], &figure.panels[0].series[1]];
    let meets = |s: &Series| s.x.iter().zip(&s.y).any(|(&x, &y)| x == lambda.re && y == 0.0);
    assert!(meets(one) && meets(two), "both branches through ({}, 0)", lambda.re);
}

#[test]
fn the_lookahead_panel_says_what_it_is_over_every_speed() {
    let speeds: Vec<f64> = (0..=70).map(|i| 5.0 + 0.5 * i as f64).collect();
    let study = LanekeepingStudy::new(&handout(), &speeds, 0.0538, 14.2, 0.7);
    let figures = lanekeeping_figures(&study);
    let panels = &figures[0].figure.panels;
    let lookahead = &panels[2];
    assert_eq!(lookahead.y_label, "x_LA for damping 0.7 [m]");
    // The same speed axis as the others, the config's x_LA beside it,
    // and a note where no lookahead gives the damping.
    assert!(panels.iter().all(|p| p.x_range == Some((5.0, 40.0))));
    assert!(lookahead.series.iter().any(|s| s.label == "the config's x_LA = 14.2 m" && s.y == [14.2, 14.2]));
    if study.lookahead.iter().any(Option::is_none) {
        assert!(lookahead.notes.iter().any(|n| n.text.contains("no x_LA up to 100 m gives damping 0.7")));
    }
    assert!(figures[0].figure.title.contains("below: the x_LA for damping 0.7"));
}
