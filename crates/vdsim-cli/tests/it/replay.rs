//! Replaying a measured drive without hand work: a log that starts late and
//! at standstill, named once in `[log]`, compared channel by channel.

use assert_cmd::Command;
use predicates::prelude::*;
use serde_json::Value;
use std::path::Path;

fn vdsim() -> Command {
    Command::cargo_bin("vdsim").unwrap()
}

/// A vehicle without Cx: a lateral replay needs none.
const VEHICLE: &str = "[vehicle]\nm = 1737.0\nCa = [180000.0, 180000.0, 216000.0, 216000.0]\nIzz = 3600.0\n\
L = 2.709\na = 1.168\nb = 1.541\nmu_peak = 1.2\nmu_slide = 0.8\n";

/// A drive made by vdsim itself: from rest at t = 5.34 s, Ux rising to
/// 20 m/s in 3 s, a sine steer; its history is the log.
fn make_log(dir: &Path) -> std::path::PathBuf {
    let cfg = dir.join("drive.toml");
    std::fs::write(
        &cfg,
        format!(
            "{VEHICLE}[simulation]\ntmodel = \"fiala\"\ndt = 0.001\nt_start = 5.34\nt_end = 10.34\n\
             speed = {{ t = [5.34, 8.34, 10.34], Ux = [0.0, 20.0, 20.0] }}\n\
             [driver]\nsteer_mode = \"sine\"\namplitude = 0.03\nfrequency = 0.4\nsteertime = 5.34\n"
        ),
    )
    .unwrap();
    let out = dir.join("drive");
    vdsim().arg("run").arg(&cfg).args(["--plot", "none", "--out"]).arg(&out).assert().success();
    // The log's own column names, as a logger writes them.
    let csv = std::fs::read_to_string(out.join("history.csv")).unwrap();
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let (t, d, u, r, ay) = (col("t"), col("delta_lf"), col("Ux"), col("r"), col("ay"));
    let mut log = String::from("time_s,deltaRoadwheels_rad,vx_mps,r_radps,ay_mps2\n");
    for line in csv.lines().skip(1) {
        let v: Vec<&str> = line.split(',').collect();
        log.push_str(&format!("{},{},{},{},{}\n", v[t], v[d], v[u], v[r], v[ay]));
    }
    let path = dir.join("log.csv");
    std::fs::write(&path, log).unwrap();
    path
}

fn summary(dir: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap()
}

#[test]
fn a_log_named_once_replays_from_standstill_and_reports_its_errors() {
    let tmp = tempfile::tempdir().unwrap();
    make_log(tmp.path());
    let cfg = tmp.path().join("replay.toml");
    std::fs::write(
        &cfg,
        format!(
            "{VEHICLE}[simulation]\ntmodel = \"fiala\"\ndt = 0.001\nt_start = \"data\"\nt_end = \"data\"\n\
             [log]\nfile = \"log.csv\"\nt_column = \"time_s\"\ndelta_column = \"deltaRoadwheels_rad\"\n\
             Ux_column = \"vx_mps\"\ncompare = {{ r = \"r_radps\", ay = \"ay_mps2\" }}\n"
        ),
    )
    .unwrap();
    let out = tmp.path().join("replay");
    vdsim()
        .arg("run")
        .arg(&cfg)
        .args(["--out"])
        .arg(&out)
        .assert()
        .success()
        .stdout(predicate::str::contains("replay of"))
        .stdout(predicate::str::contains("r      against r_radps: RMS error 0 rad/s"));
    let s = summary(&out);
    // The same drive replayed: no error at all, over the samples at speed.
    let replay = &s["replay"];
    assert_eq!(replay["min_speed"], 5.0);
    assert_eq!(replay["samples"], 5001);
    for (channel, unit) in [("r", "rad/s"), ("ay", "m/s^2")] {
        let c = &replay["channels"][channel];
        assert_eq!(c["rms"], 0.0, "{c}");
        assert_eq!(c["max"], 0.0, "{c}");
        assert_eq!(c["unit"], unit);
        // Ux reaches 5 m/s at 5.34 + 0.75 s: the samples from there count.
        let n = c["samples"].as_u64().unwrap();
        assert!((4250..=4251).contains(&n), "{c}");
        assert!(c["measured_rms"].as_f64().unwrap() > 0.0);
    }
    assert_eq!(s["warnings"].as_array().unwrap().len(), 0);
    assert_eq!(s["config"]["simulation"]["t_start"], 5.34);
    // From standstill the lateral acceleration stays within the tires' grip.
    let ay_peak = s["signals"]["ay"]["max"].as_f64().unwrap().max(-s["signals"]["ay"]["min"].as_f64().unwrap());
    assert!(ay_peak < 1.2 * 9.81, "ay peaks at {ay_peak} m/s^2");
    assert!(out.join("plots/replay.png").is_file());
}

#[test]
fn a_run_past_its_data_warns_and_a_speed_table_with_longitudinal_states_is_refused() {
    let tmp = tempfile::tempdir().unwrap();
    make_log(tmp.path());
    let cfg = tmp.path().join("past.toml");
    std::fs::write(
        &cfg,
        format!(
            "{VEHICLE}[simulation]\ndt = 0.001\nt_start = \"data\"\nt_end = 11.0\n\
             [log]\nfile = \"log.csv\"\nt_column = \"time_s\"\ndelta_column = \"deltaRoadwheels_rad\"\nUx_column = \"vx_mps\"\n"
        ),
    )
    .unwrap();
    let out = tmp.path().join("past");
    vdsim()
        .arg("run")
        .arg(&cfg)
        .args(["--plot", "none", "--out"])
        .arg(&out)
        .assert()
        .success()
        .stderr(predicate::str::contains("warning: simulation.t_end = 11 s is past the end of"));
    let warnings = summary(&out)["warnings"].clone();
    assert_eq!(warnings.as_array().unwrap().len(), 2, "{warnings}"); // the steer and the speed table
    // A log column that is not there is named with the file's columns.
    vdsim()
        .arg("run")
        .arg(&cfg)
        .args(["--set", "log.Ux_column=speed", "--plot", "none", "--out"])
        .arg(tmp.path().join("x"))
        .assert()
        .code(2)
        .stderr(predicate::str::contains("log.csv has no column `speed`"))
        .stderr(predicate::str::contains("time_s, deltaRoadwheels_rad, vx_mps"));
    // Longitudinal states would ignore the table after t = 0.
    vdsim()
        .arg("run")
        .arg(&cfg)
        .args(["--set", "simulation.longitudinal=true", "--set", "vehicle.Re=0.31", "--set", "vehicle.Jw=1.2"])
        .args(["--set", "vehicle.Cx=40000", "--plot", "none", "--out"])
        .arg(tmp.path().join("y"))
        .assert()
        .code(2)
        .stderr(
            predicate::str::contains("torque_mode = \\\"speed_control\\\"")
                .or(predicate::str::contains("torque_mode = \"speed_control\"")),
        );
}

#[test]
fn a_replay_that_would_compare_nothing_is_refused_naming_the_key() {
    let tmp = tempfile::tempdir().unwrap();
    let log = make_log(tmp.path());
    let base = "[log]\nfile = \"log.csv\"\nt_column = \"time_s\"\ndelta_column = \"deltaRoadwheels_rad\"\n\
                Ux_column = \"vx_mps\"\n";
    let check = |extra: &str, says: &[&str]| {
        let cfg = tmp.path().join("bad.toml");
        std::fs::write(&cfg, format!("{VEHICLE}[simulation]\ntmodel = \"fiala\"\n{base}{extra}")).unwrap();
        let mut assert = vdsim().arg("check").arg(&cfg).assert().code(2);
        for s in says {
            assert = assert.stderr(predicate::str::contains(*s));
        }
    };
    // A compared name that is no history column, with the closest names.
    check("compare = { nope = \"r_radps\" }\n", &["`log.compare.nope`", "valid: Uy, r,"]);
    check("compare = { Fy_lff = \"r_radps\" }\n", &["`log.compare.Fy_lff`", "did you mean Fy_lf"]);
    // min_speed above every sample: nothing would be compared.
    check("compare = { r = \"r_radps\" }\nmin_speed = 50.0\n", &["`log.min_speed`", "above every sample's speed"]);
    // A measured column with no finite value.
    let text = std::fs::read_to_string(&log).unwrap();
    let nan: String = text
        .lines()
        .enumerate()
        .map(|(i, l)| if i == 0 { format!("{l}\n") } else { format!("{},NaN\n", l.rsplit_once(',').unwrap().0) })
        .collect();
    std::fs::write(&log, nan).unwrap();
    check("compare = { ay = \"ay_mps2\" }\n", &["`log.compare.ay`", "no finite value"]);
    // A column named twice.
    let twice = text.replacen("r_radps,ay_mps2", "r_radps,r_radps", 1);
    std::fs::write(&log, twice).unwrap();
    check("compare = { r = \"r_radps\" }\n", &["two columns named `r_radps`"]);
}

#[test]
fn a_streamed_run_reports_no_replay_errors_from_its_last_rows() {
    // A streamed run keeps only its last rows in memory: errors over those
    // would pass for the whole log's (a 1e6-row log reported "10 samples").
    let dir = tempfile::tempdir().unwrap();
    let examples = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples");
    let out = dir.path().join("streamed");
    let run = vdsim()
        .arg("run")
        .arg(examples.join("replay.toml"))
        .args(["--plot", "none", "--stream", "--out"])
        .arg(&out)
        .assert()
        .success()
        .stderr(predicate::str::contains("replay not computed"));
    let stdout = String::from_utf8(run.get_output().stdout.clone()).unwrap();
    assert!(!stdout.contains("replay of"), "{stdout}");
    let s = summary(&out);
    assert!(s["replay"].is_null(), "{}", s["replay"]);
    assert!(s["warnings"].as_array().unwrap().iter().any(|w| w.as_str().unwrap().contains("streamed")));
    // The same run in memory has them.
    let whole = dir.path().join("whole");
    vdsim()
        .arg("run")
        .arg(examples.join("replay.toml"))
        .args(["--plot", "none", "--out"])
        .arg(&whole)
        .assert()
        .success();
    assert!(summary(&whole)["replay"]["channels"]["r"]["samples"].as_u64().unwrap() > 700);
}
