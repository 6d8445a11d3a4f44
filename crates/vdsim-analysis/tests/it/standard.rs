//! The standard tests' metrics on signals with known answers, and the
//! sine-with-dwell's A against the linear bicycle's closed form.

use vdsim::{Driver, History, Quantity, Simulation, Vehicle};
use vdsim_analysis::linear::LinearBicycle;
use vdsim_analysis::standard::sine_dwell::{
    SineDwellSettings, amplitudes, criteria_met, double_integral, find_a, run_metrics, sine_dwell,
};

fn history(columns: &[(&str, Vec<f64>)]) -> History {
    let q = columns.iter().map(|(n, _)| Quantity::new(n, "", "")).collect();
    History::from_columns(q, columns.iter().map(|(_, v)| v.clone()).collect()).unwrap()
}

/// A handwheel trace with known events: 0 until 0.5 s, up at 50 deg/s to
/// 50 deg at 1.5 s (BOS, 5 deg, at 0.6 s), down to -50 deg at 2.5 s (the sign
/// changes at 2.0 s), held to 3.0 s, back to 0 at 3.5 s (COS), then 0.
fn handwheel(t: f64) -> f64 {
    let deg = if t < 0.5 {
        0.0
    } else if t < 1.5 {
        50.0 * (t - 0.5)
    } else if t < 2.5 {
        50.0 - 100.0 * (t - 1.5)
    } else if t < 3.0 {
        -50.0
    } else if t < 3.5 {
        -50.0 + 100.0 * (t - 3.0)
    } else {
        0.0
    };
    deg.to_radians()
}

/// A yaw rate whose second lobe peaks at -0.4 rad/s at 2.8 s, then is -0.1
/// rad/s at COS + 1.00 s (4.5 s) and +0.02 at COS + 1.75 s (5.25 s).
fn yaw_rate(t: f64) -> f64 {
    let lerp = |t0: f64, y0: f64, t1: f64, y1: f64| y0 + (y1 - y0) * (t - t0) / (t1 - t0);
    if t < 0.5 {
        0.0
    } else if t < 1.6 {
        lerp(0.5, 0.0, 1.6, 0.3)
    } else if t < 2.8 {
        lerp(1.6, 0.3, 2.8, -0.4)
    } else if t < 4.5 {
        lerp(2.8, -0.4, 4.5, -0.1)
    } else if t < 5.25 {
        lerp(4.5, -0.1, 5.25, 0.02)
    } else {
        0.02
    }
}

#[test]
fn the_rules_events_and_ratios_on_a_built_history() {
    // 49 CFR 571.126 S7.11.6-S7.11.9 on signals whose answers are known: BOS
    // 0.6 s, COS 3.5 s, the peak after the reversal 0.4 rad/s, the ratios
    // -0.1 / -0.4 = +25% and 0.02 / -0.4 = -5%; ay = 3 sin(w (t - 0.5)) from
    // 0.5 s, so the displacement from BOS (velocity and displacement zeroed
    // there) is 3/w [cos(w s) tau - (sin(w (s + tau)) - sin(w s)) / w] with
    // s = BOS - 0.5 and tau = 1.07 s.
    let w = 2.0;
    let t: Vec<f64> = (0..=7000).map(|k| k as f64 * 1e-3).collect();
    let sw: Vec<f64> = t.iter().map(|&x| handwheel(x)).collect();
    let r: Vec<f64> = t.iter().map(|&x| yaw_rate(x)).collect();
    let ay: Vec<f64> = t.iter().map(|&x| if x < 0.5 { 0.0 } else { 3.0 * (w * (x - 0.5)).sin() }).collect();
    // The inertial path: 2 m to the left by BOS + 1.07 s, heading along E.
    let e: Vec<f64> = t.iter().map(|&x| 20.0 * x).collect();
    let n: Vec<f64> = t.iter().map(|&x| if x < 0.6 { 0.0 } else { 2.0 * ((x - 0.6) / 1.07).min(1.0) }).collect();
    let build = |sign: f64| {
        let neg = |v: &[f64]| v.iter().map(|x| sign * x).collect::<Vec<_>>();
        history(&[
            ("t", t.clone()),
            ("delta_sw", neg(&sw)),
            ("r", neg(&r)),
            ("ay", neg(&ay)),
            ("E", e.clone()),
            ("N", neg(&n)),
            ("psi", vec![0.0; t.len()]),
        ])
    };
    let m = run_metrics(&build(1.0), 1.0);
    assert!(m.warnings.is_empty(), "{:?}", m.warnings);
    assert!((m.bos.unwrap() - 0.6).abs() < 1e-9, "{m:?}");
    assert!((m.cos.unwrap() - 3.5).abs() < 1e-9, "{m:?}");
    assert!((m.yaw_rate_peak.unwrap() - 0.4).abs() < 1e-9 && (m.t_yaw_rate_peak.unwrap() - 2.8).abs() < 1e-9);
    assert!((m.yaw_ratio_1s.unwrap() - 0.25).abs() < 1e-9, "{m:?}");
    assert!((m.yaw_ratio_1_75s.unwrap() + 0.05).abs() < 1e-9, "{m:?}");
    let (s, tau) = (0.1, 1.07);
    let exact = 3.0 / w * ((w * s).cos() * tau - ((w * (s + tau)).sin() - (w * s).sin()) / w);
    assert!((m.lateral_displacement.unwrap() - exact).abs() < 1e-6, "{:?} against {exact}", m.lateral_displacement);
    assert!((m.lateral_displacement_inertial.unwrap() - 2.0).abs() < 1e-9);
    // Mirrored: the same numbers for a clockwise first steer.
    assert_eq!(run_metrics(&build(-1.0), -1.0), m);
    // A car that keeps turning the second lobe's way: no peak, no ratio.
    let spinning: Vec<f64> = t.iter().map(|&x| if x < 2.8 { yaw_rate(x) } else { -0.4 - (x - 2.8) }).collect();
    let h = history(&[("t", t.clone()), ("delta_sw", sw.clone()), ("r", spinning), ("ay", ay.clone())]);
    let m = run_metrics(&h, 1.0);
    assert_eq!((m.yaw_rate_peak, m.yaw_ratio_1s), (None, None));
    assert!(m.warnings.iter().any(|w| w.contains("S7.11.8")), "{:?}", m.warnings);
    assert!(!criteria_met(&m, false, 1500.0));
}

#[test]
fn the_double_integral_is_exact_for_a_piecewise_linear_signal() {
    // a = t on [0, 2] sampled at 0, 0.5, ...: from 0.25 to 1.75 the double
    // integral of t with v(0.25) = y(0.25) = 0 is (t^3 - t0^3)/6 - t0^2/2 (t - t0).
    let t: Vec<f64> = (0..=4).map(|k| k as f64 * 0.5).collect();
    let y = double_integral(&t, &t, 0.25, 1.75).unwrap();
    let (t0, t1): (f64, f64) = (0.25, 1.75);
    let exact = (t1.powi(3) - t0.powi(3)) / 6.0 - t0 * t0 / 2.0 * (t1 - t0);
    assert!((y - exact).abs() < 1e-12, "{y} against {exact}");
    assert_eq!(double_integral(&t, &t, 1.0, 1.0), Some(0.0));
    assert_eq!(double_integral(&t, &t, 1.0, 2.5), None);
}

/// The linear bicycle (the handout's equations, small angles) integrated by
/// a plain RK4 at `h` s under the road-wheel steer `delta(t)`: (t, r) samples.
fn linear_bicycle_yaw_rate(v: &Vehicle, ux: f64, delta: impl Fn(f64) -> f64, t_end: f64, h: f64) -> Vec<(f64, f64)> {
    let (cf, cr) = (v.ca.0[0] + v.ca.0[1], v.ca.0[2] + v.ca.0[3]);
    let f = |t: f64, x: [f64; 2]| {
        let (uy, r) = (x[0], x[1]);
        let fyf = -cf * ((uy + v.a * r) / ux - delta(t));
        let fyr = -cr * ((uy - v.b * r) / ux);
        [(fyf + fyr) / v.m - ux * r, (v.a * fyf - v.b * fyr) / v.izz]
    };
    let mut x = [0.0, 0.0];
    let mut out = vec![(0.0, 0.0)];
    let steps = (t_end / h).round() as usize;
    for k in 0..steps {
        let t = k as f64 * h;
        let add = |x: [f64; 2], d: [f64; 2], s: f64| [x[0] + s * d[0], x[1] + s * d[1]];
        let k1 = f(t, x);
        let k2 = f(t + h / 2.0, add(x, k1, h / 2.0));
        let k3 = f(t + h / 2.0, add(x, k2, h / 2.0));
        let k4 = f(t + h, add(x, k3, h));
        x = [0, 1].map(|i| x[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]));
        out.push(((k + 1) as f64 * h, x[1]));
    }
    out
}

#[test]
fn a_lightly_damped_cars_ratios_equal_the_rules_definition_computed_apart() {
    // A stable, lightly damped car (large Izz, low cornering stiffness): its
    // yaw rate swings through zero after COS, so the rule's signed ratio is
    // small and positive where the first-lobe ratio was negative. The rule's
    // numbers computed here apart: the steer's own BOS and COS (closed form),
    // the yaw rate by an RK4 at 10 us, its second-lobe peak by search.
    use vdsim::{Driver, Initial, Simulator, SineDwell, Speed};
    let ratio = 16.0;
    let vehicle = Vehicle {
        izz: 9000.0,
        ca: vdsim::PerWheel([60000.0, 60000.0, 50000.0, 50000.0]),
        steering_ratio: Some(ratio),
        ..Vehicle::handout()
    };
    let (ux, amplitude_sw) = (80.0 / 3.6, 100f64.to_radians());
    let steer = SineDwell { amplitude: amplitude_sw / ratio, frequency: 0.7, dwell: 0.5, steertime: 0.5 };
    let base = Simulation {
        small_angle: true,
        integrator: vdsim::IntegratorKind::Rk4,
        ..Simulation::default().experiment(Speed::Constant(ux), 5.0)
    };
    let sim = Simulator::new(vehicle.clone(), base, Driver::steering(steer), Initial::default()).unwrap();
    let mut h = History::new();
    sim.run(&mut h).unwrap();
    let m = run_metrics(&h, 1.0);
    // Apart: BOS where the sine reaches 5 deg, COS at 0.5 + 1/0.7 + 0.5 s.
    let w = std::f64::consts::TAU * 0.7;
    let bos = 0.5 + (5f64.to_radians() / amplitude_sw).asin() / w;
    let cos = 0.5 + 1.0 / 0.7 + 0.5;
    let samples = linear_bicycle_yaw_rate(&vehicle, ux, |t| steer_angle(&steer, t), 5.0, 1e-5);
    let at = |x: f64| samples[(x / 1e-5).round() as usize].1;
    let reversal = 0.5 + 0.5 / 0.7;
    let peak = samples
        .windows(3)
        .find(|s| s[1].0 > reversal && -s[1].1 > 0.0 && -s[1].1 >= -s[0].1 && -s[1].1 > -s[2].1)
        .map(|s| -s[1].1)
        .unwrap();
    let (want_1, want_175) = (-at(cos + 1.0) / peak, -at(cos + 1.75) / peak);
    assert!((m.bos.unwrap() - bos).abs() < 1e-3, "BOS {:?} against {bos}", m.bos);
    assert!((m.cos.unwrap() - cos).abs() < 1e-3, "COS {:?} against {cos}", m.cos);
    assert!((m.yaw_rate_peak.unwrap() - peak).abs() < 1e-3 * peak, "{:?} against {peak}", m.yaw_rate_peak);
    assert!(want_1 > 0.0, "the rule's ratio at COS + 1 s is positive here: {want_1}");
    assert!((m.yaw_ratio_1s.unwrap() - want_1).abs() < 2e-3, "{:?} against {want_1}", m.yaw_ratio_1s);
    assert!((m.yaw_ratio_1_75s.unwrap() - want_175).abs() < 2e-3, "{:?} against {want_175}", m.yaw_ratio_1_75s);
}

/// The sine with dwell's road-wheel angle, written from S7.9 apart from
/// `SineDwell::angle`: a 0.7 Hz sine, held 0.5 s at its second peak.
fn steer_angle(s: &vdsim::SineDwell, t: f64) -> f64 {
    let (tau, period) = (t - s.steertime, 1.0 / s.frequency);
    let w = std::f64::consts::TAU / period;
    match tau {
        x if x < 0.0 => 0.0,
        x if x < 0.75 * period => s.amplitude * (w * x).sin(),
        x if x < 0.75 * period + s.dwell => -s.amplitude,
        x if x < period + s.dwell => s.amplitude * (w * (x - s.dwell)).sin(),
        _ => 0.0,
    }
}

#[test]
fn a_car_that_spins_fails_the_sine_with_dwell() {
    // Rear grip well below the front's: the car keeps turning the second
    // lobe's way (or leaves the envelope) instead of recovering.
    let vehicle = Vehicle {
        steering_ratio: Some(16.0),
        mu_peak: vdsim::PerWheel([1.2, 1.2, 0.7, 0.7]),
        mu_slide: vdsim::PerWheel([0.8, 0.8, 0.5, 0.5]),
        ..Vehicle::handout()
    };
    let base = Simulation { tmodel: vdsim::TireModel::Fiala, ..Simulation::default() };
    let result = sine_dwell(&vehicle, &base, &SineDwellSettings::default()).unwrap();
    assert!(!result.pass);
    let last = result.runs.last().unwrap();
    assert!(!last.pass && last.metrics.yaw_ratio_1s.is_some_and(|x| x > 0.35), "{:?}", last.metrics);
    for run in &result.runs {
        let ratio = run.metrics.yaw_ratio_1s;
        assert!(!run.pass || ratio.is_some_and(|x| x <= 0.35), "{} deg: {ratio:?}", run.amplitude.to_degrees());
        assert!(ratio.is_none_or(|x| x > -0.5), "no large negative ratio: {ratio:?}");
    }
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
    let (a, _) = find_a(&vehicle, &base, &settings, 1.0).unwrap();
    let (a_right, _) = find_a(&vehicle, &base, &settings, -1.0).unwrap();
    assert!((a.unwrap() - a_right.unwrap()).abs() < 1e-9 * a.unwrap(), "the same A both ways");
    let lin = LinearBicycle::of(&vehicle, &vdsim::Simulation::default()).unwrap();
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
    let result = sine_dwell(&vehicle, &Simulation::default(), &SineDwellSettings::default()).unwrap();
    assert!(
        result.pass,
        "{:?}",
        result.runs.iter().map(|r| (r.amplitude.to_degrees(), r.metrics.yaw_ratio_1s, r.pass)).collect::<Vec<_>>()
    );
    assert_eq!(result.runs.len() % 2, 0, "both directions");
}

#[test]
fn the_step_steer_finds_four_metres_per_second_squared_and_the_linear_gains() {
    use vdsim_analysis::standard::step_steer::{StepSteerSettings, step_steer};
    let vehicle = Vehicle::handout();
    let s = StepSteerSettings::default();
    let result = step_steer(&vehicle, &Simulation::default(), &s).unwrap();
    assert!(result.error.is_none());
    assert!((result.ay_steady - 4.0).abs() < 0.01, "{}", result.ay_steady);
    let lin = LinearBicycle::of(&vehicle, &vdsim::Simulation::default()).unwrap().steady_gains(s.speed);
    let r_gain = result.gain(&result.r).unwrap();
    assert!((r_gain - lin.yaw_rate).abs() < 0.01 * lin.yaw_rate, "r/delta {r_gain} against {}", lin.yaw_rate);
    let (r, ay) = (result.r.unwrap(), result.ay.unwrap());
    // The yaw rate leads the lateral acceleration; both respond within 0.5 s.
    assert!(r.response_time.unwrap() > 0.0 && r.response_time.unwrap() < 0.5, "{r:?}");
    assert!(ay.response_time.unwrap() > r.response_time.unwrap() * 0.5, "{ay:?}");
    assert!(r.t_peak > result.t50());
}

/// The linear bicycle's exact response (matrix exponential of the system
/// with the steer and its rate as states) to a steer that ramps from 0 at
/// `ts` to `delta` at `ts + tr` and holds: (r, ay) at `t`.
fn linear_ramp_response(v: &Vehicle, ux: f64, delta: f64, ts: f64, tr: f64, t: f64) -> (f64, f64) {
    use nalgebra::{Matrix4, Vector4};
    let (cf, cr) = (v.ca.0[0] + v.ca.0[1], v.ca.0[2] + v.ca.0[3]);
    let a11 = -(cf + cr) / (v.m * ux);
    let a12 = -ux - (v.a * cf - v.b * cr) / (v.m * ux);
    let a21 = -(v.a * cf - v.b * cr) / (v.izz * ux);
    let a22 = -(v.a * v.a * cf + v.b * v.b * cr) / (v.izz * ux);
    let (b1, b2) = (cf / v.m, v.a * cf / v.izz);
    #[rustfmt::skip]
    let m = Matrix4::new(
        a11, a12, b1, 0.0,
        a21, a22, b2, 0.0,
        0.0, 0.0, 0.0, 1.0,
        0.0, 0.0, 0.0, 0.0,
    );
    let z = if t <= ts {
        Vector4::zeros()
    } else if t <= ts + tr {
        (m * (t - ts)).exp() * Vector4::new(0.0, 0.0, 0.0, delta / tr)
    } else {
        let z1 = (m * tr).exp() * Vector4::new(0.0, 0.0, 0.0, delta / tr);
        (m * (t - ts - tr)).exp() * Vector4::new(z1[0], z1[1], delta, 0.0)
    };
    let duy = a11 * z[0] + a12 * z[1] + b1 * z[2];
    (z[1], duy + ux * z[1])
}

#[test]
fn iso_7401_response_times_equal_the_linear_bicycles_closed_form() {
    // ISO 7401: times from the 50% point of the steer, to 90% of the steady
    // value measured from before the steer. The closed form's crossing by
    // bisection on the exact response; the test's from its RK4 history.
    use vdsim_analysis::standard::step_steer::{StepSteerSettings, step_steer};
    let vehicle = Vehicle::handout();
    let s = StepSteerSettings::default();
    let base = Simulation { small_angle: true, integrator: vdsim::IntegratorKind::Rk4, ..Simulation::default() };
    let result = step_steer(&vehicle, &base, &s).unwrap();
    let (ux, delta) = (s.speed, result.amplitude);
    let t50 = s.steertime + s.ramp_time / 2.0;
    let response = |t: f64| linear_ramp_response(&vehicle, ux, delta, s.steertime, s.ramp_time, t);
    let steady = response(60.0);
    for (name, m, pick) in [("r", result.r.unwrap(), 0usize), ("ay", result.ay.unwrap(), 1usize)] {
        let y = |t: f64| if pick == 0 { response(t).0 } else { response(t).1 };
        let target = 0.9 * if pick == 0 { steady.0 } else { steady.1 };
        let mut lo = s.steertime;
        while y(lo + 1e-3) < target {
            lo += 1e-3;
        }
        let mut hi = lo + 1e-3;
        for _ in 0..60 {
            let mid = 0.5 * (lo + hi);
            if y(mid) < target { lo = mid } else { hi = mid }
        }
        let exact = lo - t50;
        let got = m.response_time.unwrap();
        assert!((got - exact).abs() < 5e-3 * exact, "{name}: T_R90 {got} s against the closed form's {exact} s");
        assert_eq!(m.initial, 0.0, "{name}: measured from before the steer");
    }
    assert!((result.r.unwrap().steady_state - steady.0).abs() < 1e-3 * steady.0);
}

#[test]
fn a_target_the_vehicle_cannot_reach_is_not_a_result() {
    use vdsim_analysis::standard::TestError;
    use vdsim_analysis::standard::step_steer::{StepSteerSettings, step_steer};
    let slippery = Vehicle {
        mu_peak: vdsim::PerWheel::splat(0.05),
        mu_slide: vdsim::PerWheel::splat(0.05),
        steering_ratio: Some(16.0),
        ..Vehicle::handout()
    };
    let base = Simulation { tmodel: vdsim::TireModel::Fiala, ..Simulation::default() };
    let err = step_steer(&slippery, &base, &StepSteerSettings::default()).unwrap_err();
    assert!(matches!(err, TestError::Unreachable { .. }), "{err}");
    assert!(err.to_string().contains("4 m/s^2") && err.to_string().contains("the most it reached was"), "{err}");
    let err = vdsim_analysis::standard::j_turn::j_turn(&slippery, &base, &Default::default()).unwrap_err();
    assert!(matches!(err, TestError::Unreachable { .. }), "{err}");
    let err = sine_dwell(&slippery, &base, &SineDwellSettings::default()).unwrap_err();
    assert!(err.to_string().contains("0.3 g"), "{err}");
}

#[test]
fn the_constant_radius_gradient_is_the_linear_bicycles() {
    use vdsim_analysis::standard::constant_radius::{ConstantRadiusSettings, constant_radius};
    let vehicle = Vehicle::handout();
    let settings = ConstantRadiusSettings { v_end: 30.0, ..ConstantRadiusSettings::default() };
    let runs = constant_radius(&vehicle, &Simulation::default(), &settings).unwrap();
    let k_lin = LinearBicycle::of(&vehicle, &vdsim::Simulation::default()).unwrap().understeer_gradient();
    let (left, right) = (runs[0].understeer_gradient.unwrap(), runs[1].understeer_gradient.unwrap());
    assert!((left - k_lin).abs() < 0.03 * k_lin.abs(), "K = {left} rad/g, linear bicycle {k_lin}");
    assert!((left - right).abs() < 1e-3 * left.abs(), "left {left}, right {right}");
    assert!(runs[0].peak_ay > 8.0, "up to {} m/s^2", runs[0].peak_ay);
}

#[test]
fn the_j_turn_lifts_the_inner_wheels_of_a_tall_car_only() {
    use vdsim::{VehicleModel, Wheel};
    use vdsim_analysis::standard::j_turn::{JTurnSettings, first_lift, j_turn};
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
    let ramp = vdsim_analysis::handling::steer_ramp(&Vehicle::handout(), &base, 1f64.to_radians()).unwrap();
    assert!(ramp.error.is_none() && ramp.history.column("e").is_none(), "{:?}", ramp.error);
    let step =
        vdsim_analysis::standard::step_steer::step_steer(&Vehicle::handout(), &base, &Default::default()).unwrap();
    assert!(step.error.is_none());
}

/// The handout's car with a body: 1.8 m wide, 4.6 m long, centred on the CG.
fn handout_with_body() -> Vehicle {
    Vehicle { width: Some(1.8), length: Some(4.6), ..Vehicle::handout() }
}

#[test]
fn the_handout_car_passes_iso_3888_at_60_kph_within_a_fifth_of_the_courses_bound() {
    use vdsim::path::lane_change::LaneChange;
    use vdsim_analysis::standard::lane_change::{LaneChangeSettings, lane_change};
    let vehicle = handout_with_body();
    let base = Simulation { tmodel: vdsim::TireModel::Fiala, ..Simulation::default() };
    let driver = Driver::steering(vdsim::StepSteer { delta0: 0.0, deltaf: 0.0, steertime: 0.0 });
    for course in [LaneChange::Iso3888Part2, LaneChange::Iso3888Part1] {
        let r = lane_change(&vehicle, &base, &driver, course, 60.0 / 3.6, &LaneChangeSettings::default()).unwrap();
        assert!(r.at_speed.pass(), "{}: {} cones at 60 km/h", course.name(), r.at_speed.cones_hit);
        let (fastest, bound) = (r.fastest_pass.unwrap(), r.speed_bound);
        assert!(fastest >= 0.8 * bound && fastest < bound, "{}: {fastest} m/s of {bound}", course.name());
        // The bound: the tires' grip on the least peak curvature.
        assert!((r.speed_bound - (r.lateral_grip / r.bound_curvature).sqrt()).abs() < 1e-12);
        assert!(r.lateral_grip > 0.8 * 9.81 && r.lateral_grip < 1.2 * 9.81, "{}", r.lateral_grip);
    }
}

#[test]
fn the_drivers_line_keeps_the_body_off_every_cone() {
    // The body driven exactly along the line, heading turned from the line's
    // tangent by the sideslip the line allowed for: no cone inside it, on
    // either course, at either end of the speed range.
    use vdsim::path::lane_change::LaneChange;
    use vdsim_analysis::path_tracking::PathTracking;
    use vdsim_analysis::standard::lane_change::{LaneChangeSettings, driver_line};
    let vehicle = Vehicle { front_overhang: Some(0.95), ..handout_with_body() };
    for course in [LaneChange::Iso3888Part2, LaneChange::Iso3888Part1] {
        for kph in [20.0, 60.0, 100.0] {
            let speed = kph / 3.6;
            let model = vdsim_analysis::linear::LinearBicycle::of(&vehicle, &vdsim::Simulation::default()).unwrap();
            let (path, _) = driver_line(&vehicle, &model, course, &LaneChangeSettings::default(), speed).unwrap();
            let c_beta = model.sideslip_per_curvature(speed);
            let n = (path.length() / 0.05) as usize;
            let points: Vec<_> = (0..=n).map(|k| path.at(k as f64 * 0.05)).collect();
            let col = |f: &dyn Fn(&vdsim::PathPoint) -> f64| points.iter().map(f).collect::<Vec<f64>>();
            let h = history(&[
                ("t", col(&|p| p.s / speed)),
                ("s", col(&|p| p.s)),
                ("e", vec![0.0; n + 1]),
                ("dpsi", vec![0.0; n + 1]),
                ("E", col(&|p| p.east)),
                ("N", col(&|p| p.north)),
                ("psi", col(&|p| p.psi - c_beta * p.kappa)),
            ]);
            let tracking = PathTracking::of(&h, &path, &vehicle, true).unwrap();
            assert_eq!(tracking.cones_hit, Some(0), "{} at {kph} km/h", course.name());
        }
    }
}

/// The linear bicycle's transfer functions r/delta and ay/delta at `f` Hz,
/// from its equations (small angles) by a complex 2x2 solve apart from the
/// library: x = (i w I - A)^-1 B, r = x_1, ay = (A x + B)_0 + Ux x_1.
fn bicycle_transfer(v: &Vehicle, ux: f64, f: f64) -> (nalgebra::Complex<f64>, nalgebra::Complex<f64>) {
    use nalgebra::{Complex, Matrix2, Vector2};
    let (cf, cr) = (v.ca.0[0] + v.ca.0[1], v.ca.0[2] + v.ca.0[3]);
    let a = Matrix2::new(
        -(cf + cr) / (v.m * ux),
        -ux - (v.a * cf - v.b * cr) / (v.m * ux),
        -(v.a * cf - v.b * cr) / (v.izz * ux),
        -(v.a * v.a * cf + v.b * v.b * cr) / (v.izz * ux),
    );
    let b = Vector2::new(cf / v.m, v.a * cf / v.izz);
    let iw = Complex::new(0.0, std::f64::consts::TAU * f);
    let m = Matrix2::from_diagonal_element(iw) - a.map(Complex::from);
    let x = m.lu().solve(&b.map(Complex::from)).unwrap();
    let duy = iw * x[0];
    (x[1], duy + x[1] * ux)
}

#[test]
fn the_frequency_response_of_the_linear_bicycle_is_its_transfer_function() {
    use vdsim_analysis::standard::frequency_response::{FrequencyResponseSettings, frequency_response};
    let vehicle = Vehicle::handout();
    let s = FrequencyResponseSettings::default();
    let base = Simulation { small_angle: true, integrator: vdsim::IntegratorKind::Rk4, ..Simulation::default() };
    let result = frequency_response(&vehicle, &base, &s).unwrap();
    assert!(
        result.error.is_none() && result.warnings.iter().all(|w| !w.contains("died away")),
        "{:?}",
        result.warnings
    );
    assert!(result.points.last().unwrap().f >= 3.0);
    for p in &result.points {
        let (r, ay) = bicycle_transfer(&vehicle, s.speed, p.f);
        let d = |got: f64, want: f64| (got - want).abs() / want;
        assert!(d(p.r_gain, r.norm()) < 0.01, "{} Hz: |r/delta| {} against {}", p.f, p.r_gain, r.norm());
        assert!(d(p.ay_gain, ay.norm()) < 0.01, "{} Hz: |ay/delta| {} against {}", p.f, p.ay_gain, ay.norm());
        let phase = |got: f64, want: nalgebra::Complex<f64>| {
            let diff = (got.to_radians() - want.arg()).rem_euclid(std::f64::consts::TAU);
            diff.min(std::f64::consts::TAU - diff).to_degrees()
        };
        assert!(phase(p.r_phase, r) < 1.0, "{} Hz: r phase {} against {}", p.f, p.r_phase, r.arg().to_degrees());
        assert!(phase(p.ay_phase, ay) < 1.0, "{} Hz: ay phase {} against {}", p.f, p.ay_phase, ay.arg().to_degrees());
    }
    let (r1, ay1) = bicycle_transfer(&vehicle, s.speed, 1.0);
    assert!((result.r_lag_1hz.unwrap() + r1.arg().to_degrees()).abs() < 1.0);
    assert!((result.ay_lag_1hz.unwrap() + ay1.arg().to_degrees()).abs() < 1.0);
    // The steady gain: the transfer function at 0.1 Hz, within 1% of the
    // closed form's DC value as well.
    let (r0, _) = bicycle_transfer(&vehicle, s.speed, 1e-9);
    assert!((result.steady_gain_r.unwrap() - r0.norm()).abs() < 0.01 * r0.norm());
}
