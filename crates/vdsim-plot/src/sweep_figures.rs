//! The figures of a parameter sweep: each key figure (`steady_r`, `peak_ay`,
//! ...) against each varied key, one line per value of the other varied
//! keys, saved as `sweep_<metric>`.

use crate::figure::{Figure, Panel, Series, Stroke};
use crate::figure_set::NamedFigure;
use crate::style::{axis_label, palette};

/// Most lines a panel draws (one per combination of the other keys' values).
const MAX_LINES: usize = 10;

/// One key figure over the runs of a sweep.
#[derive(Clone, Debug)]
pub struct SweepMetric {
    /// Name, as in sweep.csv (`steady_r`); the figure is `sweep_<name>`.
    pub name: String,
    /// Unit (`rad/s`).
    pub unit: String,
    /// Meaning, for the title (`final yaw rate`).
    pub meaning: String,
    /// Its value in each run (None where the run failed or has none).
    pub values: Vec<Option<f64>>,
}

/// A sweep as the figures see it: the varied keys, each run's value of each
/// key as written, and the key figures.
#[derive(Clone, Debug)]
pub struct SweepTable {
    /// The varied keys (`simulation.speed`).
    pub keys: Vec<String>,
    /// Each key's unit (`m/s`; empty for a key without one, as a model
    /// name), for the axes.
    pub key_units: Vec<String>,
    /// Each run's values of the keys, as written (`20`, `"fiala"`).
    pub cases: Vec<Vec<String>>,
    /// The key figures.
    pub metrics: Vec<SweepMetric>,
}

/// The distinct values of key `k` in order of appearance.
fn distinct(cases: &[Vec<String>], k: usize) -> Vec<String> {
    let mut out: Vec<String> = Vec::new();
    for c in cases {
        if !out.contains(&c[k]) {
            out.push(c[k].clone());
        }
    }
    out
}

/// One panel: `metric` against key `k` (numbers on the axis, or the values
/// in order of appearance, named under their points), one line per
/// combination of the other keys' values (at most [`MAX_LINES`]).
fn panel(table: &SweepTable, metric: &SweepMetric, k: usize) -> Panel {
    let values = distinct(&table.cases, k);
    let numeric: Option<Vec<f64>> = values.iter().map(|v| v.parse::<f64>().ok().filter(|x| x.is_finite())).collect();
    let x_of = |v: &str| -> f64 {
        match &numeric {
            Some(_) => v.parse().unwrap_or(f64::NAN),
            None => values.iter().position(|u| u == v).map_or(f64::NAN, |i| i as f64),
        }
    };
    // Group the runs by the other keys' values.
    let mut groups: Vec<(String, Vec<usize>)> = Vec::new();
    for (i, c) in table.cases.iter().enumerate() {
        let others: Vec<String> = (0..table.keys.len())
            .filter(|&j| j != k)
            .map(|j| format!("{} = {}", short_key(&table.keys[j]), c[j]))
            .collect();
        let name = others.join(", ");
        match groups.iter_mut().find(|(g, _)| *g == name) {
            Some((_, runs)) => runs.push(i),
            None => groups.push((name, vec![i])),
        }
    }
    let many = groups.len() > MAX_LINES;
    let mut series = Vec::new();
    for (gi, (name, runs)) in groups.iter().take(MAX_LINES).enumerate() {
        let mut pts: Vec<(f64, f64)> = runs
            .iter()
            .filter_map(|&i| Some((x_of(&table.cases[i][k]), metric.values[i]?)))
            .filter(|p| p.0.is_finite() && p.1.is_finite())
            .collect();
        pts.sort_by(|a, b| a.0.total_cmp(&b.0));
        let (x, y): (Vec<f64>, Vec<f64>) = pts.into_iter().unzip();
        let label = if name.is_empty() { metric.name.clone() } else { name.clone() };
        let color = palette(gi);
        series.push(Series { label: label.clone(), x: x.clone(), y: y.clone(), color, stroke: Stroke::Solid });
        series.push(Series { label: String::new(), x, y, color, stroke: Stroke::Points });
    }
    if many {
        series.push(Series {
            label: format!("({} more combinations not drawn)", groups.len() - MAX_LINES),
            x: vec![],
            y: vec![],
            color: (150, 150, 150),
            stroke: Stroke::Solid,
        });
    }
    // Values that are not numbers sit at 0, 1, ... under their names.
    let x_ticks = if numeric.is_none() {
        values.iter().enumerate().map(|(i, v)| (i as f64, v.clone())).collect()
    } else {
        Vec::new()
    };
    Panel {
        y_label: axis_label(&metric.name, &metric.unit),
        x_label: axis_label(&table.keys[k], table.key_units.get(k).map_or("", String::as_str)),
        series,
        x_ticks,
        ..Panel::default()
    }
}

/// The last part of a dotted key (`simulation.speed` -> `speed`), for legends.
fn short_key(key: &str) -> &str {
    key.rsplit('.').next().unwrap_or(key)
}

/// The sweep's figures: for each metric with a value in some run, a figure
/// `sweep_<metric>` with a panel per varied key.
pub fn sweep_figures(table: &SweepTable) -> Vec<NamedFigure> {
    table
        .metrics
        .iter()
        .filter(|m| m.values.iter().any(Option::is_some))
        .map(|m| NamedFigure {
            name: format!("sweep_{}", m.name),
            figure: Figure {
                title: format!("{} ({}) over the sweep", m.meaning, m.name),
                x_label: String::new(),
                panels: (0..table.keys.len()).map(|k| panel(table, m, k)).collect(),
            },
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn table() -> SweepTable {
        let mut cases = Vec::new();
        let mut values = Vec::new();
        for speed in [10, 20, 30] {
            for tire in ["linear", "fiala"] {
                cases.push(vec![speed.to_string(), tire.to_string()]);
                values.push(Some(speed as f64 * if tire == "fiala" { 0.9 } else { 1.0 }));
            }
        }
        SweepTable {
            keys: vec!["simulation.speed".into(), "simulation.tmodel".into()],
            key_units: vec!["m/s".into(), String::new()],
            cases,
            metrics: vec![
                SweepMetric { name: "peak_ay".into(), unit: "m/s^2".into(), meaning: "peak".into(), values },
                SweepMetric {
                    name: "r_rise_time".into(),
                    unit: "s".into(),
                    meaning: "rise".into(),
                    values: vec![None; 6],
                },
            ],
        }
    }

    #[test]
    fn each_metric_against_each_key_one_line_per_other_value() {
        let figures = sweep_figures(&table());
        // A metric no run has draws no figure.
        assert_eq!(figures.len(), 1);
        assert_eq!(figures[0].name, "sweep_peak_ay");
        let panels = &figures[0].figure.panels;
        assert_eq!(panels.len(), 2);
        // Each axis carries its key's unit, where it has one.
        assert_eq!(panels[0].x_label, "simulation.speed [m/s]");
        assert_eq!(panels[1].x_label, "simulation.tmodel");
        // Against speed: a line per tire model, in speed order.
        let lines: Vec<&Series> = panels[0].series.iter().filter(|s| s.stroke == Stroke::Solid).collect();
        assert_eq!(lines.len(), 2);
        assert_eq!(lines[0].label, "tmodel = linear");
        assert_eq!(lines[0].x, [10.0, 20.0, 30.0]);
        assert_eq!(lines[1].y, [9.0, 18.0, 27.0]);
        // Against the tire model (not numbers): its values named at 0, 1.
        assert_eq!(panels[1].x_ticks, [(0.0, "linear".to_string()), (1.0, "fiala".to_string())]);
        let lines: Vec<&Series> = panels[1].series.iter().filter(|s| s.stroke == Stroke::Solid).collect();
        assert_eq!(lines.len(), 3);
        assert_eq!(lines[2].x, [0.0, 1.0]);
        assert_eq!(lines[2].y, [30.0, 27.0]);
    }
}
