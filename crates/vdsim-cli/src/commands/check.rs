//! `vdsim check`: validate a config and print it resolved.

use super::{load_config, parse_overrides};
use crate::Failure;
use std::path::Path;

pub fn check(config: Option<&Path>, set: &[String]) -> Result<(), Failure> {
    let config = load_config(config, &parse_overrides(set)?)?;
    let sim = config.simulator.simulation();
    print!("{}", config.resolved_toml());
    if !config.overrides.is_empty() {
        println!("# overrides: {}", config.overrides.join(" "));
    }
    println!(
        "# ok: {} is valid: {} model, {} tires, {} steer, {} steps of {} s to {} s with {}",
        config.source.as_ref().map_or("the built-in config".to_string(), |p| p.display().to_string()),
        sim.vmodel.name(),
        sim.tmodel.name(),
        config.simulator.driver().steer.name(),
        sim.steps(),
        sim.dt,
        sim.time(sim.steps()),
        sim.integrator.name(),
    );
    Ok(())
}
