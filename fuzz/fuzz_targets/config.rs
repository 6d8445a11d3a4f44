//! The config reader with `--set` overrides: any bytes give a config or an
//! error, never a panic; a config that validation accepts runs (briefly)
//! without a panic. Input: TOML text, then optionally a line `---` and one
//! `KEY=VALUE` override per line.
#![no_main]

use libfuzzer_sys::fuzz_target;
use std::path::Path;
use vdsim_io::{Config, Override};

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    let (toml, sets) = text.split_once("\n---\n").unwrap_or((text, ""));
    let overrides: Vec<Override> = sets.lines().filter_map(|l| Override::parse(l).ok()).collect();
    // Files a config names are looked up beside the examples.
    let base = Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples");
    let Ok(config) = Config::parse_with(toml, "fuzz.toml", &base, "fuzz", &overrides) else { return };
    let sim = &config.simulator;
    let s = sim.simulation();
    // Runs of a few thousand points only, so that the fuzzer keeps moving.
    let short = s.steps() <= 2000 && (s.integrator != vdsim::IntegratorKind::Dopri5 || s.t_end <= 5.0);
    if short {
        let mut history = vdsim::History::new();
        let _ = vdsim_analysis::stability::run_checked(sim, &mut history, false);
        let _ = history.stats();
    }
});
