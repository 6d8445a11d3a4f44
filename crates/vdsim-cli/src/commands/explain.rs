//! `vdsim explain`: the handout's `help <function>`.

use crate::Failure;
use vdsim::explain::{Lookup, for_terminal, listing, lookup};

pub fn explain(name: Option<&str>, markdown: bool) -> Result<(), Failure> {
    let show = |text: &str| if markdown { text.to_string() } else { for_terminal(text) };
    let Some(name) = name else {
        print!("{}", show(&listing()));
        return Ok(());
    };
    match lookup(name) {
        Lookup::Found(t) => {
            print!("{}", show(&t.text));
            Ok(())
        }
        Lookup::Alias { note, topic } => {
            println!("{}.\n", show(note).trim_end());
            print!("{}", show(&topic.text));
            Ok(())
        }
        Lookup::Key(text) => {
            print!("{}", show(&text));
            Ok(())
        }
        Lookup::Unknown { closest } => {
            let hint = match closest.as_slice() {
                [] => String::new(),
                names => format!("; did you mean {}?", names.join(", ")),
            };
            Err(Failure::input(anyhow::anyhow!(
                "nothing called `{name}` to explain{hint} (`vdsim explain` lists every topic)"
            )))
        }
    }
}
