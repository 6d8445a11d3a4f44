//! `vdsim tire`: a property file's curves and its forces at given points.

use assert_cmd::Command;
use predicates::prelude::*;
use std::path::{Path, PathBuf};

fn vdsim() -> Command {
    Command::cargo_bin("vdsim").unwrap()
}

fn sample() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/tires/sedan-245-40R18.tir")
}

#[test]
fn curves_at_chosen_loads_with_figures() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("tire");
    vdsim()
        .arg("tire")
        .arg(sample())
        .args(["--fz", "2000,4850,8000", "--out"])
        .arg(&out)
        .assert()
        .success()
        .stdout(predicate::str::contains("Fz = 4850 N: cornering stiffness 85019.0 N/rad"));
    let csv = std::fs::read_to_string(out.join("curves.csv")).unwrap();
    assert_eq!(csv.lines().next(), Some("Fz,alpha,Fy,kappa,Fx"));
    assert_eq!(csv.lines().count(), 1 + 3 * 401);
    for f in ["lateral.png", "longitudinal.png", "combined.png"] {
        assert!(out.join(f).exists(), "{f}");
    }
}

#[test]
fn forces_at_the_rows_of_a_csv() {
    let dir = tempfile::tempdir().unwrap();
    let points = dir.path().join("points.csv");
    std::fs::write(&points, "alpha,kappa,Fz\n0.05,0,4850\n0.08,0.05,4850\n0.1,0.1,0\n").unwrap();
    let out = dir.path().join("forces.csv");
    vdsim().arg("tire").arg(sample()).arg("--points").arg(&points).arg("--out").arg(&out).assert().success();
    let text = std::fs::read_to_string(&out).unwrap();
    let rows: Vec<&str> = text.lines().collect();
    assert_eq!(rows[0], "alpha,kappa,Fz,Fx,Fy");
    // At kappa = 0 the formula itself: its shifts give an Fx there, the limit
    // of Fx from either side (no jump to 0).
    assert_eq!(rows[1], "0.05,0,4850,98.63483845822518,-3419.885905403496");
    assert_eq!(rows[2], "0.08,0.05,4850,2792.352811459237,-4093.1972778507634");
    assert_eq!(rows[3], "0.1,0.1,0,0,0", "no load, no force");
}

#[test]
fn a_bad_property_file_is_bad_input_with_its_line() {
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("bad.tir");
    std::fs::write(&bad, "[UNITS]\nLENGTH = 'mm'\n").unwrap();
    vdsim()
        .arg("tire")
        .arg(&bad)
        .assert()
        .code(2)
        .stderr(predicate::str::contains("bad.tir line 2: [UNITS] LENGTH = 'mm'"));
    vdsim().arg("tire").arg(dir.path().join("none.tir")).assert().code(2).stderr(predicate::str::contains("none.tir"));
}

fn pacejka_example() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/sedan-pacejka.toml")
}

#[test]
fn relaxation_takes_the_files_lengths_or_asks_for_the_vehicles() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    vdsim()
        .arg("run")
        .arg(pacejka_example())
        .args(["--set", "simulation.relaxation=true", "--plot", "none", "--out"])
        .arg(&out)
        .assert()
        .success();
    let csv = std::fs::read_to_string(out.join("history.csv")).unwrap();
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    for name in ["alpha_lf", "alpha_kin_lf", "alpha_t_rr"] {
        assert!(header.contains(&name), "{name} in {header:?}");
    }
    let summary = std::fs::read_to_string(out.join("summary.json")).unwrap();
    assert!(summary.contains("\"relaxation\": true"), "{summary}");
    // Fiala tires have no lengths of their own.
    vdsim()
        .arg("run")
        .arg(pacejka_example())
        .args(["--set", "simulation.relaxation=true", "--set", "simulation.tmodel=fiala", "--plot", "none", "--out"])
        .arg(dir.path().join("fiala"))
        .assert()
        .code(2)
        .stderr(predicate::str::contains("`vehicle.sigma_alpha` is needed by simulation.relaxation = true"));
    vdsim()
        .arg("run")
        .arg(pacejka_example())
        .args(["--set", "simulation.relaxation=true", "--set", "vehicle.sigma_alpha=-1", "--plot", "none", "--out"])
        .arg(dir.path().join("negative"))
        .assert()
        .code(2)
        .stderr(predicate::str::contains("vehicle.sigma_alpha[lf]"));
}

#[test]
fn the_closest_fiala_tire_at_each_load() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("fit");
    vdsim()
        .arg("tire")
        .arg(sample())
        .args(["--fit-fiala", "--fz", "2000,4850", "--out"])
        .arg(&out)
        .assert()
        .success()
        .stdout(predicate::str::contains("the Fiala tire closest to Fy0(alpha)"));
    let csv = std::fs::read_to_string(out.join("fiala_fit.csv")).unwrap();
    let mut lines = csv.lines();
    assert_eq!(lines.next(), Some("Fz,Ca,mu_peak,mu_slide,fiala_peak_mu,rms_Fy,max_error_Fy,mf_Ca,mf_peak_mu"));
    for line in lines {
        let v: Vec<f64> = line.split(',').map(|x| x.parse().unwrap()).collect();
        let (fz, ca, mu_peak, mu_slide, peak, rms, mf_ca, mf_peak) = (v[0], v[1], v[2], v[3], v[4], v[5], v[7], v[8]);
        // Close to the file: the stiffness within 15%, the peak within 10%,
        // the curve within 5% of the peak force on average.
        assert!((ca / mf_ca - 1.0).abs() < 0.15, "{line}");
        assert!((peak / mf_peak - 1.0).abs() < 0.1, "{line}");
        assert!(rms < 0.05 * mf_peak * fz, "{line}");
        assert!(mu_slide < mu_peak && peak <= mu_peak, "{line}");
    }
    assert!(out.join("fiala_fit.png").exists());
    // --points and --fit-fiala are two different jobs.
    vdsim().arg("tire").arg(sample()).args(["--fit-fiala", "--points", "p.csv"]).assert().code(2);
}

#[test]
fn a_magic_formula_cars_handling_does_not_read_the_fiala_friction_keys() {
    // vehicle.mu_peak and mu_slide are the Fiala tire's: with a .tir file the
    // ramp's length, the envelope and the equilibria window come from the file.
    let dir = tempfile::tempdir().unwrap();
    let k = |sets: &[&str], name: &str| {
        let out = dir.path().join(name);
        let cfg = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/sedan-pacejka.toml");
        let mut cmd = vdsim();
        cmd.args(["analyze", "handling"]).arg(cfg);
        for s in sets {
            cmd.args(["--set", s]);
        }
        cmd.args(["--plot", "none", "--out"]).arg(&out).assert().success();
        let json: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(out.join("handling.json")).unwrap()).unwrap();
        (json["understeer_gradient_rad_per_g"].as_f64().unwrap(), json["ramp_end_time"].as_f64().unwrap())
    };
    assert_eq!(k(&[], "a"), k(&["vehicle.mu_peak=0.3", "vehicle.mu_slide=0.3"], "b"));
}

#[test]
fn points_no_tire_can_have_are_refused_with_their_row() {
    let dir = tempfile::tempdir().unwrap();
    for (row, says) in [("NaN,0,4850", "`alpha` = NaN"), ("0.1,1e300,4850", "`kappa`"), ("0.1,0,-5", "`Fz` = -5")] {
        let points = dir.path().join("points.csv");
        std::fs::write(&points, format!("alpha,kappa,Fz\n0.05,0,4850\n{row}\n")).unwrap();
        let out = dir.path().join("forces.csv");
        vdsim()
            .arg("tire")
            .arg(sample())
            .arg("--points")
            .arg(&points)
            .arg("--out")
            .arg(&out)
            .assert()
            .code(2)
            .stderr(predicate::str::contains(says).and(predicate::str::contains("row 3")));
        assert!(!out.exists());
    }
}

/// `examples/tire-test.csv`'s own column names.
const TEST_COLUMNS: &str = "Fz=FZ,alpha=SA,kappa=SL,Fx=FX,Fy=FY";

fn tire_test() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/tire-test.csv")
}

/// `vdsim tire fit` on `data` with `args`; its tire_fit.json.
fn tire_fit(data: &Path, out: &Path, args: &[&str]) -> serde_json::Value {
    vdsim()
        .args(["tire", "fit"])
        .arg(data)
        .arg("--out")
        .arg(out)
        .args(args)
        .assert()
        .success()
        .stdout(predicate::str::contains("Magic Formula 5.2 fitted in"));
    let json = out.with_file_name("tire_fit.json");
    serde_json::from_str(&std::fs::read_to_string(json).unwrap()).unwrap()
}

#[test]
fn a_fitted_tir_file_is_read_back_by_vdsim_tire_and_by_a_run() {
    let dir = tempfile::tempdir().unwrap();
    let tir = dir.path().join("fitted.tir");
    let json = tire_fit(&tire_test(), &tir, &["--angles", "deg", "--columns", TEST_COLUMNS, "--fnomin", "4850"]);
    assert_eq!(json["coefficients"].as_array().unwrap().len(), 44);
    assert!(json["stages"].as_array().unwrap().iter().all(|s| s["fitted"] == true), "{}", json["stages"]);
    assert_eq!(json["not_fitted"].as_array().unwrap().len(), 0);
    let sweeps = json["sweeps"].as_array().unwrap();
    assert_eq!(sweeps.len(), 32);
    for s in sweeps {
        let share = s["rms_percent_of_peak"].as_f64().unwrap();
        assert!((0.35..0.65).contains(&share), "{s}: the data's noise is 0.5% of the peak");
    }
    for f in
        ["tire_fit_lateral.png", "tire_fit_longitudinal.png", "tire_fit_combined_fx.png", "tire_fit_combined_fy.png"]
    {
        assert!(dir.path().join(f).is_file(), "{f}");
    }
    let text = std::fs::read_to_string(&tir).unwrap();
    assert!(text.starts_with("$ Magic Formula 5.2 coefficients fitted by vdsim tire fit"), "{text}");
    assert!(text.contains("FITTYP = 6") || text.contains("FITTYP                   = 6"));
    // The sample's cornering stiffness at its nominal load is 85019 N/rad.
    let out = vdsim()
        .arg("tire")
        .arg(&tir)
        .args(["--fz", "4850", "--plot", "none", "--out"])
        .arg(dir.path().join("c"))
        .assert()
        .success();
    let stdout = String::from_utf8(out.get_output().stdout.clone()).unwrap();
    let ca: f64 = stdout.split("cornering stiffness ").nth(1).unwrap().split(' ').next().unwrap().parse().unwrap();
    assert!((ca - 85019.0).abs() < 0.01 * 85019.0, "{stdout}");
    let cfg = dir.path().join("car.toml");
    let example = std::fs::read_to_string(pacejka_example()).unwrap();
    std::fs::write(&cfg, example.replace("tires/sedan-245-40R18.tir", tir.to_str().unwrap())).unwrap();
    assert!(std::fs::read_to_string(&cfg).unwrap().contains(tir.to_str().unwrap()));
    vdsim().arg("run").arg(&cfg).args(["--plot", "none", "--out"]).arg(dir.path().join("run")).assert().success();
}

#[test]
fn sae_data_in_a_mat_file_fit_as_their_iso_csv_does() {
    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(tire_test()).unwrap();
    let mut columns: Vec<Vec<f64>> = vec![Vec::new(); 5];
    for line in text.lines().skip(1) {
        for (c, v) in columns.iter_mut().zip(line.split(',')) {
            c.push(v.parse().unwrap());
        }
    }
    // SAE J670: the load, the slip angle and the lateral force change sign.
    for c in [0, 1, 4] {
        columns[c].iter_mut().for_each(|v| *v = -*v);
    }
    let mat = dir.path().join("sae.mat");
    let names = ["FZ", "SA", "SL", "FX", "FY"];
    let named: Vec<(&str, &[f64])> = names.iter().copied().zip(columns.iter().map(Vec::as_slice)).collect();
    vdsim_io::table_mat::write_mat_columns(&mat, &named, true).unwrap();
    let iso = tire_fit(
        &tire_test(),
        &dir.path().join("iso.tir"),
        &["--angles", "deg", "--columns", TEST_COLUMNS, "--plot", "none"],
    );
    let sae = tire_fit(
        &mat,
        &dir.path().join("sae.tir"),
        &["--angles", "deg", "--columns", TEST_COLUMNS, "--convention", "sae", "--plot", "none"],
    );
    assert_eq!(iso["coefficients"], sae["coefficients"]);
    // Read as ISO, the same data are refused, saying why.
    vdsim()
        .args(["tire", "fit"])
        .arg(&mat)
        .args(["--angles", "deg", "--columns", TEST_COLUMNS, "--out"])
        .arg(dir.path().join("wrong.tir"))
        .assert()
        .code(2)
        .stderr(predicate::str::contains("row 1: Fz = -2425: the load must be > 0 N in the ISO convention"));
    assert!(!dir.path().join("wrong.tir").exists());
}

#[test]
fn lateral_data_alone_fit_the_lateral_part_and_warn_of_the_rest() {
    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(tire_test()).unwrap();
    let mut csv = String::from("Fz,alpha,Fy\n");
    for line in text.lines().skip(1) {
        let v: Vec<&str> = line.split(',').collect();
        if v[2].parse::<f64>().unwrap() == 0.0 {
            csv.push_str(&format!("{},{},{}\n", v[0], v[1], v[4]));
        }
    }
    let data = dir.path().join("lateral.csv");
    std::fs::write(&data, csv).unwrap();
    let tir = dir.path().join("lateral.tir");
    vdsim()
        .args(["tire", "fit"])
        .arg(&data)
        .args(["--angles", "deg", "--plot", "none", "--out"])
        .arg(&tir)
        .assert()
        .success()
        .stderr(predicate::str::contains("warning: pure longitudinal not fitted: the data have no Fx"));
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("tire_fit.json")).unwrap()).unwrap();
    let not_fitted: Vec<&str> = json["not_fitted"].as_array().unwrap().iter().map(|k| k.as_str().unwrap()).collect();
    assert!(
        not_fitted.contains(&"PCX1") && not_fitted.contains(&"RBY1") && !not_fitted.contains(&"PCY1"),
        "{not_fitted:?}"
    );
    let text = std::fs::read_to_string(&tir).unwrap();
    assert!(text.contains("$ pure longitudinal: NOT fitted (the data have no Fx)"), "{text}");
    vdsim().arg("tire").arg(&tir).args(["--plot", "none", "--out"]).arg(dir.path().join("c")).assert().success();
}

#[test]
fn tyre_data_that_cannot_be_fitted_are_bad_input_saying_why() {
    let dir = tempfile::tempdir().unwrap();
    let fit = |data: &Path, args: &[&str]| {
        vdsim().args(["tire", "fit"]).arg(data).args(args).arg("--out").arg(dir.path().join("x.tir")).assert().code(2)
    };
    fit(&tire_test(), &["--angles", "deg"]).stderr(predicate::str::contains(
        "no column `Fz` for Fz (its columns: FZ, SA, SL, FX, FY); did you mean `FZ`?",
    ));
    fit(&tire_test(), &["--columns", TEST_COLUMNS]).stderr(predicate::str::contains(
        "alpha = -15: a slip angle is within +-pi/2 rad (degrees read as radians? --angles deg)",
    ));
    fit(&tire_test(), &["--columns", "Fz=FZ,slip=SA"]).stderr(predicate::str::contains("`slip` is no role"));
    let one_load = dir.path().join("one.csv");
    let text = std::fs::read_to_string(tire_test()).unwrap();
    let rows: Vec<&str> = text.lines().take(1 + 808).collect();
    std::fs::write(&one_load, rows.join("\n")).unwrap();
    fit(&one_load, &["--angles", "deg", "--columns", TEST_COLUMNS])
        .stderr(predicate::str::contains("the data have 1 load(s) (2425 N): the load dependences"));
    let nan = dir.path().join("nan.csv");
    std::fs::write(
        &nan,
        text.replacen("2425,-15.000000,0.000000,-78.96,2813.73", "2425,-15.000000,0.000000,-78.96,NaN", 1),
    )
    .unwrap();
    fit(&nan, &["--angles", "deg", "--columns", TEST_COLUMNS]).stderr(predicate::str::contains("row 1: Fy = NaN"));
    assert!(!dir.path().join("x.tir").exists());
}
