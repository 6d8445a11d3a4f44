//! The unit tests of `tir`.

use super::*;

const SAMPLE: &str = include_str!("../../../../examples/tires/sedan-245-40R18.tir");

fn sample() -> MagicFormula {
    parse_tir(SAMPLE, Path::new("sedan.tir")).unwrap().magic_formula().unwrap().0
}

/// The relaxation lengths of the PAC2002 equations (camber 0), computed
/// separately in Python from the file's PTY1 = 2.1439, PTY2 = 1.9829,
/// PTX1..3 = 2.3657, 1.4112, 0.56626, R0 = 0.344 m, FNOMIN = 4850 N:
/// sigma_alpha = PTY1 sin(2 atan(Fz/(PTY2 Fz0))) R0,
/// sigma_kappa = Fz (PTX1 + PTX2 dfz) exp(-PTX3 dfz) R0 / Fz0.
#[test]
fn the_sample_file_gives_its_relaxation_lengths() {
    let mf = sample();
    let close = |got: Option<f64>, want: f64| {
        let got = got.unwrap();
        assert!((got - want).abs() <= 1e-12 * want, "{got} against {want}");
    };
    for (fz, alpha, kappa) in [
        (4850.0, 0.5930348033038294, 0.8138008),
        (3000.0, 0.41931686935721335, 0.48259098077311013),
        (7000.0, 0.7018012425561774, 1.1554592794767418),
    ] {
        let (a, k) = mf.relaxation_lengths(fz);
        close(a, alpha);
        close(k, kappa);
    }
    // At no load, the lengths of a tenth of the nominal load.
    assert_eq!(mf.relaxation_lengths(0.0), mf.relaxation_lengths(485.0));
    // Without the coefficients (or the radius), none.
    let without = parse_tir(&SAMPLE.replace("PTY1 ", "XPTY1 ").replace("PTX1 ", "XPTX1 "), Path::new("x.tir"))
        .unwrap()
        .magic_formula()
        .unwrap()
        .0;
    assert_eq!(without.relaxation_lengths(4850.0), (None, None));
    let no_radius = parse_tir(&SAMPLE.replace("UNLOADED_RADIUS", "XRADIUS"), Path::new("x.tir"))
        .unwrap()
        .magic_formula()
        .unwrap()
        .0;
    assert_eq!(no_radius.relaxation_lengths(4850.0), (None, None));
}

/// The sample's coefficients as an MF 6.1 file (`FITTYP = 61`) with
/// PKY4, inflation-pressure terms at 250 kPa against 220 kPa, friction
/// scalings other than 1 and carcass stiffnesses.
fn mf61_text() -> String {
    let text = SAMPLE
        .replace("FITTYP                   = 6", "FITTYP                   = 61")
        .replace("LMUX                     = 1 ", "LMUX                     = 1.1 ")
        .replace("LMUY                     = 1 ", "LMUY                     = 0.9 ");
    text + "[MF61_TERMS]\nPKY4 = 1.9\nNOMPRES = 220000\nINFLPRES = 250000\nPPX1 = -0.3\nPPX2 = 0.2\nPPX3 = -0.2\n\
            PPX4 = 0.1\nPPY1 = 0.3\nPPY2 = 0.5\nPPY3 = -0.1\nPPY4 = 0.05\nLATERAL_STIFFNESS = 150000\n\
            LONGITUDINAL_STIFFNESS = 300000\nPCFY1 = 0.1\nPCFX1 = 0.05\n"
}

/// Expected values from an independent evaluation of the MF 6.1
/// equations at camber 0 (Pacejka 2012, sec. 4.3.2 with the pressure
/// terms; LMU' = 10 LMU / (1 + 9 LMU) in SVx, SVy), written separately
/// in Python from the file's text and the added keys.
#[test]
fn an_mf61_file_gives_the_hand_computed_forces() {
    let file = parse_tir(&mf61_text(), Path::new("mf61.tir")).unwrap();
    let (mf, defaulted) = file.magic_formula().unwrap();
    assert_eq!(mf.version, Version::Mf61);
    assert!(!defaulted.contains(&"PKY4") && !defaulted.contains(&"PPX1"), "{defaulted:?}");
    let close = |got: f64, want: f64| assert!((got - want).abs() <= 1e-9 * want.abs(), "{got} against {want}");
    close(mf.forces(0.05, 0.0, 4850.0).1, -3177.982445582658);
    close(mf.forces(-0.2, 0.0, 8000.0).1, 6865.865259275006);
    close(mf.fx0(0.05, 4850.0), 4280.962823362907);
    let (fx, fy) = mf.forces(0.08, 0.05, 4850.0);
    close(fx, 2805.637966837256);
    close(fy, -3723.6700892413523);
    let (fx, fy) = mf.forces(-0.05, -0.08, 6500.0);
    close(fx, -6324.184834691866);
    close(fy, 3240.5884772514873);
    close(mf.cornering_stiffness(4850.0), -81762.25595302596);
    close(mf.slip_stiffness(4850.0), 104146.71549586777);
    // Relaxation lengths from the carcass stiffnesses: |K| / Cf.
    for (fz, alpha, kappa) in
        [(4850.0, 0.5450817063535064, 0.3471557183195592), (3000.0, 0.3911612422363454, 0.20017610851304676)]
    {
        let (a, k) = mf.relaxation_lengths(fz);
        close(a.unwrap(), alpha);
        close(k.unwrap(), kappa);
    }
    // FITTYP 62 shares the force equations at camber 0.
    let mf62 =
        parse_tir(&mf61_text().replace("= 61", "= 62"), Path::new("mf62.tir")).unwrap().magic_formula().unwrap().0;
    assert_eq!(mf62.version, Version::Mf62);
    assert_eq!(mf62.forces(0.08, 0.05, 4850.0), mf.forces(0.08, 0.05, 4850.0));
}

#[test]
fn an_mf61_file_at_its_nominal_pressure_with_neutral_terms_is_the_mf52_formula() {
    // PKY4 = 2, dpi = 0 and LMU = 1: the MF 6.1 equations reduce to MF 5.2's.
    let text = SAMPLE.replace("FITTYP                   = 6", "FITTYP                   = 61")
        + "[MF61_TERMS]\nPKY4 = 2\nNOMPRES = 220000\nINFLPRES = 220000\nPPY1 = 0.3\nPPX3 = 0.2\n";
    let mf61 = parse_tir(&text, Path::new("mf61.tir")).unwrap().magic_formula().unwrap().0;
    let mf52 = sample();
    for (alpha, kappa, fz) in [(0.05, 0.0, 4850.0), (0.1, -0.05, 3000.0), (-0.3, 0.2, 7000.0)] {
        assert_eq!(mf61.forces(alpha, kappa, fz), mf52.forces(alpha, kappa, fz));
    }
}

#[test]
fn a_fittyp_vdsim_does_not_read_is_refused_with_its_line() {
    let text = SAMPLE.replace("FITTYP                   = 6", "FITTYP                   = 5");
    let err = parse_tir(&text, Path::new("old.tir")).unwrap().magic_formula().unwrap_err().to_string();
    assert_eq!(
        err,
        "old.tir line 18: FITTYP = 5: vdsim reads Magic Formula 5.2 / PAC2002 (FITTYP = 6), MF 6.1 (61) and MF 6.2 (62) files"
    );
    // Without FITTYP: MF 5.2, and said so.
    let text = SAMPLE.replace("FITTYP                   = 6", "");
    let (_, defaulted) = parse_tir(&text, Path::new("x.tir")).unwrap().magic_formula().unwrap();
    assert_eq!(defaulted.first(), Some(&"FITTYP"));
}

/// Expected values from an independent evaluation of the same equations
/// (MF 5.2 / PAC2002, gamma = 0; `vdsim::tire::pacejka`'s module docs)
/// written separately in Python from the file's text.
#[test]
fn the_sample_file_gives_the_hand_computed_forces() {
    let mf = sample();
    let close = |got: f64, want: f64| assert!((got - want).abs() <= 1e-9 * want.abs(), "{got} against {want}");
    close(mf.forces(0.05, 0.0, 4850.0).1, -3419.885905403496);
    close(mf.forces(0.1, 0.0, 2000.0).1, -2130.4372790797293);
    close(mf.forces(-0.2, 0.0, 8000.0).1, 7675.165215835902);
    close(mf.fx0(0.05, 4850.0), 4260.691763109181);
    close(mf.fx0(-0.1, 3000.0), -3477.5982078600236);
    let (fx, fy) = mf.forces(0.0, 0.05, 4850.0);
    close(fx, 4260.691763109181);
    close(fy, 70.49720312516817);
    let (fx, fy) = mf.forces(0.08, 0.05, 4850.0);
    close(fx, 2792.352811459237);
    close(fy, -4093.1972778507634);
    let (fx, fy) = mf.forces(-0.05, -0.08, 6500.0);
    close(fx, -6080.593577790872);
    close(fy, 3382.0213075313472);
    close(mf.cornering_stiffness(4850.0), -85018.98704696666);
}

proptest::proptest! {
    /// Without wheel spin the tire's lateral forces are its full forces'
    /// Fy, bit for bit (the block's shortcut changes no result).
    #[test]
    fn the_lateral_only_forces_are_the_full_ones(
        alphas in proptest::array::uniform4(-0.4..0.4f64),
        loads in proptest::array::uniform4(proptest::prop_oneof![proptest::strategy::Just(0.0), 200.0..9000.0f64]),
    ) {
        use vdsim::{PerWheel, Tire};
        let mf = std::sync::Arc::new(sample());
        let tire = vdsim::tire::pacejka::PacejkaTire { formula: PerWheel([mf.clone(), mf.clone(), mf.clone(), mf]) };
        let slip = vdsim::Slip { alpha: PerWheel(alphas), kappa: PerWheel::splat(0.0) };
        let fz = PerWheel(loads);
        let (full, lateral) = (tire.all_forces(&slip, &fz), tire.all_lateral_forces(&slip, &fz));
        for w in vdsim::Wheel::ALL {
            proptest::prop_assert_eq!(full.fy[w], lateral.fy[w], "{:?}", w);
        }
    }

    /// The formula is continuous at kappa = 0: no shortcut there (its
    /// shifts give Fx(0) = Fx0(0), the limit of Fx0 from either side).
    #[test]
    fn the_forces_are_continuous_at_zero_slip_ratio(alpha in -0.3..0.3f64, fz in 500.0..9000.0f64) {
        let mf = sample();
        let (fx0, fy0) = mf.forces(alpha, 0.0, fz);
        for tiny in [1e-15, -1e-15, 1e-12] {
            let (fx, fy) = mf.forces(alpha, tiny, fz);
            proptest::prop_assert!((fx - fx0).abs() < 1e-6 * fz, "Fx {fx0} at 0, {fx} at {tiny}");
            proptest::prop_assert!((fy - fy0).abs() < 1e-6 * fz, "Fy {fy0} at 0, {fy} at {tiny}");
        }
    }
}

#[test]
fn coefficients_that_make_no_tire_are_refused_with_their_line() {
    let line = SAMPLE.lines().position(|l| l.starts_with("PKY1")).unwrap() + 1;
    for (value, says) in [("0", "gives no lateral force"), ("21.92", "diverges")] {
        let text = SAMPLE.replace("PKY1                     = -21.92", &format!("PKY1 = {value}"));
        let err = parse_tir(&text, Path::new("bad.tir")).unwrap().magic_formula().unwrap_err().to_string();
        assert!(err.contains(&format!("bad.tir line {line}: PKY1 = {value}")) && err.contains(says), "{err}");
    }
    let text = SAMPLE.replace("PKX1                     = 22.303", "PKX1 = 0");
    let err = parse_tir(&text, Path::new("bad.tir")).unwrap().magic_formula().unwrap_err().to_string();
    assert!(err.contains("PKX1 = 0") && err.contains("slip stiffness"), "{err}");
}

#[test]
fn the_handouts_sign_convention_holds() {
    // PKY1 < 0: a small positive slip angle gives Fy = Ky alpha < 0,
    // i.e. Fy = -Ca alpha with Ca = -Ky > 0; with the shifts zeroed the
    // slope at alpha = 0 is Ky = PKY1 Fz0 sin(2 atan(Fz / (PKY2 Fz0))).
    let mut mf = sample();
    (mf.phy1, mf.phy2, mf.pvy1, mf.pvy2) = (0.0, 0.0, 0.0, 0.0);
    (mf.phx1, mf.phx2, mf.pvx1, mf.pvx2, mf.pey3, mf.pex4) = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
    for fz in [2000.0, 4850.0, 8000.0] {
        let ky = mf.cornering_stiffness(fz);
        let closed = -21.92 * 4850.0 * (2.0 * (fz / (2.0012 * 4850.0)).atan()).sin();
        assert!(ky < 0.0 && (ky - closed).abs() < 1e-9 * closed.abs());
        let alpha = 1e-6;
        let slope = (mf.fy0(alpha, fz) - mf.fy0(-alpha, fz)) / (2.0 * alpha);
        assert!((slope - ky).abs() < 1e-6 * ky.abs(), "{slope} against {ky}");
        assert!(mf.fy0(0.01, fz) < 0.0, "positive alpha, negative Fy");
        // Odd symmetry of the pure-slip forces.
        for x in [0.01, 0.1, 0.3, 1.0] {
            assert!((mf.fy0(x, fz) + mf.fy0(-x, fz)).abs() < 1e-9 * fz);
            assert!((mf.fx0(x, fz) + mf.fx0(-x, fz)).abs() < 1e-9 * fz);
        }
        // The peak lateral force is near PDY1 Fz (with its load dependence).
        // The grid's best point, then a ternary search around it.
        let best = (1..400)
            .max_by(|&i, &j| mf.fy0(-(i as f64) * 0.0025, fz).total_cmp(&mf.fy0(-(j as f64) * 0.0025, fz)))
            .unwrap();
        let (mut lo, mut hi) = ((best as f64 - 1.0) * 0.0025, (best as f64 + 1.0) * 0.0025);
        for _ in 0..200 {
            let (a, b) = (lo + (hi - lo) / 3.0, hi - (hi - lo) / 3.0);
            if mf.fy0(-a, fz) < mf.fy0(-b, fz) { lo = a } else { hi = b }
        }
        let peak = mf.fy0(-(lo + hi) / 2.0, fz);
        let dfz = (fz - 4850.0) / 4850.0;
        let d = (1.0489 - 0.18033 * dfz) * fz;
        assert!((peak - d).abs() < 1e-9 * d, "peak {peak} against D = {d}");
    }
    // No load, no force.
    assert_eq!(mf.forces(0.1, 0.1, 0.0), (0.0, 0.0));
    assert_eq!(mf.forces(0.1, 0.1, -5.0), (0.0, 0.0));
}

#[test]
fn bad_files_name_the_file_and_line() {
    let p = Path::new("bad.tir");
    let err = |text: &str| parse_tir(text, p).and_then(|f| f.magic_formula().map(|_| ())).unwrap_err().to_string();
    assert!(err("[UNITS]\nLENGTH = 'mm'\n").contains("bad.tir line 2: [UNITS] LENGTH = 'mm'"));
    assert!(err("[MODEL]\nnonsense here\n").contains("bad.tir line 2"));
    assert!(
        err(&SAMPLE.replace("PKY1                     = -21.92", "PKY1 = abc")).contains("`PKY1` = abc: not a number")
    );
    assert!(err(&SAMPLE.replace("PDY1                     = 1.0489", "")).contains("`PDY1` is missing"));
    assert!(err(&SAMPLE.replace("PDY1                     = 1.0489", "PDY1 = -1")).contains("peak force"));
    assert!(err("[VERTICAL]\nFNOMIN = 4000\n").contains("`PCX1` is missing"));
}

#[test]
fn comments_tables_and_unknown_keys_are_taken_in_stride() {
    let text = format!("{SAMPLE}\n[SHAPE]\n{{radial width\n 1.0 0.0\n}}\nNEW_KEY = 3 ! a comment\nNAME = 'a $ b'\n");
    let f = parse_tir(&text, Path::new("x.tir")).unwrap();
    assert_eq!(f.number("NEW_KEY").unwrap(), Some(3.0));
    assert_eq!(f.entries["NAME"].0, TirValue::Text("a $ b".into()));
    assert!(f.magic_formula().is_ok());
}

#[test]
fn a_written_file_reads_back_to_its_formula() {
    let path = Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/tires/sedan-245-40R18.tir"));
    let (mf, _) = read_tir(path).unwrap().magic_formula().unwrap();
    let text = tir_text(&mf, &["fitted by a test".to_string(), "two lines\nof header".to_string()]);
    assert!(text.starts_with("$ fitted by a test\n$ two lines\n$ of header\n[MDI_HEADER]"), "{text}");
    let (back, defaulted) = parse_tir(&text, Path::new("back.tir")).unwrap().magic_formula().unwrap();
    assert_eq!(back, mf);
    assert!(defaulted.is_empty(), "{defaulted:?}");
    let mut odd = mf.clone();
    odd.pdy1 = 1.0 / 3.0;
    odd.unloaded_radius = 0.0;
    let (back, _) = parse_tir(&tir_text(&odd, &[]), Path::new("odd.tir")).unwrap().magic_formula().unwrap();
    assert_eq!(back.pdy1.to_bits(), odd.pdy1.to_bits());
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig::with_cases(64))]
    /// Any finite coefficients written read back bit for bit (the
    /// fewest digits that round-trip), in every MF 5.2 key.
    #[test]
    fn any_written_coefficients_read_back_exactly(
        values in proptest::collection::vec(-1e6f64..1e6, 100),
        exponents in proptest::collection::vec(-300i32..300, 100),
    ) {
        let path = Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/tires/sedan-245-40R18.tir"));
        let (mut mf, _) = read_tir(path).unwrap().magic_formula().unwrap();
        let keys: Vec<&str> = MagicFormula::KEYS
            .iter()
            .copied()
            .filter(|k| !vdsim::tire::pacejka::MF6_ONLY.contains(k) && !matches!(*k, "FNOMIN" | "LFZO" | "PDX1" | "PDY1" | "PKY1" | "PKY2" | "PKX1" | "UNLOADED_RADIUS"))
            .collect();
        for (i, key) in keys.iter().enumerate() {
            let v = values[i % values.len()] * 10f64.powi(exponents[i % exponents.len()] / 20);
            *mf.coefficient_mut(key).unwrap() = v;
        }
        let text = tir_text(&mf, &[]);
        let file = parse_tir(&text, Path::new("p.tir")).unwrap();
        for key in keys {
            let back = file.number(key).unwrap().unwrap();
            proptest::prop_assert_eq!(back.to_bits(), mf.coefficient(key).unwrap().to_bits(), "{}", key);
        }
    }
}
