//! `vdsim tire FILE.tir`: a property file's Magic Formula curves at chosen
//! loads (curves.csv and figures), its forces at the rows of a CSV, or the
//! Fiala tire closest to it at each load (`--fit-fiala`).

use super::{discard_if_created, figure_format, make_output_folder, write_figures};
use crate::Failure;
use crate::args::{FigureArgs, PlotFormat};
use anyhow::{Context, anyhow};
use std::path::{Path, PathBuf};
use vdsim::tire::pacejka::{MagicFormula, Version};
use vdsim_io::write_atomic;
use vdsim_plot::{Figure, NamedFigure, Panel, Series, Stroke, style::palette};

/// Slip angles of the curves, rad: -0.5 to 0.5 (about +-29 deg).
const ALPHA_MAX: f64 = 0.5;
/// Slip ratios of the curves: -1 to 1.
const KAPPA_MAX: f64 = 1.0;
/// Points per curve.
const POINTS: usize = 401;

/// What `vdsim tire` does with the file.
pub enum Job {
    /// Curves at the loads (curves.csv and figures).
    Curves,
    /// Forces at the rows of this CSV.
    Points(PathBuf),
    /// The Fiala tire closest at each load.
    FitFiala,
}

pub fn tire(
    file: &Path,
    fz: &[f64],
    job: Job,
    out: Option<&Path>,
    plot: PlotFormat,
    figures: &FigureArgs,
) -> Result<(), Failure> {
    let tir = vdsim_io::tir::read_tir(file).map_err(Failure::input)?;
    let (mf, defaulted) = tir.magic_formula().map_err(Failure::input)?;
    let stem = file.file_stem().map_or("tire".into(), |s| s.to_string_lossy().into_owned());
    if let Job::Points(points) = &job {
        let out = out.map_or_else(|| PathBuf::from("vdsim-out").join(format!("{stem}-forces.csv")), Path::to_path_buf);
        return forces_at_points(&mf, points, &out);
    }
    let loads: Vec<f64> =
        if fz.is_empty() { [0.5, 1.0, 1.5].iter().map(|f| f * mf.fnomin).collect() } else { fz.to_vec() };
    if loads.len() > 20 || loads.iter().any(|f| !(f.is_finite() && *f > 0.0)) {
        return Err(Failure::input(anyhow!("`--fz`: 1 to 20 loads, each finite and > 0 N")));
    }
    let out_dir = out.map_or_else(|| PathBuf::from("vdsim-out").join(format!("{stem}-tire")), Path::to_path_buf);
    if let Job::FitFiala = job {
        return fit_fiala(&mf, file, &loads, &out_dir, plot, figures);
    }
    let created = make_output_folder(&out_dir)?;
    let written = write_curves(&mf, &loads, &out_dir).and_then(|()| {
        let mut files = vec![out_dir.join("curves.csv")];
        if let Some(format) = figure_format(plot) {
            files.extend(write_figures(&out_dir, &curve_figures(&mf, &loads), format, figures.size)?.0);
        }
        Ok(files)
    });
    let files = match written {
        Ok(files) => files,
        Err(e) => {
            discard_if_created(&out_dir, created);
            return Err(Failure::run(e));
        }
    };
    println!("{}: {}, FNOMIN = {} N", file.display(), formula_name(&mf), mf.fnomin);
    for &f in &loads {
        let peak = (0..POINTS).map(|i| mf.fy0(alpha(i), f).abs()).fold(0.0f64, f64::max);
        println!(
            "  Fz = {f} N: cornering stiffness {:.1} N/rad, slip stiffness {:.1} N, peak |Fy| {:.1} N (mu {:.4})",
            -mf.cornering_stiffness(f),
            mf.slip_stiffness(f),
            peak,
            peak / f
        );
    }
    if !defaulted.is_empty() {
        println!("  defaulted (not in the file): {}", defaulted.join(", "));
    }
    super::print_written(&out_dir, &files);
    Ok(())
}

/// "Magic Formula 5.2" (or 6.1, 6.2) by the file's FITTYP.
fn formula_name(mf: &MagicFormula) -> &'static str {
    match mf.version {
        Version::Mf52 => "Magic Formula 5.2",
        Version::Mf61 => "Magic Formula 6.1",
        Version::Mf62 => "Magic Formula 6.2",
    }
}

/// `--fit-fiala`: at each load, the Fiala tire closest to the file's
/// pure-slip Fy0(alpha) on the curves' slip angles; the table, fiala_fit.csv
/// and the figure of both curves.
/// The Fiala fits' table on the terminal: `rows` as fiala_fit.csv has them.
fn print_fiala_fits(mf: &MagicFormula, file: &Path, rows: &[[f64; 9]]) {
    println!(
        "{}: {}; the Fiala tire closest to Fy0(alpha), alpha from -{ALPHA_MAX} to {ALPHA_MAX} rad ({POINTS} points)",
        file.display(),
        formula_name(mf)
    );
    println!(
        "  {:>9} {:>12} {:>8} {:>8} {:>8} {:>9} {:>9}   {:>12} {:>8}",
        "Fz [N]", "Ca [N/rad]", "mu_peak", "mu_slide", "peak", "rms [N]", "max [N]", "file's -Ky", "peak"
    );
    for [fz, ca, mu_peak, mu_slide, peak, rms, max, file_ca, file_peak] in rows {
        println!(
            "  {fz:>9.1} {ca:>12.1} {mu_peak:>8.4} {mu_slide:>8.4} {peak:>8.4} {rms:>9.1} {max:>9.1}   {file_ca:>12.1} {file_peak:>8.4}"
        );
    }
    println!(
        "  (peak: the largest |Fy| / Fz of each curve; the Fiala tire's is mu_peak (4 - 3 r) / (3 - 2 r)^2, r = mu_slide / mu_peak)"
    );
}

fn fit_fiala(
    mf: &MagicFormula,
    file: &Path,
    loads: &[f64],
    out_dir: &Path,
    plot: PlotFormat,
    figures: &FigureArgs,
) -> Result<(), Failure> {
    let alphas: Vec<f64> = (0..POINTS).map(alpha).collect();
    let mut fits = Vec::new();
    for &f in loads {
        let fy: Vec<f64> = alphas.iter().map(|&a| mf.fy0(a, f)).collect();
        fits.push(vdsim::tire::fit::fit_fiala(&alphas, &fy, f).map_err(|e| Failure::run(anyhow!(e)))?);
    }
    // Fz, Ca, mu_peak, mu_slide, the Fiala peak, rms, max error, the file's -Ky and peak.
    let rows: Vec<[f64; 9]> = fits
        .iter()
        .map(|fit| {
            let (ca, mu) = (-mf.cornering_stiffness(fit.fz), peak_mu(mf, fit.fz));
            [fit.fz, fit.ca, fit.mu_peak, fit.mu_slide, fiala_peak_mu(fit), fit.rms, fit.max_error, ca, mu]
        })
        .collect();
    let created = make_output_folder(out_dir)?;
    let mut text = String::from("Fz,Ca,mu_peak,mu_slide,fiala_peak_mu,rms_Fy,max_error_Fy,mf_Ca,mf_peak_mu\n");
    for row in &rows {
        text.push_str(&row.map(|v| v.to_string()).join(","));
        text.push('\n');
    }
    let written = write_atomic(&out_dir.join("fiala_fit.csv"), |w| w.write_all(text.as_bytes()))
        .map_err(anyhow::Error::from)
        .and_then(|()| {
            let mut files = vec![out_dir.join("fiala_fit.csv")];
            if let Some(format) = figure_format(plot) {
                files.extend(write_figures(out_dir, &[fit_figure(mf, &fits)], format, figures.size)?.0);
            }
            Ok(files)
        });
    let files = match written {
        Ok(files) => files,
        Err(e) => {
            discard_if_created(out_dir, created);
            return Err(Failure::run(e));
        }
    };
    print_fiala_fits(mf, file, &rows);
    super::print_written(out_dir, &files);
    Ok(())
}

/// The fitted Fiala tire's peak |Fy| / Fz, in closed form
/// ([`vdsim::tire::fiala::peak_friction`]).
fn fiala_peak_mu(fit: &vdsim::tire::fit::FialaFit) -> f64 {
    vdsim::tire::fiala::peak_friction(fit.mu_peak, fit.mu_slide)
}

/// The file's peak |Fy0| / Fz over the curves' slip angles.
fn peak_mu(mf: &MagicFormula, fz: f64) -> f64 {
    (0..POINTS).map(|i| mf.fy0(alpha(i), fz).abs()).fold(0.0f64, f64::max) / fz
}

/// Fy(alpha) of the file (solid) and of its fitted Fiala tire (dashed), one
/// colour per load.
fn fit_figure(mf: &MagicFormula, fits: &[vdsim::tire::fit::FialaFit]) -> NamedFigure {
    let alphas: Vec<f64> = (0..POINTS).map(alpha).collect();
    let degrees: Vec<f64> = alphas.iter().map(|a| a.to_degrees()).collect();
    let mut series = Vec::new();
    for (i, fit) in fits.iter().enumerate() {
        series.push(Series {
            label: format!("{} at {} N", formula_name(mf), fit.fz),
            x: degrees.clone(),
            y: alphas.iter().map(|&a| mf.fy0(a, fit.fz)).collect(),
            color: palette(i),
            stroke: Stroke::Solid,
        });
        series.push(Series {
            label: format!("Fiala Ca = {:.0} N/rad, mu {:.3} / {:.3}", fit.ca, fit.mu_peak, fit.mu_slide),
            x: degrees.clone(),
            y: alphas
                .iter()
                .map(|&a| vdsim::tire::fiala::lateral_force(fit.ca, fit.mu_peak, fit.mu_slide, a, fit.fz))
                .collect(),
            color: palette(i),
            stroke: Stroke::Dashed,
        });
    }
    NamedFigure {
        name: "fiala_fit".into(),
        figure: Figure {
            title: "Pure-slip Fy(alpha): the property file and its closest Fiala tire".into(),
            x_label: "alpha [deg]".into(),
            panels: vec![Panel { y_label: "Fy [N]".into(), series, ..Panel::default() }],
        },
    }
}

fn alpha(i: usize) -> f64 {
    -ALPHA_MAX + 2.0 * ALPHA_MAX * i as f64 / (POINTS - 1) as f64
}

fn kappa(i: usize) -> f64 {
    -KAPPA_MAX + 2.0 * KAPPA_MAX * i as f64 / (POINTS - 1) as f64
}

/// `curves.csv`: for each load, Fy0(alpha) and Fx0(kappa) on the same index.
fn write_curves(mf: &MagicFormula, loads: &[f64], dir: &Path) -> anyhow::Result<()> {
    let mut text = String::from("Fz,alpha,Fy,kappa,Fx\n");
    for &f in loads {
        for i in 0..POINTS {
            let (a, k) = (alpha(i), kappa(i));
            text.push_str(&format!("{f},{a},{},{k},{}\n", mf.fy0(a, f), mf.fx0(k, f)));
        }
    }
    write_atomic(&dir.join("curves.csv"), |w| w.write_all(text.as_bytes())).map_err(anyhow::Error::from)
}

/// Fy(alpha) and Fx(kappa) per load, and the combined-slip curves (Fx, Fy)
/// at fixed slip angles as kappa runs, at the middle load.
fn curve_figures(mf: &MagicFormula, loads: &[f64]) -> Vec<NamedFigure> {
    let line = |label: String, x: Vec<f64>, y: Vec<f64>, i: usize| Series {
        label,
        x,
        y,
        color: palette(i),
        stroke: Stroke::Solid,
    };
    let alphas: Vec<f64> = (0..POINTS).map(alpha).collect();
    let kappas: Vec<f64> = (0..POINTS).map(kappa).collect();
    let lateral = loads
        .iter()
        .enumerate()
        .map(|(i, &f)| {
            line(
                format!("Fz = {f} N"),
                alphas.iter().map(|a| a.to_degrees()).collect(),
                alphas.iter().map(|&a| mf.fy0(a, f)).collect(),
                i,
            )
        })
        .collect();
    let longitudinal = loads
        .iter()
        .enumerate()
        .map(|(i, &f)| line(format!("Fz = {f} N"), kappas.clone(), kappas.iter().map(|&k| mf.fx0(k, f)).collect(), i))
        .collect();
    let f = loads[loads.len() / 2];
    let combined = [0.0f64, 2.0, 4.0, 8.0]
        .iter()
        .enumerate()
        .map(|(i, &deg)| {
            let (fx, fy): (Vec<f64>, Vec<f64>) = kappas.iter().map(|&k| mf.forces(deg.to_radians(), k, f)).unzip();
            line(format!("alpha = {deg} deg"), fx, fy, i)
        })
        .collect();
    let figure = |name: &str, title: String, x_label: &str, y_label: &str, series| NamedFigure {
        name: name.into(),
        figure: Figure {
            title,
            x_label: x_label.into(),
            panels: vec![Panel { y_label: y_label.into(), series, ..Panel::default() }],
        },
    };
    vec![
        figure("lateral", "Pure-slip lateral force Fy(alpha)".into(), "alpha [deg]", "Fy [N]", lateral),
        figure("longitudinal", "Pure-slip longitudinal force Fx(kappa)".into(), "kappa [-]", "Fx [N]", longitudinal),
        figure("combined", format!("Combined slip at Fz = {f} N, kappa from -1 to 1"), "Fx [N]", "Fy [N]", combined),
    ]
}

/// Fx and Fy (N) at each row (alpha in rad, kappa, Fz in N) of `points`.
fn forces_at_points(mf: &MagicFormula, points: &Path, out: &Path) -> Result<(), Failure> {
    let cols = vdsim_io::read_columns(points, &["alpha", "kappa", "Fz"]).map_err(Failure::input)?;
    // Slips and loads a tire can have: a row outside them is a mistake, named.
    let limits: [(&str, f64, &str); 3] = [
        ("alpha", std::f64::consts::FRAC_PI_2, "a slip angle between -pi/2 and pi/2 (rad)"),
        ("kappa", 10.0, "a slip ratio between -10 and 10"),
        ("Fz", 1e6, "a normal load between 0 and 1e6 (N)"),
    ];
    for (c, (name, limit, allowed)) in limits.iter().enumerate() {
        let low = if *name == "Fz" { 0.0 } else { -limit };
        if let Some(row) = cols[c].iter().position(|v| !(v.is_finite() && *v >= low && *v <= *limit)) {
            return Err(Failure::input(anyhow!(
                "{} row {} (data row {}): `{name}` = {}: must be {allowed}",
                points.display(),
                row + 2,
                row + 1,
                vdsim::display::short(cols[c][row])
            )));
        }
    }
    let mut text = String::from("alpha,kappa,Fz,Fx,Fy\n");
    for ((a, k), f) in cols[0].iter().zip(&cols[1]).zip(&cols[2]) {
        let (fx, fy) = mf.forces(*a, *k, *f);
        text.push_str(&format!("{a},{k},{f},{fx},{fy}\n"));
    }
    if let Some(dir) = out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir)
            .with_context(|| format!("cannot create {}", dir.display()))
            .map_err(Failure::run)?;
    }
    write_atomic(out, |w| w.write_all(text.as_bytes())).map_err(Failure::run)?;
    println!("wrote {} ({} rows)", out.display(), cols[0].len());
    Ok(())
}
