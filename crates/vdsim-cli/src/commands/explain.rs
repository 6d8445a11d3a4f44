//! `vdsim explain`: the handout's `help <function>`.

use crate::Failure;
use vdsim::explain::{TopicKind, topic, topics};

pub fn explain(name: Option<&str>) -> Result<(), Failure> {
    let all = topics();
    let Some(name) = name else {
        for kind in TopicKind::ALL {
            println!("{}:", kind.heading());
            for t in all.iter().filter(|t| t.kind == kind) {
                println!("  {:<11} {}", t.name, t.summary());
            }
            println!();
        }
        println!("vdsim explain <name> shows one in full.");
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
