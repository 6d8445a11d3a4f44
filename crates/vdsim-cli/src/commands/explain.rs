//! `vdsim explain`: the handout's `help <function>`.

use crate::Failure;
use vdsim::explain::{listing, topic, topics};

pub fn explain(name: Option<&str>) -> Result<(), Failure> {
    let all = topics();
    let Some(name) = name else {
        print!("{}", listing());
        return Ok(());
    };
    match topic(name) {
        Some(t) => {
            print!("{}", t.text);
            Ok(())
        }
        None => {
            let names: Vec<&str> = all.iter().map(|t| t.name).collect();
            Err(Failure::input(anyhow::anyhow!("nothing called `{name}` to explain; known: {}", names.join(", "))))
        }
    }
}
