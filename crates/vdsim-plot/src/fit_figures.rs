//! The figures of a fit (`vdsim fit`): for a log, each target channel
//! measured, simulated before and after the fit; and the residuals after.

use crate::figure::{Figure, Panel, Series, Stroke};
use crate::figure_set::NamedFigure;
use crate::style::{axis_label, palette};
use vdsim::History;
use vdsim_analysis::replay::MeasuredDrive;

/// Each target of `targets` against t: the log's measured samples (dashed
/// black), the run at the start values (grey) and at the fitted values.
pub fn fit_figure(
    name: &str,
    title: &str,
    drive: &MeasuredDrive,
    before: &History,
    after: &History,
    targets: &[String],
) -> NamedFigure {
    let mut panels = Vec::new();
    for target in targets {
        let Some(ch) = drive.channels.iter().find(|c| &c.column == target) else { continue };
        let unit = after.columns().iter().find(|q| &q.name == target).map_or("", |q| q.unit);
        let mut series = vec![Series::reduced(
            format!("measured ({})", ch.measured_column),
            &drive.t,
            &ch.values,
            (0, 0, 0),
            Stroke::Dashed,
        )];
        for (label, h, color) in [("before the fit", before, (160, 160, 160)), ("after the fit", after, palette(1))] {
            if let (Some(t), Some(y)) = (h.column("t"), h.column(target)) {
                series.push(Series::reduced(label, t, y, color, Stroke::Solid));
            }
        }
        panels.push(Panel { y_label: axis_label(target, unit), series, ..Panel::default() });
    }
    NamedFigure { name: name.into(), figure: Figure { title: title.into(), x_label: "t [s]".into(), panels } }
}

/// The residuals simulated - measured after the fit of each target, at the
/// samples compared, one line per log.
pub fn residuals_figure(logs: &[(String, &MeasuredDrive, &History)], targets: &[String]) -> NamedFigure {
    let mut panels = Vec::new();
    for target in targets {
        let mut series = Vec::new();
        let mut unit = String::new();
        for (i, (label, drive, h)) in logs.iter().enumerate() {
            let Some(ch) = drive.channels.iter().find(|c| &c.column == target) else { continue };
            let Some(sim) = drive.simulated(h, target) else { continue };
            unit = h.columns().iter().find(|q| &q.name == target).map_or(String::new(), |q| q.unit.to_string());
            let (x, y): (Vec<f64>, Vec<f64>) =
                drive.t.iter().zip(&sim).zip(&ch.values).filter_map(|((&t, s), &m)| Some((t, (*s)? - m))).unzip();
            series.push(Series::reduced(label.clone(), &x, &y, palette(i), Stroke::Solid));
        }
        panels.push(Panel { y_label: axis_label(&format!("{target} error"), &unit), series, ..Panel::default() });
    }
    NamedFigure {
        name: "fit_residuals".into(),
        figure: Figure {
            title: "Residuals after the fit: simulated - measured at the samples compared".into(),
            x_label: "t [s]".into(),
            panels,
        },
    }
}
