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

const STATIC: [(&str, TopicKind, &str); 43] = [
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
    ("longitudinal", TopicKind::VehicleModel, include_str!("help/longitudinal.md")),
    ("body", TopicKind::VehicleModel, include_str!("help/body.md")),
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
    ("track", TopicKind::Analysis, include_str!("help/track.md")),
    ("raceline", TopicKind::Analysis, include_str!("help/raceline.md")),
    ("handling", TopicKind::Analysis, include_str!("help/handling.md")),
    ("equilibria", TopicKind::Analysis, include_str!("help/equilibria.md")),
    ("log", TopicKind::Analysis, include_str!("help/log.md")),
    ("fit", TopicKind::Analysis, include_str!("help/fit.md")),
    ("tire-fit", TopicKind::Analysis, include_str!("help/tire_fit.md")),
    ("test-sine-dwell", TopicKind::Test, include_str!("help/test_sine_dwell.md")),
    ("test-step-steer", TopicKind::Test, include_str!("help/test_step_steer.md")),
    ("test-frequency-response", TopicKind::Test, include_str!("help/test_frequency_response.md")),
    ("test-constant-radius", TopicKind::Test, include_str!("help/test_constant_radius.md")),
    ("test-lane-change", TopicKind::Test, include_str!("help/test_lane_change.md")),
    ("test-j-turn", TopicKind::Test, include_str!("help/test_j_turn.md")),
    ("test-fishhook", TopicKind::Test, include_str!("help/test_fishhook.md")),
];

/// Every topic, blocks first in loop order. Each ends with an example and a
/// `See also:` line; a vehicle model's text has, before them, the table of
/// its history columns (name, unit, meaning), taken from the model.
pub fn topics() -> Vec<Topic> {
    STATIC
        .iter()
        .map(|&(name, kind, text)| {
            let mut text = text.to_string();
            if kind == TopicKind::VehicleModel {
                if let Some(model) = VehicleModel::from_name(name) {
                    // The table before the example and the see-also line.
                    let at = text.find("\nExample:\n").unwrap_or(text.len());
                    text.insert_str(at, &columns_table(model));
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
    let width = all.iter().map(|t| t.name.len()).max().unwrap_or(0);
    let mut out = String::new();
    for kind in TopicKind::ALL {
        out.push_str(&format!("{}:\n", kind.heading()));
        for t in all.iter().filter(|t| t.kind == kind) {
            out.push_str(&format!("  {:<width$} {}\n", t.name, t.summary()));
        }
        out.push('\n');
    }
    out.push_str("config keys: `vdsim explain keys` lists every one; `vdsim explain vehicle.Ca` shows one.\n\n");
    out.push_str("vdsim explain <name> shows one in full.\n");
    out
}

/// Every configuration key, section by section, as Markdown tables (name,
/// unit, default, what it is, and the mode it belongs to): `vdsim explain
/// keys`, and `docs/keys.md`. Made from the key definitions
/// ([`crate::catalogue`]).
pub fn keys_markdown() -> String {
    use crate::catalogue::all;
    use crate::key::Fallback;
    let mut out = String::from(
        "# Configuration keys\n\nEvery key of a vdsim config, made from the key definitions \
         (`vdsim explain keys`; `vdsim explain SECTION.KEY` shows one). Units are SI and radians; \
         an angle key also takes degrees as `NAME_deg`.\n",
    );
    let keys = all();
    let mut sections: Vec<&str> = Vec::new();
    for k in &keys {
        if !sections.contains(&k.section) {
            sections.push(k.section);
        }
    }
    for section in sections {
        out.push_str(&format!("\n## [{section}]\n\n| key | unit | default | what | with |\n|---|---|---|---|---|\n"));
        for k in keys.iter().filter(|k| k.section == section) {
            let default = match k.default {
                Fallback::Required => "required".to_string(),
                Fallback::None => "-".to_string(),
                Fallback::Value(v) => format!("`{v}`"),
            };
            let with: Vec<String> = k.with.iter().map(|(s, m)| format!("{s} = \"{m}\"")).collect();
            let unit = if k.unit.is_empty() { "-" } else { k.unit };
            let name =
                if k.spellings().len() > 1 { format!("`{0}` (`{0}_deg`)", k.name) } else { format!("`{}`", k.name) };
            let doc = k.doc.replace('|', "\\|");
            out.push_str(&format!("| {name} | {unit} | {default} | {doc} | {} |\n", with.join(", ")));
        }
    }
    out
}

/// The definitions of the key `name` (`vehicle.Ca`, `driver.deltaf_deg`,
/// or a bare `Ca` found in one section only), each as
/// [`Key::explain`](crate::key::Key::explain) gives it; several
/// where modes share a name (`driver.delta0`). None for no such key.
pub fn key_text(name: &str) -> Option<String> {
    use crate::catalogue::all;
    let named = |k: &&crate::key::Key| k.spellings().iter().any(|s| s == name.rsplit('.').next().unwrap_or(name));
    let found: Vec<_> = match name.split_once('.') {
        Some((section, _)) => all().into_iter().filter(|k| k.section == section).filter(named).collect(),
        None => {
            let found: Vec<_> = all().into_iter().filter(named).collect();
            let first = found.first().map(|k| k.section);
            if found.iter().all(|k| Some(k.section) == first) { found } else { Vec::new() }
        }
    };
    (!found.is_empty()).then(|| found.iter().map(|k| k.explain()).collect::<Vec<_>>().join("\n"))
}

/// Other names users know topics by: MATLAB's solvers, the standards'
/// numbers, the field's names for the models; each with what to say.
const ALIASES: [(&str, &str, &str); 32] = [
    ("tyre-fit", "tire-fit", "fitting Magic Formula coefficients to tyre test data is `vdsim tire fit`"),
    ("mftool", "tire-fit", "MF-Tool's job, Magic Formula coefficients from tyre test data, is `vdsim tire fit`"),
    ("ode45", "dopri5", "MATLAB's ode45 is the Dormand-Prince 5(4) method; vdsim's is `dopri5`"),
    ("rk45", "dopri5", "the adaptive Runge-Kutta 4(5) method here is Dormand-Prince, `dopri5`"),
    ("dormand-prince", "dopri5", "Dormand-Prince is `dopri5`"),
    ("adaptive", "dopri5", "the adaptive method is `dopri5`"),
    ("ode4", "rk4", "MATLAB's fixed-step ode4 is the classical Runge-Kutta method, `rk4`"),
    ("runge-kutta", "rk4", "the classical Runge-Kutta method is `rk4`"),
    ("ode1", "euler", "MATLAB's fixed-step ode1 is forward Euler, `euler`"),
    ("forward-euler", "euler", "forward Euler is `euler`"),
    ("trapezoid", "heun", "the explicit trapezoid rule is Heun's method, `heun`"),
    ("magic-formula", "pacejka", "the Magic Formula is `pacejka`"),
    ("mf", "pacejka", "the Magic Formula is `pacejka`"),
    ("pac2002", "pacejka", "PAC2002 (MF 5.2) is `pacejka`"),
    ("bicycle", "bike", "the bicycle model is `bike`"),
    ("single-track", "bike", "the single-track model is `bike`"),
    ("analyze-linear", "linear_bicycle", "`vdsim analyze linear` is `linear_bicycle`"),
    ("handling-diagram", "handling", "the handling diagram is `handling`"),
    ("phase-portrait", "equilibria", "the phase portrait is drawn by `equilibria`"),
    ("fmvss126", "test-sine-dwell", "FMVSS 126 is `vdsim test sine-dwell`"),
    ("iso7401", "test-step-steer", "ISO 7401 is `vdsim test step-steer` (and `test frequency-response`)"),
    ("speed-control", "torques", "`torque_mode = \"speed_control\"` is one of the `torques` block's modes"),
    ("constant", "torques", "`torque_mode = \"constant\"` is one of the `torques` block's modes"),
    ("torque-mode", "torques", "the torque modes are the `torques` block's"),
    ("steer-mode", "steering", "the steer modes are the `steering` block's"),
    ("swept-sine", "test-frequency-response", "the swept sine is `vdsim test frequency-response`"),
    ("bode", "test-frequency-response", "a measured Bode plot is `vdsim test frequency-response`"),
    ("iso4138", "test-constant-radius", "ISO 4138 is `vdsim test constant-radius`"),
    ("iso3888", "test-lane-change", "ISO 3888 is `vdsim test lane-change`"),
    ("load-transfer", "loads", "load transfer is the `loads` block"),
    ("replay", "log", "a measured drive is replayed through `[log]`"),
    ("identification", "fit", "parameter identification from measured drives is `vdsim fit`"),
];

/// How a name was found.
#[derive(Clone, Debug, PartialEq)]
pub enum Lookup {
    /// A topic by its name (or a tire model's other name, `fialalat`).
    Found(Topic),
    /// Another name for a topic: the note says which, then the topic.
    Alias {
        /// What the name is (`MATLAB's ode45 is ...`).
        note: &'static str,
        /// The topic it points to.
        topic: Topic,
    },
    /// A configuration key (`vehicle.Ca`), or every key (`keys`): the text.
    Key(String),
    /// No topic: the closest names, best first (perhaps none).
    Unknown {
        /// Topic (or key) names that look like the name asked for.
        closest: Vec<String>,
    },
}

/// The topic called `name` (case-insensitive; tire and model aliases such as
/// `fialalat` included).
pub fn topic(name: &str) -> Option<Topic> {
    let lower = name.to_ascii_lowercase();
    let canonical = crate::TireModel::from_name(&lower).map_or(lower.as_str(), |m| m.name());
    topics().into_iter().find(|t| t.name == canonical)
}

/// Looks `name` up: a topic, another name for one (`ode45`,
/// `iso7401`, ...; `test sine-dwell` and `sine-dwell` for the test), or the
/// closest topic names.
pub fn lookup(name: &str) -> Lookup {
    if let Some(t) = topic(name) {
        return Lookup::Found(t);
    }
    let key = name.trim().to_ascii_lowercase().replace([' ', '_'], "-");
    let key = key.trim_start_matches("vdsim-").to_string();
    if let Some(&(_, target, note)) =
        ALIASES.iter().find(|a| a.0 == key || a.0.replace('-', "") == key.replace('-', ""))
    {
        if let Some(topic) = topic(target) {
            return Lookup::Alias { note, topic };
        }
    }
    // `test sine-dwell`, `sine-dwell` (when it is no steer mode) and the like.
    for candidate in [key.clone(), format!("test-{key}"), key.replace('-', "_")] {
        if let Some(t) = topic(&candidate) {
            return Lookup::Found(t);
        }
    }
    if name == "keys" {
        return Lookup::Key(keys_markdown());
    }
    if let Some(text) = key_text(name) {
        return Lookup::Key(text);
    }
    if name.contains('.') {
        // A key misspelt: the closest keys.
        let dotted: Vec<String> = crate::catalogue::all().iter().map(|k| k.dotted()).collect();
        let dotted: Vec<&str> = dotted.iter().map(String::as_str).collect();
        let mut closest: Vec<String> =
            crate::display::closest_names(name, &dotted, 3).into_iter().map(str::to_string).collect();
        closest.dedup();
        return Lookup::Unknown { closest };
    }
    let names: Vec<&'static str> = STATIC.iter().map(|s| s.0).chain(ALIASES.iter().map(|a| a.1)).collect();
    let mut closest: Vec<String> =
        crate::display::closest_names(name, &names, 3).into_iter().map(str::to_string).collect();
    closest.dedup();
    Lookup::Unknown { closest }
}

/// `markdown` for a terminal: code blocks (```) indented four spaces without
/// their fences, backticks and `**` dropped, `# ` headings as plain lines,
/// links as `text (address)`.
pub fn for_terminal(markdown: &str) -> String {
    let mut out = String::with_capacity(markdown.len());
    let mut code = false;
    for line in markdown.lines() {
        if line.trim_start().starts_with("```") {
            code = !code;
            continue;
        }
        if code {
            out.push_str("    ");
            out.push_str(line);
        } else {
            let text = line.trim_start_matches('#').trim_start();
            let text = if line.starts_with('#') { text } else { line };
            out.push_str(&plain(text));
        }
        out.push('\n');
    }
    out
}

/// One line of Markdown prose as plain text: no backticks, no `**`, links
/// `[text](address)` as `text (address)`.
fn plain(line: &str) -> String {
    let mut s = line.replace("**", "").replace('`', "");
    while let Some(open) = s.find("](") {
        let Some(start) = s[..open].rfind('[') else { break };
        let Some(close) = s[open..].find(')').map(|c| open + c) else { break };
        let (text, address) = (s[start + 1..open].to_string(), s[open + 2..close].to_string());
        s.replace_range(start..=close, &format!("{text} ({address})"));
    }
    s
}

fn columns_table(_model: VehicleModel) -> String {
    use crate::layout::{ModelShape, model_column_list as columns};
    let lateral = columns(ModelShape::default());
    let longitudinal = columns(ModelShape { longitudinal: true, ..ModelShape::default() });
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

    #[test]
    fn every_topic_ends_with_see_also_naming_topics_and_most_with_an_example() {
        let all = topics();
        for t in &all {
            let last = t.text.trim_end().lines().last().unwrap_or("");
            let Some(list) = last.strip_prefix("See also: ") else {
                panic!("{} does not end with `See also:`: {last}", t.name);
            };
            for name in list.trim_end_matches('.').split(", ") {
                assert!(topic(name).is_some(), "{} sees also {name}, which is no topic", t.name);
                assert_ne!(name, t.name, "{} sees also itself", t.name);
            }
            // Every topic but the column-listing vehicle models shows an
            // example just before its see-also line.
            assert!(t.text.contains("\nExample:\n"), "{} has no example", t.name);
        }
    }

    #[test]
    fn other_names_point_to_their_topic_and_typos_get_the_closest() {
        match lookup("ode45") {
            Lookup::Alias { note, topic } => {
                assert_eq!(topic.name, "dopri5");
                assert!(note.contains("ode45"));
            }
            other => panic!("{other:?}"),
        }
        for (asked, found) in
            [("ISO7401", "test-step-steer"), ("test sine-dwell", "test-sine-dwell"), ("j-turn", "test-j-turn")]
        {
            let name = match lookup(asked) {
                Lookup::Found(t) | Lookup::Alias { topic: t, .. } => t.name,
                other => panic!("{asked}: {other:?}"),
            };
            assert_eq!(name, found, "{asked}");
        }
        match lookup("tireforce") {
            Lookup::Unknown { closest } => assert_eq!(closest.first().map(String::as_str), Some("tireforces")),
            other => panic!("{other:?}"),
        }
        match lookup("zzzzqqq") {
            Lookup::Unknown { closest } => assert!(closest.is_empty(), "{closest:?}"),
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn terminal_text_has_no_markdown_marks() {
        for t in topics() {
            let text = for_terminal(&t.text);
            assert!(!text.contains("```") && !text.contains('`') && !text.contains("**"), "{}:\n{text}", t.name);
        }
        let text = for_terminal("# Title\nSee `x` and [the paper](https://e.org).\n\n```toml\n[a]\nb = 1\n```\n");
        assert_eq!(text, "Title\nSee x and the paper (https://e.org).\n\n    [a]\n    b = 1\n");
    }
}
