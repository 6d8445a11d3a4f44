//! [`Simulator::warnings`]: what the user should know before trusting a
//! run that will go ahead: a table it runs past, a parameter in the wrong
//! unit.

use super::Simulator;
use crate::params::Speed;

impl Simulator {
    /// What the user should know before trusting the run, one sentence each:
    /// a run that starts before or ends after a table it replays (the steer
    /// data, a speed table), whose end values are then held.
    pub fn warnings(&self) -> Vec<String> {
        let sim = &self.simulation;
        let mut spans = Vec::new();
        spans.extend(self.driver.steer.data_span());
        if let Speed::Table(table) = &sim.speed {
            let t = table.times();
            if let (Some(&a), Some(&b)) = (t.first(), t.last()) {
                spans.push(("simulation.speed (a table over t)", a, b));
            }
        }
        let show = crate::display::time;
        let mut out = Vec::new();
        let hair = 0.5 * sim.dt;
        for (what, first, last) in spans {
            if sim.t_end > last + hair {
                out.push(format!(
                    "simulation.t_end = {} s is past the end of {what} at {} s: its last value is held for the last {} s",
                    show(sim.t_end),
                    show(last),
                    show(sim.t_end - last)
                ));
            }
            if sim.t_start < first - hair {
                out.push(format!(
                    "simulation.t_start = {} s is before the start of {what} at {} s: its first value is held for the first {} s",
                    show(sim.t_start),
                    show(first),
                    show(first - sim.t_start)
                ));
            }
        }
        out.extend(self.plausibility());
        out
    }

    /// Values that run but that no real vehicle has, with the likely
    /// mistake (a unit): a mass in tonnes, a speed in km/h, a steer angle in
    /// degrees given to a key in radians.
    fn plausibility(&self) -> Vec<String> {
        let (veh, sim) = (&self.vehicle, &self.simulation);
        let mut out = Vec::new();
        if veh.m < 100.0 {
            out.push(format!(
                "vehicle.m = {} kg is not the mass of a road vehicle: masses are in kg (did you mean {} kg, the value in tonnes?)",
                crate::display::short(veh.m),
                crate::display::short(veh.m * 1000.0)
            ));
        }
        let top = sim.speed.max();
        if top > 60.0 && top.is_finite() {
            out.push(format!(
                "simulation.speed reaches {} m/s = {:.0} km/h: speeds are in m/s (if you meant {} km/h, that is {} m/s)",
                crate::display::short(top),
                top * 3.6,
                crate::display::short(top),
                crate::display::short(top / 3.6)
            ));
        }
        // An open-loop steer's largest road-wheel angle over the run.
        let open_loop = ["step", "ramp", "sine", "sine_dwell", "data"].contains(&self.driver.steer.name());
        if open_loop {
            let n = 400;
            let largest = (0..=n)
                .map(|k| sim.t_start + (sim.t_end - sim.t_start) * k as f64 / n as f64)
                .chain(self.driver.steer.breakpoints())
                .map(|t| self.driver.open_loop_at(t).0[crate::Wheel::Lf].abs())
                .filter(|d| d.is_finite())
                .fold(0.0f64, f64::max);
            if largest > 0.6 {
                let key = match self.driver.steer_as::<crate::StepSteer>() {
                    Some(s) if s.deltaf.abs() > 0.6 => {
                        format!(" (did you mean deltaf_deg = {}?)", crate::display::short(s.deltaf))
                    }
                    _ => String::new(),
                };
                out.push(format!(
                    "driver.steer_mode = \"{}\": the road-wheel angle reaches {} rad = {:.0} deg, more than a car's \
                     wheels turn: angles are in rad, and a key ending in _deg takes degrees{key}",
                    self.driver.steer.name(),
                    crate::display::short(largest),
                    largest.to_degrees()
                ));
            }
        }
        out
    }
}
