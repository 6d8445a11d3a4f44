//! The fit's two passes: each stage in turn (the others' coefficients
//! held), then each force's stages jointly over all their data; and the sign
//! of the RVY set, folded to the start's.

use super::problem::{determined_coefficients, fit_entries, kind_of, measured};
use super::sweeps::loads_of;
use super::{
    FittedCoefficient, MIN_LOADS, Stage, StageReport, Sweep, TireFitError, TireTestData, not_fitted, table_of,
};
use crate::tire::pacejka::MagicFormula;

/// Data rows, each with the stage that fits it.
pub(super) type Entries = Vec<(usize, Stage)>;

/// Each stage in turn from `mf` (the others' coefficients held), or why
/// not: the formula after them, each stage's report, and the data rows each
/// fitted stage used.
pub(super) fn fit_stages(
    data: &TireTestData,
    sweeps: &[Sweep],
    mut mf: MagicFormula,
) -> Result<(MagicFormula, Vec<StageReport>, Entries), TireFitError> {
    let mut stages: Vec<StageReport> = Vec::new();
    let mut fitted_entries: Vec<(usize, Stage)> = Vec::new();
    for stage in Stage::ALL {
        let rows: Vec<usize> =
            sweeps.iter().filter(|s| s.kind == kind_of(stage)).flat_map(|s| s.rows.clone()).collect();
        if let Some(reason) = why_not_fitted(stage, data, &rows, &stages) {
            stages.push(not_fitted(stage, reason));
            continue;
        }
        let entries: Vec<(usize, Stage)> = rows.iter().map(|&i| (i, stage)).collect();
        let (fitted, evaluations, _) = fit_entries(stage.name(), data, &entries, stage.coefficients(), &mf, true)?;
        mf = fitted;
        // Its RMS is the joint fit's, set below.
        stages.push(StageReport { stage, points: rows.len(), rms: None, evaluations, not_fitted: None });
        fitted_entries.extend(entries);
    }
    if stages.iter().all(|s| s.not_fitted.is_some()) {
        let why: Vec<String> =
            stages.iter().map(|s| format!("{}: {}", s.stage.name(), s.not_fitted.as_deref().unwrap_or(""))).collect();
        return Err(TireFitError::Nothing(format!("no stage could be fitted ({})", why.join("; "))));
    }
    Ok((mf, stages, fitted_entries))
}

/// Why `stage` cannot be fitted on its `rows` of `data`, after the stages
/// reported so far (`done`): no force measured, no sweep, a combined stage
/// without both pure ones, or too few loads for the load dependences.
fn why_not_fitted(stage: Stage, data: &TireTestData, rows: &[usize], done: &[StageReport]) -> Option<String> {
    if measured(stage, data).is_none() {
        let force = if matches!(stage, Stage::Lateral | Stage::CombinedFy) { "Fy" } else { "Fx" };
        return Some(format!("the data have no {force}"));
    }
    let needs_pure = matches!(stage, Stage::CombinedFx | Stage::CombinedFy);
    let pure_missing = |s: Stage| done.iter().any(|r| r.stage == s && r.not_fitted.is_some());
    if rows.is_empty() {
        Some(format!("the data have no {} sweep", kind_of(stage).name()))
    } else if needs_pure && (pure_missing(Stage::Lateral) || pure_missing(Stage::Longitudinal)) {
        Some("it needs both pure-slip stages fitted first".to_string())
    } else {
        let distinct = loads_of(&rows.iter().map(|&i| data.fz[i]).collect::<Vec<_>>()).len();
        (distinct < MIN_LOADS && !needs_pure)
            .then(|| format!("its sweeps are at {distinct} load(s); the load dependences need {MIN_LOADS}"))
    }
}

/// Each force's `fitted` stages' coefficients together over all their data
/// (`entries`): each stage's fit held the others' coefficients, so its
/// errors leaked into the next (the combined weights made up for the pure
/// curves'), and only a joint fit's covariance carries every coefficient's
/// uncertainty. Fx (pure longitudinal and combined Fx) and Fy (pure lateral
/// and combined Fy) share no coefficient: two joint fits, exactly the one of
/// both. The formula, every fitted coefficient, and the evaluations used.
pub(super) fn fit_jointly(
    data: &TireTestData,
    start: &MagicFormula,
    fitted: &[Stage],
    entries: &[(usize, Stage)],
    mut mf: MagicFormula,
) -> Result<(MagicFormula, Vec<FittedCoefficient>, usize), TireFitError> {
    let mut coefficients = Vec::new();
    let mut joint_evaluations = 0;
    for block in [[Stage::Lateral, Stage::CombinedFy], [Stage::Longitudinal, Stage::CombinedFx]] {
        let block: Vec<Stage> = block.into_iter().filter(|s| fitted.contains(s)).collect();
        if block.is_empty() {
            continue;
        }
        let entries: Vec<(usize, Stage)> = entries.iter().copied().filter(|e| block.contains(&e.1)).collect();
        let table = table_of(&block);
        // One start, the stages' result. (Tried: the combined stage fitted
        // again from three other shapes and curvatures, C, E = (1.3, 0.6),
        // (1.0, 0.6), (1.3, -0.5), and from the sample file's own; on the
        // generated data every one ended in the same minimum, in three
        // times the time.)
        let (joint, used, errors) = fit_entries("joint", data, &entries, &table, &mf, false)?;
        joint_evaluations += used;
        for key in table.iter().map(|c| c.0) {
            *mf.coefficient_mut(key).expect("a key") = joint.coefficient(key).expect("a key");
        }
        let determined = determined_coefficients(&errors);
        for ((&(key, lo, hi, _), u), determined) in table.iter().zip(errors.uncertainties).zip(determined) {
            let stage = *block.iter().find(|s| s.coefficients().iter().any(|c| c.0 == key)).expect("a stage's key");
            coefficients.push(FittedCoefficient {
                key,
                stage,
                value: joint.coefficient(key).expect("a key"),
                start: start.coefficient(key).expect("a key"),
                bounds: (lo, hi),
                determined,
                std_error: u.std_error,
                at_bound: u.at_bound,
                correlated: u.correlated,
            });
        }
    }
    Ok((mf, coefficients, joint_evaluations))
}

/// The equivalent set of RVY1, RVY2, RVY6 (all three's signs flipped give
/// the same forces) whose RVY6 has the start's sign (`positive`): the
/// coefficients and their correlations with the others flipped with them.
pub(super) fn fold_rvy_sign(mf: &mut MagicFormula, coefficients: &mut [FittedCoefficient], positive: bool) {
    if mf.rvy6 == 0.0 || (mf.rvy6 > 0.0) == positive {
        return;
    }
    let flipped = |k: &str| matches!(k, "RVY1" | "RVY2" | "RVY6");
    for key in ["RVY1", "RVY2", "RVY6"] {
        *mf.coefficient_mut(key).expect("a key") *= -1.0;
    }
    for c in coefficients.iter_mut() {
        if flipped(c.key) {
            c.value = -c.value;
        }
        // A flipped coefficient's correlation with an unflipped one changes
        // sign.
        c.correlated = c.correlated.map(|(k, r)| (k, if flipped(c.key) == flipped(k) { r } else { -r }));
    }
}
