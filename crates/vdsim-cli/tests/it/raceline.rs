//! `vdsim track` and `vdsim raceline` as a user runs them: the example
//! circuit, the three methods, the line driven by the transient model, the
//! line as a path file, and bad input refused with exit 2.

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

fn json(path: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

#[test]
fn track_prints_the_example_circuit_and_draws_it() {
    let dir = tempfile::tempdir().unwrap();
    vdsim()
        .arg("track")
        .arg(examples().join("tracks/circuit.csv"))
        .arg("--out")
        .arg(dir.path())
        .assert()
        .success()
        .stdout(predicate::str::contains("1246.7 m centre line through 622 points, closed"))
        .stdout(predicate::str::contains("width 11 to 11 m"))
        .stdout(predicate::str::contains("tightest radius"));
    assert!(dir.path().join("track.png").exists());
}

#[test]
fn the_three_lines_order_as_they_should_and_min_time_drives_within_a_percent() {
    let dir = tempfile::tempdir().unwrap();
    let mut laps = Vec::new();
    for method in ["shortest", "min-curvature", "min-time"] {
        let out = dir.path().join(method);
        let mut cmd = vdsim();
        cmd.arg("raceline").arg(examples().join("raceline-circuit.toml")).args(["--method", method, "--out"]).arg(&out);
        if method != "min-time" {
            cmd.args(["--plot", "none"]);
        } else {
            cmd.arg("--drive");
        }
        cmd.assert().success().stdout(predicate::str::contains(format!("{method} line on tracks/circuit.csv")));
        let report = json(&out.join("raceline.json"));
        assert_eq!(report["method"], method);
        // The line keeps about half of width_opt (1.9 + 1.4 m) from the edges.
        assert!(report["edge_clearance_m"].as_f64().unwrap() > 1.6, "{report}");
        let header = std::fs::read_to_string(out.join("raceline.csv")).unwrap();
        assert!(header.lines().nth(1) == Some("s,x,y,psi,kappa,v,ax,ay,t"), "{}", header.lines().nth(1).unwrap());
        laps.push((report["lap_time_s"].as_f64().unwrap(), report["length_m"].as_f64().unwrap(), report));
    }
    let (shortest, curvy, quick) = (&laps[0], &laps[1], &laps[2]);
    assert!(shortest.1 < curvy.1, "the shortest line is the shortest");
    assert!(quick.0 < curvy.0 && curvy.0 < shortest.0, "lap times {} {} {}", quick.0, curvy.0, shortest.0);
    // Driven by the handout's car (lanekeeping, speed control): within 1% of
    // the line's estimate, the path error under 0.2 m.
    let drive = &quick.2["drive"];
    let ratio = drive["lap_time_ratio"].as_f64().unwrap();
    assert!((ratio - 1.0).abs() < 0.01, "{drive}");
    assert!(drive["max_abs_e_m"].as_f64().unwrap() < 0.2, "{drive}");
    let out = dir.path().join("min-time");
    for f in ["plots/raceline.png", "plots/speed.png", "plots/gg.png", "drive/history.csv", "drive/summary.json"] {
        assert!(out.join(f).exists(), "{f}");
    }
}

#[test]
fn the_line_is_a_path_file_and_its_speeds_a_speed_table() {
    let dir = tempfile::tempdir().unwrap();
    let line = dir.path().join("line");
    vdsim()
        .arg("raceline")
        .arg(examples().join("raceline-circuit.toml"))
        .args(["--plot", "none", "--out"])
        .arg(&line)
        .assert()
        .success();
    let estimate = json(&line.join("raceline.json"))["lap_time_s"].as_f64().unwrap();
    let text = std::fs::read_to_string(examples().join("raceline-circuit.toml")).unwrap();
    let config = text
        .replace("speed = \"profile\"", "speed = { file = \"line/raceline.csv\", s_column = \"s\", column = \"v\" }")
        .replace("[track]\nfile = \"tracks/circuit.csv\"", "[path]\nfile = \"line/raceline.csv\"\nclosed = true")
        .replace("t_end = 50.0", "t_end = 56.0");
    assert!(config.contains("[path]") && config.contains("line/raceline.csv"), "{config}");
    std::fs::write(dir.path().join("drive.toml"), config).unwrap();
    let out = dir.path().join("run");
    vdsim()
        .arg("run")
        .arg(dir.path().join("drive.toml"))
        .args(["--plot", "none", "--out"])
        .arg(&out)
        .assert()
        .success();
    let pt = &json(&out.join("summary.json"))["path_tracking"];
    let lap = pt["lap_time"].as_f64().unwrap();
    assert!((lap / estimate - 1.0).abs() < 0.01, "{lap} against {estimate}");
    // The run's own figure of the speed target's lap is the line's estimate.
    let target = pt["lap_time_target"].as_f64().unwrap();
    assert!((target / estimate - 1.0).abs() < 1e-3, "{target} against {estimate}");
    assert!(pt["max_abs_e"].as_f64().unwrap() < 0.2, "{pt}");
}

#[test]
fn bad_raceline_input_is_refused_with_exit_2_naming_it() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = examples().join("raceline-circuit.toml");
    let out = dir.path().join("x");
    vdsim()
        .arg("raceline")
        .arg(&cfg)
        .args(["--width-opt", "12", "--out"])
        .arg(&out)
        .assert()
        .code(2)
        .stderr(predicate::str::contains("narrower than width_opt = 12 m"));
    vdsim()
        .arg("raceline")
        .arg(&cfg)
        .args(["--width-opt=-1", "--out"])
        .arg(&out)
        .assert()
        .code(2)
        .stderr(predicate::str::contains("--width-opt -1"));
    vdsim()
        .arg("raceline")
        .arg(&cfg)
        .args(["--set", "track.file=nowhere.csv", "--out"])
        .arg(&out)
        .assert()
        .code(2)
        .stderr(predicate::str::contains("track.file").and(predicate::str::contains("nowhere.csv")));
    let bad = dir.path().join("bad.csv");
    std::fs::write(&bad, "# x_m,y_m,w_tr_right_m,w_tr_left_m\n0,0,5,5\n10,0,5,oops\n10,10,5,5\n").unwrap();
    vdsim()
        .arg("raceline")
        .arg(&cfg)
        .arg("--track")
        .arg(&bad)
        .arg("--out")
        .arg(&out)
        .assert()
        .code(2)
        .stderr(predicate::str::contains("line 3").and(predicate::str::contains("w_tr_left_m")));
    vdsim().arg("track").arg(&bad).assert().code(2).stderr(predicate::str::contains("bad.csv line 3"));
    // The default config has no track.
    vdsim()
        .args(["raceline", "--out"])
        .arg(&out)
        .assert()
        .code(2)
        .stderr(predicate::str::contains("give --track FILE"));
    assert!(!out.join("raceline.csv").exists());
}
