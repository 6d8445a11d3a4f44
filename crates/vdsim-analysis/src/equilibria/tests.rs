//! The unit tests of `equilibria`.

use super::*;

#[test]
fn classification_follows_the_eigenvalue_signs() {
    let c = Complex::new;
    assert_eq!(EquilibriumType::classify([c(-2.0, 0.0), c(-1.0, 0.0)]), EquilibriumType::StableNode);
    assert_eq!(EquilibriumType::classify([c(1.0, 0.0), c(2.0, 0.0)]), EquilibriumType::UnstableNode);
    assert_eq!(EquilibriumType::classify([c(-1.0, 0.0), c(2.0, 0.0)]), EquilibriumType::Saddle);
    assert_eq!(EquilibriumType::classify([c(-1.0, -3.0), c(-1.0, 3.0)]), EquilibriumType::StableFocus);
    assert_eq!(EquilibriumType::classify([c(1.0, -3.0), c(1.0, 3.0)]), EquilibriumType::UnstableFocus);
}

#[test]
fn a_saddles_manifolds_follow_the_field_to_where_they_must() {
    // x' = y, y' = x - x^3 - y: the saddle at 0 has eigenvalues
    // (-1 +- sqrt 5)/2; its unstable branches end in the stable foci at
    // (+-1, 0), its stable branches come from beyond the window.
    let f = |x: [f64; 2]| Some([x[1], x[0] - x[0].powi(3) - x[1]]);
    let m = saddle_manifolds(&f, [0.0, 0.0], [2.0, 2.0], 40.0);
    assert_eq!(m.len(), 4);
    let unstable: Vec<&Manifold> = m.iter().filter(|b| !b.stable).collect();
    assert_eq!(unstable.len(), 2);
    let mut ends: Vec<f64> = unstable.iter().map(|b| *b.points.0.last().unwrap()).collect();
    ends.sort_by(f64::total_cmp);
    assert!((ends[0] + 1.0).abs() < 1e-3 && (ends[1] - 1.0).abs() < 1e-3, "{ends:?}");
    // Each branch leaves along its eigenvector: lambda+ = (sqrt 5 - 1)/2
    // has v = (1, lambda+), so the first step's slope is lambda+.
    let lp = (5f64.sqrt() - 1.0) / 2.0;
    let b = unstable[0];
    assert!((b.points.1[1] / b.points.0[1] - lp).abs() < 1e-6);
    // The stable branches leave the window (|x| or |y| reaches 2), and the
    // field is tangent to every branch: each chord is parallel to the
    // field at its midpoint to within the step's curvature.
    for b in m.iter().filter(|b| b.stable) {
        let (x, y) = (b.points.0.last().unwrap(), b.points.1.last().unwrap());
        assert!(x.abs() >= 2.0 || y.abs() >= 2.0, "ends inside at ({x}, {y})");
    }
    for b in &m {
        let (xs, ys) = &b.points;
        for k in 1..xs.len() - 1 {
            let chord = [xs[k + 1] - xs[k], ys[k + 1] - ys[k]];
            let d = f([(xs[k] + xs[k + 1]) / 2.0, (ys[k] + ys[k + 1]) / 2.0]).unwrap();
            let cross = (chord[0] * d[1] - chord[1] * d[0]) / (norm(chord) * norm(d));
            assert!(cross.abs() < 1e-3, "off the field by {cross} at point {k}");
        }
    }
    // A node has no manifolds.
    assert!(saddle_manifolds(&f, [1.0, 0.0], [2.0, 2.0], 10.0).is_empty());
}

#[test]
fn finds_every_root_of_a_known_system() {
    // x' = y, y' = x - x^3 - y: a saddle at 0, stable foci at +-1.
    let f = |x: [f64; 2]| Some([x[1], x[0] - x[0].powi(3) - x[1]]);
    let eq = find_equilibria(&f, (-2.0, 2.0), (-2.0, 2.0), 9, 1e-12);
    let mut xs: Vec<f64> = eq.iter().map(|e| e.uy).collect();
    xs.sort_by(f64::total_cmp);
    assert_eq!(xs.len(), 3, "{eq:?}");
    for (x, want) in xs.iter().zip([-1.0, 0.0, 1.0]) {
        assert!((x - want).abs() < 1e-9);
    }
    for e in &eq {
        assert!(e.residual < 1e-12);
        let want = if e.uy.abs() < 0.5 { EquilibriumType::Saddle } else { EquilibriumType::StableFocus };
        assert_eq!(e.kind, want);
    }
}
