//! `vdsim fit`: known parameters recovered from logs vdsim made itself.

use assert_cmd::Command;
use predicates::prelude::*;
use serde_json::Value;
use std::path::{Path, PathBuf};

fn vdsim() -> Command {
    Command::cargo_bin("vdsim").unwrap()
}

/// The handout's vehicle; Ca is what the fits look for.
fn vehicle(ca: [f64; 2]) -> String {
    format!(
        "[vehicle]\nm = 1737.0\nCa = [{f}, {f}, {r}, {r}]\nIzz = 3600.0\nL = 2.709\na = 1.168\nb = 1.541\n\
         mu_peak = 1.2\nmu_slide = 0.8\n",
        f = ca[0],
        r = ca[1]
    )
}

/// A drive by vdsim with cornering stiffnesses `ca`: 20 m/s, a 0.6 Hz sine
/// steer of `amplitude` rad, `extra` config lines; written as a log with
/// its own column names, Gaussian noise of `noise` (r in rad/s, ay in m/s^2)
/// added to the measured channels.
fn make_log(dir: &Path, name: &str, ca: [f64; 2], amplitude: f64, noise: [f64; 2], extra: &str) -> PathBuf {
    let cfg = dir.join(format!("{name}.toml"));
    std::fs::write(
        &cfg,
        format!(
            "{}[simulation]\ntmodel = \"fiala\"\ndt = 0.005\nt_end = 6.0\n{extra}\n[driver]\nsteer_mode = \"sine\"\n\
             amplitude = {amplitude}\nfrequency = 0.6\n",
            vehicle(ca)
        ),
    )
    .unwrap();
    let out = dir.join(name);
    vdsim().arg("run").arg(&cfg).args(["--plot", "none", "--out"]).arg(&out).assert().success();
    let csv = std::fs::read_to_string(out.join("history.csv")).unwrap();
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let col = |n: &str| header.iter().position(|h| *h == n).unwrap();
    let (t, d, u, r, ay) = (col("t"), col("delta_lf"), col("Ux"), col("r"), col("ay"));
    // A fixed-seed generator: the same noise every run of the test.
    let mut state: u64 = 0x2545_f491_4f6c_dd1d;
    let mut uniform = || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    let mut gauss = || {
        let (u1, u2) = (uniform().max(1e-300), uniform());
        (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
    };
    let mut log = String::from("time,steer,speed,yaw_rate,lat_acc\n");
    for line in csv.lines().skip(1) {
        let v: Vec<f64> = line.split(',').map(|x| x.parse().unwrap()).collect();
        log.push_str(&format!(
            "{},{},{},{},{}\n",
            v[t],
            v[d],
            v[u],
            v[r] + noise[0] * gauss(),
            v[ay] + noise[1] * gauss()
        ));
    }
    let path = dir.join(format!("{name}.csv"));
    std::fs::write(&path, log).unwrap();
    path
}

/// The fit's config: the handout's Ca (the start), the log's columns.
fn fit_config(dir: &Path, log: &Path, extra: &str) -> PathBuf {
    let cfg = dir.join("fit.toml");
    std::fs::write(
        &cfg,
        format!(
            "{}[simulation]\ntmodel = \"fiala\"\ndt = 0.005\nt_start = \"data\"\nt_end = \"data\"\n{extra}\n\
             [log]\nfile = \"{}\"\nt_column = \"time\"\ndelta_column = \"steer\"\nUx_column = \"speed\"\n\
             compare = {{ r = \"yaw_rate\", ay = \"lat_acc\" }}\n",
            vehicle([180000.0, 216000.0]),
            log.file_name().unwrap().to_string_lossy()
        ),
    )
    .unwrap();
    cfg
}

fn fit_json(out: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(out.join("fit.json")).unwrap()).unwrap()
}

const TRUE: [f64; 2] = [150000.0, 240000.0];

/// `vdsim fit CFG [ARGS] --param vehicle.Ca.front --param vehicle.Ca.rear
/// --target r --target ay --out OUT`, which must succeed: its stdout and
/// fit.json.
fn fit_both_stiffnesses(cfg: &Path, args: &[&str], out: &Path) -> (String, Value) {
    let run = vdsim()
        .arg("fit")
        .arg(cfg)
        .args(args)
        .args(["--param", "vehicle.Ca.front", "--param", "vehicle.Ca.rear", "--target", "r", "--target", "ay", "--out"])
        .arg(out)
        .assert()
        .success();
    (String::from_utf8(run.get_output().stdout.clone()).unwrap(), fit_json(out))
}

/// Asserts each stiffness of `j` within 1% of the truth.
fn assert_true_stiffnesses(j: &Value) {
    for (name, truth) in [("vehicle.Ca.front", TRUE[0]), ("vehicle.Ca.rear", TRUE[1])] {
        let value = j["params"][name]["value"].as_f64().unwrap();
        assert!((value / truth - 1.0).abs() < 0.01, "{name}: {value} against {truth}");
    }
}

#[test]
fn known_cornering_stiffnesses_come_back_from_a_clean_log() {
    let tmp = tempfile::tempdir().unwrap();
    let log = make_log(tmp.path(), "clean", TRUE, 0.04, [0.0, 0.0], "");
    let cfg = fit_config(tmp.path(), &log, "");
    let out = tmp.path().join("fit");
    let (stdout, j) = fit_both_stiffnesses(&cfg, &[], &out);
    assert!(stdout.contains("vehicle.Ca.front"), "{stdout}");
    assert_true_stiffnesses(&j);
    for name in ["vehicle.Ca.front", "vehicle.Ca.rear"] {
        let p = &j["params"][name];
        assert!(p["determined"].as_bool().unwrap(), "{p}");
        assert_eq!(p["start"].as_f64().unwrap(), if name.ends_with("front") { 180000.0 } else { 216000.0 });
    }
    // Before: the handout's Ca; after: (nearly) none.
    for r in j["rms"].as_array().unwrap() {
        assert!(r["after"].as_f64().unwrap() < 0.01 * r["before"].as_f64().unwrap(), "{r}");
    }
    assert_eq!(j["correlation"].as_array().unwrap().len(), 2);
    assert!(j["runs"].as_u64().unwrap() > 3);
    for f in ["fit_1.png", "fit_residuals.png"] {
        assert!(out.join(f).is_file(), "{f}");
    }
}

#[test]
fn with_noise_the_error_lies_within_the_reported_standard_error_and_far_starts_converge() {
    let tmp = tempfile::tempdir().unwrap();
    let log = make_log(tmp.path(), "noisy", TRUE, 0.04, [0.005, 0.1], "");
    let cfg = fit_config(tmp.path(), &log, "");
    for (start, out) in [(None, "near"), (Some(["vehicle.Ca=[60000, 60000, 500000, 500000]"]), "far")] {
        let out = tmp.path().join(out);
        let mut cmd = vdsim();
        cmd.arg("fit").arg(&cfg);
        if let Some(set) = start {
            cmd.args(["--set", set[0]]);
        }
        cmd.args(["--param", "vehicle.Ca.front=20000:600000", "--param", "vehicle.Ca.rear=20000:800000"])
            .args(["--target", "r", "--target", "ay", "--out"])
            .arg(&out)
            .assert()
            .success();
        let j = fit_json(&out);
        for (name, truth) in [("vehicle.Ca.front", TRUE[0]), ("vehicle.Ca.rear", TRUE[1])] {
            let p = &j["params"][name];
            let (value, se) = (p["value"].as_f64().unwrap(), p["std_error"].as_f64().unwrap());
            // Three standard errors: a 99.7% interval for the error of the fit.
            assert!((value - truth).abs() < 3.0 * se, "{name}: {value} +- {se} against {truth}");
            assert!(se < 0.02 * truth, "{name}: std error {se}");
        }
    }
}

#[test]
fn a_parameter_the_data_cannot_see_is_poorly_determined() {
    // A steady turn from its steady state: the yaw inertia changes nothing.
    let tmp = tempfile::tempdir().unwrap();
    // The steady state of a 0.02 rad step, taken from a long run.
    let cfg = tmp.path().join("settle.toml");
    std::fs::write(
        &cfg,
        format!(
            "{}[simulation]\ntmodel = \"fiala\"\ndt = 0.005\nt_end = 20.0\n[driver]\nsteer_mode = \"step\"\ndeltaf = 0.02\n",
            vehicle(TRUE)
        ),
    )
    .unwrap();
    let out = tmp.path().join("settle");
    vdsim().arg("run").arg(&cfg).args(["--plot", "none", "--out"]).arg(&out).assert().success();
    let s: Value = serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let (uy, r) = (s["signals"]["Uy"]["final"].as_f64().unwrap(), s["signals"]["r"]["final"].as_f64().unwrap());
    let initial = format!("[initial]\nUy = {uy}\nr = {r}\n");
    // A log of that steady turn: constant steer from the steady state.
    let log = tmp.path().join("steady.csv");
    let mut text = String::from("time,steer,speed,yaw_rate,lat_acc\n");
    for k in 0..=600 {
        text.push_str(&format!("{},0.02,20,{r},{}\n", k as f64 * 0.005, r * 20.0));
    }
    std::fs::write(&log, text).unwrap();
    let cfg = fit_config(tmp.path(), &log, &initial);
    let fit_out = tmp.path().join("fit");
    vdsim()
        .arg("fit")
        .arg(&cfg)
        .args(["--set", "vehicle.Ca=[150000, 150000, 240000, 240000]"])
        .args(["--param", "vehicle.Izz", "--param", "vehicle.Ca.front", "--target", "r", "--target", "ay", "--out"])
        .arg(&fit_out)
        .assert()
        .success()
        .stdout(predicate::str::contains("poorly determined"));
    let j = fit_json(&fit_out);
    let izz = &j["params"]["vehicle.Izz"];
    assert_eq!(izz["determined"], false, "{izz}");
    assert!(izz["std_error"].is_null(), "{izz}");
    // The front stiffness the steady turn does see.
    assert_eq!(j["params"]["vehicle.Ca.front"]["determined"], true, "{j}");
}

#[test]
fn bad_fits_are_refused_with_the_reason() {
    let tmp = tempfile::tempdir().unwrap();
    let log = make_log(tmp.path(), "clean", TRUE, 0.04, [0.0, 0.0], "");
    let cfg = fit_config(tmp.path(), &log, "");
    for (args, message) in [
        (vec!["--param", "vehicle.Caa", "--target", "r"], "the config has no key `vehicle.Caa`"),
        (vec!["--param", "vehicle.Ca", "--target", "r"], "fit `vehicle.Ca.front` and `vehicle.Ca.rear`"),
        (vec!["--param", "vehicle.Izz=5000:1000", "--target", "r"], "must be below the upper"),
        (vec!["--param", "vehicle.Izz", "--target", "beta"], "[log] compare has no `beta`"),
        (vec!["--param", "vehicle.Izz", "--param", "vehicle.Izz", "--target", "r"], "`vehicle.Izz` is named twice"),
        (vec!["--param", "simulation.dt", "--target", "r"], "`[simulation]` sets how the run is made"),
        (vec!["--param", "log.min_speed", "--target", "r"], "keys of [vehicle], [driver], [initial]"),
        (vec!["--param", "vehicle.Izz", "--target", "r:0"], "must be a number > 0"),
        (vec!["--param", "vehicle.Izz", "--target", "r", "--target", "r:2"], "`r` is named twice"),
    ] {
        vdsim()
            .arg("fit")
            .arg(&cfg)
            .args(&args)
            .args(["--out"])
            .arg(tmp.path().join("x"))
            .assert()
            .code(2)
            .stderr(predicate::str::contains(message));
    }
}

#[test]
fn steady_segments_give_the_understeer_gradient_and_with_sideslip_the_stiffnesses() {
    // Linear tires and small angles at 20 m/s, the steer held on five
    // plateaus of 3 s: each plateau's steady state is the linear bicycle's,
    // whose K is known. (With the full kinematics, atan slips and cos(delta),
    // K comes out 0.4% higher, as `analyze handling` finds too.)
    let tmp = tempfile::tempdir().unwrap();
    let (mut t, mut d) = (vec![0.0], vec![0.0]);
    for level in 1..=5 {
        let start = *t.last().unwrap();
        t.extend([start + 1.0, start + 4.0]);
        d.extend([0.008 * level as f64; 2]);
    }
    let list = |v: &[f64]| v.iter().map(|x| format!("{x}")).collect::<Vec<_>>().join(", ");
    let cfg = tmp.path().join("plateaus.toml");
    std::fs::write(
        &cfg,
        format!(
            "{}[simulation]\ndt = 0.005\nsmall_angle = true\nt_end = {}\n[driver]\nsteer_mode = \"data\"\nt_exp = [{}]\ndelta_exp = [{}]\n",
            vehicle([180000.0, 216000.0]),
            t.last().unwrap(),
            list(&t),
            list(&d)
        ),
    )
    .unwrap();
    let out = tmp.path().join("plateaus");
    vdsim().arg("run").arg(&cfg).args(["--plot", "none", "--out"]).arg(&out).assert().success();
    let csv = std::fs::read_to_string(out.join("history.csv")).unwrap();
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let col = |n: &str| header.iter().position(|h| *h == n).unwrap();
    let mut log = String::from("time,steer,speed,yaw_rate,lat_acc,sideslip\n");
    for line in csv.lines().skip(1) {
        let v: Vec<&str> = line.split(',').collect();
        let f = |n: &str| v[col(n)];
        log.push_str(&format!("{},{},{},{},{},{}\n", f("t"), f("delta_lf"), f("Ux"), f("r"), f("ay"), f("beta")));
    }
    let log_path = tmp.path().join("plateaus.csv");
    std::fs::write(&log_path, log).unwrap();
    let fit_cfg = fit_config(tmp.path(), &log_path, "");
    let text = std::fs::read_to_string(&fit_cfg).unwrap().replace(
        "compare = { r = \"yaw_rate\", ay = \"lat_acc\" }",
        "compare = { r = \"yaw_rate\", ay = \"lat_acc\", beta = \"sideslip\" }",
    );
    std::fs::write(&fit_cfg, text.replace("tmodel = \"fiala\"\n", "small_angle = true\n")).unwrap();
    let steady_out = tmp.path().join("steady");
    vdsim()
        .arg("fit")
        .arg(&fit_cfg)
        .args(["--steady", "--out"])
        .arg(&steady_out)
        .assert()
        .success()
        .stdout(predicate::str::contains("understeer gradient K ="));
    let j: Value = serde_json::from_str(&std::fs::read_to_string(steady_out.join("steady.json")).unwrap()).unwrap();
    assert_eq!(j["segments"].as_array().unwrap().len(), 5, "{j}");
    let (k, ci, lin) = (
        j["understeer_gradient"]["value"].as_f64().unwrap(),
        j["understeer_gradient"]["ci95"].as_f64().unwrap(),
        j["config_understeer_gradient"].as_f64().unwrap(),
    );
    assert!((k - lin).abs() <= ci.max(1e-4 * lin.abs()), "K {k} +- {ci} against {lin}");
    for (axle, truth) in [("front", 180000.0), ("rear", 216000.0)] {
        let c = j["cornering_stiffness"][axle]["value"].as_f64().unwrap();
        assert!((c / truth - 1.0).abs() < 0.01, "{axle}: {c} against {truth}");
    }
    assert!(steady_out.join("steady.png").is_file());
}

#[test]
fn a_held_out_log_is_reported_before_and_after_but_not_fitted_on() {
    let tmp = tempfile::tempdir().unwrap();
    let a = make_log(tmp.path(), "a", TRUE, 0.04, [0.0, 0.0], "");
    let b = make_log(tmp.path(), "b", TRUE, 0.02, [0.0, 0.0], "");
    let cfg = fit_config(tmp.path(), &a, "");
    let out = tmp.path().join("fit");
    vdsim()
        .arg("fit")
        .arg(&cfg)
        .arg("--log")
        .arg(&a)
        .arg("--holdout")
        .arg(&b)
        .args(["--param", "vehicle.Ca.front", "--param", "vehicle.Ca.rear", "--target", "r", "--out"])
        .arg(&out)
        .assert()
        .success()
        .stdout(predicate::str::contains("b.csv (held out)"));
    let j = fit_json(&out);
    let rms = j["rms"].as_array().unwrap();
    assert_eq!(rms.len(), 2, "{j}");
    let held: Vec<&Value> = rms.iter().filter(|r| r["holdout"] == true).collect();
    assert_eq!(held.len(), 1);
    assert!(held[0]["log"].as_str().unwrap().ends_with("b.csv"));
    // The same car: what fits a fits b.
    assert!(held[0]["after"].as_f64().unwrap() < 0.01 * held[0]["before"].as_f64().unwrap(), "{}", held[0]);
    assert!(out.join("fit_2.png").is_file(), "the held-out log's figure");
}

#[test]
fn a_log_fitted_on_cannot_also_be_held_out() {
    let tmp = tempfile::tempdir().unwrap();
    let log = make_log(tmp.path(), "clean", TRUE, 0.04, [0.0, 0.0], "");
    let cfg = fit_config(tmp.path(), &log, "");
    // The config's own log, and a --log named again as --holdout (by another path).
    for extra in [vec![], vec!["--log".to_string(), log.display().to_string()]] {
        vdsim()
            .arg("fit")
            .arg(&cfg)
            .args(["--param", "vehicle.Izz", "--target", "r"])
            .args(&extra)
            .arg("--holdout")
            .arg(tmp.path().join(".").join("clean.csv"))
            .args(["--out"])
            .arg(tmp.path().join("x"))
            .assert()
            .code(2)
            .stderr(predicate::str::contains("that log is also fitted on"));
    }
}

#[test]
fn a_parameter_on_its_bound_is_not_determined_and_has_no_standard_error() {
    // The truth (240000) lies above the bound: the fit ends on it.
    let tmp = tempfile::tempdir().unwrap();
    let log = make_log(tmp.path(), "clean", TRUE, 0.04, [0.0, 0.0], "");
    let cfg = fit_config(tmp.path(), &log, "");
    let out = tmp.path().join("fit");
    vdsim()
        .arg("fit")
        .arg(&cfg)
        .args(["--param", "vehicle.Ca.front", "--param", "vehicle.Ca.rear=100000:230000", "--target", "r", "--out"])
        .arg(&out)
        .assert()
        .success()
        .stdout(predicate::str::contains("at its bound"));
    let j = fit_json(&out);
    let rear = &j["params"]["vehicle.Ca.rear"];
    assert!((rear["value"].as_f64().unwrap() - 230000.0).abs() < 1.0, "{rear}");
    assert_eq!((rear["at_bound"].as_bool(), rear["determined"].as_bool()), (Some(true), Some(false)), "{rear}");
    assert!(rear["std_error"].is_null() && rear["std_error_independent"].is_null(), "{rear}");
    assert_eq!(j["params"]["vehicle.Ca.front"]["at_bound"], false);
}

#[test]
fn a_start_far_below_converges_on_the_log_scale_of_a_positive_parameter() {
    // From Ca = 30000 N/rad (a fifth of the truth) an additive step may
    // land on Ca <= 0, which the config refuses; a stiffness is searched as
    // p0 exp(x) and cannot.
    let tmp = tempfile::tempdir().unwrap();
    let log = make_log(tmp.path(), "clean", TRUE, 0.04, [0.0, 0.0], "");
    let cfg = fit_config(tmp.path(), &log, "");
    let (_, j) =
        fit_both_stiffnesses(&cfg, &["--set", "vehicle.Ca=[30000, 30000, 40000, 40000]"], &tmp.path().join("fit"));
    assert_true_stiffnesses(&j);
}

#[test]
fn weights_move_the_fit_between_targets_and_a_target_made_worse_is_said() {
    // Only the front stiffness is free and the rear is wrong: no value fits
    // both channels, and the weights choose between them.
    let tmp = tempfile::tempdir().unwrap();
    let log = make_log(tmp.path(), "clean", TRUE, 0.04, [0.0, 0.0], "");
    let cfg = fit_config(tmp.path(), &log, "");
    let after = |weights: [&str; 2]| {
        let out = tmp.path().join(format!("fit-{}-{}", weights[0], weights[1]).replace(':', "_"));
        let run = vdsim()
            .arg("fit")
            .arg(&cfg)
            .args(["--param", "vehicle.Ca.front", "--target", weights[0], "--target", weights[1], "--out"])
            .arg(&out)
            .assert()
            .success();
        let stderr = String::from_utf8(run.get_output().stderr.clone()).unwrap();
        let j = fit_json(&out);
        let rms = |t: &str| {
            let row = j["rms"].as_array().unwrap().iter().find(|r| r["target"] == t).unwrap();
            (row["before"].as_f64().unwrap(), row["after"].as_f64().unwrap())
        };
        for w in weights {
            let (name, given) = w.split_once(':').map_or((w, 1.0), |(n, g)| (n, g.parse().unwrap()));
            assert_eq!(j["target_weights"][name].as_f64(), Some(given), "{j}");
        }
        (rms("r"), rms("ay"), j["warnings"].clone(), stderr)
    };
    let (r_heavy, ay_light, _, _) = after(["r:100", "ay"]);
    let (r_light, ay_heavy, _, _) = after(["ay:100", "r"]);
    assert!(r_heavy.1 < r_light.1, "r weighted up fits r better: {} against {}", r_heavy.1, r_light.1);
    assert!(ay_heavy.1 < ay_light.1, "ay weighted up fits ay better: {} against {}", ay_heavy.1, ay_light.1);
    // A log whose ay reads 1.3 times too high (a sensor's gain), fitted
    // from the true stiffnesses: matching ay costs r, which the fit makes
    // worse, and says so; weighting ay down keeps r.
    let text = std::fs::read_to_string(&log).unwrap();
    let mut scaled = String::new();
    for (k, line) in text.lines().enumerate() {
        if k == 0 {
            scaled.push_str(line);
        } else {
            let mut v: Vec<String> = line.split(',').map(String::from).collect();
            v[4] = (v[4].parse::<f64>().unwrap() * 1.3).to_string();
            scaled.push_str(&v.join(","));
        }
        scaled.push('\n');
    }
    let gain = tmp.path().join("gain.csv");
    std::fs::write(&gain, scaled).unwrap();
    let cfg = fit_config(tmp.path(), &gain, "");
    let fitted = |weights: [&str; 2], out: &str| {
        let out = tmp.path().join(out);
        let run = vdsim()
            .arg("fit")
            .arg(&cfg)
            .args(["--set", "vehicle.Ca=[150000, 150000, 240000, 240000]"])
            .args(["--param", "vehicle.Ca.front", "--target", weights[0], "--target", weights[1], "--out"])
            .arg(&out)
            .assert()
            .success();
        (String::from_utf8(run.get_output().stderr.clone()).unwrap(), fit_json(&out))
    };
    let (stderr, j) = fitted(["r", "ay"], "gain-even");
    assert!(stderr.contains("warning: the fit made `r` worse over the fitted logs"), "{stderr}");
    assert_eq!(j["warnings"].as_array().unwrap().len(), 1, "{j}");
    let (stderr, j) = fitted(["r", "ay:1e-3"], "gain-light");
    assert!(!stderr.contains("warning"), "{stderr}");
    assert!(j["warnings"].as_array().unwrap().is_empty(), "{j}");
}

#[test]
fn the_standard_error_of_a_drive_with_correlated_noise_is_the_hac_one_and_says_so() {
    // White noise: the HAC error is near the textbook one.
    let tmp = tempfile::tempdir().unwrap();
    let log = make_log(tmp.path(), "noisy", TRUE, 0.04, [0.005, 0.1], "");
    let cfg = fit_config(tmp.path(), &log, "");
    let (stdout, j) = fit_both_stiffnesses(&cfg, &[], &tmp.path().join("fit"));
    assert!(stdout.contains("HAC sandwich"), "{stdout}");
    let u = &j["uncertainty"];
    assert!(u["method"].as_str().unwrap().contains("Newey-West"), "{u}");
    assert!(u["residual_lag1_correlation"].as_f64().unwrap().abs() < 0.1, "{u}");
    let (samples, effective) = (u["samples"].as_f64().unwrap(), u["effective_samples"].as_f64().unwrap());
    assert!(effective > 0.8 * samples && effective <= samples, "{u}");
    for name in ["vehicle.Ca.front", "vehicle.Ca.rear"] {
        let p = &j["params"][name];
        let ratio = p["std_error"].as_f64().unwrap() / p["std_error_independent"].as_f64().unwrap();
        assert!((0.7..1.5).contains(&ratio), "{name}: HAC / independent {ratio}");
    }
}

/// The CSV log at `csv` as a MAT-file of its columns (N x 1 doubles).
fn as_mat(csv: &Path, mat: &Path, compress: bool) {
    let text = std::fs::read_to_string(csv).unwrap();
    let header: Vec<String> = text.lines().next().unwrap().split(',').map(String::from).collect();
    let mut columns: Vec<Vec<f64>> = vec![Vec::new(); header.len()];
    for line in text.lines().skip(1) {
        for (c, v) in columns.iter_mut().zip(line.split(',')) {
            c.push(v.parse().unwrap());
        }
    }
    let named: Vec<(&str, &[f64])> = header.iter().map(String::as_str).zip(columns.iter().map(Vec::as_slice)).collect();
    vdsim_io::table_mat::write_mat_columns(mat, &named, compress).unwrap();
}

#[test]
fn a_matlab_log_fits_as_its_csv_does_and_a_v73_file_is_refused_saying_how_to_save_it() {
    let tmp = tempfile::tempdir().unwrap();
    let log = make_log(tmp.path(), "noisy", TRUE, 0.04, [0.005, 0.1], "");
    let cfg = fit_config(tmp.path(), &log, "");
    let (_, from_csv) = fit_both_stiffnesses(&cfg, &[], &tmp.path().join("csv"));
    for compress in [false, true] {
        let mat = tmp.path().join(format!("noisy-{compress}.mat"));
        as_mat(&log, &mat, compress);
        let out = tmp.path().join(format!("mat-{compress}"));
        let (_, from_mat) = fit_both_stiffnesses(&cfg, &["--log", mat.to_str().unwrap()], &out);
        for name in ["vehicle.Ca.front", "vehicle.Ca.rear"] {
            assert_eq!(
                from_mat["params"][name]["value"], from_csv["params"][name]["value"],
                "{name}, compress {compress}"
            );
        }
        // vdsim run replays it too, and vdsim plot draws it.
        let mat_cfg = fit_config(tmp.path(), &mat, "");
        vdsim()
            .arg("run")
            .arg(&mat_cfg)
            .args(["--plot", "none", "--out"])
            .arg(tmp.path().join("run"))
            .assert()
            .success();
        vdsim()
            .arg("plot")
            .arg(&mat)
            .args(["--y", "yaw_rate", "--x", "time", "--out"])
            .arg(tmp.path().join("plot.png"))
            .assert()
            .success();
    }
    let v73 = tmp.path().join("v73.mat");
    let mut bytes =
        b"MATLAB 7.3 MAT-file, Platform: GLNXA64, Created on: Mon Dec 21 10:00:00 2026 HDF5 schema 1.00 .".to_vec();
    bytes.resize(1024, 0);
    std::fs::write(&v73, bytes).unwrap();
    vdsim()
        .arg("run")
        .arg(fit_config(tmp.path(), &v73, ""))
        .args(["--plot", "none", "--out"])
        .arg(tmp.path().join("v73"))
        .assert()
        .code(2)
        .stderr(predicate::str::contains("MATLAB 7.3 MAT-file (HDF5)").and(predicate::str::contains("'-v7'")));
}

#[test]
fn a_vdsim_history_in_parquet_is_a_log() {
    // A run's own history.parquet replayed as a log: no error at all.
    let tmp = tempfile::tempdir().unwrap();
    let source = tmp.path().join("source.toml");
    std::fs::write(
        &source,
        format!(
            "{}[simulation]\ntmodel = \"fiala\"\ndt = 0.005\nt_end = 4.0\noutput_format = \"parquet\"\n[driver]\n\
             steer_mode = \"sine\"\namplitude = 0.04\nfrequency = 0.6\n",
            vehicle(TRUE)
        ),
    )
    .unwrap();
    let out = tmp.path().join("source");
    vdsim().arg("run").arg(&source).args(["--plot", "none", "--out"]).arg(&out).assert().success();
    let history = out.join("history.parquet");
    assert!(history.is_file());
    let cfg = tmp.path().join("replay.toml");
    std::fs::write(
        &cfg,
        format!(
            "{}[simulation]\ntmodel = \"fiala\"\ndt = 0.005\nt_start = \"data\"\nt_end = \"data\"\n[log]\nfile = \"{}\"\n\
             t_column = \"t\"\ndelta_column = \"delta_lf\"\nUx_column = \"Ux\"\ncompare = {{ r = \"r\", ay = \"ay\" }}\n",
            vehicle(TRUE),
            history.display()
        ),
    )
    .unwrap();
    let replay = tmp.path().join("replay");
    vdsim().arg("run").arg(&cfg).args(["--plot", "none", "--out"]).arg(&replay).assert().success();
    let summary: Value = serde_json::from_str(&std::fs::read_to_string(replay.join("summary.json")).unwrap()).unwrap();
    let channels = summary["replay"]["channels"].as_object().unwrap_or_else(|| panic!("{}", summary["replay"]));
    assert_eq!(channels.len(), 2);
    for c in channels.values() {
        assert!(c["samples"].as_u64().unwrap() > 700 && c["rms"].as_f64().unwrap() < 1e-9, "{c}");
    }
}
