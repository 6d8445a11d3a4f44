//! Signals and leftovers (issue 12): SIGINT and SIGTERM remove the run's
//! temporary files and exit 130 and 143; temporary files that a killed run
//! (SIGKILL) left are cleaned by the next run in the same folder.
#![cfg(unix)]

use std::path::Path;
use std::process::{Command, Stdio};
use std::time::Duration;

fn vdsim_path() -> std::path::PathBuf {
    assert_cmd::cargo::cargo_bin("vdsim")
}

/// Every file name under `dir` (recursively) that looks temporary.
fn temporaries(dir: &Path) -> Vec<String> {
    let mut found = Vec::new();
    if let Ok(entries) = std::fs::read_dir(dir) {
        for e in entries.flatten() {
            let name = e.file_name().to_string_lossy().into_owned();
            if name.contains(".tmp") {
                found.push(name);
            }
            if e.path().is_dir() {
                found.extend(temporaries(&e.path()));
            }
        }
    }
    found
}

/// Starts a long run (6e5 steps, its history about 300 MB) into `out`,
/// sends `signal` after `delay`, and returns the exit code.
fn interrupted_run(out: &Path, signal: &str, delay: Duration) -> Option<i32> {
    let mut child = Command::new(vdsim_path())
        .args(["run", "--plot", "none", "--set", "simulation.t_end=60", "--set", "simulation.dt=1e-4", "--out"])
        .arg(out)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    std::thread::sleep(delay);
    let sent = Command::new("kill").arg(format!("-{signal}")).arg(child.id().to_string()).status().unwrap();
    assert!(sent.success());
    child.wait().unwrap().code()
}

#[test]
fn sigint_and_sigterm_leave_no_temporary_files_and_exit_130_and_143() {
    for (signal, code) in [("INT", 130), ("TERM", 143)] {
        for delay_ms in [30, 400, 900] {
            let dir = tempfile::tempdir().unwrap();
            let out = dir.path().join("out");
            let got = interrupted_run(&out, signal, Duration::from_millis(delay_ms));
            if got == Some(0) {
                continue; // finished before the signal came: nothing to check
            }
            // None: the signal came before the process had installed its
            // handler (on a loaded machine the binary may take longer than
            // 30 ms to load), so it died at once, having written nothing;
            // the checks below hold all the same.
            assert!(got == Some(code) || got.is_none(), "SIG{signal} after {delay_ms} ms: {got:?}");
            assert_eq!(temporaries(dir.path()), Vec::<String>::new(), "SIG{signal} after {delay_ms} ms");
            // The folder this run made is gone if nothing finished in it.
            if out.exists() {
                assert!(std::fs::read_dir(&out).unwrap().next().is_some(), "no empty folder left");
            }
        }
    }
}

/// A process id that is not running now.
fn dead_pid() -> u32 {
    (1_000_000..4_000_000).step_by(7919).find(|p| !Path::new("/proc").join(p.to_string()).exists()).unwrap()
}

#[test]
fn a_later_run_cleans_what_a_killed_run_left() {
    if !Path::new("/proc/self").exists() {
        return; // liveness is read from /proc
    }
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    std::fs::create_dir_all(&out).unwrap();
    let dead = dead_pid();
    let stale_file = out.join(format!("history.csv.tmp{dead}"));
    let stale_plots = out.join(format!(".plots.tmp{dead}"));
    std::fs::write(&stale_file, "t,r\n0,0\n").unwrap();
    std::fs::create_dir_all(&stale_plots).unwrap();
    std::fs::write(stale_plots.join("r.png"), "x").unwrap();
    // A live process's temporary file is not touched (this test's own pid).
    let live = out.join(format!("summary.json.tmp{}", std::process::id()));
    std::fs::write(&live, "{}").unwrap();
    let status = Command::new(vdsim_path()).args(["run", "--out"]).arg(&out).stdout(Stdio::null()).status().unwrap();
    assert!(status.success());
    assert!(!stale_file.exists() && !stale_plots.exists(), "stale temporaries removed");
    assert!(live.exists(), "a running process's file kept");
    assert!(out.join("history.csv").exists() && out.join("plots").is_dir());
}

#[test]
fn an_interrupted_rerun_leaves_no_earlier_summary_or_figures() {
    // A finished run with figures, then a long rerun into its folder,
    // interrupted: before, the earlier summary.json (status ok) and plots/
    // stayed beside no history.
    for delay_ms in [30, 300] {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("out");
        let status =
            Command::new(vdsim_path()).args(["run", "--out"]).arg(&out).stdout(Stdio::null()).status().unwrap();
        assert!(status.success() && out.join("summary.json").exists() && out.join("plots").is_dir());
        let earlier = std::fs::read(out.join("summary.json")).unwrap();
        let got = interrupted_run(&out, "INT", Duration::from_millis(delay_ms));
        if got == Some(0) {
            continue; // finished before the signal came
        }
        // None: killed before its handler was installed (see above).
        assert!(got == Some(130) || got.is_none(), "{got:?}");
        let mut left: Vec<String> =
            std::fs::read_dir(&out).unwrap().flatten().map(|e| e.file_name().to_string_lossy().into_owned()).collect();
        left.sort();
        // Either the rerun had begun (nothing of the earlier run is left),
        // or the signal came before it touched the folder (on a loaded
        // machine, while the config loads): the earlier run whole, as it was.
        let untouched = left == ["history.csv", "plots", "summary.json"]
            && std::fs::read(out.join("summary.json")).unwrap() == earlier;
        assert!(left.is_empty() || untouched, "after {delay_ms} ms the folder holds {left:?}");
    }
}
