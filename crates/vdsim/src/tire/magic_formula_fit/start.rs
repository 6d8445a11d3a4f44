//! A start for the fit from the data alone ([`estimate_start`]): each
//! stage's shape, peak, stiffness and shifts read off its sweeps.

use super::*;

/// A start for the fit read from the data, as tyre engineers read one off
/// the curves (Pacejka sec. 4.3.2): at each load of the pure sweeps, the
/// peak D = max |F|, the slope at zero slip K (a line through the points
/// within 0.02 of zero) and the asymptote y_a (the mean |F| at the largest
/// slips); the friction's load dependence (PDY1, PDY2 or PDX1, PDX2) by a
/// line through the loads' peaks over dfz; C = 1 + (1 - (2/pi) asin(y_a /
/// D)); B = K / (C D); E from the peak's slip x_m, where C atan(B x_m - E
/// (B x_m - atan(B x_m))) = pi/2. The cornering stiffness's PKY2 starts at
/// 2 (PKY1 from K at the nominal load), the slip stiffness's PKX2 and PKX3
/// at 0, shifts at 0; the combined-slip weights start at the values common
/// to published passenger-car sets (RBX1 10, RBX2 10, RCX1 1, RBY1 7,
/// RBY2 5, RCY1 1, RVY4 10, RVY5 1.9, RVY6 -10). The longitudinal coefficients of
/// data with no longitudinal sweep start (and stay) at generic values
/// (PCX1 1.65, PDX1 1, PKX1 20), flagged as not fitted.
///
/// `fnomin` (N) is the nominal load: given, or the middle load of the test.
pub fn estimate_start(data: &TireTestData, fnomin: Option<f64>) -> Result<MagicFormula, TireFitError> {
    check(data)?;
    let loads = loads_of(&data.fz);
    let fnomin = fnomin.unwrap_or_else(|| (loads[loads.len() / 2] / 10.0).round() * 10.0);
    let sweeps = sweeps_of(data, &loads);
    let mut mf = MagicFormula::neutral(Version::Mf52);
    mf.fnomin = fnomin;
    for (key, value) in [
        ("PCX1", 1.65),
        ("PDX1", 1.0),
        ("PKX1", 20.0),
        ("PCY1", 1.3),
        ("PDY1", 1.0),
        ("PKY1", -20.0),
        ("PKY2", 2.0),
        ("RBX1", 10.0),
        ("RBX2", 10.0),
        ("RCX1", 1.0),
        ("RBY1", 7.0),
        ("RBY2", 5.0),
        ("RCY1", 1.0),
        ("RVY4", 10.0),
        ("RVY5", 1.9),
        ("RVY6", -10.0),
    ] {
        *mf.coefficient_mut(key).expect("a key") = value;
    }
    let fz0 = fnomin;
    let read = |kind: SweepKind, force: &[f64], slip: &[f64]| read_curve(&sweeps, &loads, kind, (force, slip), fz0);
    if let Some(fy) = data.fy.as_deref()
        && let Some(curve) = read(SweepKind::Lateral, fy, &data.alpha)
    {
        mf.pdy1 = curve.mu.max(0.06);
        mf.pdy2 = curve.mu_slope.clamp(-1.9, 1.9);
        mf.pcy1 = curve.c;
        mf.pey1 = curve.e;
        let shape = (2.0 * (curve.load / (mf.pky2 * fz0)).atan()).sin();
        mf.pky1 = (curve.stiffness / (fz0 * shape)).clamp(-190.0, -0.2);
    }
    if let Some(fx) = data.fx.as_deref()
        && let Some(curve) = read(SweepKind::Longitudinal, fx, &data.kappa)
    {
        mf.pdx1 = curve.mu.max(0.06);
        mf.pdx2 = curve.mu_slope.clamp(-1.9, 1.9);
        mf.pcx1 = curve.c;
        mf.pex1 = curve.e;
        mf.pkx1 = (curve.stiffness / curve.load).clamp(0.2, 190.0);
    }
    Ok(mf)
}

/// One load's pure-slip sweep read off the data, `rows` of (`force`,
/// `slip`) at `load` (N), nominal load `fz0`: (dfz, mu = D / Fz, the slope
/// K near zero slip, the shape C from the sliding force's share of the
/// peak, the peak's slip x_m, the load); None where the sweep shows no
/// slope or no peak.
fn load_shape(rows: &[usize], (force, slip): (&[f64], &[f64]), load: f64, fz0: f64) -> Option<LoadShape> {
    let peak_row = *rows.iter().max_by(|&&i, &&j| force[i].abs().total_cmp(&force[j].abs()))?;
    let d = force[peak_row].abs();
    let x_m = slip[peak_row].abs();
    let (mut sxy, mut sxx) = (0.0, 0.0);
    let near: Vec<usize> = rows.iter().copied().filter(|&i| slip[i].abs() < 0.02).collect();
    for &i in &near {
        sxy += slip[i] * force[i];
        sxx += slip[i] * slip[i];
    }
    let smax = rows.iter().fold(0.0f64, |m, &i| m.max(slip[i].abs()));
    let ends: Vec<f64> = rows.iter().filter(|&&i| slip[i].abs() >= 0.9 * smax).map(|&i| force[i].abs()).collect();
    let ya = ends.iter().sum::<f64>() / ends.len().max(1) as f64;
    if near.len() < 2 || sxx <= 0.0 || d <= 0.0 {
        return None;
    }
    let c = 1.0 + (1.0 - std::f64::consts::FRAC_2_PI * (ya / d).min(0.999).asin());
    Some(((load - fz0) / fz0, d / load, sxy / sxx, c.clamp(1.05, 2.0), x_m, load))
}

/// One load's shape: (dfz, mu, K, C, x_m, Fz).
type LoadShape = (f64, f64, f64, f64, f64, f64);

/// The pure-slip curve of `kind` from every load's sweep of (`force`,
/// `slip`): the friction's line over dfz (a single load: flat), the
/// stiffness, shape and curvature at the load nearest `fz0`.
fn read_curve(
    sweeps: &[Sweep],
    loads: &[f64],
    kind: SweepKind,
    (force, slip): (&[f64], &[f64]),
    fz0: f64,
) -> Option<Curve> {
    let mut per_load: Vec<LoadShape> = Vec::new();
    for &load in loads {
        let rows: Vec<usize> = sweeps
            .iter()
            .filter(|s| s.kind == kind && (s.fz - load).abs() <= LOAD_GAP * load)
            .flat_map(|s| s.rows.clone())
            .collect();
        if rows.len() >= MIN_SWEEP_POINTS {
            per_load.extend(load_shape(&rows, (force, slip), load, fz0));
        }
    }
    if per_load.is_empty() {
        return None;
    }
    let n = per_load.len() as f64;
    let (mx, my) = (per_load.iter().map(|p| p.0).sum::<f64>() / n, per_load.iter().map(|p| p.1).sum::<f64>() / n);
    let sxx: f64 = per_load.iter().map(|p| (p.0 - mx).powi(2)).sum();
    let slope = if sxx > 0.0 { per_load.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum::<f64>() / sxx } else { 0.0 };
    let nominal = per_load.iter().min_by(|a, b| a.0.abs().total_cmp(&b.0.abs())).copied()?;
    let (_, _, k, c, x_m, load) = nominal;
    let mu = my - slope * mx;
    let d = (mu + slope * nominal.0) * load;
    let b = k.abs() / (c * d);
    let bx = b * x_m;
    let e = if bx > (bx).atan() { (bx - (std::f64::consts::FRAC_PI_2 / c).tan()) / (bx - bx.atan()) } else { 0.0 };
    Some(Curve { mu, mu_slope: slope, stiffness: k, load, c, e: e.clamp(-5.0, 0.9) })
}

/// A pure-slip curve's shape read off the data at its nominal load.
struct Curve {
    /// Friction at the nominal load and its slope over dfz.
    mu: f64,
    mu_slope: f64,
    /// The slope at zero slip, N per unit slip, at `load`.
    stiffness: f64,
    load: f64,
    c: f64,
    e: f64,
}
