//! Figures of a track and of a racing line: the track's edges and centre
//! line with the line coloured by speed, speed and curvature against the
//! line's arc length, and the g-g diagram of the lap with the car's limit.

use crate::figure::{Figure, Panel, Series, Stroke};
use crate::figure_set::NamedFigure;
use vdsim::path::track::Track;
use vdsim_analysis::lap::LapCar;

/// Speed bands' colours, slow to fast (blue to yellow, perceptually ordered).
const BANDS: [(u8, u8, u8); 6] =
    [(68, 1, 84), (65, 68, 135), (42, 120, 142), (34, 168, 132), (122, 209, 81), (253, 231, 37)];

/// The track's edges (black) and its centre line (gray, dashed), sampled
/// every metre or so.
pub fn track_series(track: &Track) -> Vec<Series> {
    let count = (track.length().ceil() as usize).clamp(16, 20_000);
    let stations = track.stations(count);
    let mut edges: [(Vec<f64>, Vec<f64>); 3] = Default::default();
    for st in stations.iter().chain(track.is_closed().then(|| &stations[0])) {
        for (edge, offset) in edges.iter_mut().zip([st.w_left, -st.w_right, 0.0]) {
            let (e, n) = st.offset(offset);
            edge.0.push(e);
            edge.1.push(n);
        }
    }
    let [left, right, centre] = edges;
    vec![
        Series { label: "edges".into(), x: left.0, y: left.1, color: (0, 0, 0), stroke: Stroke::Solid },
        Series { label: String::new(), x: right.0, y: right.1, color: (0, 0, 0), stroke: Stroke::Solid },
        Series {
            label: "centre line".into(),
            x: centre.0,
            y: centre.1,
            color: (150, 150, 150),
            stroke: Stroke::Dashed,
        },
    ]
}

/// The track alone, `title` at the top.
pub fn track_figure(track: &Track, title: &str) -> NamedFigure {
    let panel = Panel {
        y_label: "N [m]".into(),
        x_label: "E [m]".into(),
        series: track_series(track),
        equal_axes: true,
        ..Panel::default()
    };
    NamedFigure {
        name: "track".into(),
        figure: Figure { title: title.into(), x_label: "E [m]".into(), panels: vec![panel] },
    }
}

/// The line's points (E, N) in speed bands of `v` (m/s), one series each.
fn by_speed(east: &[f64], north: &[f64], v: &[f64]) -> Vec<Series> {
    let (lo, hi) = v.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| (a.min(x), b.max(x)));
    let width = ((hi - lo) / BANDS.len() as f64).max(1e-9);
    let band = |x: f64| (((x - lo) / width) as usize).min(BANDS.len() - 1);
    BANDS
        .iter()
        .enumerate()
        .filter_map(|(k, &color)| {
            let (x, y): (Vec<f64>, Vec<f64>) =
                (0..v.len()).filter(|&i| band(v[i]) == k).map(|i| (east[i], north[i])).unzip();
            let (a, b) = (lo + k as f64 * width, lo + (k + 1) as f64 * width);
            (!x.is_empty()).then(|| Series { label: format!("{a:.0}-{b:.0} m/s"), x, y, color, stroke: Stroke::Points })
        })
        .collect()
}

/// What the line figures are drawn from: the line's samples and its lap.
#[derive(Clone, Copy, Debug)]
pub struct LineData<'a> {
    /// Arc length along the line, m.
    pub s: &'a [f64],
    /// East, m.
    pub east: &'a [f64],
    /// North, m.
    pub north: &'a [f64],
    /// Curvature, 1/m.
    pub kappa: &'a [f64],
    /// Speed, m/s.
    pub v: &'a [f64],
    /// Longitudinal acceleration, m/s^2.
    pub ax: &'a [f64],
    /// Lateral acceleration, m/s^2.
    pub ay: &'a [f64],
}

/// The line's figures: `raceline` (the track and the line coloured by
/// speed), `speed` (speed and curvature against s) and `gg` (the lap's
/// accelerations inside `car`'s limit at its slowest and fastest speed).
pub fn raceline_figures(track: &Track, line: &LineData<'_>, car: &LapCar, title: &str) -> Vec<NamedFigure> {
    let mut map = track_series(track);
    map.extend(by_speed(line.east, line.north, line.v));
    let map =
        Panel { y_label: "N [m]".into(), x_label: "E [m]".into(), series: map, equal_axes: true, ..Panel::default() };
    let speed = Panel {
        y_label: "v [m/s]".into(),
        series: vec![Series::reduced("v", line.s, line.v, crate::style::palette(0), Stroke::Solid)],
        hide_legend: true,
        ..Panel::default()
    };
    let curvature = Panel {
        y_label: "K [1/m]".into(),
        series: vec![Series::reduced("K", line.s, line.kappa, crate::style::palette(1), Stroke::Solid)],
        hide_legend: true,
        ..Panel::default()
    };
    let mut gg = vec![Series {
        label: "lap".into(),
        x: line.ay.to_vec(),
        y: line.ax.to_vec(),
        color: crate::style::palette(0),
        stroke: Stroke::Points,
    }];
    let (v_lo, v_hi) = line.v.iter().fold((f64::INFINITY, 0.0f64), |(a, b), &x| (a.min(x), b.max(x)));
    for (k, v) in [v_lo, v_hi].into_iter().enumerate() {
        gg.push(limit(car, v, crate::style::palette(3 + k)));
    }
    let gg = Panel {
        y_label: "ax [m/s^2]".into(),
        x_label: "ay [m/s^2]".into(),
        series: gg,
        equal_axes: true,
        ..Panel::default()
    };
    let named = |name: &str, what: &str, x_label: &str, panels: Vec<Panel>| NamedFigure {
        name: name.into(),
        figure: Figure { title: format!("{title}: {what}"), x_label: x_label.into(), panels },
    };
    vec![
        named("raceline", "the line by speed", "E [m]", vec![map]),
        named("speed", "speed and curvature along the line", "s [m]", vec![speed, curvature]),
        named("gg", "accelerations and the g-g limit", "ay [m/s^2]", vec![gg]),
    ]
}

/// The g-g limit of `car` at speed `v` (m/s) as a closed curve of the net
/// acceleration: min(ax_tire, a_drive) - drag at full drive, -(min(ax_tire,
/// b_max) + drag) at full braking, with ax_tire = ax_max (1 - |ay /
/// ay_max|^e)^(1/e).
fn limit(car: &LapCar, v: f64, color: (u8, u8, u8)) -> Series {
    let (ax_max, ay_max) = car.limits(v);
    let (mut x, mut y) = (vec![], vec![]);
    for k in 0..=200 {
        let ay = ay_max * (-1.0 + 2.0 * k as f64 / 200.0);
        let ax = ax_max * (1.0 - (ay / ay_max).abs().powf(car.exponent)).max(0.0).powf(1.0 / car.exponent);
        x.push(ay);
        y.push(ax.min(car.drive_ax(v)) - car.drag_ax(v));
    }
    for k in (0..=200).rev() {
        let ay = ay_max * (-1.0 + 2.0 * k as f64 / 200.0);
        let ax = ax_max * (1.0 - (ay / ay_max).abs().powf(car.exponent)).max(0.0).powf(1.0 / car.exponent);
        x.push(ay);
        y.push(-(ax.min(car.brake) + car.drag_ax(v)));
    }
    Series { label: format!("limit at {v:.0} m/s"), x, y, color, stroke: Stroke::Solid }
}
