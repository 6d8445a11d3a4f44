//! `--format csv | parquet | both` (and `simulation.output_format`): the
//! history as CSV, Parquet or both, the same values; `plot` reads either.

use assert_cmd::Command;
use predicates::prelude::*;
use std::path::{Path, PathBuf};

fn vdsim() -> Command {
    Command::cargo_bin("vdsim").unwrap()
}

fn example(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples").join(name)
}

fn bits(h: &vdsim::History, name: &str) -> Vec<u64> {
    h.column(name).unwrap().iter().map(|x| x.to_bits()).collect()
}

#[test]
fn both_formats_hold_the_same_values_bit_for_bit() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    vdsim()
        .arg("run")
        .arg(example("braking-lock.toml"))
        .args(["--plot", "none", "--format", "both", "--out"])
        .arg(&out)
        .assert()
        .success()
        .stdout(predicate::str::contains("{history.csv, history.parquet, summary.json}"));
    let csv = vdsim_io::read_history(&out.join("history.csv")).unwrap();
    let parquet = vdsim_io::read_history(&out.join("history.parquet")).unwrap();
    assert_eq!(csv.len(), parquet.len());
    let names: Vec<String> = csv.columns().iter().map(|q| q.name.clone()).collect();
    assert_eq!(names, parquet.columns().iter().map(|q| q.name.clone()).collect::<Vec<_>>());
    for name in &names {
        assert_eq!(bits(&csv, name), bits(&parquet, name), "{name}");
    }
}

#[test]
fn the_config_key_chooses_the_format_and_a_new_run_removes_the_other_file() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    let run = |sets: &[&str]| {
        let mut cmd = vdsim();
        cmd.arg("run").args(["--plot", "none", "--out"]).arg(&out);
        for s in sets {
            cmd.args(["--set", s]);
        }
        cmd.assert()
    };
    run(&[]).success();
    assert!(out.join("history.csv").exists());
    run(&["simulation.output_format=parquet"]).success();
    assert!(out.join("history.parquet").exists());
    assert!(!out.join("history.csv").exists(), "the earlier run's csv no longer applies");
    let summary = std::fs::read_to_string(out.join("summary.json")).unwrap();
    assert!(summary.contains("\"output_format\": \"parquet\""), "{summary}");
    run(&["simulation.output_format=feather"])
        .code(2)
        .stderr(predicate::str::contains("simulation.output_format").and(predicate::str::contains("parquet")));
}

#[test]
fn plot_reads_a_parquet_history() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    vdsim().arg("run").args(["--plot", "none", "--format", "parquet", "--out"]).arg(&out).assert().success();
    let figure = dir.path().join("r.png");
    vdsim().arg("plot").arg(out.join("history.parquet")).args(["--y", "r,Uy", "--out"]).arg(&figure).assert().success();
    assert!(std::fs::metadata(&figure).unwrap().len() > 1000);
    // A file that is not Parquet is bad input, named.
    let fake = dir.path().join("fake.parquet");
    std::fs::write(&fake, "t,r\n0,1\n").unwrap();
    vdsim()
        .arg("plot")
        .arg(&fake)
        .args(["--y", "r", "--out"])
        .arg(dir.path().join("x.png"))
        .assert()
        .code(2)
        .stderr(predicate::str::contains("fake.parquet").and(predicate::str::contains("not a Parquet file")));
}

#[test]
fn compare_writes_each_runs_history_in_the_format() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("cmp");
    vdsim()
        .arg("compare")
        .args(["--vary", "simulation.tmodel=linear,fiala", "--plot", "none", "--format", "parquet", "--out"])
        .arg(&out)
        .assert()
        .success();
    for run in ["tmodel=linear", "tmodel=fiala"] {
        assert!(out.join(run).join("history.parquet").exists(), "{run}");
        assert!(!out.join(run).join("history.csv").exists(), "{run}");
    }
}

fn run_to(out: &Path, extra: &[&str]) -> assert_cmd::assert::Assert {
    vdsim()
        .arg("run")
        .arg(example("braking-lock.toml"))
        .args(["--plot", "none", "--format", "both", "--out"])
        .arg(out)
        .args(extra)
        .assert()
}

#[test]
fn a_streamed_run_writes_the_same_files_as_one_kept_in_memory() {
    let dir = tempfile::tempdir().unwrap();
    let (memory, streamed) = (dir.path().join("memory"), dir.path().join("streamed"));
    run_to(&memory, &[]).success();
    run_to(&streamed, &["--stream"]).success();
    let read = |d: &Path, f: &str| std::fs::read(d.join(f)).unwrap();
    assert_eq!(read(&memory, "history.csv"), read(&streamed, "history.csv"), "history.csv byte for byte");
    let (a, b) = (
        vdsim_io::read_history(&memory.join("history.parquet")).unwrap(),
        vdsim_io::read_history(&streamed.join("history.parquet")).unwrap(),
    );
    for q in a.columns() {
        assert_eq!(bits(&a, &q.name), bits(&b, &q.name), "{}", q.name);
    }
    let summary = |d: &Path| -> serde_json::Value {
        serde_json::from_str(&std::fs::read_to_string(d.join("summary.json")).unwrap()).unwrap()
    };
    let (sa, sb) = (summary(&memory), summary(&streamed));
    assert_eq!(sa["signals"], sb["signals"], "statistics over every row");
    assert_eq!(sa["points"], sb["points"]);
    assert_eq!(sb["streamed"]["rows"], sa["points"]);
}

#[test]
fn a_streamed_run_that_fails_keeps_its_rows_up_to_the_failure() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("failed");
    // Forward Euler far outside its stability region on the exactly linear
    // model (the built-in default at 1 m/s), run anyway: it leaves the sane
    // envelope after a few hundred steps.
    let sets = ["simulation.speed=1.0", "simulation.dt=0.01", "simulation.t_end=20.0", "simulation.small_angle=true"];
    let mut cmd = vdsim();
    cmd.arg("run").args(["--plot", "none", "--format", "both", "--allow-unstable", "--stream", "--out"]).arg(&out);
    for s in sets {
        cmd.args(["--set", s]);
    }
    cmd.assert().code(1).stderr(predicate::str::contains("went wayward").and(predicate::str::contains("failure.csv")));
    let csv = std::fs::read_to_string(out.join("history.csv")).unwrap();
    let rows = csv.lines().count() - 1;
    assert!(rows > 5 && rows < 2001, "{rows} rows");
    let failure = std::fs::read_to_string(out.join("failure.csv")).unwrap();
    assert_eq!(failure.lines().count() - 1, rows.min(50));
    assert_eq!(failure.lines().last(), csv.lines().last());
    let parquet = vdsim_io::read_history(&out.join("history.parquet")).unwrap();
    assert_eq!(parquet.len(), rows);
    let names: Vec<String> =
        std::fs::read_dir(&out).unwrap().map(|e| e.unwrap().file_name().into_string().unwrap()).collect();
    assert!(!names.iter().any(|n| n.contains(".tmp")), "no temporary file left: {names:?}");
}

#[test]
fn a_streamed_run_the_guard_stops_at_the_start_writes_only_its_summary() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("guarded");
    vdsim()
        .arg("run")
        .args(["--plot", "none", "--stream", "--set", "simulation.dt=0.1", "--out"])
        .arg(&out)
        .assert()
        .code(1)
        .stderr(predicate::str::contains("unstable at t = 0 s"));
    let names: Vec<String> =
        std::fs::read_dir(&out).unwrap().map(|e| e.unwrap().file_name().into_string().unwrap()).collect();
    assert_eq!(names, ["summary.json"]);
}
