//! Path following from the command line: the examples, `analyze
//! lanekeeping`, and every bad path input refused with exit 2 and nothing
//! written.

use assert_cmd::Command;
use predicates::prelude::*;
use serde_json::Value;
use std::path::{Path, PathBuf};

fn vdsim() -> Command {
    Command::cargo_bin("vdsim").unwrap()
}

fn examples() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples")
}

fn summary(dir: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap()
}

#[test]
fn the_circle_example_tracks_within_a_centimetre_and_records_the_path_columns() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("c");
    vdsim()
        .arg("run")
        .arg(examples().join("circle-lanekeeping.toml"))
        .args(["--plot", "svg", "--out"])
        .arg(&out)
        .assert()
        .success();
    let s = summary(&out);
    let pt = &s["path_tracking"];
    assert!(pt["max_abs_e"].as_f64().unwrap() < 0.01, "{pt}");
    assert_eq!(pt["completed"], true);
    let header = std::fs::read_to_string(out.join("history.csv")).unwrap().lines().next().unwrap().to_string();
    for col in ["s", "e", "dpsi", "K", "delta_FFW", "delta_FB", "e_LA"] {
        assert!(header.split(',').any(|c| c == col), "{col} missing from {header}");
    }
    assert!(out.join("plots/tracking.svg").exists());
}

#[test]
fn the_track_example_laps_with_the_speed_profile() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("t");
    vdsim()
        .arg("run")
        .arg(examples().join("track-profile.toml"))
        .args(["--plot", "none", "--out"])
        .arg(&out)
        .assert()
        .success();
    let pt = &summary(&out)["path_tracking"];
    let lap = pt["lap_time"].as_f64().unwrap();
    assert!(lap > 20.0 && lap < 40.0, "{pt}");
    assert!(pt["max_abs_e"].as_f64().unwrap() < 0.5, "{pt}");
}

#[test]
fn the_lane_change_counts_cones() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("l");
    let slow = ["--set", "simulation.speed=8", "--set", "simulation.t_end=16"];
    vdsim()
        .arg("run")
        .arg(examples().join("iso3888-2.toml"))
        .args(slow)
        .args(["--plot", "none", "--out"])
        .arg(&out)
        .assert()
        .success();
    assert_eq!(summary(&out)["path_tracking"]["cones_hit"], 0, "at 8 m/s the line clears every cone");
    vdsim()
        .arg("run")
        .arg(examples().join("iso3888-2.toml"))
        .args(["--plot", "none", "--out"])
        .arg(&out)
        .assert()
        .success();
    assert_eq!(summary(&out)["path_tracking"]["cones_hit"], 0, "at 60 km/h the least-curvature line clears them too");
    // The lanes' centre line with a highway lookahead cuts the transitions.
    vdsim()
        .arg("run")
        .arg(examples().join("iso3888-2.toml"))
        .args(["--set", "path.line=centre", "--set", "driver.k_LK=0.0538", "--set", "driver.x_LA=14.2"])
        .args(["--plot", "none", "--out"])
        .arg(&out)
        .assert()
        .success();
    assert!(
        summary(&out)["path_tracking"]["cones_hit"].as_u64().unwrap() > 0,
        "at 60 km/h the centre line is too tight"
    );
}

#[test]
fn analyze_lanekeeping_reports_the_closed_loop() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("a");
    vdsim()
        .args(["analyze", "lanekeeping"])
        .arg(examples().join("circle-lanekeeping.toml"))
        .args(["--speeds", "5:5:40", "--plot", "png", "--out"])
        .arg(&out)
        .assert()
        .success()
        .stdout(predicate::str::contains("stable from 5.00 to 40.00 m/s"));
    let json: Value = serde_json::from_str(&std::fs::read_to_string(out.join("lanekeeping.json")).unwrap()).unwrap();
    assert_eq!(json["speeds"].as_array().unwrap().len(), 8);
    assert_eq!(json["eigenvalues"][0].as_array().unwrap().len(), 4);
    assert!(out.join("lanekeeping.png").exists() && out.join("lanekeeping_root_locus.png").exists());
}

/// A config with `[path]` section `path` and a driver, in `dir`, run: exit 2,
/// `message` in stderr, no output folder.
fn refused(dir: &Path, path: &str, extra: &str, message: &str) {
    let config = format!(
        "[vehicle]\nm = 1737.0\nCa = 180000.0\nCx = 40000.0\nIzz = 3600.0\nL = 2.709\na = 1.168\nb = 1.541\nmu_peak = 1.2\nmu_slide = 0.8\n{extra}\n{path}\n[driver]\nsteer_mode = \"lanekeeping\"\n"
    );
    let file = dir.join("c.toml");
    std::fs::write(&file, config).unwrap();
    let out = dir.join("out");
    vdsim().arg("run").arg(&file).arg("--out").arg(&out).assert().code(2).stderr(predicate::str::contains(message));
    assert!(!out.exists(), "an output folder after bad input ({message})");
}

#[test]
fn bad_paths_are_refused_naming_the_key_or_file() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(d.join("two.csv"), "E,N\n0,0\n1,0\n").unwrap();
    std::fs::write(d.join("repeat.csv"), "E,N\n0,0\n1,0\n1,0\n2,0\n").unwrap();
    std::fs::write(d.join("nan.csv"), "E,N\n0,0\n1,0\nnan,0\n3,0\n").unwrap();
    std::fs::write(d.join("cols.csv"), "east,north\n0,0\n1,0\n2,0\n").unwrap();
    let file = |name: &str| format!("[path]\nfile = \"{name}\"\n");
    refused(d, &file("two.csv"), "", "a path needs at least 3 points, has 2");
    refused(d, &file("repeat.csv"), "", "point 2 (0-based) repeats the point before it");
    refused(d, &file("nan.csv"), "", "is not finite");
    refused(d, &file("cols.csv"), "", "has no column `E`");
    refused(d, &file("missing.csv"), "", "missing.csv");
    // Out and back, and closed = true on ends 100 m apart (points, and s, K).
    std::fs::write(d.join("cusp.csv"), "E,N\n0,0\n10,0\n20,0\n10,0.5\n0,0.5\n").unwrap();
    refused(d, &file("cusp.csv"), "", "cusp.csv");
    refused(d, &file("cusp.csv"), "", "point 2 (0-based, E = 20, N = 0 m) turns the path back on itself");
    std::fs::write(d.join("line.csv"), "s,K\n0,0\n100,0\n").unwrap();
    let closed = |name: &str| format!("[path]\nfile = \"{name}\"\nclosed = true\n");
    refused(d, &closed("line.csv"), "", "closed = true, but the path's end (E = 100, N = 0 m");
    let arc: String = (0..=31)
        .map(|i| std::f64::consts::PI * i as f64 / 31.0)
        .map(|p| format!("{},{}\n", 50.0 * p.sin(), 50.0 * (1.0 - p.cos())))
        .collect();
    std::fs::write(d.join("arc.csv"), format!("E,N\n{arc}")).unwrap();
    refused(d, &closed("arc.csv"), "", "joins point 31 back to point 0 across 100 m");
    refused(d, "[path]\nshape = \"circle\"\nradius = 0.0\n", "", "`path.radius`: radius = 0");
    refused(d, "[path]\nshape = \"iso3888-2\"\n", "", "`vehicle.width`");
    refused(d, "", "", "`[path]` is needed by steer_mode = \"lanekeeping\"");
    refused(d, "[path]\nshape = \"circle\"\n", "", "`path.radius`");
    refused(d, "[path]\nshape = \"straight\"\nradius = 5.0\n", "", "`path.radius`");
}

#[test]
fn driving_past_the_end_of_an_open_path_is_not_tracking_it() {
    // A 50 m straight at 15 m/s for 10 s: the path ends at 3.33 s, the run
    // goes on 100 m with no path. Tracking is measured to the end, with a
    // warning.
    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(examples().join("circle-lanekeeping.toml")).unwrap();
    let (before, after) = text.split_once("[path]").unwrap();
    let rest = after.split_once("\n[").map_or(String::new(), |(_, r)| format!("\n[{r}"));
    let cfg = dir.path().join("straight.toml");
    std::fs::write(&cfg, format!("{before}[path]\nshape = \"straight\"\nlength = 50.0\n{rest}")).unwrap();
    let out = dir.path().join("end");
    vdsim()
        .arg("run")
        .arg(&cfg)
        .args(["--set", "simulation.speed=15", "--set", "simulation.t_end=10", "--plot", "none", "--out"])
        .arg(&out)
        .assert()
        .success()
        .stderr(predicate::str::contains("warning: the car reached the end of the open path (50 m)"));
    let s = summary(&out);
    let pt = &s["path_tracking"];
    let at = pt["end_reached_at"].as_f64().unwrap();
    assert!((at - 50.0 / 15.0).abs() < 0.01, "{pt}");
    assert_eq!(pt["completed"], true);
    assert!(s["warnings"].as_array().unwrap().iter().any(|w| w.as_str().unwrap().contains("end of the open path")));
}
