//! The `vdsim` command as a user runs it.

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

const HEADER: &str = "t,Uy,r,delta_lf,delta_rf,delta_lr,delta_rr,alpha_lf,alpha_rf,alpha_lr,alpha_rr,\
Fz_lf,Fz_rf,Fz_lr,Fz_rr,Fy_lf,Fy_rf,Fy_lr,Fy_rr,dUy_dt,dr_dt,Ux,ay,beta,E,N,psi";

fn read_summary(dir: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap()
}

fn files_in(dir: &Path) -> Vec<String> {
    let mut names: Vec<_> =
        std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    names.sort();
    names
}

#[test]
fn run_without_a_config_runs_the_builtin_default() {
    let cwd = tempfile::tempdir().unwrap();
    vdsim()
        .arg("run")
        .current_dir(cwd.path())
        .assert()
        .success()
        .stdout(predicate::str::contains("r [rad/s]"))
        .stdout(predicate::str::contains("ay [m/s^2]"))
        .stdout(predicate::str::contains("Uy [m/s]"));
    let out = cwd.path().join("vdsim-out/default");
    assert_eq!(files_in(&out), ["history.csv", "plots", "summary.json"]);
    let csv = std::fs::read_to_string(out.join("history.csv")).unwrap();
    let mut lines = csv.lines();
    assert_eq!(lines.next(), Some(HEADER));
    let rows: Vec<Vec<f64>> = lines.map(|l| l.split(',').map(|v| v.parse().unwrap()).collect()).collect();
    assert_eq!(rows.len(), 3001);
    assert_eq!(rows[3000][0], 3.0);
    let summary = read_summary(&out);
    assert_eq!(summary["status"], "ok");
    assert_eq!(summary["steps"], 3000);
    assert_eq!(summary["config"]["vehicle"]["m"], 1737.0);
    assert_eq!(summary["config"]["driver"]["deltaf"], 2f64.to_radians());
    assert!(summary["integration_seconds"].as_f64().unwrap() > 0.0);
    // The CSV reads back bit for bit: its last r is the summary's final r.
    let r_final = summary["signals"]["r"]["final"].as_f64().unwrap();
    assert_eq!(rows[3000][2].to_bits(), r_final.to_bits());
    for name in HEADER.split(',').skip(1) {
        let s = &summary["signals"][name];
        for field in ["min", "max", "final", "t_min", "t_max", "unit"] {
            assert!(!s[field].is_null(), "summary lacks signals.{name}.{field}");
        }
    }
}

#[test]
fn run_an_example_into_a_chosen_folder() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out/fiala");
    vdsim()
        .args(["run", examples().join("hw1-fiala.toml").to_str().unwrap(), "--out"])
        .arg(&out)
        .assert()
        .success()
        .stdout(predicate::str::contains("fiala tires"));
    let summary = read_summary(&out);
    assert_eq!(summary["config"]["simulation"]["tmodel"], "fiala");
}

#[test]
fn the_default_folder_is_named_after_the_config() {
    let cwd = tempfile::tempdir().unwrap();
    std::fs::copy(examples().join("hw1-linear.toml"), cwd.path().join("my-car.toml")).unwrap();
    vdsim().args(["run", "my-car.toml"]).current_dir(cwd.path()).assert().success();
    assert!(cwd.path().join("vdsim-out/my-car/history.csv").exists());
}

#[test]
fn every_example_checks_and_runs() {
    let tmp = tempfile::tempdir().unwrap();
    let mut n = 0;
    for entry in std::fs::read_dir(examples()).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_none_or(|e| e != "toml") {
            continue;
        }
        n += 1;
        vdsim().arg("check").arg(&path).assert().success().stdout(predicate::str::contains("# ok:"));
        vdsim().arg("run").arg(&path).arg("--out").arg(tmp.path().join(path.file_stem().unwrap())).assert().success();
    }
    assert!(n >= 5, "only {n} examples");
}

#[test]
fn check_prints_the_resolved_config_as_toml() {
    let out = vdsim().args(["check", examples().join("data-steer.toml").to_str().unwrap()]).assert().success();
    let text = String::from_utf8(out.get_output().stdout.clone()).unwrap();
    let parsed: toml_like::Table = toml_like::parse(&text);
    assert_eq!(parsed.get("steer_mode").map(String::as_str), Some("\"data\""));
    assert_eq!(parsed.get("integrator").map(String::as_str), Some("\"euler\""));
    assert_eq!(parsed.get("g").map(String::as_str), Some("9.81"));
}

/// A minimal `key = value` reader, enough to see what `check` printed.
mod toml_like {
    pub type Table = std::collections::HashMap<String, String>;
    pub fn parse(text: &str) -> Table {
        text.lines()
            .filter_map(|l| l.split_once(" = "))
            .map(|(k, v)| (k.trim().to_string(), v.trim().to_string()))
            .collect()
    }
}

#[test]
fn explain_shows_a_blocks_call_and_equations() {
    vdsim()
        .args(["explain", "tireforces"])
        .assert()
        .success()
        .stdout(predicate::str::contains("F = tireforces(tire, slip, Fz)"))
        .stdout(predicate::str::contains("alpha_sl = atan(3 mu_peak Fz / Ca)"))
        .stdout(predicate::str::contains("(N)"));
    vdsim()
        .args(["explain", "bike"])
        .assert()
        .success()
        .stdout(predicate::str::contains("alpha_lf   [rad]     tire slip angle, lf wheel"));
}

#[test]
fn explain_without_a_name_lists_everything() {
    let out = vdsim().arg("explain").assert().success();
    let text = String::from_utf8(out.get_output().stdout.clone()).unwrap();
    for name in [
        "steering",
        "torques",
        "slips",
        "loads",
        "tireforces",
        "derivs",
        "bike",
        "linear",
        "fiala",
        "step",
        "ramp",
        "sine",
        "data",
        "euler",
    ] {
        assert!(text.contains(&format!("  {name} ")), "list lacks {name}");
    }
    vdsim().args(["explain", "nosuch"]).assert().code(2).stderr(predicate::str::contains("nothing called `nosuch`"));
    vdsim().args(["explain", "pacejka"]).assert().success().stdout(predicate::str::contains("Magic Formula 5.2"));
}

#[test]
fn explain_reads_as_text_points_other_names_to_topics_and_suggests() {
    // Text for a terminal: code indented, no fences or backticks.
    let out = vdsim().args(["explain", "relaxation"]).assert().success();
    let text = String::from_utf8(out.get_output().stdout.clone()).unwrap();
    assert!(!text.contains("```") && !text.contains('`'), "{text}");
    assert!(text.contains("\n    relaxation = true"), "{text}");
    assert!(text.trim_end().ends_with("See also: slips, tireforces, pacejka."), "{text}");
    // --markdown keeps the source.
    vdsim()
        .args(["explain", "relaxation", "--markdown"])
        .assert()
        .success()
        .stdout(predicate::str::contains("```toml"));
    // MATLAB's name leads to the method.
    vdsim()
        .args(["explain", "ode45"])
        .assert()
        .success()
        .stdout(predicate::str::contains("vdsim's is dopri5"))
        .stdout(predicate::str::contains("Dormand-Prince 5(4)"));
    // A typo gets the closest topics.
    vdsim().args(["explain", "tireforce"]).assert().code(2).stderr(predicate::str::contains("did you mean tireforces"));
}

#[test]
fn explain_shows_a_config_key_and_lists_them_all() {
    vdsim()
        .args(["explain", "vehicle.Ca"])
        .assert()
        .success()
        .stdout(predicate::str::contains("vehicle.Ca: cornering stiffness"))
        .stdout(predicate::str::contains("unit:     N/rad"))
        .stdout(predicate::str::contains("default:  none: required"));
    vdsim()
        .args(["explain", "driver.k_LK"])
        .assert()
        .success()
        .stdout(predicate::str::contains("default:  0.0538"))
        .stdout(predicate::str::contains("used by:  steer_mode = \"lanekeeping\""));
    let out = vdsim().args(["explain", "keys"]).assert().success();
    let text = String::from_utf8(out.get_output().stdout.clone()).unwrap();
    for row in ["| m | kg | required |", "| rtol | 1 | 1e-6 |", "| radius | m | required |"] {
        assert!(text.contains(row), "no {row:?} in {text}");
    }
    vdsim()
        .args(["explain", "simulation.dtt"])
        .assert()
        .code(2)
        .stderr(predicate::str::contains("did you mean simulation.dt"));
}

fn write_config(dir: &Path, name: &str, edit: impl Fn(String) -> String) -> PathBuf {
    let text = std::fs::read_to_string(examples().join("hw1-linear.toml")).unwrap();
    let path = dir.join(name);
    std::fs::write(&path, edit(text)).unwrap();
    path
}

#[test]
fn bad_input_exits_2_and_leaves_no_output() {
    type Case = (&'static str, fn(String) -> String, &'static str);
    let cases: [Case; 5] = [
        ("model.toml", |t| t.replace("\"bike\"", "\"car\""), "is not a known vehicle model; valid: bike"),
        ("typo.toml", |t| t.replace("Izz =", "Izzz ="), "did you mean `vehicle.Izz`?"),
        ("mass.toml", |t| t.replace("m = 1737.0", "m = -1737.0"), "`vehicle.m` = -1737"),
        ("syntax.toml", |t| t.replace("[driver]", "[driver"), "is not valid TOML"),
        (
            "data.toml",
            |t| t.replace("steer_mode = \"step\"", "steer_mode = \"data\"").replace("deltaf = 0.0349066", ""),
            "missing key `driver.t_exp`",
        ),
    ];
    for (name, edit, message) in cases {
        let dir = tempfile::tempdir().unwrap();
        let path = write_config(dir.path(), name, edit);
        for cmd in ["run", "check"] {
            vdsim()
                .arg(cmd)
                .arg(&path)
                .current_dir(dir.path())
                .assert()
                .code(2)
                .stderr(predicate::str::starts_with("error: "))
                .stderr(predicate::str::contains(message))
                .stderr(predicate::str::contains("panicked").not());
        }
        assert!(!dir.path().join("vdsim-out").exists(), "{name}: an output folder was left");
    }
    vdsim()
        .args(["run", "/nonexistent/car.toml"])
        .assert()
        .code(2)
        .stderr(predicate::str::contains("cannot read config file /nonexistent/car.toml"))
        // Said once: not again as the cause's own "cannot read /nonexistent/car.toml".
        .stderr(predicate::str::contains("No such file").count(1));
}

#[test]
fn a_line_of_matlab_gets_told_what_toml_wants() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = dir.path().join("course.toml");
    std::fs::write(
        &cfg,
        "vehicle.m = 1737;   % kg
",
    )
    .unwrap();
    vdsim()
        .arg("check")
        .arg(&cfg)
        .assert()
        .code(2)
        .stderr(predicate::str::contains("line 1 looks like MATLAB"))
        .stderr(predicate::str::contains("write `m = 1737` under `[vehicle]`"));
}

#[test]
fn an_output_path_that_is_a_file_is_an_error() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("taken");
    std::fs::write(&file, "x").unwrap();
    vdsim().arg("run").arg("--out").arg(&file).assert().code(2).stderr(predicate::str::contains("is not a folder"));
}

#[test]
fn a_run_that_leaves_the_sane_envelope_stops_and_keeps_its_last_steps() {
    let dir = tempfile::tempdir().unwrap();
    // Forward Euler far outside its stability region on the exactly linear
    // model, run anyway.
    let path = write_config(dir.path(), "unstable.toml", |t| {
        t.replace("speed = 20.0", "speed = 1.0")
            .replace("dt = 0.001", "dt = 0.01")
            .replace("t_end = 3.0", "t_end = 20.0\nsmall_angle = true")
    });
    let out = dir.path().join("out");
    vdsim()
        .arg("run")
        .arg(&path)
        .args(["--allow-unstable", "--out"])
        .arg(&out)
        .assert()
        .code(1)
        .stderr(predicate::str::contains("went wayward at t = "))
        .stderr(predicate::str::contains("more than the vehicle could physically reach"))
        .stderr(predicate::str::contains("failure.csv"));
    let csv = std::fs::read_to_string(out.join("history.csv")).unwrap();
    let rows = csv.lines().count() - 1;
    assert!(rows > 5 && rows < 2001, "{rows} rows");
    let failure = std::fs::read_to_string(out.join("failure.csv")).unwrap();
    assert_eq!(failure.lines().next(), csv.lines().next(), "failure.csv has every column");
    assert_eq!(failure.lines().count() - 1, rows.min(50));
    assert_eq!(failure.lines().last(), csv.lines().last());
    let summary = read_summary(&out);
    assert_eq!(summary["status"], "failed");
    assert_eq!(summary["points"], rows);
}

#[test]
fn a_run_that_goes_non_finite_names_the_time_block_and_wheel_and_keeps_the_history() {
    let dir = tempfile::tempdir().unwrap();
    // A cornering stiffness near f64::MAX: at 80 deg of steer, Ca alpha overflows.
    let path = write_config(dir.path(), "huge.toml", |t| t.replace("t_end = 3.0", "t_end = 3.0\nsmall_angle = true"));
    let out = dir.path().join("out");
    vdsim()
        .arg("run")
        .arg(&path)
        .args(["--set", "vehicle.Ca=1.7e308", "--set", "driver.deltaf_deg=80", "--allow-unstable", "--out"])
        .arg(&out)
        .assert()
        .code(1)
        .stderr(predicate::str::contains("went non-finite at t = 0.1 s: Fy_lf = inf"))
        .stderr(predicate::str::contains("first produced by block `tireforces` (wheel lf)"));
    let csv = std::fs::read_to_string(out.join("history.csv")).unwrap();
    assert_eq!(csv.lines().count() - 1, 100, "rows up to t = 0.099 s");
    let summary = read_summary(&out);
    assert_eq!(summary["status"], "failed");
    assert!(summary["error"].as_str().unwrap().contains("tireforces"));
}

#[test]
fn a_step_outside_the_stability_region_fails_the_run_before_it_starts() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    // 5 m/s: eigenvalues -105.9 and -69.6 1/s; Euler needs dt <= 2/105.9 = 0.0189 s.
    let args = ["--plot", "png", "--set", "simulation.speed=5", "--set", "simulation.dt=0.025"];
    vdsim()
        .arg("run")
        .args(args)
        .arg("--out")
        .arg(&out)
        .assert()
        .code(1)
        .stderr(predicate::str::contains(
            "the integration is unstable at t = 0 s: simulation.dt = 0.025 s is outside euler's stability region there",
        ))
        .stderr(predicate::str::contains("needs dt <= 0.01889 s"))
        .stderr(predicate::str::contains("simulation.integrator = \"dopri5\""))
        .stderr(predicate::str::contains("--allow-unstable"));
    let summary = read_summary(&out);
    assert_eq!(summary["status"], "failed");
    assert_eq!(summary["stability"][0]["stable"], false);
    assert!(!out.join("history.csv").exists(), "a run that never started has no history");
    assert!(!out.join("plots").exists(), "nor figures");
    // With --allow-unstable: a warning, the run, and the summary's entry.
    vdsim()
        .arg("run")
        .args(args)
        .args(["--allow-unstable", "--out"])
        .arg(&out)
        .assert()
        .success()
        .stderr(predicate::str::contains(
            "warning: simulation.dt = 0.025 s is outside euler's stability region at t = 0 s",
        ))
        .stderr(predicate::str::contains("the largest stable dt is 1.8893e-2 s"))
        .stderr(predicate::str::contains("integrator = \"dopri5\""));
    let summary = read_summary(&out);
    let first = &summary["stability"][0];
    assert_eq!(first["stable"], false);
    assert_eq!(first["eigenvalues"].as_array().unwrap().len(), 5, "Uy, r and the world frame E, N, psi");
    assert!(first["max_stable_dt"].as_f64().unwrap() < 0.025);
    assert!(out.join("history.csv").exists() && out.join("plots").is_dir());
    // A rerun with --plot none removes the old figures.
    vdsim().args(["run", "--plot", "none", "--out"]).arg(&out).assert().success();
    assert!(!out.join("plots").exists(), "stale figures removed");
    // The default run is well inside: no warning, a stable entry.
    let ok = dir.path().join("ok");
    vdsim()
        .args(["run", "--plot", "none", "--out"])
        .arg(&ok)
        .assert()
        .success()
        .stderr(predicate::str::contains("warning").not());
    let summary = read_summary(&ok);
    assert_eq!(summary["stability"][0]["stable"], true);
    assert_eq!(summary["integrator"]["method"], "euler");
    assert_eq!(summary["integrator"]["accepted_steps"], 3000);
}

#[test]
fn dopri5_from_the_command_line_records_its_steps() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    vdsim()
        .arg("run")
        .arg(examples().join("hw1-fiala.toml"))
        .args(["--plot", "none", "--set", "simulation.integrator=dopri5", "--set", "simulation.output=steps", "--out"])
        .arg(&out)
        .assert()
        .success();
    let summary = read_summary(&out);
    assert_eq!(summary["integrator"]["method"], "dopri5");
    let steps = summary["integrator"]["accepted_steps"].as_u64().unwrap();
    assert!(steps > 10 && steps < 1000, "{steps}");
    let csv = std::fs::read_to_string(out.join("history.csv")).unwrap();
    assert!(csv.lines().next().unwrap().ends_with(",h"));
    assert_eq!(csv.lines().count() as u64, steps + 2, "header, t = 0, one row per accepted step");
}

#[test]
fn trace_prints_every_block_in_loop_order_for_the_window() {
    let dir = tempfile::tempdir().unwrap();
    let out = vdsim()
        .args(["run", "--plot", "none", "--trace", "0.0995:0.1005", "--out"])
        .arg(dir.path().join("t"))
        .assert()
        .success();
    let text = String::from_utf8(out.get_output().stdout.clone()).unwrap();
    assert_eq!(text.matches("t = 0.1 s\n").count(), 1, "{text}");
    assert!(!text.contains("t = 0.099 s"), "outside the window");
    let order = ["state", "steering", "slips", "loads", "tireforces", "derivs", "integrate"];
    let positions: Vec<usize> = order.iter().map(|b| text.find(&format!("  {b} ")).unwrap()).collect();
    assert!(positions.windows(2).all(|w| w[0] < w[1]), "blocks out of loop order: {text}");
    assert!(text.contains("delta [rad]: lf 0.0349066"), "{text}");
    assert!(text.contains("(euler, h = 0.001 s) -> Uy = 0.00723012"), "{text}");
    assert!(text.contains("  loads       (static weights) -> Fz [N]"), "{text}");
    // Only the quantities a lateral model has: no torques, spins, slip
    // ratios or longitudinal forces, and no exponent for a plain number
    // (in the trace itself: the summary after it names the output folder,
    // whose random name may hold "e0").
    let trace = &text[..text.find("vdsim: ").expect("the run's summary after the trace")];
    for absent in ["torques", "omega", "kappa", "Fx", "dUx/dt", "e-", "e0", "e1"] {
        assert!(!trace.contains(absent), "the trace shows {absent}: {trace}");
    }
    vdsim().args(["run", "--trace", "1:0"]).assert().code(2).stderr(predicate::str::contains("T0 <= T1"));
}

#[test]
fn trace_replays_load_transfer_with_the_loads_the_run_used() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("t");
    let output = vdsim()
        .arg("run")
        .arg(examples().join("fourwheel-step.toml"))
        .args(["--plot", "none", "--trace", "1:1", "--out"])
        .arg(&out)
        .assert()
        .success();
    let text = String::from_utf8(output.get_output().stdout.clone()).unwrap();
    let csv = std::fs::read_to_string(out.join("history.csv")).unwrap();
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let row: Vec<f64> = csv.lines().nth(1001).unwrap().split(',').map(|v| v.parse().unwrap()).collect();
    let fz_lf = row[header.iter().position(|h| *h == "Fz_lf").unwrap()];
    let shown = vdsim::display::readable(fz_lf);
    assert!(text.contains(&format!("Fz [N]: lf {shown}")), "trace Fz differs from the history's {fz_lf}: {text}");
    assert!(text.contains("  loads       (ax, ay of this evaluation, solved with the forces) -> Fz"), "{text}");
}

#[test]
fn grid_times_are_the_decimals_a_person_wrote() {
    // k dt gives 0.10200000000000001 at k = 102; the grid gives 0.102.
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("t");
    vdsim().args(["run", "--plot", "none", "--out"]).arg(&out).assert().success();
    let csv = std::fs::read_to_string(out.join("history.csv")).unwrap();
    let times: Vec<&str> = csv.lines().skip(1).map(|l| l.split(',').next().unwrap()).collect();
    assert_eq!(times[102], "0.102");
    assert_eq!(times[700], "0.7");
    for (k, t) in times.iter().enumerate() {
        assert!(t.len() <= 5, "t_{k} = {t}");
        assert_eq!(t.parse::<f64>().unwrap(), k as f64 / 1000.0);
    }
    let summary = std::fs::read_to_string(out.join("summary.json")).unwrap();
    assert!(!summary.contains("0000000000"), "{summary}");
}

#[test]
fn a_longitudinal_runs_trace_shows_the_wheels() {
    let dir = tempfile::tempdir().unwrap();
    let output = vdsim()
        .arg("run")
        .arg(examples().join("braking-lock.toml"))
        .args(["--plot", "none", "--trace", "0.5:0.5", "--out"])
        .arg(dir.path().join("t"))
        .assert()
        .success();
    let text = String::from_utf8(output.get_output().stdout.clone()).unwrap();
    for present in ["t = 0.5 s", "torques", "omega [rad/s]", "kappa", "Fx [N]", "dUx/dt"] {
        assert!(text.contains(present), "the trace lacks {present}: {text}");
    }
}

#[test]
fn summary_has_step_response_metrics_for_a_step_steer_only() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("step");
    vdsim().args(["run", "--plot", "none", "--out"]).arg(&out).assert().success();
    let s = read_summary(&out);
    let r = &s["step_response"]["r"];
    assert!((r["steady_state"].as_f64().unwrap() - 0.22421).abs() < 1e-4);
    assert!(r["rise_time"].as_f64().unwrap() > 0.0 && r["settling_time"].as_f64().unwrap() > 0.0);
    assert!(s["step_response"]["ay"]["overshoot_percent"].as_f64().unwrap() > 50.0, "ay jumps at the step");
    let sine = dir.path().join("sine");
    vdsim()
        .arg("run")
        .arg(examples().join("sine-steer.toml"))
        .args(["--plot", "none", "--out"])
        .arg(&sine)
        .assert()
        .success();
    assert!(read_summary(&sine).get("step_response").is_none(), "absent, not zero, without a step");
}

#[test]
fn analyze_linear_writes_the_handling_numbers_and_figures() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("lin");
    vdsim()
        .args(["analyze", "linear", "--speeds", "5:5:40", "--out"])
        .arg(&out)
        .assert()
        .success()
        .stdout(predicate::str::contains("understeer gradient K = 0.009919 rad/g"))
        .stdout(predicate::str::contains("characteristic speed 51.76"));
    let j: Value = serde_json::from_str(&std::fs::read_to_string(out.join("linear.json")).unwrap()).unwrap();
    let k = 1737.0 * 9.81 * 1.541 / 2.709 / 360000.0 - 1737.0 * 9.81 * 1.168 / 2.709 / 432000.0;
    assert!((j["understeer_gradient_rad_per_g"].as_f64().unwrap() - k).abs() < 1e-15);
    assert!((j["understeer_gradient_deg_per_g"].as_f64().unwrap() - k.to_degrees()).abs() < 1e-12);
    assert!((j["characteristic_speed"].as_f64().unwrap() - (9.81 * 2.709 / k).sqrt()).abs() < 1e-12);
    assert!(j["critical_speed"].is_null());
    let gain = 20.0 / (2.709 + k * 400.0 / 9.81);
    assert!((j["yaw_rate_gain"].as_f64().unwrap() - gain).abs() < 1e-12 * gain);
    assert_eq!(j["eigenvalues"].as_array().unwrap().len(), 2);
    assert!(j["natural_frequency_hz"].as_f64().unwrap() > 0.0 && j["damping_ratio"].as_f64().unwrap() > 0.0);
    assert_eq!(j["speeds"].as_array().unwrap().len(), 8, "5:5:40 is 5, 10, ..., 40");
    for f in ["root_locus.png", "yaw_rate_gain.png", "bode.png"] {
        assert!(out.join(f).exists(), "{f}");
    }
    // An oversteering car has a critical speed instead.
    let over = dir.path().join("over");
    vdsim()
        .args(["analyze", "linear", "--plot", "none", "--set", "vehicle.Ca=[216000, 216000, 60000, 60000]"])
        .args(["--set", "vehicle.a=1.8", "--set", "vehicle.b=0.909", "--out"])
        .arg(&over)
        .assert()
        .success()
        .stdout(predicate::str::contains("critical speed"));
    let j: Value = serde_json::from_str(&std::fs::read_to_string(over.join("linear.json")).unwrap()).unwrap();
    assert!(j["characteristic_speed"].is_null() && j["critical_speed"].as_f64().unwrap() > 0.0);
    vdsim()
        .args(["analyze", "linear", "--speeds", "40:1"])
        .assert()
        .code(2)
        .stderr(predicate::str::contains("not a speed range"));
}

#[test]
fn analyze_handling_fits_the_linear_understeer_gradient() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("hd");
    vdsim().args(["analyze", "handling", "--out"]).arg(&out).assert().success();
    let j: Value = serde_json::from_str(&std::fs::read_to_string(out.join("handling.json")).unwrap()).unwrap();
    let k = 1737.0 * 9.81 * 1.541 / 2.709 / 360000.0 - 1737.0 * 9.81 * 1.168 / 2.709 / 432000.0;
    let fitted = j["understeer_gradient_rad_per_g"].as_f64().unwrap();
    assert!(((fitted - k) / k).abs() < 0.01, "fitted K {fitted} vs closed form {k}");
    assert!(out.join("handling.png").exists() && out.join("history.csv").exists());
    // Fiala tires: the car reaches less than mu_peak g, and understeers more.
    let fia = dir.path().join("fia");
    vdsim()
        .args(["analyze", "handling"])
        .arg(examples().join("hw1-fiala.toml"))
        .args(["--plot", "none", "--out"])
        .arg(&fia)
        .assert()
        .success();
    let j: Value = serde_json::from_str(&std::fs::read_to_string(fia.join("handling.json")).unwrap()).unwrap();
    let peak = j["peak_ay"].as_f64().unwrap();
    assert!(peak < 1.2 * 9.81 && peak > 0.6 * 9.81, "peak ay {peak}");
    assert!(j["understeer_gradient_rad_per_g"].as_f64().unwrap() > k);
}

#[test]
fn sweep_runs_every_combination_and_keeps_going_past_failures() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("sw");
    vdsim()
        .args([
            "sweep",
            "--vary",
            "simulation.speed=10:10:30",
            "--vary",
            "driver.deltaf_deg=1,2",
            "--keep-histories",
            "--out",
        ])
        .arg(&out)
        .assert()
        .success()
        .stdout(predicate::str::contains("sweep: 6 runs"));
    let csv = std::fs::read_to_string(out.join("sweep.csv")).unwrap();
    let rows: Vec<&str> = csv.lines().skip(1).collect();
    assert_eq!(rows.len(), 6);
    assert!(rows[5].starts_with("30.0,2,ok,"), "{}", rows[5]);
    assert!(out.join("runs/0006/history.csv").exists());
    // One run that fails: its row records the error, the others run, the
    // exit code says so.
    let failing = dir.path().join("failing");
    vdsim()
        .args(["sweep", "--vary", "simulation.dt=0.001,0.1", "--out"])
        .arg(&failing)
        .assert()
        .code(1)
        .stderr(predicate::str::contains("1 of 2 runs failed"));
    let csv = std::fs::read_to_string(failing.join("sweep.csv")).unwrap();
    assert!(csv.lines().nth(1).unwrap().starts_with("0.001,ok,"));
    assert!(csv.lines().nth(2).unwrap().starts_with("0.1,failed,\"the integration is unstable"));
    // Bad input in any run is bad input of the sweep: exit 2, nothing made.
    for (vary, message) in [
        ("simulation.dt=0.001,-1", "run 2 of the sweep (simulation.dt=-1)"),
        ("simulation.foo=1,2", "simulation.foo"),
        ("simulation.tmodel=linear,fialaa", "fialaa"),
    ] {
        let bad = dir.path().join("bad");
        vdsim()
            .args(["sweep", "--vary", vary, "--out"])
            .arg(&bad)
            .assert()
            .code(2)
            .stderr(predicate::str::contains(message));
        assert!(!bad.exists(), "{vary}: no folder after bad input");
    }
    vdsim()
        .args(["sweep", "--vary", "driver.deltaf_deg=0:1:100000", "--vary", "simulation.speed=0:1:100000"])
        .assert()
        .code(2)
        .stderr(predicate::str::contains("more than 1000000 combinations"));
    vdsim()
        .args(["sweep", "--vary", "simulation.speed=40:5:10"])
        .assert()
        .code(2)
        .stderr(predicate::str::contains("not a range"));
}

#[test]
fn analyze_equilibria_finds_true_zeros_and_classifies_them() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("eq");
    vdsim()
        .args(["analyze", "equilibria"])
        .arg(examples().join("hw1-fiala.toml"))
        .args(["--delta-deg", "0", "--set", "simulation.small_angle=true", "--out"])
        .arg(&out)
        .assert()
        .success()
        .stdout(predicate::str::contains("stable focus"))
        .stdout(predicate::str::contains("saddle"));
    assert!(out.join("phase_portrait.png").exists());
    let j: Value = serde_json::from_str(&std::fs::read_to_string(out.join("equilibria.json")).unwrap()).unwrap();
    let eq = j["equilibria"].as_array().unwrap();
    assert!(eq.len() >= 3, "straight running and a pair of drift equilibria: {eq:?}");
    let mut saw_origin = false;
    for e in eq {
        assert!(e["residual"].as_f64().unwrap() < 1e-9);
        let l: Vec<(f64, f64)> = e["eigenvalues"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| (v[0].as_f64().unwrap(), v[1].as_f64().unwrap()))
            .collect();
        let kind = e["type"].as_str().unwrap();
        let expected = if l[0].1.abs() > 1e-9 {
            if l[0].0 < 0.0 { "stable focus" } else { "unstable focus" }
        } else if l[0].0 < 0.0 && l[1].0 < 0.0 {
            "stable node"
        } else if l[0].0 > 0.0 && l[1].0 > 0.0 {
            "unstable node"
        } else {
            "saddle"
        };
        assert_eq!(kind, expected, "{e}");
        if e["Uy"].as_f64().unwrap().abs() < 1e-9 && e["r"].as_f64().unwrap().abs() < 1e-9 {
            saw_origin = true;
            assert_eq!(kind, "stable focus", "straight running at 20 m/s is stable");
        }
    }
    assert!(saw_origin);
}

#[test]
fn a_car_still_sliding_out_has_no_steady_state() {
    // At 40 m/s with Fiala tires the 2 deg step leaves the car sliding out:
    // dUy/dt is still about -4 m/s^2 at the end. Its Uy has no steady state,
    // no settling time: null, with a warning saying so.
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("slide");
    vdsim()
        .arg("run")
        .arg(examples().join("hw1-fiala.toml"))
        .args(["--set", "simulation.speed=40", "--set", "driver.deltaf_deg=2", "--plot", "none", "--out"])
        .arg(&out)
        .assert()
        .success()
        .stderr(predicate::str::contains("warning: Uy has not settled by the end"));
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let uy = &summary["step_response"]["Uy"];
    assert!(uy["steady_state"].is_null() && uy["settling_time"].is_null() && uy["settled"] == false, "{uy}");
    assert!(uy["peak"].as_f64().is_some(), "the peak is still a result");
    assert!(summary["warnings"].as_array().unwrap().iter().any(|w| w.as_str().unwrap().contains("Uy has not settled")));
    // The handout's default settles: every metric there.
    let out = dir.path().join("default");
    vdsim().arg("run").args(["--plot", "none", "--out"]).arg(&out).assert().success();
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["step_response"]["r"]["settled"], true);
    assert!(summary["step_response"]["r"]["settling_time"].as_f64().is_some());
}

#[test]
fn every_example_in_the_help_runs_as_written() {
    // `vdsim --help`'s examples, typed in a fresh folder beside `examples/`:
    // each runs (no placeholder file names).
    let help = vdsim().arg("--help").assert().success().get_output().stdout.clone();
    let help = String::from_utf8(help).unwrap();
    let dir = tempfile::tempdir().unwrap();
    std::os::unix::fs::symlink(examples(), dir.path().join("examples")).unwrap();
    let lines: Vec<&str> = help
        .lines()
        .skip_while(|l| !l.starts_with("Examples:"))
        .filter_map(|l| l.trim().strip_prefix("vdsim "))
        .collect();
    assert!(lines.len() >= 10, "{help}");
    for line in lines {
        // The command, without the description after two spaces.
        let command = line.split("  ").next().unwrap();
        let args: Vec<&str> = command.split_whitespace().collect();
        let mut cmd = vdsim();
        cmd.current_dir(dir.path()).args(&args);
        if matches!(args[0], "run" | "compare" | "sweep" | "analyze") {
            cmd.args(["--plot", "none"]);
        }
        cmd.assert().success();
    }
}

#[test]
fn values_no_real_vehicle_has_get_a_warning_naming_the_likely_unit() {
    let dir = tempfile::tempdir().unwrap();
    for (set, says) in [
        ("driver.deltaf=2.0", "did you mean deltaf_deg = 2?"),
        ("simulation.speed=72", "if you meant 72 km/h, that is 20 m/s"),
        ("vehicle.m=1.737", "did you mean 1737 kg"),
    ] {
        let out = dir.path().join(set.replace(['.', '='], "_"));
        let assert = vdsim()
            .arg("run")
            .arg(examples().join("hw1-fiala.toml"))
            .args(["--set", set, "--plot", "none", "--out"])
            .arg(&out)
            .assert()
            .stderr(predicate::str::contains(says));
        // The run itself may still go on (a warning, not an error) or fail on
        // what the value does, but the likely mistake is said first.
        let code = assert.get_output().status.code();
        assert!(matches!(code, Some(0) | Some(1)), "{set}: {code:?}");
    }
    // The handout's own values: no warning.
    vdsim()
        .arg("run")
        .arg(examples().join("hw1-fiala.toml"))
        .args(["--plot", "none", "--out"])
        .arg(dir.path().join("ok"))
        .assert()
        .success()
        .stderr(predicate::str::contains("warning").not());
}

#[test]
fn completions_and_the_man_page_come_from_the_same_definitions() {
    for shell in ["bash", "zsh", "fish"] {
        let out = vdsim().args(["completions", shell]).assert().success().get_output().stdout.clone();
        let text = String::from_utf8(out).unwrap();
        for word in ["run", "explain", "frequency-response", "--speed-kph"] {
            assert!(text.contains(word), "{shell}: no `{word}`");
        }
    }
    let man = String::from_utf8(vdsim().arg("man").assert().success().get_output().stdout.clone()).unwrap();
    assert!(man.contains(".TH vdsim 1") && man.contains("vehicle"), "{}", &man[..200.min(man.len())]);
    vdsim().args(["completions", "tcsh"]).assert().code(2);
}

#[test]
fn a_stiff_run_under_dopri5_stops_early_naming_its_fastest_mode() {
    // Wheels of 1e-5 kg m^2: the wheel-spin modes are at -2.6e7 1/s, and
    // dopri5 would need some 3e7 steps for the 4 s (stop_when_stiff = false:
    // minutes). Hairer's test stops it within a tenth of a second of the run.
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("stiff");
    let started = std::time::Instant::now();
    vdsim()
        .arg("run")
        .arg(examples().join("accel-out-of-corner.toml"))
        .args(["--set", "vehicle.Jw=1e-5", "--set", "simulation.integrator=dopri5", "--plot", "none", "--out"])
        .arg(&out)
        .assert()
        .code(1)
        .stderr(predicate::str::contains("the run is stiff at t = 0.1"))
        .stderr(predicate::str::contains("the linearised model's fastest mode there is -2562"))
        .stderr(predicate::str::contains("(mostly omega_"));
    // Not a timed test: a bound a hundred times what it takes, against the
    // minutes it took before.
    assert!(started.elapsed().as_secs() < 20);
}

#[test]
fn a_steer_no_wheel_can_take_stops_the_run_at_once() {
    // k_LK = 1e6 rad/m asks for 254845 rad of steer at t = 0: under dopri5
    // this took 45 s and 33 M evaluations for 2.4 s before leaving the path.
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("steer");
    vdsim()
        .arg("run")
        .arg(examples().join("circle-lanekeeping.toml"))
        .args(["--set", "driver.k_LK=1e6", "--set", "simulation.integrator=dopri5", "--plot", "none", "--out"])
        .arg(&out)
        .assert()
        .code(1)
        .stderr(predicate::str::contains(
            "at t = 0 s: |delta_lf| = 254845.1644 rad (14601552 deg) is beyond 90 deg, more than any road wheel steers",
        ));
}

#[test]
fn the_courses_parameter_script_converts_to_a_config_that_runs() {
    let dir = tempfile::tempdir().unwrap();
    let out = vdsim().arg("convert").arg(examples().join("hw1-params.m")).assert().success();
    let toml = String::from_utf8(out.get_output().stdout.clone()).unwrap();
    assert!(out.get_output().stderr.is_empty(), "{}", String::from_utf8_lossy(&out.get_output().stderr));
    assert!(toml.contains("L = 2.709  # m") && toml.contains("deltaf = 0.0349065850398866  # rad"), "{toml}");
    let cfg = dir.path().join("hw1.toml");
    std::fs::write(&cfg, &toml).unwrap();
    let run = |config: &std::path::Path, name: &str| {
        let out = dir.path().join(name);
        vdsim().arg("run").arg(config).args(["--plot", "none", "--out"]).arg(&out).assert().success();
        read_summary(&out)
    };
    // The run of examples/hw1-fiala.toml (which writes 2 deg as 0.0349066).
    let (a, b) = (run(&cfg, "converted"), run(&examples().join("hw1-fiala.toml"), "listing"));
    let (ra, rb) = (a["signals"]["r"]["final"].as_f64().unwrap(), b["signals"]["r"]["final"].as_f64().unwrap());
    assert!((ra - rb).abs() < 1e-5 * rb.abs(), "{ra} against {rb}");
}

#[test]
fn a_script_line_that_is_no_plain_assignment_is_refused_with_its_line() {
    let dir = tempfile::tempdir().unwrap();
    for (text, says) in [
        ("vehicle.m = 1737;\nsimulation.tmodel = {'linear', 'fiala_lat'};\n", "p.m:2: a cell of 2 names"),
        ("vehicle.m = 1737;\n\nfor i = 1:4\n", "p.m:3:"),
        ("vehicle.m = m_car;\n", "p.m:1: `m_car` is not set on an earlier line"),
        ("% only a comment\n", "sets no struct fields"),
    ] {
        let script = dir.path().join("p.m");
        std::fs::write(&script, text).unwrap();
        vdsim()
            .current_dir(dir.path())
            .args(["convert", "p.m"])
            .assert()
            .code(2)
            .stdout(predicate::str::is_empty())
            .stderr(predicate::str::contains(says));
    }
    vdsim().args(["convert", "no-such.m"]).assert().code(2).stderr(predicate::str::contains("cannot read no-such.m"));
    // A device or a folder is no script: refused at once, not read for ever.
    for path in ["/dev/zero", "."] {
        vdsim()
            .current_dir(dir.path())
            .args(["convert", path])
            .timeout(std::time::Duration::from_secs(20))
            .assert()
            .code(2)
            .stderr(predicate::str::contains(format!("cannot read {path}")));
    }
    // Converted, but vdsim would refuse a key: said at once, with the line.
    let course = std::fs::read_to_string(examples().join("hw1-params.m")).unwrap();
    let line = course.lines().count() + 1;
    std::fs::write(dir.path().join("p.m"), format!("{course}vehicle.mass_kg = 3;\n")).unwrap();
    vdsim()
        .current_dir(dir.path())
        .args(["convert", "p.m"])
        .assert()
        .success()
        .stdout(predicate::str::contains("mass_kg = 3"))
        .stderr(
            predicate::str::contains("vehicle.mass_kg").and(predicate::str::contains(format!("(set on p.m:{line})"))),
        );
}

#[test]
fn dopri5_runs_through_wheel_lock_at_a_tight_tolerance_and_counts_the_events() {
    // Before lock was an event this stopped with "the adaptive step fell to
    // 1.38e-12 s at t = 0.2317 s".
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("t");
    let run = vdsim()
        .arg("run")
        .arg(examples().join("braking-lock.toml"))
        .args(["--plot", "none", "--set", "simulation.integrator=dopri5", "--set", "simulation.rtol=1e-10"])
        .args(["--set", "simulation.atol=1e-12", "--out"])
        .arg(&out)
        .assert()
        .success();
    let text = String::from_utf8(run.get_output().stdout.clone()).unwrap();
    assert!(text.contains("rejected, 2 events located)"), "{text}");
    let summary = read_summary(&out);
    assert_eq!(summary["integrator"]["events"], 2, "the front pair and the rear pair lock");
    assert_eq!(summary["status"], "ok");
}
