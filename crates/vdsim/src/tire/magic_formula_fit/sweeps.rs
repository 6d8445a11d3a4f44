//! The data's sweeps: which rows belong to which slip sweep at which load,
//! the loads themselves, and the checks on the rows.

use super::*;

/// The sweeps of the data: runs of consecutive rows of one kind at one load
/// (a combined one also at one slip angle); a row with neither slip joins
/// the sweep it is in. Loads are grouped by [`LOAD_GAP`].
pub(super) fn sweeps_of(data: &TireTestData, loads: &[f64]) -> Vec<Sweep> {
    let load_of = |fz: f64| nearest(loads, fz);
    // Whether row i can be a point of a sweep of `kind` at slip angle
    // `alpha`: a lateral sweep holds kappa at 0, a longitudinal one alpha,
    // a combined one alpha at its value.
    let joins = |kind: SweepKind, alpha: f64, i: usize| match kind {
        SweepKind::Lateral => data.kappa[i].abs() <= PURE_KAPPA,
        SweepKind::Longitudinal => data.alpha[i].abs() <= PURE_ALPHA,
        SweepKind::Combined => (data.alpha[i] - alpha).abs() <= SWEEP_ALPHA_GAP,
    };
    let mut sweeps: Vec<Sweep> = Vec::new();
    for i in 0..data.fz.len() {
        let a = data.alpha[i];
        let load = load_of(data.fz[i]);
        if let Some(last) = sweeps.last_mut()
            && load_of(last.fz) == load
            && joins(last.kind, last.alpha, i)
        {
            last.rows.end = i + 1;
            continue;
        }
        let kind = kind_at(data, i);
        let mut sweep = Sweep {
            kind,
            fz: loads[load],
            alpha: if kind == SweepKind::Combined { a } else { 0.0 },
            rows: i..i + 1,
            rms_fx: None,
            rms_fy: None,
            peak: 0.0,
        };
        // A sweep's first row can look like another kind (a combined
        // sweep that starts at kappa = 0 reads as lateral): one row alone
        // before this sweep that this sweep can hold is its first.
        if let Some(last) = sweeps.last()
            && last.rows.len() == 1
            && load_of(data.fz[last.rows.start]) == load
            && joins(kind, sweep.alpha, last.rows.start)
        {
            sweep.rows.start = last.rows.start;
            sweeps.pop();
        }
        sweeps.push(sweep);
    }
    for s in &mut sweeps {
        settle(s, data);
    }
    sweeps
}

/// The kind of sweep row `i` starts: by which slips it has; with neither,
/// the kind of the next row.
fn kind_at(data: &TireTestData, i: usize) -> SweepKind {
    match (data.alpha[i].abs() <= PURE_ALPHA, data.kappa[i].abs() <= PURE_KAPPA) {
        (false, true) => SweepKind::Lateral,
        (true, false) => SweepKind::Longitudinal,
        (false, false) => SweepKind::Combined,
        (true, true) => match (i + 1 < data.fz.len()).then(|| data.alpha[i + 1].abs() <= PURE_ALPHA) {
            Some(true) => SweepKind::Longitudinal,
            _ => SweepKind::Lateral,
        },
    }
}

/// A sweep's load (and a combined one's slip angle) as its rows' mean, and
/// the peak of the force it measures.
fn settle(s: &mut Sweep, data: &TireTestData) {
    let rows = s.rows.clone();
    let n = rows.len() as f64;
    s.fz = rows.clone().map(|i| data.fz[i]).sum::<f64>() / n;
    if s.kind == SweepKind::Combined {
        s.alpha = rows.clone().map(|i| data.alpha[i]).sum::<f64>() / n;
    }
    let peak =
        |col: &Option<Vec<f64>>| col.as_ref().map_or(0.0, |c| rows.clone().fold(0.0f64, |m, i| m.max(c[i].abs())));
    s.peak = match s.kind {
        SweepKind::Lateral => peak(&data.fy),
        SweepKind::Longitudinal => peak(&data.fx),
        SweepKind::Combined => peak(&data.fx).max(peak(&data.fy)),
    };
}

/// The index of the value of `values` nearest `x`.
fn nearest(values: &[f64], x: f64) -> usize {
    (0..values.len()).min_by(|&i, &j| (values[i] - x).abs().total_cmp(&(values[j] - x).abs())).unwrap_or(0)
}

/// The loads of the test: the rows' Fz sorted and cut where one exceeds the
/// one before by more than [`LOAD_GAP`] of itself; each group's mean, N.
pub fn loads_of(fz: &[f64]) -> Vec<f64> {
    let mut sorted = fz.to_vec();
    sorted.sort_by(f64::total_cmp);
    let mut groups: Vec<(f64, usize)> = Vec::new();
    let mut previous = f64::NEG_INFINITY;
    for &f in &sorted {
        if f - previous > LOAD_GAP * f || groups.is_empty() {
            groups.push((0.0, 0));
        }
        let g = groups.last_mut().expect("pushed");
        g.0 += f;
        g.1 += 1;
        previous = f;
    }
    groups.into_iter().map(|(sum, n)| sum / n as f64).collect()
}

/// Checks the data's shape and values: equal lengths, a force column,
/// finite values, loads > 0 (the error names the 1-based row).
pub(super) fn check(data: &TireTestData) -> Result<(), TireFitError> {
    let n = data.fz.len();
    let mut columns: Vec<(&'static str, &[f64])> =
        vec![("Fz", &data.fz), ("alpha", &data.alpha), ("kappa", &data.kappa)];
    if let Some(fx) = &data.fx {
        columns.push(("Fx", fx));
    }
    if let Some(fy) = &data.fy {
        columns.push(("Fy", fy));
    }
    if columns.len() == 3 {
        return Err(TireFitError::Shape("the data have no force: a tyre fit needs Fx or Fy (or both)".into()));
    }
    if let Some((name, c)) = columns.iter().find(|(_, c)| c.len() != n) {
        return Err(TireFitError::Shape(format!(
            "{name} has {} rows and Fz {n}: every column needs one value per row",
            c.len()
        )));
    }
    for i in 0..n {
        for (name, c) in &columns {
            if !c[i].is_finite() {
                return Err(TireFitError::BadValue {
                    row: i + 1,
                    column: name,
                    value: format!("{}", c[i]),
                    why: "every value must be a finite number (remove the row, or fill it)",
                });
            }
        }
        if data.fz[i] <= 0.0 {
            return Err(TireFitError::BadValue {
                row: i + 1,
                column: "Fz",
                value: crate::display::short(data.fz[i]),
                why: "the load must be > 0 N in the ISO convention (SAE data, whose load is negative: --convention sae)",
            });
        }
        if data.alpha[i].abs() >= std::f64::consts::FRAC_PI_2 {
            return Err(TireFitError::BadValue {
                row: i + 1,
                column: "alpha",
                value: crate::display::short(data.alpha[i]),
                why: "a slip angle is within +-pi/2 rad (degrees read as radians? --angles deg)",
            });
        }
        if data.kappa[i].abs() > 1.5 {
            return Err(TireFitError::BadValue {
                row: i + 1,
                column: "kappa",
                value: crate::display::short(data.kappa[i]),
                why: "a slip ratio is within +-1.5 (a percentage? divide it by 100)",
            });
        }
    }
    Ok(())
}
