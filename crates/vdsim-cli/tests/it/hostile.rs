//! Hostile input (issue 12): files that are not regular files, that are
//! huge, that are not UTF-8 or hide characters, and values that once made
//! `vdsim` panic, hang or print hundreds of digits. Each is exit 2 with a
//! message that names the file (and line) or the key, and leaves nothing.

use assert_cmd::Command;
use predicates::prelude::*;
use std::path::{Path, PathBuf};
use std::time::Duration;

fn vdsim() -> Command {
    let mut c = Command::cargo_bin("vdsim").unwrap();
    c.timeout(Duration::from_secs(60));
    c
}

fn examples() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples")
}

/// `examples/data-steer.toml` in `dir`, its steer table at `table`.
fn data_steer_config(dir: &Path, table: &Path) -> PathBuf {
    let text = std::fs::read_to_string(examples().join("data-steer.toml")).unwrap();
    let text = text.replace("file = \"data-steer.csv\"", &format!("file = \"{}\"", table.display()));
    let path = dir.join("replay.toml");
    std::fs::write(&path, text).unwrap();
    path
}

/// Runs `config` expecting exit 2 with `message` on stderr and no output folder.
fn refused(config: &Path, message: &str) {
    let out = config.parent().unwrap().join("out");
    vdsim().arg("run").arg(config).arg("--out").arg(&out).assert().code(2).stderr(predicate::str::contains(message));
    assert!(!out.exists(), "no output after bad input ({message})");
}

#[test]
fn a_device_or_a_fifo_as_a_table_is_refused_at_once() {
    // Before: /dev/zero grew until the allocator aborted; a FIFO blocked forever.
    let dir = tempfile::tempdir().unwrap();
    refused(&data_steer_config(dir.path(), Path::new("/dev/zero")), "/dev/zero is a device, not a regular file");
    let fifo = dir.path().join("steer.fifo");
    if std::process::Command::new("mkfifo").arg(&fifo).status().is_ok_and(|s| s.success()) {
        refused(&data_steer_config(dir.path(), &fifo), "steer.fifo is a FIFO, not a regular file");
    }
    refused(&data_steer_config(dir.path(), dir.path()), "is a directory, not a regular file");
}

#[test]
fn a_table_over_the_size_limit_is_refused_before_it_is_read() {
    let dir = tempfile::tempdir().unwrap();
    let big = dir.path().join("big.csv");
    std::fs::File::create(&big).unwrap().set_len(vdsim_io::MAX_INPUT_BYTES + 1).unwrap();
    refused(&data_steer_config(dir.path(), &big), "big.csv is larger than 256 MiB");
}

#[test]
fn invalid_utf8_is_reported_with_its_line_and_byte() {
    // Before: "stream did not contain valid UTF-8", no line.
    let dir = tempfile::tempdir().unwrap();
    let table = dir.path().join("steer.csv");
    std::fs::write(&table, b"time_s,steer_rad\n0,0\n1,0.01\xfe\n2,0\n").unwrap();
    refused(&data_steer_config(dir.path(), &table), "steer.csv line 3, byte 7: not valid UTF-8 text");
}

#[test]
fn hidden_characters_in_a_header_are_shown() {
    // Before: "no column steer_rad; its columns are: time_s, steer_rad".
    let dir = tempfile::tempdir().unwrap();
    let table = dir.path().join("steer.csv");
    std::fs::write(&table, "time_s,steer_rad\0\n0,0\n1,0.01\n").unwrap();
    refused(&data_steer_config(dir.path(), &table), "its columns are: time_s, steer_rad\\0");
}

#[test]
fn a_megabyte_line_is_cut_in_the_message() {
    // Before: the whole 1 MB cell was echoed.
    let dir = tempfile::tempdir().unwrap();
    let table = dir.path().join("steer.csv");
    std::fs::write(&table, format!("time_s,steer_rad\n0,0\n1,{}\n", "9".repeat(1 << 20) + "x")).unwrap();
    let config = data_steer_config(dir.path(), &table);
    let output = vdsim().arg("run").arg(&config).output().unwrap();
    assert_eq!(output.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(stderr.contains("line 3, column `steer_rad`") && stderr.contains("more characters"), "{stderr}");
    assert!(stderr.len() < 1000, "{} bytes of message", stderr.len());
}

#[test]
fn extreme_numbers_are_short_in_messages() {
    // Before: |Uy| = 12558720896712004000...(300 digits) is beyond 65.
    let output = vdsim()
        .args(["run", "--plot", "none", "--allow-unstable", "--set", "vehicle.m=1e-300", "--out"])
        .arg(tempfile::tempdir().unwrap().path().join("o"))
        .output()
        .unwrap();
    assert_eq!(output.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&output.stderr);
    let line = stderr.lines().find(|l| l.starts_with("error:")).unwrap();
    assert!(line.contains("e30") && !line.contains("00000000000"), "{line}");
    assert!(line.len() < 400, "{line}");
}

#[test]
fn a_huge_mass_is_bad_input_not_a_panic() {
    // Before: m = 1e308 with load transfer panicked (exit 101) in `loads`, and
    // killed a whole sweep; analyze linear printed K = NaN.
    let config = examples().join("fourwheel-step.toml");
    for (command, rest) in [
        (&["run"][..], ["--set", "vehicle.m=1e308"]),
        (&["analyze", "handling"][..], ["--set", "vehicle.m=1e308"]),
        (&["analyze", "linear"][..], ["--set", "vehicle.m=1e308"]),
        (&["sweep"][..], ["--vary", "vehicle.m=1e308,1737"]),
    ] {
        let out = tempfile::tempdir().unwrap();
        vdsim().args(command).arg(&config).args(rest).arg("--out").arg(out.path().join("o")).assert().code(2).stderr(
            predicate::str::contains("`vehicle.m` = 1e308: must be small enough that the weight m g is finite"),
        );
    }
}

#[test]
fn analyses_check_their_sizes_before_allocating() {
    // Before: 1:1e-12:40 tried to allocate 312 TB.
    vdsim()
        .args(["analyze", "linear", "--speeds", "1:1e-12:40"])
        .assert()
        .code(2)
        .stderr(predicate::str::contains("gives 3.9e13 speeds; at most 10000"));
}

#[test]
fn a_history_spanning_more_than_f64_plots_in_finite_time() {
    // Before: the axis computation hung on +-1e308.
    let dir = tempfile::tempdir().unwrap();
    let history = dir.path().join("history.csv");
    std::fs::write(&history, "t,r\n0,-1e308\n1,1e308\n2,0\n").unwrap();
    let out = dir.path().join("r.png");
    vdsim().arg("plot").arg(&history).args(["--y", "r", "--out"]).arg(&out).assert().success();
    assert!(out.exists());
}

#[test]
fn adaptive_runs_that_cannot_finish_are_refused_or_stopped() {
    // Before: each of these never finished (or wrote 10 GiB of steps).
    let config = examples().join("hw1-dopri5.toml");
    for (set, message) in [
        ("simulation.h_max=1e-12", "`simulation.h_max` = 1e-12: must be at least t_end / 2e7"),
        ("simulation.h_max=1e-7", "`simulation.h_max` = 1e-7"),
        ("simulation.atol=4.9e-324", "`simulation.atol` = 4.94066e-324: must be finite and >= 1e-20"),
        ("simulation.rtol=1e-300", "`simulation.rtol` = 1e-300: must be finite and >= 1e-13"),
        ("simulation.speed=1e-6", "`simulation.speed` = 1e-6 m/s is below `simulation.v_low`"),
    ] {
        vdsim()
            .arg("run")
            .arg(&config)
            .args(["--plot", "none", "--set", set])
            .assert()
            .code(2)
            .stderr(predicate::str::contains(message));
    }
}

#[test]
fn a_sine_faster_than_the_step_can_sample_is_refused() {
    // Before: a 1 MHz sine at dt = 1 ms was sampled at its zeros, silently.
    vdsim()
        .arg("run")
        .arg(examples().join("sine-steer.toml"))
        .args(["--set", "driver.frequency=1e6"])
        .assert()
        .code(2)
        .stderr(predicate::str::contains("`driver.frequency` = 1000000 Hz is above the Nyquist frequency"))
        .stderr(predicate::str::contains("aliasing"));
}

#[test]
fn a_plots_file_in_the_way_is_bad_input_before_anything_is_written() {
    // Before: exit 1 after a complete-looking history.csv and summary.json.
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    std::fs::create_dir_all(&out).unwrap();
    std::fs::write(out.join("plots"), "not a folder").unwrap();
    vdsim()
        .args(["run", "--out"])
        .arg(&out)
        .assert()
        .code(2)
        .stderr(predicate::str::contains("plots exists and is not a folder"));
    assert!(!out.join("history.csv").exists() && !out.join("summary.json").exists());
}

#[test]
fn the_default_at_a_tenth_of_a_second_says_the_integration_is_unstable() {
    // Before: a warning, then exit 0 with ay = 350 m/s^2.
    let out = tempfile::tempdir().unwrap();
    vdsim()
        .args(["run", "--set", "simulation.dt=0.1", "--out"])
        .arg(out.path().join("o"))
        .assert()
        .code(1)
        .stderr(predicate::str::contains("the integration is unstable at t = 0 s: simulation.dt = 0.1 s"))
        .stderr(predicate::str::contains("needs dt <= 0.08365 s"));
}

#[test]
fn keys_of_the_longitudinal_model_are_refused_in_a_lateral_run() {
    // Before: initial.Ux was silently ignored (or = 0 gave exit 1 and an empty history).
    for set in ["initial.Ux=0", "initial.Ux=-20", "initial.omega=10"] {
        vdsim()
            .args(["run", "--set", set])
            .assert()
            .code(2)
            .stderr(predicate::str::contains("is not used by simulation.longitudinal = false"));
    }
}
