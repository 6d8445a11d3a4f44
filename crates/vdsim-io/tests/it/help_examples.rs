//! Every config fragment in `vdsim explain`'s examples is a valid config:
//! each ```toml block of a topic, laid over the built-in default (its
//! `[driver]` replacing the default's where it names a steer mode; with a
//! `[log]`, the default's steer and speed left to the log), loads.

use toml::Table;

/// `over` laid over `base`: tables merged key by key, other values replaced.
fn merge(base: &mut Table, over: &Table) {
    for (key, value) in over {
        match (base.get_mut(key), value) {
            (Some(toml::Value::Table(b)), toml::Value::Table(o)) => merge(b, o),
            _ => {
                base.insert(key.clone(), value.clone());
            }
        }
    }
}

/// The ```toml blocks of `text`.
fn toml_blocks(text: &str) -> Vec<String> {
    let mut blocks = Vec::new();
    let mut current: Option<String> = None;
    for line in text.lines() {
        match (&mut current, line.trim_start()) {
            (None, l) if l.starts_with("```toml") => current = Some(String::new()),
            (Some(_), l) if l.starts_with("```") => blocks.extend(current.take()),
            (Some(block), _) => {
                block.push_str(line);
                block.push('\n');
            }
            _ => {}
        }
    }
    blocks
}

#[test]
fn every_toml_example_of_every_topic_loads_over_the_default() {
    let default: Table = include_str!("../../src/config/default.toml").parse().unwrap();
    // The log the `[log]` example names, with the columns it maps.
    let dir = tempfile::tempdir().unwrap();
    let mut log = String::from("time_s,deltaRoadwheels_rad,vx_mps,r_radps,ay_mps2\n");
    for k in 0..=100 {
        log.push_str(&format!("{},0.01,20,0.1,2\n", 5.34 + k as f64 * 0.01));
    }
    std::fs::write(dir.path().join("drive.csv"), log).unwrap();
    let mut checked = 0;
    for topic in vdsim::explain::topics() {
        for block in toml_blocks(&topic.text) {
            let fragment: Table = block.parse().unwrap_or_else(|e| panic!("{}: not TOML: {e}\n{block}", topic.name));
            let mut config = default.clone();
            // A fragment that names a steer mode gives the whole driver.
            if fragment.get("driver").and_then(|d| d.get("steer_mode")).is_some() {
                config.remove("driver");
            }
            // A fragment with a [log] takes the steer and the speed from it.
            if fragment.contains_key("log") {
                config.remove("driver");
                if let Some(toml::Value::Table(sim)) = config.get_mut("simulation") {
                    sim.remove("speed");
                }
            }
            merge(&mut config, &fragment);
            if let Err(e) = vdsim_io::Config::from_table(&config, dir.path(), topic.name) {
                panic!("{}'s example does not load: {e}\n{block}", topic.name);
            }
            checked += 1;
        }
    }
    assert!(checked >= 19, "only {checked} examples");
}
