//! `vdsim test`: the standard tests. The procedures and metrics are in
//! `vdsim::standard`; here are the arguments, test.json, the figures, the
//! report and the printed table.

use super::{discard_if_created, figure_format, load_config, make_output_folder, parse_overrides, write_figures};
use crate::Failure;
use crate::args::{SineDwellArgs, StandardTest};
use serde_json::{Value, json};
use std::path::PathBuf;
use vdsim::standard::sine_dwell::{SineDwellResult, SineDwellSettings, sine_dwell as run_sine_dwell};
use vdsim_io::{Config, Report, write_json};
use vdsim_plot::{Figure, Format, NamedFigure, Panel, Series, Size, Stroke, style::palette};

pub fn test(test: StandardTest) -> Result<(), Failure> {
    match test {
        StandardTest::SineDwell(args) => sine_dwell(&args),
    }
}

/// `v` with `digits` decimals, `-` for none; no `-0.0`.
fn opt(v: Option<f64>, digits: usize) -> String {
    v.map_or("-".into(), |x| {
        let text = format!("{x:.digits$}");
        if text.starts_with('-') && text[1..].chars().all(|c| c == '0' || c == '.') {
            text[1..].to_string()
        } else {
            text
        }
    })
}

fn verdict(pass: bool) -> &'static str {
    if pass { "pass" } else { "fail" }
}

/// The criteria table: one row per run.
fn rows(result: &SineDwellResult) -> Vec<Vec<String>> {
    result
        .runs
        .iter()
        .map(|r| {
            vec![
                format!("{:.1}", r.amplitude.to_degrees()),
                if r.direction > 0.0 { "left".into() } else { "right".into() },
                opt(r.first_peak_r, 4),
                opt(r.yaw_ratio_1s.map(|x| 100.0 * x), 1),
                opt(r.yaw_ratio_1_75s.map(|x| 100.0 * x), 1),
                if r.displacement_applies {
                    opt(r.lateral_displacement, 2)
                } else {
                    format!("({})", opt(r.lateral_displacement, 2))
                },
                r.error.clone().unwrap_or_default(),
                verdict(r.pass).into(),
            ]
        })
        .collect()
}

const HEADER: [&str; 8] = [
    "amplitude [deg]",
    "direction",
    "first r peak [rad/s]",
    "r(COS+1.00)/peak [%]",
    "r(COS+1.75)/peak [%]",
    "Y(BOS+1.07) [m]",
    "note",
    "result",
];

fn figures(result: &SineDwellResult) -> Vec<NamedFigure> {
    // Every run drawn; only the smallest, a middle and the largest amplitude
    // labelled, so the legend stays small.
    let panel = |direction: f64, label: &str| {
        let runs: Vec<_> = result.runs.iter().filter(|r| r.direction == direction).collect();
        let named = [0, runs.len() / 2, runs.len().saturating_sub(1)];
        let mut series: Vec<Series> = runs
            .iter()
            .enumerate()
            .filter_map(|(i, r)| {
                let (t, y) = (r.history.column("t")?, r.history.column("r")?);
                let label =
                    if named.contains(&i) { format!("{:.0} deg", r.amplitude.to_degrees()) } else { String::new() };
                let color = if named.contains(&i) {
                    palette(named.iter().position(|&n| n == i).unwrap_or(0))
                } else {
                    (175, 175, 175)
                };
                Some(Series { label, x: t.to_vec(), y: y.to_vec(), color, stroke: Stroke::Solid })
            })
            .collect();
        // The labelled runs drawn last, over the gray ones.
        series.sort_by_key(|s| !s.label.is_empty());
        Panel { y_label: format!("r [rad/s], {label}"), series, ..Panel::default() }
    };
    let yaw = Figure {
        title: "Yaw rate of every sine-with-dwell run".into(),
        x_label: "t [s]".into(),
        panels: vec![panel(1.0, "left"), panel(-1.0, "right")],
    };
    let ramp = (|| {
        let (d, ay) = (result.ramp.column("delta_sw")?, result.ramp.column("ay")?);
        let series = vec![
            Series {
                label: "slowly increasing steer".into(),
                x: d.iter().map(|v| v.to_degrees()).collect(),
                y: ay.to_vec(),
                color: palette(0),
                stroke: Stroke::Solid,
            },
            Series {
                label: format!("A = {:.2} deg at 0.3 g", result.a.to_degrees()),
                x: vec![result.a.to_degrees()],
                y: vec![0.3 * 9.81],
                color: (0, 0, 0),
                stroke: Stroke::Points,
            },
        ];
        Some(Figure {
            title: "Slowly increasing steer".into(),
            x_label: "handwheel angle [deg]".into(),
            panels: vec![Panel { y_label: "ay [m/s^2]".into(), series, ..Panel::default() }],
        })
    })();
    let mut out = vec![NamedFigure { name: "yaw_rate", figure: yaw }];
    out.extend(ramp.map(|figure| NamedFigure { name: "slowly_increasing_steer", figure }));
    out
}

fn test_json(result: &SineDwellResult, config: &Config) -> Value {
    let sim = &config.simulator;
    json!({
        "test": "sine-dwell",
        "standard": "FMVSS 126",
        "A_deg": result.a.to_degrees(),
        "speed_kph": result.settings.speed * 3.6,
        "vmodel": sim.simulation().vmodel.name(),
        "tmodel": sim.tire().name(),
        "runs": result.runs.iter().map(|r| json!({
            "amplitude_deg": r.amplitude.to_degrees(),
            "direction": if r.direction > 0.0 { "left" } else { "right" },
            "first_peak_r": r.first_peak_r,
            "yaw_ratio_1s": r.yaw_ratio_1s,
            "yaw_ratio_1_75s": r.yaw_ratio_1_75s,
            "lateral_displacement_m": r.lateral_displacement,
            "displacement_applies": r.displacement_applies,
            "error": r.error,
            "pass": r.pass,
        })).collect::<Vec<_>>(),
        "pass": result.pass,
        "config": serde_json::to_value(&config.resolved).unwrap_or(Value::Null),
        "overrides": config.overrides,
    })
}

fn report(result: &SineDwellResult, config: &Config, figures: &[NamedFigure]) -> anyhow::Result<Report> {
    let sim = &config.simulator;
    let v = sim.vehicle();
    let vehicle = vec![
        ("m".into(), format!("{} kg", v.m)),
        ("Izz".into(), format!("{} kg m^2", v.izz)),
        ("a, b".into(), format!("{} m, {} m", v.a, v.b)),
        ("steering ratio".into(), format!("{}", v.steering_ratio.unwrap_or(f64::NAN))),
        ("model".into(), format!("{} model, {} tires", sim.simulation().vmodel.name(), sim.tire().name())),
        ("config".into(), config.source.as_ref().map_or("the built-in config".into(), |p| p.display().to_string())),
    ];
    let s = &result.settings;
    let settings = vec![
        ("speed".into(), format!("{:.1} km/h", s.speed * 3.6)),
        ("slowly increasing steer".into(), format!("{:.1} deg/s of handwheel", s.ramp_rate.to_degrees())),
        ("A (handwheel at 0.3 g)".into(), format!("{:.2} deg", result.a.to_degrees())),
        ("sine with dwell".into(), format!("{} Hz, dwell {} s", s.frequency, s.dwell)),
        (
            "criteria".into(),
            "r(COS+1.00 s) <= 35%, r(COS+1.75 s) <= 20% of the first peak; Y(BOS+1.07 s) >= 1.83 m from 5 A".into(),
        ),
    ];
    let mut svgs = Vec::new();
    for f in figures {
        let bytes = f.figure.render(Format::Svg, Size::default())?;
        svgs.push((f.figure.title.clone(), String::from_utf8(bytes)?));
    }
    Ok(Report {
        title: "FMVSS 126 sine with dwell".into(),
        summary: format!(
            "{}: {} of {} runs passed.",
            if result.pass { "PASS" } else { "FAIL" },
            result.runs.iter().filter(|r| r.pass).count(),
            result.runs.len()
        ),
        sections: vec![("Vehicle".into(), vehicle), ("Settings".into(), settings)],
        header: HEADER.iter().map(|h| h.to_string()).collect(),
        rows: rows(result),
        figures: svgs,
    })
}

fn print_table(result: &SineDwellResult) {
    println!(
        "FMVSS 126 sine with dwell at {:.1} km/h: A = {:.2} deg (handwheel at 0.3 g)",
        result.settings.speed * 3.6,
        result.a.to_degrees()
    );
    println!("  {:>9} {:>6} {:>10} {:>10} {:>8}  result", "amp [deg]", "dir", "r1.00 [%]", "r1.75 [%]", "Y [m]");
    for r in rows(result) {
        println!("  {:>9} {:>6} {:>10} {:>10} {:>8}  {}", r[0], r[1], r[3], r[4], r[5], r[7]);
    }
    println!("  {}", if result.pass { "PASS" } else { "FAIL" });
}

fn sine_dwell(args: &SineDwellArgs) -> Result<(), Failure> {
    let config = load_config(args.config.as_deref(), &parse_overrides(&args.set.set)?)?;
    if !(args.speed_kph.is_finite() && args.speed_kph > 0.0 && args.speed_kph < 400.0) {
        return Err(Failure::input(anyhow::anyhow!(
            "`--speed-kph` = {}: must be between 0 and 400 (km/h)",
            args.speed_kph
        )));
    }
    let settings = SineDwellSettings { speed: args.speed_kph / 3.6, ..SineDwellSettings::default() };
    let sim = &config.simulator;
    let result =
        run_sine_dwell(sim.vehicle(), sim.simulation(), &settings).map_err(Failure::input)?.ok_or_else(|| {
            Failure::run(anyhow::anyhow!(
                "the slowly increasing steer never reached 0.3 g of lateral acceleration: A cannot be found"
            ))
        })?;
    let out_dir =
        args.out.clone().unwrap_or_else(|| PathBuf::from("vdsim-out").join(format!("{}-sine-dwell", config.name)));
    let created = make_output_folder(&out_dir)?;
    let figs = figures(&result);
    let written = write_json(&test_json(&result, &config), &out_dir.join("test.json"))
        .map_err(anyhow::Error::from)
        .and_then(|()| report(&result, &config, &figs))
        .and_then(|r| r.write(&out_dir.join("report.html")).map_err(anyhow::Error::from))
        .and_then(|()| match figure_format(args.plot) {
            Some(format) => write_figures(&out_dir, &figs, format, args.figures.size).map(|_| ()),
            None => Ok(()),
        });
    if let Err(e) = written {
        discard_if_created(&out_dir, created);
        return Err(Failure::run(e.context("writing the sine-with-dwell test")));
    }
    print_table(&result);
    println!("wrote {}/{{test.json, report.html}}", out_dir.display());
    Ok(())
}
