//! Figures, overrides, comparisons and `vdsim plot`, as a user runs them.

use assert_cmd::Command;
use predicates::prelude::*;
use serde_json::Value;
use std::path::{Path, PathBuf};

fn vdsim() -> Command {
    Command::cargo_bin("vdsim").unwrap()
}

fn example(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples").join(name)
}

const FIGURES: [&str; 7] = ["accel", "path", "slips", "states", "steering", "tire_curves", "tireforces"];

/// Width and height from a PNG's IHDR chunk.
fn png_size(path: &Path) -> (u32, u32) {
    let bytes = std::fs::read(path).unwrap();
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "{} is not a PNG", path.display());
    assert_eq!(&bytes[12..16], b"IHDR");
    let be = |i: usize| u32::from_be_bytes(bytes[i..i + 4].try_into().unwrap());
    (be(16), be(20))
}

fn svg_texts(path: &Path) -> Vec<String> {
    let svg = std::fs::read_to_string(path).unwrap();
    assert!(svg.starts_with("<svg"), "{} is not an SVG", path.display());
    svg.lines().map(|l| l.trim().to_string()).filter(|l| !l.starts_with('<')).collect()
}

fn summary(dir: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap()
}

fn files(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> =
        std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    v.sort();
    v
}

#[test]
fn run_writes_the_six_figures_as_png_by_default() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("run");
    vdsim().args(["run", "--out"]).arg(&out).assert().success().stdout(predicate::str::contains("plots: 7 figures"));
    let expected: Vec<String> = FIGURES.iter().map(|f| format!("{f}.png")).collect();
    assert_eq!(files(&out.join("plots")), expected);
    for f in FIGURES {
        assert_eq!(png_size(&out.join(format!("plots/{f}.png"))), (1200, 800), "{f}");
    }
}

#[test]
fn svg_figures_carry_titles_and_axis_labels_with_units() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("svg");
    vdsim()
        .arg("run")
        .arg(example("hw1-fiala.toml"))
        .args(["--plot", "svg", "--size", "900x600", "--out"])
        .arg(&out)
        .assert()
        .success();
    let expect: [(&str, &[&str]); 7] = [
        ("path", &["Path of the CG in the world frame", "E [m]", "N [m]"]),
        ("states", &["States: lateral velocity Uy and yaw rate r", "Uy [m/s]", "r [rad/s]", "t [s]"]),
        ("steering", &["delta [rad]", "lf", "rf", "lr", "rr"]),
        ("slips", &["alpha [rad]", "lf"]),
        ("tireforces", &["Fy [N]", "Fz [N]"]),
        ("accel", &["ay [m/s^2]", "beta [rad]"]),
        ("tire_curves", &["Fy front [N]", "alpha front [rad]", "alpha rear [rad]", "lf: visited"]),
    ];
    for (name, texts) in expect {
        let path = out.join(format!("plots/{name}.svg"));
        let svg = std::fs::read_to_string(&path).unwrap();
        assert!(svg.contains("width=\"900\"") && svg.contains("height=\"600\""), "{name} size");
        let found = svg_texts(&path);
        for t in texts {
            assert!(found.iter().any(|f| f == t), "{name}.svg lacks {t:?}");
        }
        // The text's font is inside the file: one family, declared by an
        // @font-face whose source is data in the file.
        let families: std::collections::BTreeSet<&str> =
            svg.split("font-family=\"").skip(1).filter_map(|s| s.split('"').next()).collect();
        assert_eq!(families.into_iter().collect::<Vec<_>>(), ["DejaVu Sans"], "{name}");
        assert!(svg.contains("@font-face { font-family: \"DejaVu Sans\"") && svg.contains("base64,AAEAAA"), "{name}");
    }
}

#[test]
fn degrees_relabel_the_angle_axes() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("deg");
    vdsim().args(["run", "--plot", "svg", "--deg", "--out"]).arg(&out).assert().success();
    let texts = svg_texts(&out.join("plots/steering.svg"));
    assert!(texts.iter().any(|t| t == "delta [deg]"));
    // 2 deg step: the axis reaches 2.
    assert!(texts.iter().any(|t| t == "2"), "{texts:?}");
    let texts = svg_texts(&out.join("plots/states.svg"));
    assert!(texts.iter().any(|t| t == "r [deg/s]"));
}

#[test]
fn plot_none_writes_no_figures() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("none");
    vdsim().args(["run", "--plot", "none", "--out"]).arg(&out).assert().success();
    assert_eq!(files(&out), ["history.csv", "summary.json"]);
}

/// The resolved configs of two summaries, flattened to "section.key" -> value.
fn differing_keys(a: &Value, b: &Value) -> Vec<String> {
    let mut keys = Vec::new();
    for (section, table) in a["config"].as_object().unwrap() {
        for (key, value) in table.as_object().unwrap() {
            if &b["config"][section][key] != value {
                keys.push(format!("{section}.{key}"));
            }
        }
    }
    keys
}

#[test]
fn set_changes_exactly_the_named_keys_and_is_recorded() {
    let tmp = tempfile::tempdir().unwrap();
    let (plain, set) = (tmp.path().join("plain"), tmp.path().join("set"));
    let cfg = example("hw1-linear.toml");
    vdsim().arg("run").arg(&cfg).args(["--plot", "none", "--out"]).arg(&plain).assert().success();
    vdsim()
        .arg("run")
        .arg(&cfg)
        .args(["--plot", "none", "--set", "simulation.tmodel=fiala", "--set", "driver.deltaf_deg=4", "--out"])
        .arg(&set)
        .assert()
        .success()
        .stdout(predicate::str::contains("fiala tires"));
    let (a, b) = (summary(&plain), summary(&set));
    assert_eq!(differing_keys(&a, &b), ["simulation.tmodel", "driver.deltaf"]);
    assert_eq!(b["config"]["driver"]["deltaf"], 4f64.to_radians());
    assert_eq!(b["overrides"], serde_json::json!(["simulation.tmodel=fiala", "driver.deltaf_deg=4"]));
    assert_eq!(a["overrides"], serde_json::json!([]));
}

#[test]
fn a_bad_override_is_the_same_error_as_in_a_file() {
    let tmp = tempfile::tempdir().unwrap();
    for (set, message) in [
        ("vehicle.Izzz=3000", "unknown key `vehicle.Izzz`; did you mean `vehicle.Izz`?"),
        ("simulation.tmodel=pacejkaa", "`simulation.tmodel` = \"pacejkaa\" is not a known tire model"),
        ("simulation.tmodel=pacejka", "`vehicle.tir` is needed by tmodel = \"pacejka\""),
        ("vehicle.m=heavy", "`vehicle.m` must be a number, found a string (\"heavy\")"),
        ("nonsense", "expected KEY=VALUE"),
    ] {
        for cmd in ["run", "check", "compare"] {
            vdsim()
                .arg(cmd)
                .args(["--set", set])
                .current_dir(tmp.path())
                .assert()
                .code(2)
                .stderr(predicate::str::contains(message));
        }
    }
    assert!(!tmp.path().join("vdsim-out").exists());
    // The error names the --set that gave the value, not the config file.
    for set in ["vehicle.Izzz=3000", "vehicle.m=heavy", "vehicle.m=-5", "vehicle.a=3"] {
        vdsim()
            .arg("run")
            .arg(example("hw1-linear.toml"))
            .args(["--set", "simulation.dt=0.002", "--set", set])
            .current_dir(tmp.path())
            .assert()
            .code(2)
            .stderr(predicate::str::contains(format!("error: `--set {set}`: ")));
    }
    vdsim()
        .arg("run")
        .arg(example("hw1-linear.toml"))
        .args(["--set", "simulation.dt=0.002", "--set", "vehicle.L=3"])
        .current_dir(tmp.path())
        .assert()
        .code(2)
        .stderr(predicate::str::contains("error: `--set vehicle.L=3`: `vehicle.a` + `vehicle.b`"));
    vdsim()
        .args(["check", "--set", "simulation.tmodel=fiala"])
        .assert()
        .success()
        .stdout(predicate::str::contains("tmodel = \"fiala\""))
        .stdout(predicate::str::contains("# overrides: simulation.tmodel=fiala"));
}

#[test]
fn compare_two_configs() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("cmp");
    vdsim()
        .arg("compare")
        .arg(example("hw1-linear.toml"))
        .arg(example("hw1-fiala.toml"))
        .arg("--out")
        .arg(&out)
        .assert()
        .success()
        .stdout(predicate::str::contains("steady r [rad/s]"))
        .stdout(predicate::str::contains("hw1-linear"))
        .stdout(predicate::str::contains("hw1-fiala"));
    assert_eq!(files(&out), ["compare.csv", "hw1-fiala", "hw1-linear", "plots"]);
    for run in ["hw1-linear", "hw1-fiala"] {
        assert_eq!(files(&out.join(run)), ["history.csv", "summary.json"]);
    }
    for f in FIGURES {
        assert_eq!(png_size(&out.join(format!("plots/{f}.png"))), (1200, 800));
    }
    let csv = std::fs::read_to_string(out.join("compare.csv")).unwrap();
    assert!(csv.starts_with("run,status,steady_r,peak_r,peak_ay,final_Uy\n\"hw1-linear\",ok,0.224"), "{csv}");
}

#[test]
fn compare_with_vary_labels_runs_by_what_differs() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("vary");
    vdsim()
        .arg("compare")
        .arg(example("hw1-linear.toml"))
        .args(["--vary", "simulation.tmodel=linear,fiala", "--plot", "svg", "--out"])
        .arg(&out)
        .assert()
        .success();
    assert_eq!(files(&out), ["compare.csv", "plots", "tmodel=fiala", "tmodel=linear"]);
    let (a, b) = (summary(&out.join("tmodel=linear")), summary(&out.join("tmodel=fiala")));
    assert_eq!(differing_keys(&a, &b), ["simulation.tmodel"]);
    let texts = svg_texts(&out.join("plots/states.svg"));
    assert!(texts.iter().any(|t| t == "tmodel=linear") && texts.iter().any(|t| t == "tmodel=fiala"), "{texts:?}");
}

#[test]
fn compare_needs_two_runs() {
    vdsim()
        .arg("compare")
        .arg(example("hw1-linear.toml"))
        .assert()
        .code(2)
        .stderr(predicate::str::contains("compare needs at least two runs"));
}

#[test]
fn plot_chosen_columns_of_histories() {
    let tmp = tempfile::tempdir().unwrap();
    let (a, b) = (tmp.path().join("lin"), tmp.path().join("fia"));
    vdsim().arg("run").arg(example("hw1-linear.toml")).args(["--plot", "none", "--out"]).arg(&a).assert().success();
    vdsim().arg("run").arg(example("hw1-fiala.toml")).args(["--plot", "none", "--out"]).arg(&b).assert().success();
    let png = tmp.path().join("figs/r_ay.png");
    vdsim()
        .arg("plot")
        .arg(a.join("history.csv"))
        .args(["--y", "r,ay", "--size", "800x500", "--out"])
        .arg(&png)
        .assert()
        .success();
    assert_eq!(png_size(&png), (800, 500));
    let svg = tmp.path().join("overlay.svg");
    vdsim()
        .arg("plot")
        .arg(a.join("history.csv"))
        .arg(b.join("history.csv"))
        .args(["--y", "Fy_lf,Fy_lr", "--out"])
        .arg(&svg)
        .assert()
        .success();
    let texts = svg_texts(&svg);
    for t in ["lin: Fy_lf", "fia: Fy_lr", "Fy_lf, Fy_lr [N]", "t [s]"] {
        assert!(texts.iter().any(|x| x == t), "overlay lacks {t:?}: {texts:?}");
    }
    vdsim()
        .arg("plot")
        .arg(a.join("history.csv"))
        .args(["--y", "r,yaw", "--out"])
        .arg(tmp.path().join("x.png"))
        .assert()
        .code(2)
        .stderr(predicate::str::contains("has no column `yaw`; its columns are: t, Uy, r, delta_lf"));
    vdsim()
        .arg("plot")
        .arg(a.join("history.csv"))
        .args(["--y", "r", "--out"])
        .arg(tmp.path().join("x.jpg"))
        .assert()
        .code(2)
        .stderr(predicate::str::contains("must end in .png or .svg"));
    assert!(!tmp.path().join("x.png").exists());
}

#[test]
fn an_output_path_that_cannot_be_written_is_a_clear_error() {
    let tmp = tempfile::tempdir().unwrap();
    let file = tmp.path().join("plain-file");
    std::fs::write(&file, "x").unwrap();
    vdsim()
        .arg("run")
        .arg("--out")
        .arg(file.join("sub"))
        .assert()
        .code(2)
        .stderr(predicate::str::contains("cannot create output folder"));
    vdsim()
        .arg("plot")
        .arg(example("data-steer.csv"))
        .args(["--x", "time_s", "--y", "steer_rad", "--out"])
        .arg(file.join("fig.png"))
        .assert()
        .code(2)
        .stderr(predicate::str::contains("cannot create folder"));
    vdsim()
        .args(["run", "--size", "10x10"])
        .assert()
        .code(2)
        .stderr(predicate::str::contains("between 100 and 10000 pixels"));
}

#[test]
fn longitudinal_runs_add_the_wheels_figure() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("brake");
    vdsim()
        .arg("run")
        .arg(example("braking-lock.toml"))
        .args(["--plot", "svg", "--set", "simulation.dt=0.001", "--out"])
        .arg(&out)
        .assert()
        .success();
    let texts = svg_texts(&out.join("plots/wheels.svg"));
    for t in ["T [N m]", "omega [rad/s]", "kappa [-]", "Fx [N]"] {
        assert!(texts.iter().any(|x| x == t), "wheels.svg lacks {t:?}");
    }
    assert!(svg_texts(&out.join("plots/states.svg")).iter().any(|x| x == "Ux [m/s]"));
    assert!(svg_texts(&out.join("plots/accel.svg")).iter().any(|x| x == "ax [m/s^2]"));
    // One legend per figure: the four wheels are named once, not per panel.
    let wheels = svg_texts(&out.join("plots/wheels.svg"));
    assert_eq!(wheels.iter().filter(|x| *x == "lf").count(), 1, "{wheels:?}");
    // The tire figures of slip ratios.
    for (name, texts) in [
        ("tire_curves_x", &["Fx front [N]", "kappa front [-]", "kappa rear [-]"][..]),
        // Straight-line braking: left and right wheels use the same forces,
        // one set of points each and one legend entry (drawn apart, rf and
        // rr hid lf and lr while the legend listed all four).
        ("friction_circle", &["Fx [N]", "Fy [N]", "lf = rf: visited", "lr = rr: visited"][..]),
    ] {
        let found = svg_texts(&out.join(format!("plots/{name}.svg")));
        for t in texts {
            assert!(found.iter().any(|f| f == t), "{name}.svg lacks {t:?}: {found:?}");
        }
    }
    let found = svg_texts(&out.join("plots/friction_circle.svg"));
    assert!(!found.iter().any(|f| f == "rf: visited" || f == "lf: visited"), "{found:?}");
}

#[test]
fn compare_overlays_the_shared_columns_and_names_the_others() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("mixed");
    vdsim()
        .arg("compare")
        .arg(example("hw1-linear.toml"))
        .arg(example("braking-lock.toml"))
        .args(["--set", "simulation.dt=0.001", "--out"])
        .arg(&out)
        .assert()
        .success()
        .stderr(predicate::str::contains("columns not in every run, left out of the overlays: Fx_lf"))
        .stderr(predicate::str::contains("omega_lf"));
    assert!(out.join("plots/states.png").exists());
    assert!(!out.join("plots/wheels.png").exists(), "the wheels figure needs columns one run lacks");
}
