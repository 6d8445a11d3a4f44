//! The standard tests' metrics on signals with known answers, and the
//! sine-with-dwell's A against the linear bicycle's closed form.

use vdsim::analysis::linear::LinearBicycle;
use vdsim::standard::sine_dwell::{SineDwellSettings, amplitudes, find_a, run_metrics, sine_dwell};
use vdsim::{History, Quantity, Simulation, Vehicle};

fn history(columns: &[(&str, Vec<f64>)]) -> History {
    let q = columns.iter().map(|(n, _)| Quantity::new(n, "", "")).collect();
    History::from_columns(q, columns.iter().map(|(_, v)| v.clone()).collect()).unwrap()
}

#[test]
fn the_yaw_ratio_of_a_signal_built_to_thirty_percent() {
    // r: a half sine peaking at 0.5 rad/s at t = 1.0, then decaying so that
    // at COS + 1.0 s (COS = 2.0) it is exactly 0.15 rad/s (30%), at COS + 1.75 s 0.05 (10%).
    let t: Vec<f64> = (0..=5000).map(|k| k as f64 * 1e-3).collect();
    let r: Vec<f64> = t
        .iter()
        .map(|&t| {
            if t < 0.5 {
                0.0
            } else if t < 1.5 {
                0.5 * (std::f64::consts::PI * (t - 0.5)).sin()
            } else if t < 3.0 {
                -0.1 + 0.25 * (t - 1.5) / 1.5 // up to 0.15 at t = 3.0
            } else if t < 3.75 {
                0.15 - 0.1 * (t - 3.0) / 0.75 // 0.05 at t = 3.75
            } else {
                0.05
            }
        })
        .collect();
    // The CG moves 2 m to the left by BOS + 1.07 s (BOS = 0.5), heading along E.
    let e: Vec<f64> = t.iter().map(|&t| 20.0 * t).collect();
    let n: Vec<f64> = t.iter().map(|&t| if t < 0.5 { 0.0 } else { 2.0 * ((t - 0.5) / 1.07).min(1.0) }).collect();
    let psi = vec![0.0; t.len()];
    let h = history(&[("t", t), ("r", r.clone()), ("E", e), ("N", n), ("psi", psi)]);
    let (peak, r1, r175, d) = run_metrics(&h, 1.0, 0.5, 2.0);
    assert!((peak.unwrap() - 0.5).abs() < 1e-6, "{peak:?}");
    assert!((r1.unwrap() - 0.30).abs() < 1e-6, "{r1:?}");
    assert!((r175.unwrap() - 0.10).abs() < 1e-6, "{r175:?}");
    assert!((d.unwrap() - 2.0).abs() < 1e-9, "{d:?}");
    // The same manoeuvre mirrored, measured for a right steer.
    let mirrored: Vec<f64> = r.iter().map(|v| -v).collect();
    let hm = history(&[
        ("t", h.column("t").unwrap().to_vec()),
        ("r", mirrored),
        ("E", h.column("E").unwrap().to_vec()),
        ("N", h.column("N").unwrap().iter().map(|v| -v).collect()),
        ("psi", vec![0.0; 5001]),
    ]);
    let (peak_m, r1_m, _, d_m) = run_metrics(&hm, -1.0, 0.5, 2.0);
    assert_eq!((peak_m, r1_m), (peak, r1));
    assert!((d_m.unwrap() - 2.0).abs() < 1e-9);
}

#[test]
fn the_amplitude_series_follows_the_regulation() {
    let a = 20f64.to_radians();
    let deg: Vec<f64> = amplitudes(a).iter().map(|x| x.to_degrees()).collect();
    assert!((deg[0] - 30.0).abs() < 1e-9 && (deg[1] - 40.0).abs() < 1e-9, "{deg:?}");
    assert!((deg[deg.len() - 1] - 270.0).abs() < 1e-9, "up to 270 deg when 6.5 A is less: {deg:?}");
    let big = amplitudes(60f64.to_radians());
    assert!((big[big.len() - 1].to_degrees() - 300.0).abs() < 1e-9, "capped at 300 deg");
}

#[test]
fn a_equals_the_closed_form_of_the_linear_ramp_response() {
    // delta at 0.3 g on the regression line: 0.3 g / G(0) + rho tau, with
    // G(s) the linear bicycle's ay/delta and tau = -G'(0)/G(0), times the ratio.
    let ratio = 16.0;
    let vehicle = Vehicle { steering_ratio: Some(ratio), ..Vehicle::handout() };
    let settings = SineDwellSettings::default();
    let ux = settings.speed;
    let base = Simulation { small_angle: true, dt: 1e-3, ..Simulation::default() };
    let (a, _) = find_a(&vehicle, &base, &settings).unwrap();
    let lin = LinearBicycle::new(&vehicle, 9.81);
    let (m, b) = lin.matrices(ux);
    let det = m[0][0] * m[1][1] - m[0][1] * m[1][0];
    let inv = |v: [f64; 2]| [(m[1][1] * v[0] - m[0][1] * v[1]) / det, (-m[1][0] * v[0] + m[0][0] * v[1]) / det];
    let x0 = inv(b).map(|v| -v); // -A^-1 B
    let a2b = inv(inv(b)); // A^-2 B
    let g0 = ux * x0[1];
    let g1 = x0[0] - ux * a2b[1];
    let tau = -g1 / g0;
    let rho = settings.ramp_rate / ratio;
    let expected = ratio * (0.3 * 9.81 / g0 + rho * tau);
    let a = a.unwrap();
    assert!(tau > 0.0, "the response lags: tau = {tau}");
    assert!(
        (a - expected).abs() < 0.01 * expected,
        "A = {} deg, closed form {} deg",
        a.to_degrees(),
        expected.to_degrees()
    );
}

#[test]
fn the_linear_bicycle_passes_the_sine_with_dwell() {
    let vehicle = Vehicle { steering_ratio: Some(16.0), ..Vehicle::handout() };
    let result = sine_dwell(&vehicle, &Simulation::default(), &SineDwellSettings::default()).unwrap().unwrap();
    assert!(
        result.pass,
        "{:?}",
        result.runs.iter().map(|r| (r.amplitude.to_degrees(), r.yaw_ratio_1s, r.pass)).collect::<Vec<_>>()
    );
    assert_eq!(result.runs.len() % 2, 0, "both directions");
}

#[test]
fn the_step_steer_finds_four_metres_per_second_squared_and_the_linear_gains() {
    use vdsim::standard::step_steer::{StepSteerSettings, step_steer};
    let vehicle = Vehicle::handout();
    let s = StepSteerSettings::default();
    let result = step_steer(&vehicle, &Simulation::default(), &s).unwrap();
    assert!(result.error.is_none());
    assert!((result.ay_steady - 4.0).abs() < 0.01, "{}", result.ay_steady);
    let lin = LinearBicycle::new(&vehicle, 9.81).steady_gains(s.speed);
    let r_gain = result.gain(&result.r).unwrap();
    assert!((r_gain - lin.yaw_rate).abs() < 0.01 * lin.yaw_rate, "r/delta {r_gain} against {}", lin.yaw_rate);
    let (r, ay) = (result.r.unwrap(), result.ay.unwrap());
    // The yaw rate leads the lateral acceleration; both respond within 0.5 s.
    assert!(r.response_time.unwrap() > 0.0 && r.response_time.unwrap() < 0.5, "{r:?}");
    assert!(ay.response_time.unwrap() > r.response_time.unwrap() * 0.5, "{ay:?}");
    assert!(r.t_peak > result.t50());
}

#[test]
fn the_constant_radius_gradient_is_the_linear_bicycles() {
    use vdsim::standard::constant_radius::{ConstantRadiusSettings, constant_radius};
    let vehicle = Vehicle::handout();
    let settings = ConstantRadiusSettings { v_end: 30.0, ..ConstantRadiusSettings::default() };
    let runs = constant_radius(&vehicle, &Simulation::default(), &settings).unwrap();
    let k_lin = LinearBicycle::new(&vehicle, 9.81).understeer_gradient();
    let (left, right) = (runs[0].understeer_gradient.unwrap(), runs[1].understeer_gradient.unwrap());
    assert!((left - k_lin).abs() < 0.03 * k_lin.abs(), "K = {left} rad/g, linear bicycle {k_lin}");
    assert!((left - right).abs() < 1e-3 * left.abs(), "left {left}, right {right}");
    assert!(runs[0].peak_ay > 8.0, "up to {} m/s^2", runs[0].peak_ay);
}

#[test]
fn the_j_turn_lifts_the_inner_wheels_of_a_tall_car_only() {
    use vdsim::standard::j_turn::{JTurnSettings, first_lift, j_turn};
    use vdsim::{VehicleModel, Wheel};
    // A hand-made history: Fz_rr reaches 0 at t = 0.3, Fz_lf at 0.5.
    let t: Vec<f64> = (0..=10).map(|k| k as f64 * 0.1).collect();
    let fall = |at: f64| t.iter().map(|&x| if x >= at - 1e-9 { 0.0 } else { 1000.0 }).collect::<Vec<_>>();
    let h = history(&[
        ("t", t.clone()),
        ("Fz_lf", fall(0.5)),
        ("Fz_rf", vec![1e3; 11]),
        ("Fz_lr", vec![1e3; 11]),
        ("Fz_rr", fall(0.3)),
    ]);
    let (at, wheel) = first_lift(&h).unwrap();
    assert!((at - 0.3).abs() < 1e-9 && wheel == Wheel::Rr);
    let base = Simulation { vmodel: VehicleModel::FourWheel, tmodel: vdsim::TireModel::Fiala, ..Simulation::default() };
    let low = Vehicle { steering_ratio: Some(16.0), h: Some(0.4), ..Vehicle::handout_full() };
    let tall = Vehicle { h: Some(0.9), ..low.clone() };
    assert!(j_turn(&low, &base, &JTurnSettings::default()).unwrap().lift.is_none());
    let lifted = j_turn(&tall, &base, &JTurnSettings::default()).unwrap().lift.unwrap();
    assert!(matches!(lifted.1, Wheel::Lf | Wheel::Lr), "a left turn lifts a left wheel: {lifted:?}");
}

#[test]
fn experiments_drop_the_configs_path() {
    // A config that follows a path: the handling ramp and the step steer run
    // open loop, without projecting onto (and aborting off) that path.
    let path = std::sync::Arc::new(vdsim::Path::circle(30.0).unwrap());
    let base = Simulation { path: Some(path), ..Simulation::default() };
    let ramp = vdsim::analysis::handling::steer_ramp(&Vehicle::handout(), &base, 1f64.to_radians()).unwrap();
    assert!(ramp.error.is_none() && ramp.history.column("e").is_none(), "{:?}", ramp.error);
    let step = vdsim::standard::step_steer::step_steer(&Vehicle::handout(), &base, &Default::default()).unwrap();
    assert!(step.error.is_none());
}
