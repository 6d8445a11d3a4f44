//! The handout's `help <function>`: each block, model, tire model, steer mode
//! and integrator documents its call, equations, parameters and units.

use crate::vehicle_model::VehicleModel;

/// What a help topic describes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TopicKind {
    /// A block of the step loop.
    Block,
    /// A vehicle model (`simulation.vmodel`).
    VehicleModel,
    /// A tire model (`simulation.tmodel`).
    TireModel,
    /// A steer mode (`driver.steer_mode`).
    SteerMode,
    /// An integrator (`simulation.integrator`).
    Integrator,
    /// An analysis (`vdsim analyze`).
    Analysis,
    /// A standard test (`vdsim test`).
    Test,
}

impl TopicKind {
    /// Every kind, in the order `vdsim explain` lists them.
    pub const ALL: [TopicKind; 7] = [
        TopicKind::Block,
        TopicKind::VehicleModel,
        TopicKind::TireModel,
        TopicKind::SteerMode,
        TopicKind::Integrator,
        TopicKind::Analysis,
        TopicKind::Test,
    ];

    /// Heading for lists of this kind.
    pub fn heading(self) -> &'static str {
        match self {
            TopicKind::Block => "blocks (in loop order)",
            TopicKind::VehicleModel => "vehicle models (simulation.vmodel)",
            TopicKind::TireModel => "tire models (simulation.tmodel)",
            TopicKind::SteerMode => "steer modes (driver.steer_mode)",
            TopicKind::Integrator => "integrators (simulation.integrator)",
            TopicKind::Analysis => "analyses (vdsim analyze)",
            TopicKind::Test => "standard tests (vdsim test)",
        }
    }
}

/// One help topic.
#[derive(Clone, Debug, PartialEq)]
pub struct Topic {
    /// Its name, as `vdsim explain <name>` takes it.
    pub name: &'static str,
    /// What it describes.
    pub kind: TopicKind,
    /// Full text: call, equations, parameters, units.
    pub text: String,
}

impl Topic {
    /// The first line of the text: the call or a one-line description.
    pub fn summary(&self) -> &str {
        self.text.lines().next().unwrap_or("")
    }
}

const STATIC: [(&str, TopicKind, &str); 32] = [
    ("path", TopicKind::Block, include_str!("help/path.md")),
    ("steering", TopicKind::Block, include_str!("help/steering.md")),
    ("torques", TopicKind::Block, include_str!("help/torques.md")),
    ("slips", TopicKind::Block, include_str!("help/slips.md")),
    ("loads", TopicKind::Block, include_str!("help/loads.md")),
    ("relaxation", TopicKind::Block, include_str!("help/relaxation.md")),
    ("tireforces", TopicKind::Block, include_str!("help/tireforces.md")),
    ("derivs", TopicKind::Block, include_str!("help/derivs.md")),
    ("integrate", TopicKind::Block, include_str!("help/integrate.md")),
    ("bike", TopicKind::VehicleModel, include_str!("help/bike.md")),
    ("fourwheel", TopicKind::VehicleModel, include_str!("help/fourwheel.md")),
    ("linear", TopicKind::TireModel, include_str!("help/linear.md")),
    ("fiala", TopicKind::TireModel, include_str!("help/fiala.md")),
    ("fiala_coupled", TopicKind::TireModel, include_str!("help/fiala_coupled.md")),
    ("pacejka", TopicKind::TireModel, include_str!("help/pacejka.md")),
    ("step", TopicKind::SteerMode, include_str!("help/step.md")),
    ("ramp", TopicKind::SteerMode, include_str!("help/ramp.md")),
    ("sine", TopicKind::SteerMode, include_str!("help/sine.md")),
    ("data", TopicKind::SteerMode, include_str!("help/data.md")),
    ("lanekeeping", TopicKind::SteerMode, include_str!("help/lanekeeping.md")),
    ("sine_dwell", TopicKind::SteerMode, include_str!("help/sine_dwell.md")),
    ("euler", TopicKind::Integrator, include_str!("help/euler.md")),
    ("heun", TopicKind::Integrator, include_str!("help/heun.md")),
    ("rk4", TopicKind::Integrator, include_str!("help/rk4.md")),
    ("dopri5", TopicKind::Integrator, include_str!("help/dopri5.md")),
    ("linear_bicycle", TopicKind::Analysis, include_str!("help/linear_bicycle.md")),
    ("speed_profile", TopicKind::Analysis, include_str!("help/speed_profile.md")),
    ("test-sine-dwell", TopicKind::Test, include_str!("help/test_sine_dwell.md")),
    ("test-step-steer", TopicKind::Test, include_str!("help/test_step_steer.md")),
    ("test-constant-radius", TopicKind::Test, include_str!("help/test_constant_radius.md")),
    ("test-lane-change", TopicKind::Test, include_str!("help/test_lane_change.md")),
    ("test-j-turn", TopicKind::Test, include_str!("help/test_j_turn.md")),
];

/// Every topic, blocks first in loop order. A vehicle model's text ends with
/// the table of its history columns (name, unit, meaning), taken from the model.
pub fn topics() -> Vec<Topic> {
    STATIC
        .iter()
        .map(|&(name, kind, text)| {
            let mut text = text.to_string();
            if kind == TopicKind::VehicleModel {
                if let Some(model) = VehicleModel::from_name(name) {
                    text.push_str(&columns_table(model));
                }
            }
            Topic { name, kind, text }
        })
        .collect()
}

/// What `vdsim explain` prints without a name: every topic by kind, one line
/// each with its summary.
pub fn listing() -> String {
    let all = topics();
    let mut out = String::new();
    for kind in TopicKind::ALL {
        out.push_str(&format!("{}:\n", kind.heading()));
        for t in all.iter().filter(|t| t.kind == kind) {
            out.push_str(&format!("  {:<11} {}\n", t.name, t.summary()));
        }
        out.push('\n');
    }
    out.push_str("vdsim explain <name> shows one in full.\n");
    out
}

/// The topic called `name` (case-insensitive; tire and model aliases such as
/// `fialalat` included).
pub fn topic(name: &str) -> Option<Topic> {
    let lower = name.to_ascii_lowercase();
    let canonical = crate::tire::TireModel::from_name(&lower).map_or(lower.as_str(), |m| m.name());
    topics().into_iter().find(|t| t.name == canonical)
}

fn columns_table(_model: VehicleModel) -> String {
    use crate::layout::vehicle_column_list as columns;
    let lateral = columns(&crate::Simulation::default());
    let longitudinal = columns(&crate::Simulation { longitudinal: true, ..crate::Simulation::default() });
    let line = |q: &crate::Quantity| format!("  {:<10} {:<9} {}\n", q.name, format!("[{}]", q.unit), q.description);
    let mut out = String::from("\nhistory.csv columns:\n");
    out.push_str(&line(&crate::Quantity::new("t", "s", "time")));
    for q in &lateral {
        out.push_str(&line(q));
    }
    out.push_str("with simulation.longitudinal = true, also:\n");
    for q in longitudinal.iter().skip(lateral.len()) {
        out.push_str(&line(q));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_topic_has_text_and_blocks_show_their_call() {
        for t in topics() {
            assert!(t.text.len() > 40, "{} too short", t.name);
            if t.kind == TopicKind::Block && t.name != "integrate" {
                assert!(t.summary().contains(&format!("{}(", t.name)), "{}", t.summary());
            }
        }
        assert!(topic("fialalat").unwrap().text.contains("alpha_sl"));
        assert!(topic("bike").unwrap().text.contains("alpha_lf"));
        assert!(topic("nonsense").is_none());
    }
}
