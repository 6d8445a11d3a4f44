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
