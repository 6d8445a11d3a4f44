//! `vdsim::tire::magic_formula_fit` on data generated from the sample
//! `.tir` (examples/tires/sedan-245-40R18.tir, read by our reader) with
//! Gaussian noise of 0.5% of each sweep's peak force.

use vdsim::tire::magic_formula_fit::{
    Stage, SweepKind, TestProgramme, TireFit, TireTestData, estimate_start, fit_magic_formula,
};
use vdsim::tire::pacejka::MagicFormula;

fn sample() -> MagicFormula {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/tires/sedan-245-40R18.tir");
    vdsim_io::tir::read_tir(std::path::Path::new(path)).unwrap().magic_formula().unwrap().0
}

/// Every sweep's fitted forces against the noise-free truth within 1% of
/// the sweep's peak (RMS), and against the data at the noise's level
/// (0.5%: the fit neither misses the curves nor follows the noise).
fn assert_forces_back(fit: &TireFit, data: &TireTestData, truth: &MagicFormula) {
    for s in &fit.sweeps {
        let mut worst = 0.0f64;
        for (force, measured) in [(0, s.rms_fx), (1, s.rms_fy)] {
            let Some(measured) = measured else { continue };
            let rows = s.rows.clone();
            let sum: f64 = rows
                .clone()
                .map(|i| {
                    let (f, t) = (
                        fit.formula.forces(data.alpha[i], data.kappa[i], data.fz[i]),
                        truth.forces(data.alpha[i], data.kappa[i], data.fz[i]),
                    );
                    if force == 0 { (f.0 - t.0).powi(2) } else { (f.1 - t.1).powi(2) }
                })
                .sum();
            let against_truth = (sum / rows.len() as f64).sqrt() / s.peak;
            worst = worst.max(against_truth);
            assert!(
                against_truth < 0.01,
                "{:?} at {:.0} N: {:.3}% of the peak from the truth",
                s.kind,
                s.fz,
                100.0 * against_truth
            );
            let against_data = measured / s.peak;
            assert!(
                (0.0035..0.0065).contains(&against_data),
                "{:?} at {:.0} N: RMS {:.3}% of the peak against the data (noise 0.5%)",
                s.kind,
                s.fz,
                100.0 * against_data
            );
        }
        assert!(worst > 0.0 || s.rms_fx.is_none() && s.rms_fy.is_none());
    }
}

/// Every coefficient the fit says is determined within 3 standard errors of
/// the truth (the folded signs of RBX2, RBY2 and RVY4 compared as such),
/// 25 of the 44 at least; their normalised errors neither all tiny nor
/// large (RMS between 0.3 and 2). (The ones it says are not: PEY1-3 and
/// PKX2-3, pairs the data trade against each other, and RBX1, RCX1, REX1,
/// whose set from these data lies 5 to 6 linearised errors from the
/// file's with the same forces.)
fn assert_coefficients_within_errors(fit: &TireFit, truth: &MagicFormula) {
    let mut z2 = Vec::new();
    for c in fit.coefficients.iter().filter(|c| c.determined) {
        let mut t = truth.coefficient(c.key).unwrap();
        if matches!(c.key, "RBX2" | "RBY2" | "RVY4") {
            t = t.abs();
        }
        let z = (c.value - t) / c.std_error.unwrap();
        assert!(z.abs() < 3.0, "{}: {} against {}, std error {:?}: {z:.2} sigma", c.key, c.value, t, c.std_error);
        z2.push(z * z);
    }
    assert!(z2.len() >= 25, "{} determined", z2.len());
    let rms = (z2.iter().sum::<f64>() / z2.len() as f64).sqrt();
    assert!((0.3..2.0).contains(&rms), "normalised errors' RMS {rms}");
}

#[test]
fn data_from_the_sample_tire_give_it_back_from_a_start_read_off_the_data() {
    let truth = sample();
    let data = TestProgramme::standard(truth.fnomin).run(&truth);
    let start = estimate_start(&data, None).unwrap();
    assert_eq!(start.fnomin, 5340.0, "the middle load, rounded");
    let start = estimate_start(&data, Some(truth.fnomin)).unwrap();
    let fit = fit_magic_formula(&data, &start).unwrap();
    assert!(fit.stages.iter().all(|s| s.not_fitted.is_none()), "{:?}", fit.stages);
    assert_eq!(fit.loads.len(), 4);
    assert_eq!(fit.sweeps.len(), 4 * 8, "a lateral, a longitudinal and six combined sweeps per load");
    assert_forces_back(&fit, &data, &truth);
    assert_coefficients_within_errors(&fit, &truth);
    // The correlated pairs the data cannot tell apart are said so.
    let pey1 = fit.coefficients.iter().find(|c| c.key == "PEY1").unwrap();
    assert!(!pey1.determined && pey1.correlated.unwrap().0 == "PEY3", "{pey1:?}");
}

#[test]
fn a_start_far_off_converges() {
    let truth = sample();
    let data = TestProgramme::standard(truth.fnomin).run(&truth);
    let mut start = truth.clone();
    start.pcy1 = 1.0;
    start.pdy1 *= 0.6;
    start.pky1 *= 0.4;
    start.pky2 *= 2.0;
    start.pcx1 = 1.2;
    start.pdx1 *= 1.5;
    start.pkx1 *= 2.5;
    for key in ["PHY1", "PVY1", "PHX1", "PVX1", "RBY3", "RVY1", "RHX1"] {
        *start.coefficient_mut(key).unwrap() = 0.0;
    }
    start.rbx1 = 5.0;
    start.rby1 = 20.0;
    let fit = fit_magic_formula(&data, &start).unwrap();
    assert_forces_back(&fit, &data, &truth);
    assert_coefficients_within_errors(&fit, &truth);
}

#[test]
fn lateral_data_alone_fit_the_lateral_part_and_say_the_rest_was_not() {
    let truth = sample();
    let mut programme = TestProgramme::standard(truth.fnomin);
    programme.combined_alphas.clear();
    let full = programme.run(&truth);
    let lateral: Vec<usize> = (0..full.fz.len()).filter(|&i| full.kappa[i] == 0.0).collect();
    let pick = |c: &[f64]| lateral.iter().map(|&i| c[i]).collect::<Vec<_>>();
    let data = TireTestData {
        fz: pick(&full.fz),
        alpha: pick(&full.alpha),
        kappa: vec![0.0; lateral.len()],
        fx: None,
        fy: Some(pick(full.fy.as_ref().unwrap())),
    };
    let start = estimate_start(&data, Some(truth.fnomin)).unwrap();
    let fit = fit_magic_formula(&data, &start).unwrap();
    let why = |stage: Stage| fit.stages.iter().find(|s| s.stage == stage).unwrap().not_fitted.clone();
    assert_eq!(why(Stage::Lateral), None);
    assert_eq!(why(Stage::Longitudinal).as_deref(), Some("the data have no Fx"));
    assert_eq!(why(Stage::CombinedFy).as_deref(), Some("the data have no combined sweep"));
    assert!(fit.coefficients.iter().all(|c| c.stage == Stage::Lateral));
    assert_eq!((fit.formula.pkx1, fit.formula.pcx1), (start.pkx1, start.pcx1), "kept from the start");
    assert!(fit.sweeps.iter().all(|s| s.kind == SweepKind::Lateral));
    assert_forces_back(&fit, &data, &truth);
}

#[test]
fn data_that_cannot_be_fitted_say_why() {
    let truth = sample();
    let data = TestProgramme::standard(truth.fnomin).run(&truth);
    let message = |d: &TireTestData| fit_magic_formula(d, &truth).unwrap_err().to_string();
    // One load only.
    let mut one = TestProgramme::standard(truth.fnomin);
    one.loads = vec![4000.0];
    let m = message(&one.run(&truth));
    assert!(m.starts_with("the data have 1 load(s) (4000 N): the load dependences"), "{m}");
    // A NaN.
    let mut nan = data.clone();
    nan.fy.as_mut().unwrap()[41] = f64::NAN;
    assert_eq!(message(&nan), "row 42: Fy = NaN: every value must be a finite number (remove the row, or fill it)");
    // A sweep of three points.
    let mut short = data.clone();
    for c in [&mut short.fz, &mut short.alpha, &mut short.kappa, short.fx.as_mut().unwrap(), short.fy.as_mut().unwrap()]
    {
        c.drain(104..202);
    }
    let m = message(&short);
    assert!(m.starts_with("rows 102 to 104 (pure longitudinal sweep at Fz = 2425 N) have 3 point(s)"), "{m}");
    // SAE-signed data read as ISO.
    let mut sae = data.clone();
    for f in sae.fy.as_mut().unwrap() {
        *f = -*f;
    }
    let m = message(&sae);
    assert!(m.starts_with("the lateral force rises with the slip angle") && m.contains("--convention sae"), "{m}");
    let mut negative = data;
    negative.fz[0] = -2425.0;
    assert!(message(&negative).starts_with("row 1: Fz = -2425: the load must be > 0 N"));
}

/// The written file gives the fitted formula's forces, from an MF 6.1 start
/// too (its PKY4, pressure terms and dpi are not MF 5.2's and not written:
/// they must not stay in the fitted formula).
#[test]
fn the_written_file_gives_the_fitted_forces_from_an_mf61_start_too() {
    let truth = sample();
    let data = TestProgramme::standard(truth.fnomin).run(&truth);
    let mut start = truth.clone();
    start.version = vdsim::tire::pacejka::Version::Mf61;
    start.pky4 = 1.7;
    start.ppy1 = 0.3;
    start.dpi = 0.1;
    let fit = fit_magic_formula(&data, &start).unwrap();
    let text = vdsim_io::tir::tir_text(&fit.formula, &["a test".to_string()]);
    let (back, _) =
        vdsim_io::tir::parse_tir(&text, std::path::Path::new("fitted.tir")).unwrap().magic_formula().unwrap();
    for (alpha, kappa, fz) in [(0.05, 0.0, 4000.0), (-0.1, 0.08, 6000.0), (0.02, -0.3, 2500.0)] {
        assert_eq!(back.forces(alpha, kappa, fz), fit.formula.forces(alpha, kappa, fz));
    }
    assert_forces_back(&fit, &data, &truth);
}
