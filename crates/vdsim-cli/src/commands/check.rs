//! `vdsim check`: validate a config and print it resolved.

use super::load_config;
use crate::Failure;
use std::path::Path;

pub fn check(config: Option<&Path>) -> Result<(), Failure> {
    let config = load_config(config)?;
    let sim = config.simulator.simulation();
    print!("{}", config.resolved_toml());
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
