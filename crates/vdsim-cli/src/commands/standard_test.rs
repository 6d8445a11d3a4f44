//! `vdsim test`: the standard tests. The procedures and metrics are in
//! `vdsim_analysis::standard`; here are the arguments, test.json, the figures, the
//! report and the printed table.

use super::{
    discard_if_created, figure_format, load_vehicle_config, make_output_folder, parse_overrides, write_figures,
};
use crate::Failure;
use crate::args::{StandardTest, TestArgs};
use serde_json::Value;
use std::path::PathBuf;
use vdsim::path::lane_change::LaneChange;
use vdsim_analysis::standard::TestError;
use vdsim_analysis::standard::constant_radius::{CircleRun, ConstantRadiusSettings};
use vdsim_analysis::standard::frequency_response::FrequencyResponseResult;
use vdsim_analysis::standard::j_turn::JTurnResult;
use vdsim_analysis::standard::lane_change::{CourseRun, LaneChangeResult};
use vdsim_analysis::standard::sine_dwell::SineDwellResult;
use vdsim_analysis::standard::step_steer::StepSteerResult;
use vdsim_analysis::step_response::StepMetrics;
use vdsim_io::standard_test::{Outcome, Request, direction_name};
use vdsim_io::{Config, Report, write_json};
use vdsim_plot::{Figure, Format, NamedFigure, Panel, Series, Size, Stroke, style::palette};

/// The config of a test, and its speed (m/s) checked.
fn load(args: &TestArgs) -> Result<(Config, f64), Failure> {
    let overrides = parse_overrides(&args.set.set)?;
    // The test defines the driver: a config of [vehicle] and [simulation] is enough.
    let config = load_vehicle_config(args.config.as_deref(), &overrides)?;
    if !(args.speed_kph.is_finite() && args.speed_kph > 0.0 && args.speed_kph < 400.0) {
        return Err(Failure::input(anyhow::anyhow!(
            "`--speed-kph` = {}: must be between 0 and 400 (km/h)",
            vdsim::display::short(args.speed_kph)
        )));
    }
    Ok((config, args.speed_kph / 3.6))
}

/// The output folder of test `name`.
fn out_folder(args: &TestArgs, config: &Config, name: &str) -> PathBuf {
    args.out.clone().unwrap_or_else(|| PathBuf::from("vdsim-out").join(format!("{}-{name}", config.name)))
}

/// A test that cannot be done: bad input exits 2, a target the vehicle
/// cannot reach 1.
fn test_failure(error: TestError) -> Failure {
    match error {
        TestError::Param(e) => Failure::input(e),
        e => Failure::run(e),
    }
}

/// Runs the test (its procedure and test.json in `vdsim_io::standard_test`,
/// as Python's), then its figures, report, table and exit code.
pub fn test(test: StandardTest) -> Result<(), Failure> {
    let (args, request) = match &test {
        StandardTest::SineDwell(a) => (&a.test, Request::SineDwell),
        StandardTest::StepSteer(a) => (&a.test, Request::StepSteer { ay: a.ay }),
        StandardTest::FrequencyResponse(a) => (&a.test, Request::FrequencyResponse { ay: a.ay }),
        StandardTest::ConstantRadius(a) => (&a.test, Request::ConstantRadius { radius: a.radius }),
        StandardTest::LaneChange(a) => {
            let course = if a.standard == "3888-2" { LaneChange::Iso3888Part2 } else { LaneChange::Iso3888Part1 };
            (&a.test, Request::LaneChange { course })
        }
        StandardTest::JTurn(a) => (&a.test, Request::JTurn),
    };
    let (config, speed) = load(args)?;
    let outcome = vdsim_io::standard_test::run(&request, &config, speed).map_err(test_failure)?;
    let json = outcome.json(&config);
    match &outcome {
        Outcome::SineDwell(r) => sine_dwell(args, &config, r, &json),
        Outcome::StepSteer(r) => step_steer(args, &config, r, &json),
        Outcome::FrequencyResponse(r) => frequency_response(args, &config, r, &json),
        Outcome::ConstantRadius { runs, k_handling, speed, settings } => {
            constant_radius(args, &config, (runs, *k_handling, *speed, settings), &json)
        }
        Outcome::LaneChange { result, speed } => lane_change(args, &config, (result, *speed), &json),
        Outcome::JTurn(r) => j_turn(args, &config, r, &json),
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
            let m = &r.metrics;
            let y = |v: Option<f64>| if r.displacement_applies { opt(v, 2) } else { format!("({})", opt(v, 2)) };
            let mut notes: Vec<String> = r.error.iter().cloned().collect();
            notes.extend(m.warnings.iter().cloned());
            vec![
                format!("{:.1}", r.amplitude.to_degrees()),
                if r.direction > 0.0 { "left".into() } else { "right".into() },
                opt(m.bos, 3),
                opt(m.cos, 3),
                opt(m.yaw_rate_peak, 4),
                opt(m.yaw_ratio_1s.map(|x| 100.0 * x), 1),
                opt(m.yaw_ratio_1_75s.map(|x| 100.0 * x), 1),
                y(m.lateral_displacement),
                y(m.lateral_displacement_inertial),
                notes.join("; "),
                verdict(r.pass).into(),
            ]
        })
        .collect()
}

const HEADER: [&str; 11] = [
    "amplitude [deg]",
    "direction",
    "BOS [s]",
    "COS [s]",
    "peak r after reversal [rad/s]",
    "r(COS+1.00)/peak [%]",
    "r(COS+1.75)/peak [%]",
    "Y(BOS+1.07), S7.11.9 [m]",
    "Y inertial [m]",
    "note",
    "result",
];

/// A vertical dashed line at `x` over `y`'s range, unlabelled.
fn vertical(x: f64, (lo, hi): (f64, f64), color: (u8, u8, u8)) -> Series {
    Series { label: String::new(), x: vec![x, x], y: vec![lo, hi], color, stroke: Stroke::Dashed }
}

fn figures(result: &SineDwellResult) -> Vec<NamedFigure> {
    // Every run drawn; only the smallest, a middle and the largest amplitude
    // of each direction labelled, so the legend stays small.
    let named = |runs: &[&vdsim_analysis::standard::sine_dwell::SineDwellRun], i: usize| {
        let picks = [0, runs.len() / 2, runs.len().saturating_sub(1)];
        picks.iter().position(|&n| n == i)
    };
    let style =
        |runs: &[&vdsim_analysis::standard::sine_dwell::SineDwellRun], i: usize, offset: usize| match named(runs, i) {
            Some(k) => (
                format!("{:.0} deg {}", runs[i].amplitude.to_degrees(), direction_name(runs[i].direction)),
                palette(k + offset),
            ),
            None => (String::new(), (175, 175, 175)),
        };
    let cos = result.runs.iter().filter_map(|r| r.metrics.cos).fold(f64::NAN, f64::max);
    let (t1, t2) = (cos + 1.0, cos + 1.75);
    // The criterion's quantity: r over the peak after the reversal (S7.11.8),
    // signed, so the limits are the same for every run.
    let mut ratio: Vec<Series> = Vec::new();
    let mut raw: Vec<Series> = Vec::new();
    for (offset, direction) in [(0, 1.0), (3, -1.0)] {
        let runs: Vec<_> = result.runs.iter().filter(|r| r.direction == direction).collect();
        for (i, r) in runs.iter().enumerate() {
            let (Some(t), Some(y)) = (r.history.column("t"), r.history.column("r")) else { continue };
            let (label, color) = style(&runs, i, offset);
            let stroke = if direction > 0.0 { Stroke::Solid } else { Stroke::Dashed };
            if let Some(peak) = r.metrics.yaw_rate_peak {
                let y: Vec<f64> = y.iter().map(|v| -direction * v / peak).collect();
                ratio.push(Series { label: label.clone(), x: t.to_vec(), y, color, stroke });
            }
            raw.push(Series { label, x: t.to_vec(), y: y.to_vec(), color, stroke });
        }
    }
    // The labelled runs drawn last, over the gray ones.
    ratio.sort_by_key(|s| !s.label.is_empty());
    raw.sort_by_key(|s| !s.label.is_empty());
    let span = |series: &[Series]| {
        series
            .iter()
            .flat_map(|s| s.y.iter().copied())
            .filter(|v| v.is_finite())
            .fold((0.0f64, 0.0f64), |(lo, hi), v| (lo.min(v), hi.max(v)))
    };
    if cos.is_finite() {
        let (rs, ws) = (span(&ratio), span(&raw));
        let limit = (200, 0, 0);
        for (at, value, label) in
            [(t1, 0.35, "35% at COS + 1.00 s (S5.2.1)"), (t2, 0.20, "20% at COS + 1.75 s (S5.2.2)")]
        {
            ratio.push(vertical(at, rs, (90, 90, 90)));
            raw.push(vertical(at, ws, (90, 90, 90)));
            ratio.push(Series {
                label: label.into(),
                x: vec![at - 0.3, at + 0.3],
                y: vec![value, value],
                color: limit,
                stroke: Stroke::Solid,
            });
            ratio.push(Series {
                label: String::new(),
                x: vec![at],
                y: vec![value],
                color: limit,
                stroke: Stroke::Points,
            });
        }
    }
    let yaw = Figure {
        title: "Yaw rate of every sine-with-dwell run, and the criteria".into(),
        x_label: "t [s]".into(),
        panels: vec![
            Panel { y_label: "r / peak after reversal [-]".into(), series: ratio, ..Panel::default() },
            Panel { y_label: "r [rad/s]".into(), series: raw, hide_legend: true, ..Panel::default() },
        ],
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
    let mut out = vec![NamedFigure { name: "yaw_rate".into(), figure: yaw }];
    out.extend(ramp.map(|figure| NamedFigure { name: "slowly_increasing_steer".into(), figure }));
    out
}

fn report(result: &SineDwellResult, config: &Config, figures: &[NamedFigure]) -> anyhow::Result<Report> {
    let vehicle = vehicle_section(config);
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
    let svgs = svg_figures(figures)?;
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
    println!(
        "  {:>9} {:>6} {:>10} {:>10} {:>8} {:>10}  result",
        "amp [deg]", "dir", "r1.00 [%]", "r1.75 [%]", "Y [m]", "inertial"
    );
    for r in rows(result) {
        println!("  {:>9} {:>6} {:>10} {:>10} {:>8} {:>10}  {}", r[0], r[1], r[5], r[6], r[7], r[8], r[10]);
    }
    println!("  {}", if result.pass { "PASS" } else { "FAIL" });
}

fn sine_dwell(args: &TestArgs, config: &Config, result: &SineDwellResult, json: &Value) -> Result<(), Failure> {
    let out_dir = out_folder(args, config, "sine-dwell");
    let figs = figures(result);
    let files = write_test(&out_dir, json, report(result, config, &figs), &figs, args.plot, args.figures.size)?;
    print_table(result);
    super::print_written(&out_dir, &files);
    if result.pass {
        Ok(())
    } else {
        let failed = result.runs.iter().filter(|r| !r.pass).count();
        Err(Failure::criteria(anyhow::anyhow!(
            "FMVSS 126: {failed} of {} sine-with-dwell runs did not meet the criteria (S5.2)",
            result.runs.len()
        )))
    }
}

/// The vehicle section of a report.
fn vehicle_section(config: &Config) -> Vec<(String, String)> {
    let sim = &config.simulator;
    let v = sim.vehicle();
    vec![
        ("m".into(), format!("{} kg", v.m)),
        ("Izz".into(), format!("{} kg m^2", v.izz)),
        ("a, b".into(), format!("{} m, {} m", v.a, v.b)),
        ("steering ratio".into(), v.steering_ratio.map_or("none (road-wheel angles)".into(), |r| r.to_string())),
        ("model".into(), format!("{} model, {} tires", sim.simulation().vmodel.name(), sim.tire().name())),
        ("config".into(), config.source.as_ref().map_or("the built-in config".into(), |p| p.display().to_string())),
    ]
}

/// Writes test.json, report.html and the figures of a test into `out_dir`;
/// removes a folder it made if a write fails.
fn write_test(
    out_dir: &std::path::Path,
    json: &Value,
    report: anyhow::Result<Report>,
    figs: &[NamedFigure],
    plot: crate::args::PlotFormat,
    size: Size,
) -> Result<Vec<std::path::PathBuf>, Failure> {
    let created = make_output_folder(out_dir)?;
    let written = write_json(json, &out_dir.join("test.json"))
        .map_err(anyhow::Error::from)
        .and(report)
        .and_then(|r| r.write(&out_dir.join("report.html")).map_err(anyhow::Error::from))
        .and_then(|()| {
            let mut files = vec![out_dir.join("test.json"), out_dir.join("report.html")];
            if let Some(format) = figure_format(plot) {
                files.extend(write_figures(out_dir, figs, format, size)?.0);
            }
            Ok(files)
        });
    written.map_err(|e| {
        discard_if_created(out_dir, created);
        Failure::run(e.context("writing the test"))
    })
}

/// The figures as SVG for the report: the first carries the embedded font,
/// whose `@font-face` serves the whole page, the others none.
fn svg_figures(figures: &[NamedFigure]) -> anyhow::Result<Vec<(String, String)>> {
    figures
        .iter()
        .enumerate()
        .map(|(i, f)| {
            let svg = String::from_utf8(f.figure.render(Format::Svg, Size::default())?)?;
            Ok((f.figure.title.clone(), if i == 0 { svg } else { vdsim_plot::font::without_embedded_font(&svg) }))
        })
        .collect()
}

fn step_steer_rows(result: &StepSteerResult) -> Vec<Vec<String>> {
    let per = if result.amplitude_sw.is_some() { "per handwheel rad" } else { "per road-wheel rad" };
    let row = |name: &str, unit: &str, m: &Option<StepMetrics>| {
        let m = m.as_ref();
        vec![
            name.to_string(),
            opt(m.map(|m| m.steady_state), 4),
            opt(m.and_then(|m| m.response_time), 3),
            opt(m.and_then(|m| m.peak_response_time), 3),
            opt(m.map(|m| m.overshoot_percent), 2),
            format!("{} {unit} {per}", opt(result.gain(&m.copied()), 4)),
            if result.error.is_some() { "fail".into() } else { "measured".into() },
        ]
    };
    vec![row("yaw rate r [rad/s]", "1/s", &result.r), row("lateral acceleration ay [m/s^2]", "m/s^2", &result.ay)]
}

fn step_steer_figures(result: &StepSteerResult) -> Vec<NamedFigure> {
    let (h, t50) = (&result.history, result.t50());
    // The flat tail trimmed: up to twice the latest of the responses' peak
    // and settling times after the 50% point, at least 1.5 s.
    let later = [&result.r, &result.ay]
        .iter()
        .filter_map(|m| m.as_ref())
        .map(|m| m.settling_time.max(m.peak_response_time.unwrap_or(0.0)))
        .fold(0.0f64, f64::max);
    let x_range = Some((result.settings.steertime - 0.2, t50 + (2.0 * later).max(1.5)));
    let panel = |name: &str, unit: &str, i: usize, m: Option<&StepMetrics>| -> Option<Panel> {
        let (t, y) = (h.column("t")?, h.column(name)?);
        let mut series =
            vec![Series { label: name.into(), x: t.to_vec(), y: y.to_vec(), color: palette(i), stroke: Stroke::Solid }];
        let mut notes = Vec::new();
        if let Some(m) = m {
            let mark = (0, 0, 0);
            series.push(vertical(t50, (m.initial, m.peak), (120, 120, 120)));
            if let Some(tr) = m.response_time {
                let level = m.initial + 0.9 * (m.steady_state - m.initial);
                series.push(Series {
                    label: String::new(),
                    x: vec![t50 + tr],
                    y: vec![level],
                    color: mark,
                    stroke: Stroke::Points,
                });
                notes.push(vdsim_plot::Note { x: t50 + tr, y: level, text: format!("T_R90 = {tr:.3} s"), color: mark });
            }
            if let Some(tp) = m.peak_response_time {
                series.push(Series {
                    label: String::new(),
                    x: vec![t50 + tp],
                    y: vec![m.peak],
                    color: mark,
                    stroke: Stroke::Points,
                });
                notes.push(vdsim_plot::Note {
                    x: t50 + tp,
                    y: m.peak,
                    text: format!("T_peak = {tp:.3} s"),
                    color: mark,
                });
            }
        }
        Some(Panel {
            y_label: format!("{name} [{unit}]"),
            series,
            notes,
            x_range,
            hide_legend: true,
            ..Panel::default()
        })
    };
    let steer = if h.column("delta_sw").is_some() { ("delta_sw", "rad") } else { ("delta_lf", "rad") };
    let panels: Vec<Panel> = [
        panel(steer.0, steer.1, 0, None),
        panel("r", "rad/s", 1, result.r.as_ref()),
        panel("ay", "m/s^2", 2, result.ay.as_ref()),
    ]
    .into_iter()
    .flatten()
    .collect();
    vec![NamedFigure {
        name: "step_response".into(),
        figure: Figure {
            title: "ISO 7401 step steer: times from the 50% point of the steer (dashed)".into(),
            x_label: "t [s]".into(),
            panels,
        },
    }]
}

fn step_steer_report(result: &StepSteerResult, config: &Config, figs: &[NamedFigure]) -> anyhow::Result<Report> {
    let settings = &result.settings;
    let settings_rows = vec![
        ("speed".into(), format!("{:.1} km/h", settings.speed * 3.6)),
        ("target steady ay".into(), format!("{} m/s^2 (reached {:.3})", settings.ay_target, result.ay_steady)),
        (
            "steer amplitude".into(),
            format!(
                "{:.3} deg road-wheel{}",
                result.amplitude.to_degrees(),
                result.amplitude_sw.map_or(String::new(), |a| format!(", {:.2} deg handwheel", a.to_degrees()))
            ),
        ),
        ("steer time".into(), format!("{} s (times from its 50% point)", settings.ramp_time)),
    ];
    svg_figures(figs).map(|svgs| Report {
        title: "ISO 7401 step steer".into(),
        summary: match &result.error {
            None => "Measured (ISO 7401 sets no pass limits).".into(),
            Some(e) => format!("The run failed: {e}"),
        },
        sections: vec![("Vehicle".into(), vehicle_section(config)), ("Settings".into(), settings_rows)],
        header: [
            "quantity",
            "steady",
            "response time [s]",
            "peak response time [s]",
            "overshoot [%]",
            "gain",
            "result",
        ]
        .iter()
        .map(|s| s.to_string())
        .collect(),
        rows: step_steer_rows(result),
        figures: svgs,
    })
}

fn step_steer(args: &TestArgs, config: &Config, result: &StepSteerResult, json: &Value) -> Result<(), Failure> {
    let settings = &result.settings;
    let figs = step_steer_figures(result);
    let report = step_steer_report(result, config, &figs);
    let out_dir = out_folder(args, config, "step-steer");
    let files = write_test(&out_dir, json, report, &figs, args.plot, args.figures.size)?;
    println!(
        "ISO 7401 step steer at {:.1} km/h: {:.3} deg road-wheel for ay = {:.3} m/s^2",
        settings.speed * 3.6,
        result.amplitude.to_degrees(),
        result.ay_steady
    );
    println!("  {:<32} {:>10} {:>10} {:>10} {:>8}", "", "steady", "T_R90 [s]", "T_peak [s]", "U [%]");
    for r in step_steer_rows(result) {
        println!("  {:<32} {:>10} {:>10} {:>10} {:>8}  {}", r[0], r[1], r[2], r[3], r[4], r[6]);
    }
    for w in &result.warnings {
        println!("  warning: {w}");
    }
    super::print_written(&out_dir, &files);
    match (&result.error, result.r.is_some() && result.ay.is_some()) {
        (Some(e), _) => Err(Failure::run(anyhow::anyhow!("the step-steer run failed: {e}"))),
        (None, false) => Err(Failure::run(anyhow::anyhow!(
            "ISO 7401 step steer: no metrics to report ({})",
            result.warnings.join("; ")
        ))),
        (None, true) => Ok(()),
    }
}

fn constant_radius_rows(runs: &[CircleRun], k_handling: Option<f64>) -> Vec<Vec<String>> {
    runs.iter()
        .map(|r| {
            vec![
                direction_name(r.direction).into(),
                opt(r.understeer_gradient.map(f64::to_degrees), 4),
                opt(k_handling.map(f64::to_degrees), 4),
                format!("{:.2}", r.peak_ay),
                r.stop.clone().unwrap_or_default(),
                if r.understeer_gradient.is_some() { "measured".into() } else { "fail".into() },
            ]
        })
        .collect()
}

fn constant_radius_figure(runs: &[CircleRun], radius: f64, l: f64, g: f64) -> NamedFigure {
    let mut series: Vec<Series> = runs
        .iter()
        .enumerate()
        .filter_map(|(i, r)| {
            let (ay, d) = (r.history.column("ay")?, r.history.column("delta_lf")?);
            let part = vdsim_analysis::standard::constant_radius::quasi_steady(&r.history);
            let (ay, d) = (&ay[part.clone()], &d[part]);
            let stroke = if r.direction > 0.0 { Stroke::Solid } else { Stroke::Dashed };
            Some(Series {
                label: direction_name(r.direction).into(),
                x: ay.iter().map(|a| a.abs()).collect(),
                y: d.iter().map(|v| v.abs().to_degrees()).collect(),
                color: palette(i),
                stroke,
            })
        })
        .collect();
    if let Some(k) = runs.first().and_then(|r| r.understeer_gradient) {
        let x: Vec<f64> = (0..=10).map(|i| i as f64).collect();
        let y = x.iter().map(|a| (l / radius + k * a / g).to_degrees()).collect();
        series.push(Series {
            label: format!("L/R + K ay/g, K = {:.3} deg/g", k.to_degrees()),
            x,
            y,
            color: (0, 0, 0),
            stroke: Stroke::Points,
        });
    }
    let panel = Panel { y_label: "|delta_lf| [deg]".into(), series, ..Panel::default() };
    NamedFigure {
        name: "steer_vs_ay".into(),
        figure: Figure {
            title: format!("ISO 4138 constant radius, R = {radius} m"),
            x_label: "|ay| [m/s^2]".into(),
            panels: vec![panel],
        },
    }
}

fn constant_radius(
    args: &TestArgs,
    config: &Config,
    (runs, k_handling, speed, settings): (&[CircleRun], Option<f64>, f64, &ConstantRadiusSettings),
    json: &Value,
) -> Result<(), Failure> {
    let sim = &config.simulator;
    let figs = vec![constant_radius_figure(runs, settings.radius, sim.vehicle().l, sim.simulation().g)];
    let settings_rows = vec![
        ("radius".into(), format!("{} m", settings.radius)),
        ("speed".into(), format!("from {} m/s, rising {} m/s^2", settings.v_start, settings.ramp)),
        ("driver".into(), "lanekeeping, Fiala feedforward".into()),
        ("analyze handling at".into(), format!("{:.1} km/h, 1 deg/s ramp", speed * 3.6)),
    ];
    let rows = constant_radius_rows(runs, k_handling);
    let report = svg_figures(&figs).map(|svgs| Report {
        title: "ISO 4138 steady-state circular driving".into(),
        summary: "Measured (ISO 4138 sets no pass limits).".into(),
        sections: vec![("Vehicle".into(), vehicle_section(config)), ("Settings".into(), settings_rows)],
        header: ["direction", "K [deg/g]", "K, analyze handling [deg/g]", "peak ay [m/s^2]", "stopped", "result"]
            .iter()
            .map(|s| s.to_string())
            .collect(),
        rows: rows.clone(),
        figures: svgs,
    });
    let out_dir = out_folder(args, config, "constant-radius");
    let files = write_test(&out_dir, json, report, &figs, args.plot, args.figures.size)?;
    println!("ISO 4138 constant radius, R = {} m:", settings.radius);
    println!("  {:<6} {:>10} {:>12} {:>10}", "", "K [deg/g]", "handling", "peak ay");
    for r in rows {
        println!("  {:<6} {:>10} {:>12} {:>10}  {}", r[0], r[1], r[2], r[3], r[5]);
    }
    super::print_written(&out_dir, &files);
    match runs.iter().find(|r| r.understeer_gradient.is_none()) {
        None => Ok(()),
        Some(r) => Err(Failure::run(anyhow::anyhow!(
            "ISO 4138: the {} circle gave no understeer gradient{}",
            direction_name(r.direction),
            r.stop.as_ref().map_or(String::new(), |s| format!(" ({s})"))
        ))),
    }
}

fn course_row(r: &CourseRun) -> Vec<String> {
    vec![
        format!("{:.1}", r.speed * 3.6),
        r.cones_hit.to_string(),
        format!("{:.3}", r.max_abs_e),
        if r.completed { "yes".into() } else { "no".into() },
        r.error.clone().unwrap_or_default(),
        verdict(r.pass()).into(),
    ]
}

fn lane_change_figure(result: &LaneChangeResult) -> NamedFigure {
    let mut series = vdsim_plot::path_figures::reference_series(&result.at_speed.path);
    let mut add = |run: &CourseRun, i: usize| {
        if let (Some(e), Some(n)) = (run.history.column("E"), run.history.column("N")) {
            let label = format!("{:.1} km/h ({})", run.speed * 3.6, verdict(run.pass()));
            series.push(Series { label, x: e.to_vec(), y: n.to_vec(), color: palette(i), stroke: Stroke::Solid });
        }
    };
    add(&result.at_speed, 0);
    if let Some(best) = result.fastest_pass.and_then(|v| result.search.iter().find(|r| (r.speed - v).abs() < 1e-9)) {
        add(best, 2);
    }
    let panel = Panel { y_label: "N [m]".into(), x_label: "E [m]".into(), series, ..Panel::default() };
    NamedFigure {
        name: "course".into(),
        figure: Figure {
            title: format!("ISO {} course and the driver's line", &result.course.name()[3..]),
            x_label: String::new(),
            panels: vec![panel],
        },
    }
}

fn lane_change(
    args: &TestArgs,
    config: &Config,
    (result, speed): (&LaneChangeResult, f64),
    json: &Value,
) -> Result<(), Failure> {
    let (course, sim, settings) = (result.course, &config.simulator, &result.settings);
    let figs = vec![lane_change_figure(result)];
    let mut rows = vec![course_row(&result.at_speed)];
    rows.extend(result.search.iter().map(course_row));
    let title = format!("ISO {} double lane change", &course.name()[3..]);
    let summary = format!(
        "{} at {:.1} km/h; fastest passing entry speed {}; the course's point-mass bound {:.1} km/h ({:.3} g of \
         lateral grip on the least-curvature line, radius {:.1} m).",
        if result.at_speed.pass() { "PASS" } else { "FAIL" },
        speed * 3.6,
        result.fastest_pass.map_or("none from 10 km/h".into(), |v| format!(
            "{:.1} km/h ({:.0}% of the bound)",
            v * 3.6,
            100.0 * v / result.speed_bound
        )),
        result.speed_bound * 3.6,
        result.lateral_grip / sim.simulation().g,
        1.0 / result.bound_curvature
    );
    let settings = vec![
        ("course".into(), format!("{} from vehicle.width", course.name())),
        ("entry speed".into(), format!("{:.1} km/h", speed * 3.6)),
        (
            "driver".into(),
            format!(
                "lanekeeping (Fiala feedforward, k_LK {} rad/m, x_LA {:.2} m for a damping ratio of {}) on the \
                 least-curvature line {} m inside every lane, reversing over {} m or more",
                settings.k_lk, result.at_speed.x_la, settings.damping, settings.margin, settings.transition
            ),
        ),
        (
            "speed".into(),
            if sim.simulation().longitudinal {
                "released at the entry (coasting)".into()
            } else {
                "constant".to_string()
            },
        ),
    ];
    let report = svg_figures(&figs).map(|svgs| Report {
        title: title.clone(),
        summary: summary.clone(),
        sections: vec![("Vehicle".into(), vehicle_section(config)), ("Settings".into(), settings)],
        header: ["entry speed [km/h]", "cones hit", "max |e| [m]", "completed", "note", "result"]
            .iter()
            .map(|s| s.to_string())
            .collect(),
        rows: rows.clone(),
        figures: svgs,
    });
    let out_dir = out_folder(args, config, "lane-change");
    let files = write_test(&out_dir, json, report, &figs, args.plot, args.figures.size)?;
    println!("{title}: {summary}");
    println!("  {:>10} {:>6} {:>10}  result", "v [km/h]", "cones", "max|e| [m]");
    for r in rows {
        println!("  {:>10} {:>6} {:>10}  {}", r[0], r[1], r[2], r[5]);
    }
    super::print_written(&out_dir, &files);
    if result.at_speed.pass() {
        Ok(())
    } else {
        Err(Failure::criteria(anyhow::anyhow!(
            "{title}: not passed at {:.1} km/h ({} cones hit{})",
            speed * 3.6,
            result.at_speed.cones_hit,
            if result.at_speed.completed { "" } else { ", the course not completed" }
        )))
    }
}

fn j_turn_figure(result: &JTurnResult) -> NamedFigure {
    let h = &result.history;
    let mut panels = Vec::new();
    if let Some(t) = h.column("t") {
        // Each wheel's colour of the run figures (right wheels dashed); the
        // axis from 0, so that a lift shows.
        let fz: Vec<Series> = vdsim::Wheel::ALL
            .iter()
            .filter_map(|&w| {
                let name = format!("Fz_{}", w.name());
                let stroke =
                    if matches!(w, vdsim::Wheel::Rf | vdsim::Wheel::Rr) { Stroke::Dashed } else { Stroke::Solid };
                Some(Series {
                    label: name.clone(),
                    x: t.to_vec(),
                    y: h.column(&name)?.to_vec(),
                    color: vdsim_plot::style::wheel_color(w),
                    stroke,
                })
            })
            .collect();
        let top = fz.iter().flat_map(|s| s.y.iter().copied()).filter(|v| v.is_finite()).fold(0.0f64, f64::max);
        panels.push(Panel {
            y_label: "Fz [N]".into(),
            series: fz,
            y_range: Some((0.0, 1.05 * top.max(1.0))),
            ..Panel::default()
        });
        for (name, unit, i) in [("ay", "m/s^2", 0), ("beta", "rad", 1)] {
            if let Some(y) = h.column(name) {
                let series = vec![Series {
                    label: name.into(),
                    x: t.to_vec(),
                    y: y.to_vec(),
                    color: palette(i),
                    stroke: Stroke::Solid,
                }];
                panels.push(Panel { y_label: format!("{name} [{unit}]"), series, ..Panel::default() });
            }
        }
    }
    NamedFigure {
        name: "j_turn".into(),
        figure: Figure {
            title: "J-turn: normal loads, lateral acceleration, sideslip".into(),
            x_label: "t [s]".into(),
            panels,
        },
    }
}

fn j_turn_report(
    result: &JTurnResult,
    config: &Config,
    figs: &[NamedFigure],
    rows: &[Vec<String>],
    lift: &Option<String>,
) -> anyhow::Result<Report> {
    let (settings, speed) = (&result.settings, result.settings.speed);
    let settings_rows = vec![
        ("speed".into(), format!("{:.1} km/h", speed * 3.6)),
        (
            "steer".into(),
            format!(
                "{:.0} deg/s of handwheel to {} x {:.3} deg (road-wheel angle of 0.3 g)",
                settings.rate.to_degrees(),
                settings.multiple,
                result.delta_03g.to_degrees()
            ),
        ),
        ("loads".into(), "load transfer".into()),
    ];
    svg_figures(figs).map(|svgs| Report {
        title: "J-turn".into(),
        summary: lift.clone().map_or("No wheel lifted.".into(), |l| format!("A wheel lifted: {l}.")),
        sections: vec![("Vehicle".into(), vehicle_section(config)), ("Settings".into(), settings_rows)],
        header: [
            "speed [km/h]",
            "road-wheel step [deg]",
            "first wheel lift",
            "peak ay [m/s^2]",
            "peak beta [deg]",
            "note",
            "result",
        ]
        .iter()
        .map(|s| s.to_string())
        .collect(),
        rows: rows.to_vec(),
        figures: svgs,
    })
}

fn j_turn(args: &TestArgs, config: &Config, result: &JTurnResult, json: &Value) -> Result<(), Failure> {
    let (settings, speed) = (&result.settings, result.settings.speed);
    let lift = result.lift.map(|(t, w)| {
        format!("{} at t = {:.3} s ({:.3} s after the steer began)", w.name(), t, t - settings.steertime)
    });
    let figs = vec![j_turn_figure(result)];
    let rows = vec![vec![
        format!("{:.1}", speed * 3.6),
        format!("{:.2}", result.amplitude.to_degrees()),
        lift.clone().unwrap_or_else(|| "none".into()),
        format!("{:.2}", result.peak_ay),
        format!("{:.2}", result.peak_beta.to_degrees()),
        result.error.clone().unwrap_or_default(),
        if result.lift.is_some() { "fail".into() } else { "pass".into() },
    ]];
    let report = j_turn_report(result, config, &figs, &rows, &lift);
    let out_dir = out_folder(args, config, "j-turn");
    let files = write_test(&out_dir, json, report, &figs, args.plot, args.figures.size)?;
    println!(
        "J-turn at {:.1} km/h, {:.2} deg road-wheel: first wheel lift {}; peak ay {:.2} m/s^2, peak beta {:.2} deg  {}",
        speed * 3.6,
        result.amplitude.to_degrees(),
        rows[0][2],
        result.peak_ay,
        result.peak_beta.to_degrees(),
        rows[0][6]
    );
    super::print_written(&out_dir, &files);
    match &lift {
        None => Ok(()),
        Some(l) => Err(Failure::criteria(anyhow::anyhow!("J-turn: a wheel lifted, {l}"))),
    }
}

fn frequency_rows(result: &FrequencyResponseResult) -> Vec<Vec<String>> {
    let per = if result.amplitude_sw.is_some() { "per handwheel rad" } else { "per road-wheel rad" };
    let row = |name: &str, value: Option<f64>, unit: &str, digits: usize| {
        vec![name.to_string(), opt(value, digits), unit.to_string(), "measured".into()]
    };
    vec![
        row("steady-state gain r/delta (0.1 Hz)", result.steady_gain_r, &format!("1/s {per}"), 4),
        row("steady-state gain ay/delta (0.1 Hz)", result.steady_gain_ay, &format!("m/s^2 {per}"), 4),
        row("yaw-rate resonance frequency", result.resonance_frequency, "Hz", 3),
        row("resonance peak over the steady gain", result.resonance_ratio, "", 3),
        row("phase lag of r at 1 Hz", result.r_lag_1hz, "deg", 1),
        row("phase lag of ay at 1 Hz", result.ay_lag_1hz, "deg", 1),
    ]
}

fn frequency_figures(result: &FrequencyResponseResult) -> Vec<NamedFigure> {
    let f: Vec<f64> = result.points.iter().map(|p| p.f).collect();
    let series = |label: &str, y: Vec<f64>, i: usize| Series {
        label: label.into(),
        x: f.clone(),
        y,
        color: palette(i),
        stroke: Stroke::Solid,
    };
    let low = |g: Option<f64>| g.unwrap_or(1.0);
    let gain = Panel {
        y_label: "gain / steady-state gain [-]".into(),
        series: vec![
            series("r/delta", result.points.iter().map(|p| p.r_gain / low(result.steady_gain_r)).collect(), 0),
            series("ay/delta", result.points.iter().map(|p| p.ay_gain / low(result.steady_gain_ay)).collect(), 1),
        ],
        x_log: true,
        notes: result
            .resonance_frequency
            .zip(result.resonance_ratio)
            .map(|(fr, ratio)| vdsim_plot::Note {
                x: fr,
                y: ratio,
                text: format!("resonance {fr:.2} Hz"),
                color: (0, 0, 0),
            })
            .into_iter()
            .collect(),
        ..Panel::default()
    };
    let phase = Panel {
        y_label: "phase [deg]".into(),
        series: vec![
            series("r/delta", result.points.iter().map(|p| p.r_phase).collect(), 0),
            series("ay/delta", result.points.iter().map(|p| p.ay_phase).collect(), 1),
        ],
        x_log: true,
        hide_legend: true,
        ..Panel::default()
    };
    vec![NamedFigure {
        name: "frequency_response".into(),
        figure: Figure {
            title: format!("ISO 7401 frequency response at {:.0} km/h", result.settings.speed * 3.6),
            x_label: "f [Hz]".into(),
            panels: vec![gain, phase],
        },
    }]
}

fn frequency_response(
    args: &TestArgs,
    config: &Config,
    result: &FrequencyResponseResult,
    json: &Value,
) -> Result<(), Failure> {
    let (settings, speed) = (&result.settings, result.settings.speed);
    let figs = frequency_figures(result);
    let rows = frequency_rows(result);
    let report = svg_figures(&figs).map(|svgs| Report {
        title: "ISO 7401 frequency response".into(),
        summary: match &result.error {
            None => "Measured (ISO 7401 sets no pass limits).".into(),
            Some(e) => format!("The run failed: {e}"),
        },
        sections: vec![
            ("Vehicle".into(), vehicle_section(config)),
            (
                "Settings".into(),
                vec![
                    ("speed".into(), format!("{:.1} km/h", speed * 3.6)),
                    (
                        "input".into(),
                        format!(
                            "swept sine {} to {} Hz over {} s, then {} s of no steer",
                            settings.f_start, settings.f_end, settings.sweep, settings.tail
                        ),
                    ),
                    (
                        "amplitude".into(),
                        format!(
                            "{:.3} deg road-wheel{} ({} m/s^2 on the linear gain)",
                            result.amplitude.to_degrees(),
                            result
                                .amplitude_sw
                                .map_or(String::new(), |a| format!(", {:.2} deg handwheel", a.to_degrees())),
                            settings.ay_amplitude
                        ),
                    ),
                ],
            ),
        ],
        header: ["quantity", "value", "unit", "result"].iter().map(|s| s.to_string()).collect(),
        rows: rows.clone(),
        figures: svgs,
    });
    let out_dir = out_folder(args, config, "frequency-response");
    let files = write_test(&out_dir, json, report, &figs, args.plot, args.figures.size)?;
    println!("ISO 7401 frequency response at {:.1} km/h:", speed * 3.6);
    for r in &rows {
        println!("  {:<40} {:>10} {}", r[0], r[1], r[2]);
    }
    for w in &result.warnings {
        println!("  warning: {w}");
    }
    super::print_written(&out_dir, &files);
    match &result.error {
        None => Ok(()),
        Some(e) => Err(Failure::run(anyhow::anyhow!("the frequency-response run failed: {e}"))),
    }
}
