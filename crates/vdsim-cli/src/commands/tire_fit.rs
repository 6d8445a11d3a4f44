//! `vdsim tire fit DATA --out FITTED.tir`: Magic Formula 5.2 coefficients
//! fitted to tyre test data ([`vdsim::tire::magic_formula_fit`]), written as
//! a `.tir` file with tire_fit.json and figures of data and fit beside it.

use super::{figure_format, print_written, write_figures};
use crate::Failure;
use crate::args::{AngleUnit, TireConvention, TireFitArgs, TireFitModel};
use anyhow::anyhow;
use serde_json::json;
use std::path::{Path, PathBuf};
use std::time::Instant;
use vdsim::tire::magic_formula_fit::{Sweep, SweepKind, TireFit, TireTestData, estimate_start, fit_magic_formula};
use vdsim_io::write_json;
use vdsim_plot::{Figure, NamedFigure, Panel, Series, Stroke, style::palette};

/// The quantities a tyre test's rows hold, by the names `--columns` uses.
const ROLES: [&str; 5] = ["Fz", "alpha", "kappa", "Fx", "Fy"];

/// Which data column holds each role: `--columns ROLE=COLUMN,...`, else
/// the role's own name; kappa, Fx and Fy may be absent (None).
fn column_names(args: &TireFitArgs, header: &[String]) -> Result<[Option<String>; 5], Failure> {
    let mut names: [Option<String>; 5] = Default::default();
    for pair in &args.columns {
        let Some((role, column)) = pair.split_once('=') else {
            return Err(Failure::input(anyhow!(
                "`--columns`: `{pair}` is no ROLE=COLUMN (roles {})",
                ROLES.join(", ")
            )));
        };
        let Some(slot) = ROLES.iter().position(|r| r.eq_ignore_ascii_case(role.trim())) else {
            return Err(Failure::input(anyhow!(
                "`--columns`: `{role}` is no role: the roles are {}",
                ROLES.join(", ")
            )));
        };
        names[slot] = Some(column.trim().to_string());
    }
    for (slot, role) in ROLES.iter().enumerate() {
        let explicit = names[slot].is_some();
        let name = names[slot].clone().unwrap_or_else(|| role.to_string());
        if header.contains(&name) {
            names[slot] = Some(name);
        } else if explicit || slot < 2 {
            let known: Vec<&str> = header.iter().map(String::as_str).collect();
            let closest = vdsim::display::closest_names(&name, &known, 1);
            let hint = closest.first().map_or(String::new(), |c| format!("; did you mean `{c}`?"));
            return Err(Failure::input(anyhow!(
                "{}: no column `{name}` for {role} (its columns: {}){hint}; name it with --columns {role}=COLUMN",
                args.data.display(),
                header.join(", ")
            )));
        } else {
            names[slot] = None;
        }
    }
    if names[3].is_none() && names[4].is_none() {
        return Err(Failure::input(anyhow!(
            "{}: no column Fx or Fy (its columns: {}): name the measured forces with --columns Fx=COLUMN,Fy=COLUMN",
            args.data.display(),
            header.join(", ")
        )));
    }
    Ok(names)
}

/// The data as the fit reads them: ISO-W, SI, rad.
fn read_data(args: &TireFitArgs) -> Result<TireTestData, Failure> {
    let header = vdsim_io::table_csv::read_header(&args.data).map_err(Failure::input)?;
    let names = column_names(args, &header)?;
    let present: Vec<&str> = names.iter().flatten().map(String::as_str).collect();
    let mut columns = vdsim_io::read_columns(&args.data, &present).map_err(Failure::input)?.into_iter();
    let mut take = |slot: usize| names[slot].as_ref().map(|_| columns.next().expect("one column per name"));
    let (fz, alpha, kappa, fx, fy) = (take(0), take(1), take(2), take(3), take(4));
    let (mut fz, mut alpha) = (fz.expect("required"), alpha.expect("required"));
    let mut fy = fy;
    let kappa = kappa.unwrap_or_else(|| vec![0.0; fz.len()]);
    if args.angles == AngleUnit::Deg {
        alpha.iter_mut().for_each(|a| *a = a.to_radians());
    }
    if args.convention == TireConvention::Sae {
        // SAE J670: z down and y to the right; the load, the slip angle and
        // the lateral force are the ISO ones with the other sign.
        fz.iter_mut().for_each(|f| *f = -*f);
        alpha.iter_mut().for_each(|a| *a = -*a);
        if let Some(fy) = fy.as_mut() {
            fy.iter_mut().for_each(|f| *f = -*f);
        }
    }
    Ok(TireTestData { fz, alpha, kappa, fx, fy })
}

pub fn tire_fit(args: &TireFitArgs) -> Result<(), Failure> {
    // The one formula it fits (a new one is a variant here and its fit).
    match args.model {
        TireFitModel::Mf52 => {}
    }
    if let Some(f) = args.fnomin
        && !(f.is_finite() && f > 0.0)
    {
        return Err(Failure::input(anyhow!("`--fnomin` = {f}: a nominal load is finite and > 0 N")));
    }
    let data = read_data(args)?;
    let started = Instant::now();
    let start = match &args.start {
        Some(path) => {
            let (mut mf, _) = vdsim_io::tir::read_tir(path).and_then(|t| t.magic_formula()).map_err(Failure::input)?;
            if let Some(f) = args.fnomin {
                mf.fnomin = f;
            }
            mf
        }
        None => estimate_start(&data, args.fnomin).map_err(Failure::input)?,
    };
    let fit = fit_magic_formula(&data, &start).map_err(|e| match e {
        vdsim::tire::magic_formula_fit::TireFitError::NoConvergence { .. } => Failure::run(anyhow!(e)),
        e => Failure::input(anyhow!("{}: {e}", args.data.display())),
    })?;
    let seconds = started.elapsed().as_secs_f64();
    let dir =
        args.out.parent().filter(|d| !d.as_os_str().is_empty()).map_or_else(|| PathBuf::from("."), Path::to_path_buf);
    std::fs::create_dir_all(&dir).map_err(|e| Failure::run(anyhow!("cannot create {}: {e}", dir.display())))?;
    let header = header_lines(args, &fit, &data);
    vdsim_io::write_atomic(&args.out, |w| w.write_all(vdsim_io::tir::tir_text(&fit.formula, &header).as_bytes()))
        .map_err(Failure::run)?;
    let mut files = vec![args.out.clone()];
    let json_path = dir.join("tire_fit.json");
    write_json(&fit_json(args, &fit, &data, seconds), &json_path).map_err(|e| Failure::run(anyhow!(e)))?;
    files.push(json_path);
    if let Some(format) = figure_format(args.plot) {
        let figures = fit_figures(&fit, &data);
        files.extend(write_figures(&dir, &figures, format, args.figures.size).map_err(Failure::run)?.0);
    }
    print_summary(args, &fit, &data, seconds);
    print_written(&dir, &files);
    Ok(())
}

/// The test's loads, N: "2425, 3880, 5335".
fn loads_text(fit: &TireFit) -> String {
    fit.loads.iter().map(|l| format!("{l:.0}")).collect::<Vec<_>>().join(", ")
}

/// The `$` lines at the top of the written file: what was fitted from what.
fn header_lines(args: &TireFitArgs, fit: &TireFit, data: &TireTestData) -> Vec<String> {
    let mut lines = vec![
        format!("Magic Formula 5.2 coefficients fitted by vdsim tire fit {}", env!("CARGO_PKG_VERSION")),
        format!(
            "from {} ({} rows, {} sweeps at {} loads: {} N; {} convention{})",
            args.data.display(),
            data.fz.len(),
            fit.sweeps.len(),
            fit.loads.len(),
            loads_text(fit),
            if args.convention == TireConvention::Sae { "SAE" } else { "ISO" },
            if args.angles == AngleUnit::Deg { ", slip angles in deg" } else { "" }
        ),
        match &args.start {
            Some(s) => format!("start and the coefficients not fitted: {}", s.display()),
            None => "start read off the data; coefficients not fitted are generic (see below)".into(),
        },
    ];
    for s in &fit.stages {
        lines.push(match (&s.not_fitted, s.rms) {
            (None, Some(rms)) => format!("{}: fitted on {} points, RMS {rms:.1} N", s.stage.name(), s.points),
            (Some(why), _) => format!("{}: NOT fitted ({why}); its coefficients are the start's", s.stage.name()),
            (None, None) => format!("{}: fitted", s.stage.name()),
        });
    }
    lines
}

/// tire_fit.json: every coefficient with its standard error, the stages,
/// the RMS error per load and sweep.
fn fit_json(args: &TireFitArgs, fit: &TireFit, data: &TireTestData, seconds: f64) -> serde_json::Value {
    json!({
        "data": args.data.display().to_string(),
        "tir": args.out.display().to_string(),
        "model": "mf52",
        "convention": if args.convention == TireConvention::Sae { "sae" } else { "iso" },
        "rows": data.fz.len(),
        "fnomin": fit.formula.fnomin,
        "loads": fit.loads,
        "seconds": seconds,
        "uncertainty": "least squares: s^2 (J^T J)^-1 of the residuals (F_model - F)/Fz over every fitted coefficient, s^2 = RSS/(n - k); determined: a standard error and no |correlation| >= 0.99 with another",
        "coefficients": fit.coefficients.iter().map(|c| json!({
            "key": c.key,
            "stage": c.stage.name(),
            "value": c.value,
            "start": c.start,
            "std_error": c.std_error,
            "bounds": [c.bounds.0, c.bounds.1],
            "at_bound": c.at_bound,
            "determined": c.determined,
            "most_correlated": c.correlated.map(|(k, r)| json!({ "key": k, "correlation": r })),
        })).collect::<Vec<_>>(),
        "stages": fit.stages.iter().map(|s| json!({
            "stage": s.stage.name(),
            "fitted": s.not_fitted.is_none(),
            "not_fitted_because": s.not_fitted,
            "points": s.points,
            "rms": s.rms,
            "evaluations": s.evaluations,
        })).collect::<Vec<_>>(),
        "joint_evaluations": fit.joint_evaluations,
        "sweeps": fit.sweeps.iter().map(|s| json!({
            "kind": s.kind.name(),
            "Fz": s.fz,
            "alpha": s.alpha,
            "rows": [s.rows.start + 1, s.rows.end],
            "points": s.rows.len(),
            "peak": s.peak,
            "rms_Fx": s.rms_fx,
            "rms_Fy": s.rms_fy,
            "rms_percent_of_peak": s.rms_fx.into_iter().chain(s.rms_fy).fold(None, |m: Option<f64>, r| Some(m.map_or(r, |m| m.max(r)))).map(|r| 100.0 * r / s.peak),
        })).collect::<Vec<_>>(),
        "not_fitted": fit.stages.iter().filter(|s| s.not_fitted.is_some()).flat_map(|s| s.stage.keys()).collect::<Vec<_>>(),
    })
}

/// What the fit did, printed.
fn print_summary(args: &TireFitArgs, fit: &TireFit, data: &TireTestData, seconds: f64) {
    println!(
        "{}: {} rows, {} sweeps at {} loads ({} N); Magic Formula 5.2 fitted in {seconds:.2} s, FNOMIN = {} N",
        args.data.display(),
        data.fz.len(),
        fit.sweeps.len(),
        fit.loads.len(),
        loads_text(fit),
        fit.formula.fnomin
    );
    for s in &fit.stages {
        match (&s.not_fitted, s.rms) {
            (None, Some(rms)) => println!("  {:<18} {:>5} points, RMS {rms:.1} N", s.stage.name(), s.points),
            (Some(why), _) => {
                eprintln!("warning: {} not fitted: {why}; its coefficients are the start's", s.stage.name())
            }
            _ => {}
        }
    }
    println!("  {:<6} {:>14} {:>12}", "key", "value", "std error");
    for c in &fit.coefficients {
        let error = c.std_error.map_or("-".to_string(), |e| format!("{e:.4e}"));
        let note = if c.at_bound {
            format!("at its bound [{}, {}]", c.bounds.0, c.bounds.1)
        } else if !c.determined {
            c.correlated.map_or("not determined".into(), |(k, r)| {
                format!("not determined alone (correlation {r:+.3} with {k})")
            })
        } else {
            String::new()
        };
        println!("{}", format!("  {:<6} {:>14.6} {:>12}  {note}", c.key, c.value, error).trim_end());
    }
    let worst = fit
        .sweeps
        .iter()
        .flat_map(|s| s.rms_fx.into_iter().chain(s.rms_fy).map(move |r| (r / s.peak, s)))
        .max_by(|a, b| a.0.total_cmp(&b.0));
    if let Some((share, s)) = worst {
        println!(
            "  worst sweep: {} at Fz = {:.0} N{}, RMS {:.2}% of its peak {:.0} N",
            s.kind.name(),
            s.fz,
            if s.kind == SweepKind::Combined {
                format!(", alpha = {:.2} deg", s.alpha.to_degrees())
            } else {
                String::new()
            },
            100.0 * share,
            s.peak
        );
    }
}

/// Per stage, the data (points) and the fitted formula (lines) at each
/// load: Fy(alpha), Fx(kappa), and the combined sweeps' Fx and Fy(kappa).
/// One sweep's data (points) and fit (a line) in `color`: against alpha
/// (deg) for a lateral sweep, kappa otherwise; `measured` the force the
/// figure draws (Fy where `lateral_force`, else Fx).
fn sweep_series(
    fit: &TireFit,
    data: &TireTestData,
    s: &Sweep,
    color: (u8, u8, u8),
    measured: &[f64],
    lateral_force: bool,
) -> [Series; 2] {
    let kind = s.kind;
    let x_of = |i: usize| if kind == SweepKind::Lateral { data.alpha[i].to_degrees() } else { data.kappa[i] };
    let label = if kind == SweepKind::Combined {
        format!("Fz = {:.0} N, alpha = {:.1} deg", s.fz, s.alpha.to_degrees())
    } else {
        format!("Fz = {:.0} N", s.fz)
    };
    let mut rows: Vec<usize> = s.rows.clone().collect();
    let points = Series {
        label: format!("{label} (data)"),
        x: rows.iter().map(|&i| x_of(i)).collect(),
        y: rows.iter().map(|&i| measured[i]).collect(),
        color,
        stroke: Stroke::Points,
    };
    rows.sort_by(|&a, &b| x_of(a).total_cmp(&x_of(b)));
    let model = |i: usize| {
        let (fx, fy) = fit.formula.forces(data.alpha[i], data.kappa[i], data.fz[i]);
        if lateral_force { fy } else { fx }
    };
    let line = Series {
        label: format!("{label} (fit)"),
        x: rows.iter().map(|&i| x_of(i)).collect(),
        y: rows.iter().map(|&i| model(i)).collect(),
        color,
        stroke: Stroke::Solid,
    };
    [points, line]
}

fn fit_figures(fit: &TireFit, data: &TireTestData) -> Vec<NamedFigure> {
    let mut out = Vec::new();
    let kinds = [
        (SweepKind::Lateral, "lateral", "Fy(alpha), pure lateral", "alpha [deg]", "Fy [N]"),
        (SweepKind::Longitudinal, "longitudinal", "Fx(kappa), pure longitudinal", "kappa [-]", "Fx [N]"),
        (SweepKind::Combined, "combined_fx", "Fx(kappa), combined slip", "kappa [-]", "Fx [N]"),
        (SweepKind::Combined, "combined_fy", "Fy(kappa), combined slip", "kappa [-]", "Fy [N]"),
    ];
    for (kind, name, title, x_label, y_label) in kinds {
        let lateral_force = name != "longitudinal" && name != "combined_fx";
        let Some(measured) = (if lateral_force { data.fy.as_ref() } else { data.fx.as_ref() }) else { continue };
        // The combined sweeps at the load nearest FNOMIN only (one figure
        // of every load's would hold dozens of curves).
        let nominal = fit
            .loads
            .iter()
            .copied()
            .min_by(|a, b| (a - fit.formula.fnomin).abs().total_cmp(&(b - fit.formula.fnomin).abs()));
        let sweeps: Vec<_> = fit
            .sweeps
            .iter()
            .filter(|s| s.kind == kind)
            .filter(|s| kind != SweepKind::Combined || nominal.is_some_and(|l| (s.fz - l).abs() <= 0.05 * l))
            .collect();
        if sweeps.is_empty() {
            continue;
        }
        let series = sweeps
            .iter()
            .enumerate()
            .flat_map(|(n, s)| sweep_series(fit, data, s, palette(n), measured, lateral_force))
            .collect();
        out.push(NamedFigure {
            name: format!("tire_fit_{name}"),
            figure: Figure {
                title: format!("{title}: data and the fitted Magic Formula"),
                x_label: x_label.into(),
                panels: vec![Panel { y_label: y_label.into(), series, ..Panel::default() }],
            },
        });
    }
    out
}
