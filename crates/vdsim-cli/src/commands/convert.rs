//! `vdsim convert params.m`: the course's MATLAB parameter script as a
//! vdsim config, printed (`> cfg.toml`), checked as vdsim reads configs.

use crate::Failure;
use anyhow::anyhow;
use std::path::Path;
use vdsim_io::Config;
use vdsim_io::matlab_params::MatlabParams;

pub fn convert(script: &Path) -> Result<(), Failure> {
    let name = script.display().to_string();
    // Regular files only, of a bounded size, UTF-8 (a FIFO or a device
    // would block or grow without end).
    let text = vdsim_io::input::read_text(script).map_err(|e| Failure::input(anyhow!("cannot read {name}: {e}")))?;
    let params = MatlabParams::parse(&text, &name).map_err(Failure::input)?;
    if params.fields.is_empty() {
        return Err(Failure::input(anyhow!(
            "{name} sets no struct fields (lines such as `vehicle.m = 1737;`): nothing to convert"
        )));
    }
    let toml = params.to_toml(&name);
    // What vdsim will say of it, said now, with the script's line.
    let (base, stem) = Config::base_and_name(script);
    if let Err(full) = Config::parse_with(&toml, &name, &base, &stem, &[]) {
        let located = |message: String| {
            let line = params
                .fields
                .iter()
                .filter(|f| message.contains(&format!("{}.{}", f.section, f.key)))
                .max_by_key(|f| f.key.len())
                .map(|f| format!(" (set on {name}:{})", f.line))
                .unwrap_or_default();
            format!("{message}{line}")
        };
        match Config::parse_vehicle_with(&toml, &name, &base, &stem, &[]) {
            Ok(_) => eprintln!("note: a vehicle for `vdsim test`; to run it needs more: {}", located(full.to_string())),
            Err(e) => eprintln!("warning: vdsim cannot use the converted config as it is: {}", located(e.to_string())),
        }
    }
    print!("{toml}");
    Ok(())
}
