//! The configuration: defaults, degrees, tables, and every bad input with its
//! message.

use proptest::prelude::*;
use std::path::Path;
use toml::{Table, Value};
use vdsim::{History, Speed, StepSteer, Wheel};
use vdsim_io::config::BUILTIN_TOML;
use vdsim_io::{Config, ConfigError};

fn builtin_table() -> Table {
    BUILTIN_TOML.parse().unwrap()
}

/// The built-in config with `edits` applied: `("section.key", Some(value))` sets
/// (TOML value syntax), `None` removes.
fn with(edits: &[(&str, Option<&str>)]) -> Result<Config, ConfigError> {
    with_base(edits, Path::new("."))
}

fn with_base(edits: &[(&str, Option<&str>)], base: &Path) -> Result<Config, ConfigError> {
    let mut root = builtin_table();
    for (path, value) in edits {
        let (section, key) = path.split_once('.').unwrap_or((path, ""));
        if key.is_empty() {
            match value {
                Some(v) => {
                    root.insert(section.into(), format!("x = {v}").parse::<Table>().unwrap()["x"].clone());
                }
                None => {
                    root.remove(section);
                }
            }
            continue;
        }
        let table =
            root.entry(section.to_string()).or_insert_with(|| Value::Table(Table::new())).as_table_mut().unwrap();
        match value {
            Some(v) => {
                let parsed: Table = format!("x = {v}").parse().unwrap();
                table.insert(key.into(), parsed["x"].clone());
            }
            None => {
                table.remove(key);
            }
        }
    }
    Config::from_table(&root, base, "test")
}

fn err(edits: &[(&str, Option<&str>)]) -> String {
    match with(edits) {
        Ok(_) => panic!("{edits:?} should be rejected"),
        Err(e) => e.to_string(),
    }
}

fn assert_contains(message: &str, parts: &[&str]) {
    for p in parts {
        assert!(message.contains(p), "message {message:?} lacks {p:?}");
    }
}

#[test]
fn the_builtin_is_the_handouts_simulation_one() {
    let c = Config::builtin().unwrap();
    let sim = c.simulator.simulation();
    assert_eq!((sim.dt, sim.t_end, sim.steps()), (0.001, 3.0, 3000));
    assert_eq!(sim.speed, Speed::Constant(20.0));
    let step = c.simulator.driver().steer_as::<StepSteer>().expect("step");
    assert_eq!(step.deltaf, 2f64.to_radians());
    assert_eq!(step.steertime, 0.1);
    assert_eq!(c.simulator.vehicle().ca[Wheel::Lr], 216000.0);
    assert_eq!(c.name, "default");
}

#[test]
fn defaults_are_filled_in_the_resolved_config() {
    let c = with(&[("simulation", None), ("driver.delta0", None), ("driver.steertime", None)]).unwrap();
    let sim = c.resolved["simulation"].as_table().unwrap();
    for key in ["vmodel", "tmodel", "speed", "g", "dt", "t_end", "integrator", "small_angle"] {
        assert!(sim.contains_key(key), "resolved simulation lacks {key}");
    }
    assert_eq!(sim["g"].as_float(), Some(9.81));
    let drv = c.resolved["driver"].as_table().unwrap();
    assert_eq!(drv["delta0"].as_float(), Some(0.0));
    assert_eq!(drv["deltaf"].as_float(), Some(2f64.to_radians()));
    assert!(!drv.contains_key("deltaf_deg"));
    let text = c.resolved_toml();
    assert!(text.contains("steertime = 0.0"), "{text}");
}

#[test]
fn names_are_case_insensitive_and_the_handouts_spellings_work() {
    for name in ["fiala", "fialalat", "fiala_lat", "Fiala_Lat"] {
        let c = with(&[("simulation.tmodel", Some(&format!("\"{name}\"")))]).unwrap();
        assert_eq!(c.simulator.simulation().tmodel, vdsim::TireModel::Fiala);
        assert_eq!(c.resolved["simulation"]["tmodel"].as_str(), Some("fiala"));
    }
}

#[test]
fn unknown_names_list_the_valid_ones() {
    assert_contains(
        &err(&[("simulation.vmodel", Some("\"car\""))]),
        &["`simulation.vmodel` = \"car\" is not a known vehicle model", "valid: bike"],
    );
    assert_contains(
        &err(&[("simulation.tmodel", Some("\"pacejkaa\""))]),
        &["`simulation.tmodel` = \"pacejkaa\"", "tire model", "linear, fiala, fialalat, fiala_lat"],
    );
    assert_contains(
        &err(&[("driver.steer_mode", Some("\"random\""))]),
        &["`driver.steer_mode` = \"random\"", "steer mode", "step, ramp, sine, data"],
    );
    assert_contains(
        &err(&[("simulation.integrator", Some("\"ode45\""))]),
        &["`simulation.integrator` = \"ode45\"", "valid: euler"],
    );
}

#[test]
fn unknown_keys_suggest_the_closest_known_one() {
    assert_contains(
        &err(&[("vehicle.Izzz", Some("1.0"))]),
        &["unknown key `vehicle.Izzz`", "did you mean `vehicle.Izz`?", "m, Izz, L, a, b", "Ca, Cx, mu_peak, mu_slide"],
    );
    assert_contains(
        &err(&[("simulation.t_ned", Some("1.0"))]),
        &["unknown key `simulation.t_ned`", "did you mean `simulation.t_end`?"],
    );
    assert_contains(&err(&[("vehicel", Some("{ m = 1 }"))]), &["unknown key `vehicel`", "did you mean `vehicle`?"]);
    assert_contains(
        &err(&[("driver.deltaramp", Some("0.1"))]),
        &["`driver.deltaramp` is not used by driver.steer_mode = \"step\"", "steer_mode = \"ramp\""],
    );
}

#[test]
fn a_steering_actuator_lags_any_steer_mode_and_its_time_constant_is_checked() {
    let c = with(&[("driver.steer_lag", Some("0.05"))]).unwrap();
    let names: Vec<&str> = c.simulator.layout().column_quantities().iter().map(|q| q.name.as_str()).collect();
    assert!(names.contains(&"delta_act_lf") && names.contains(&"delta_cmd_rr"), "{names:?}");
    assert_eq!(c.simulator.driver().steer_as::<StepSteer>().map(|s| s.steertime), Some(0.1));
    assert_contains(&err(&[("driver.steer_lag", Some("-0.05"))]), &["driver.steer_lag", "-0.05", "> 0"]);
}

#[test]
fn missing_keys_say_who_needs_them() {
    assert_contains(&err(&[("driver.steer_mode", Some("\"data\""))]), &["missing key `driver.t_exp`", "`file`"]);
    assert_contains(&err(&[("vehicle.m", None)]), &["missing key `vehicle.m`", "kg"]);
    assert_contains(&err(&[("driver.deltaf_deg", None)]), &["missing key `driver.deltaf`", "step"]);
    assert_contains(&err(&[("vehicle", None)]), &["missing key `vehicle`"]);
    assert_contains(&err(&[("driver", None)]), &["missing key `driver`"]);
}

#[test]
fn wrong_types_name_the_key_and_the_value() {
    assert_contains(
        &err(&[("vehicle.m", Some("\"heavy\""))]),
        &["`vehicle.m` must be a number, found a string (\"heavy\")"],
    );
    assert_contains(
        &err(&[("simulation.small_angle", Some("1"))]),
        &["`simulation.small_angle` must be true or false"],
    );
    assert_contains(&err(&[("vehicle.Ca", Some("[1.0, \"x\", 1.0, 1.0]"))]), &["`vehicle.Ca[1]` must be a number"]);
    assert_contains(&err(&[("simulation.speed", Some("\"fast\""))]), &["`simulation.speed` must be a number (m/s)"]);
}

#[test]
fn values_the_models_cannot_use() {
    let cases: [(&str, &str, &[&str]); 14] = [
        // Named as written, in degrees (once reported as `driver.deltaf`).
        ("driver.deltaf_deg", "nan", &["`driver.deltaf_deg` = NaN: must be a finite number"]),
        ("simulation.dt", "1e-9", &["= 3000000000 steps; at most 20000000 steps"]),
        ("vehicle.m", "-1.0", &["`vehicle.m` = -1: must be finite and > 0 (kg)"]),
        ("vehicle.m", "nan", &["`vehicle.m` = NaN: must be a finite number"]),
        ("vehicle.Izz", "0", &["`vehicle.Izz` = 0"]),
        ("vehicle.Ca", "[1.0, 1.0, 0.0, 1.0]", &["`vehicle.Ca[lr]` = 0", "N/rad"]),
        ("vehicle.L", "inf", &["`vehicle.L` = inf"]),
        ("simulation.speed", "0.0", &["`simulation.speed` = 0", "m/s"]),
        ("simulation.dt", "-0.001", &["`simulation.dt` = -0.001"]),
        ("simulation.t_end", "0.0001", &["`simulation.t_end` = 0.0001 s is less than `simulation.dt` = 0.001 s"]),
        ("vehicle.L", "2.8", &["`vehicle.a` + `vehicle.b`", "2.709", "`vehicle.L` = 2.8"]),
        ("vehicle.mu_slide", "1.3", &["`vehicle.mu_slide` = 1.3 exceeds `vehicle.mu_peak` = 1.2 on wheel lf"]),
        (
            "vehicle.Ca",
            "[1.0, 2.0, 3.0]",
            &["`vehicle.Ca` must be a number or 4 numbers [lf, rf, lr, rr], found 3 values"],
        ),
        ("simulation.speed", "{ t = [0.0, 1.0], Ux = [20.0, -1.0] }", &["`simulation.speed.Ux` = -1"]),
    ];
    for (key, value, parts) in cases {
        assert_contains(&err(&[(key, Some(value))]), parts);
    }
}

#[test]
fn a_small_wheelbase_mismatch_within_1e_6_is_accepted() {
    assert!(with(&[("vehicle.L", Some("2.7090001"))]).is_ok());
}

#[test]
fn angles_in_degrees() {
    let c = with(&[("driver.deltaf_deg", None), ("driver.deltaf_deg", Some("4")), ("initial.r_deg", Some("10.0"))])
        .unwrap();
    assert_eq!(c.simulator.driver().open_loop_at(1.0).0[Wheel::Lf], 4f64.to_radians());
    assert_eq!(c.simulator.initial().r, 10f64.to_radians());
    assert_contains(
        &err(&[("driver.deltaf", Some("0.1"))]),
        &["`driver.deltaf` and `driver.deltaf_deg` are both given"],
    );
}

fn data_driver(extra: &[(&'static str, Option<&'static str>)]) -> Vec<(&'static str, Option<&'static str>)> {
    let mut e = vec![
        ("driver.steer_mode", Some("\"data\"")),
        ("driver.delta0", None),
        ("driver.deltaf_deg", None),
        ("driver.steertime", None),
    ];
    e.extend_from_slice(extra);
    e
}

#[test]
fn data_mode_interpolates_and_holds_the_end_values() {
    let c = with(&data_driver(&[
        ("driver.t_exp", Some("[0.5, 1.0, 2.0]")),
        ("driver.delta_exp_deg", Some("[0.0, 2.0, 1.0]")),
    ]))
    .unwrap();
    let mut h = History::new();
    c.simulator.run(&mut h).unwrap();
    let (t, d) = (h.column("t").unwrap(), h.column("delta_lf").unwrap());
    for (ti, di) in t.iter().zip(d) {
        let expected = if *ti <= 0.5 {
            0.0
        } else if *ti <= 1.0 {
            2f64.to_radians() * (ti - 0.5) / 0.5
        } else if *ti <= 2.0 {
            2f64.to_radians() + (1f64.to_radians() - 2f64.to_radians()) * (ti - 1.0)
        } else {
            1f64.to_radians()
        };
        assert!((di - expected).abs() < 1e-15, "t {ti}: {di} vs {expected}");
    }
    assert_eq!(h.column("delta_lr").unwrap().iter().copied().fold(0.0, f64::max), 0.0);
}

#[test]
fn bad_data_tables() {
    assert_contains(
        &err(&data_driver(&[("driver.t_exp", Some("[0.0, 1.0, 1.0]")), ("driver.delta_exp", Some("[0.0, 1.0, 2.0]"))])),
        &["`driver.t_exp`", "strictly increase", "sample 2"],
    );
    assert_contains(
        &err(&data_driver(&[("driver.t_exp", Some("[0.0, 1.0, 2.0]")), ("driver.delta_exp", Some("[0.0, 1.0]"))])),
        &["`driver.t_exp`", "3 values", "2"],
    );
    assert_contains(
        &err(&data_driver(&[("driver.t_exp", Some("[0.0]")), ("driver.delta_exp", Some("[0.0]"))])),
        &["at least 2 samples"],
    );
}

#[test]
fn data_mode_from_a_csv_file() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("steer.csv"), "time,angle\n0,0\n1,0.02\n").unwrap();
    let ok = with_base(
        &data_driver(&[
            ("driver.file", Some("\"steer.csv\"")),
            ("driver.t_column", Some("\"time\"")),
            ("driver.delta_column", Some("\"angle\"")),
        ]),
        dir.path(),
    )
    .unwrap();
    assert_eq!(ok.simulator.driver().open_loop_at(0.5).0[Wheel::Lf], 0.01);
    let e = with_base(&data_driver(&[("driver.file", Some("\"steer.csv\""))]), dir.path()).unwrap_err().to_string();
    assert_contains(&e, &["`driver.file`", "no column `t`", "time, angle"]);
    let e = with_base(&data_driver(&[("driver.file", Some("\"nope.csv\""))]), dir.path()).unwrap_err().to_string();
    assert_contains(&e, &["`driver.file`", "cannot read", "nope.csv"]);
    std::fs::write(dir.path().join("bad.csv"), "t,delta\n0,0\n1\n").unwrap();
    let e = with_base(&data_driver(&[("driver.file", Some("\"bad.csv\""))]), dir.path()).unwrap_err().to_string();
    assert_contains(&e, &["bad.csv line 3", "malformed CSV"]);
    let e = with_base(
        &data_driver(&[("driver.file", Some("\"steer.csv\"")), ("driver.t_exp", Some("[0.0, 1.0]"))]),
        dir.path(),
    )
    .unwrap_err()
    .to_string();
    assert_contains(&e, &["`driver.file` and `driver.t_exp` are both given", "either from `file`"]);
}

#[test]
fn speed_table_inline_and_from_csv() {
    let c = with(&[("simulation.speed", Some("{ t = [0.0, 2.0], Ux = [10.0, 30.0] }"))]).unwrap();
    let mut h = History::new();
    c.simulator.run(&mut h).unwrap();
    let (t, ux) = (h.column("t").unwrap(), h.column("Ux").unwrap());
    for (ti, u) in t.iter().zip(ux) {
        let expected = if *ti >= 2.0 { 30.0 } else { 10.0 + 10.0 * ti };
        assert!((u - expected).abs() < 1e-12, "t {ti}: Ux {u}");
    }
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("log.csv"), "time_s,Speed_mps\n0,15\n3,25\n").unwrap();
    let c = with_base(
        &[("simulation.speed", Some("{ file = \"log.csv\", t_column = \"time_s\", column = \"Speed_mps\" }"))],
        dir.path(),
    )
    .unwrap();
    assert_eq!(c.simulator.simulation().speed.value(1.5, 0.0), 20.0);
    assert_contains(&err(&[("simulation.speed", Some("{ t = [0.0, 1.0] }"))]), &["missing key `simulation.speed.Ux`"]);
}

#[test]
fn invalid_toml_is_reported_with_its_position() {
    let e = Config::parse("[vehicle\nm = 1", "my.toml", Path::new("."), "my").unwrap_err().to_string();
    assert_contains(&e, &["my.toml is not valid TOML", "line 1"]);
}

proptest! {
    #[test]
    fn per_wheel_vectors_need_exactly_four_values(values in prop::collection::vec(1.0f64..1e6, 0..8)) {
        let list = format!("[{}]", values.iter().map(|v| format!("{v:?}")).collect::<Vec<_>>().join(", "));
        let result = with(&[("vehicle.Ca", Some(&list))]);
        if values.len() == 4 {
            let c = result.unwrap();
            prop_assert_eq!(c.simulator.vehicle().ca.0.to_vec(), values);
        } else {
            let e = result.unwrap_err().to_string();
            let expected = format!("found {} values", values.len());
            prop_assert!(e.contains(&expected), "{}", e);
        }
    }

    #[test]
    fn degrees_and_radians_give_the_same_angle(deg in -30.0f64..30.0) {
        let a = with(&[("driver.deltaf_deg", Some(&format!("{deg:?}")))]).unwrap();
        let b = with(&[("driver.deltaf_deg", None), ("driver.deltaf", Some(&format!("{:?}", deg.to_radians())))]).unwrap();
        prop_assert_eq!(a.simulator.driver().open_loop_at(1.0), b.simulator.driver().open_loop_at(1.0));
        prop_assert_eq!(a.resolved_toml(), b.resolved_toml());
    }

    #[test]
    fn scalar_per_wheel_values_are_spread_over_the_wheels(mu in 0.1f64..2.0) {
        let c = with(&[("vehicle.mu_peak", Some(&format!("{mu:?}"))), ("vehicle.mu_slide", Some(&format!("{:?}", mu / 2.0)))]).unwrap();
        prop_assert_eq!(c.simulator.vehicle().mu_peak.0, [mu; 4]);
    }
}

#[test]
fn integrator_options() {
    let c = with(&[
        ("simulation.integrator", Some("\"dopri5\"")),
        ("simulation.rtol", Some("1e-8")),
        ("simulation.h_max", Some("0.01")),
        ("simulation.output", Some("\"steps\"")),
    ])
    .unwrap();
    let s = c.simulator.simulation();
    assert_eq!((s.tolerances.rtol, s.tolerances.atol, s.tolerances.h_max), (1e-8, 1e-9, Some(0.01)));
    assert_eq!(s.output, vdsim::OutputMode::Steps);
    let sim = c.resolved["simulation"].as_table().unwrap();
    assert_eq!(sim["atol"].as_float(), Some(1e-9), "the default tolerance is in the resolved config");
    assert_contains(
        &err(&[("simulation.rtol", Some("1e-8"))]),
        &["`simulation.rtol` is not used by simulation.integrator = \"euler\"", "simulation.integrator = \"dopri5\""],
    );
    assert_contains(
        &err(&[("simulation.integrator", Some("\"dopri5\"")), ("simulation.rtol", Some("-1.0"))]),
        &["`simulation.rtol` = -1: must be finite and >= 1e-13"],
    );
    assert_contains(&err(&[("simulation.output", Some("\"all\""))]), &["output mode", "valid: grid, steps"]);
    for name in ["euler", "heun", "rk4", "dopri5"] {
        assert!(with(&[("simulation.integrator", Some(&format!("\"{name}\"")))]).is_ok(), "{name}");
    }
}

const FULL: [(&str, Option<&str>); 4] = [
    ("vehicle.d", Some("[1.5, 1.4]")),
    ("vehicle.Re", Some("0.31")),
    ("vehicle.Jw", Some("1.2")),
    ("vehicle.h", Some("0.55")),
];

fn full(extra: &[(&'static str, Option<&'static str>)]) -> Vec<(&'static str, Option<&'static str>)> {
    let mut e = FULL.to_vec();
    e.extend_from_slice(extra);
    e
}

#[test]
fn models_name_the_parameters_they_need() {
    assert_contains(
        &err(&[("simulation.vmodel", Some("\"fourwheel\""))]),
        &["`vehicle.d` is needed by vmodel = \"fourwheel\"", "track widths"],
    );
    assert_contains(
        &err(&[("simulation.longitudinal", Some("true"))]),
        &["`vehicle.Re` is needed by simulation.longitudinal = true"],
    );
    assert_contains(
        &err(&[("simulation.loads", Some("\"transfer\"")), ("vehicle.d", Some("1.5"))]),
        &["`vehicle.h` is needed by simulation.loads = \"transfer\""],
    );
    assert_contains(&err(&[("simulation.loads", Some("\"dynamic\""))]), &["load model", "valid: static, transfer"]);
    let c = with(&full(&[("simulation.vmodel", Some("\"fourwheel\"")), ("simulation.longitudinal", Some("true"))]))
        .unwrap();
    let v = c.simulator.vehicle();
    assert_eq!((v.d, v.re, v.jw.map(|j| j.0)), (Some([1.5, 1.4]), Some(0.31), Some([1.2; 4])));
    assert_eq!(c.resolved["vehicle"]["d"].as_array().map(Vec::len), Some(2));
}

#[test]
fn torque_modes() {
    use vdsim::{ConstantTorque, PerWheel, StepTorque};
    let long = |extra: &[(&'static str, Option<&'static str>)]| {
        let mut e = full(&[("simulation.longitudinal", Some("true"))]);
        e.extend_from_slice(extra);
        with(&e)
    };
    let c = long(&[("driver.torque_mode", Some("\"constant\"")), ("driver.T", Some("[10, 20, 30, 40]"))]).unwrap();
    assert_eq!(
        c.simulator.driver().torque_as::<ConstantTorque>(),
        Some(&ConstantTorque(PerWheel([10.0, 20.0, 30.0, 40.0])))
    );
    let c = long(&[
        ("driver.torque_mode", Some("\"step\"")),
        ("driver.Tf_total", Some("1000")),
        ("driver.front_share", Some("0.25")),
        ("driver.torquetime", Some("1.5")),
    ])
    .unwrap();
    assert_eq!(
        c.simulator.driver().torque_as::<StepTorque>(),
        Some(&StepTorque { t0: PerWheel::splat(0.0), tf: PerWheel([125.0, 125.0, 375.0, 375.0]), torquetime: 1.5 })
    );
    let c = long(&[
        ("driver.torque_mode", Some("\"data\"")),
        ("driver.torque_t", Some("[0.0, 1.0]")),
        ("driver.torque_T", Some("[[0, 0, 0, 0], [100, 100, 200, 200]]")),
    ])
    .unwrap();
    assert_eq!(c.simulator.driver().open_loop_at(0.5).1, PerWheel([50.0, 50.0, 100.0, 100.0]));
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("tq.csv"), "t,T_lf,T_rf,T_lr,T_rr\n0,0,0,0,0\n2,-100,-100,-50,-50\n").unwrap();
    let mut e = full(&[
        ("simulation.longitudinal", Some("true")),
        ("driver.torque_mode", Some("\"data\"")),
        ("driver.torque_file", Some("\"tq.csv\"")),
    ]);
    e.push(("driver.torque_t_column", Some("\"t\"")));
    let c = with_base(&e, dir.path()).unwrap();
    assert_eq!(c.simulator.driver().open_loop_at(1.0).1, PerWheel([-50.0, -50.0, -25.0, -25.0]));
    // Errors.
    assert_contains(
        &long(&[("driver.torque_mode", Some("\"constant\"")), ("driver.T", Some("1")), ("driver.T_total", Some("4"))])
            .unwrap_err()
            .to_string(),
        &["`driver.T` and `driver.T_total` are both given"],
    );
    assert_contains(
        &long(&[("driver.torque_mode", Some("\"step\""))]).unwrap_err().to_string(),
        &["missing key `driver.Tf`", "torque_mode = \"step\""],
    );
    assert_contains(
        &long(&[
            ("driver.torque_mode", Some("\"constant\"")),
            ("driver.T_total", Some("4")),
            ("driver.front_share", Some("1.5")),
        ])
        .unwrap_err()
        .to_string(),
        &["`driver.front_share` = 1.5: must be between 0 and 1"],
    );
    assert_contains(
        &long(&[("driver.torque_mode", Some("\"boost\""))]).unwrap_err().to_string(),
        &["`driver.torque_mode` = \"boost\" is not a known torque mode; valid: none, constant, step, data"],
    );
    assert_contains(
        &long(&[("driver.Tf", Some("100"))]).unwrap_err().to_string(),
        &[
            "`driver.Tf` is not used by driver.steer_mode = \"step\" and driver.torque_mode = \"none\"",
            "torque_mode = \"step\"",
        ],
    );
    assert_contains(
        &long(&[
            ("driver.torque_mode", Some("\"data\"")),
            ("driver.torque_t", Some("[0.0, 1.0]")),
            ("driver.torque_T", Some("[[1, 2, 3]]")),
        ])
        .unwrap_err()
        .to_string(),
        &["`driver.torque_T[0]` must be a number or 4 numbers [lf, rf, lr, rr], found 3 values"],
    );
}

#[test]
fn initial_longitudinal_state() {
    let c = with(&full(&[
        ("simulation.longitudinal", Some("true")),
        ("initial.Ux", Some("12.0")),
        ("initial.omega", Some("[40, 40, 38, 38]")),
        ("initial.psi_deg", Some("90")),
    ]))
    .unwrap();
    let i = c.simulator.initial();
    assert_eq!((i.ux, i.omega.map(|o| o.0[2]), i.psi), (Some(12.0), Some(38.0), Some(90f64.to_radians())));
    assert_contains(
        &err(&full(&[("simulation.longitudinal", Some("true")), ("initial.omega", Some("-1"))])),
        &["`initial.omega[lf]` = -1: must be finite and >= 0"],
    );
}

#[test]
fn a_key_only_a_model_uses_is_needed_only_by_that_model() {
    // A lateral bicycle runs without Cx: its slip ratios are 0.
    let config = with(&[("vehicle.Cx", None)]).expect("a lateral run needs no Cx");
    let mut h = History::new();
    config.simulator.run(&mut h).unwrap();
    let with_cx = with(&[]).unwrap();
    let mut h2 = History::new();
    with_cx.simulator.run(&mut h2).unwrap();
    assert_eq!(h.column("r"), h2.column("r"), "Cx changes nothing without slip ratios");
    // Slip ratios need it, and the message says who needs it.
    let longitudinal = [
        ("vehicle.Cx", None),
        ("simulation.longitudinal", Some("true")),
        ("vehicle.Re", Some("0.31")),
        ("vehicle.Jw", Some("1.2")),
    ];
    assert_contains(
        &err(&longitudinal),
        &["`vehicle.Cx` is needed by simulation.longitudinal = true", "N per unit slip"],
    );
}

#[test]
fn a_speed_table_with_longitudinal_states_must_be_followed_by_a_speed_controller() {
    let table = Some("{ t = [0.0, 2.0, 4.0], Ux = [22.0, 20.0, 18.0] }");
    let base = [
        ("simulation.speed", table),
        ("simulation.longitudinal", Some("true")),
        ("vehicle.Re", Some("0.31")),
        ("vehicle.Jw", Some("1.2")),
    ];
    assert_contains(
        &err(&base),
        &[
            "`simulation.longitudinal` and `simulation.speed` do not go together",
            "coast",
            "torque_mode = \"speed_control\"",
        ],
    );
    let mut followed = base.to_vec();
    followed.push(("driver.torque_mode", Some("\"speed_control\"")));
    followed.push(("simulation.t_end", Some("4.0")));
    let config = with(&followed).expect("a speed controller follows the table");
    let mut h = History::new();
    config.simulator.run(&mut h).unwrap();
    let ux = h.column("Ux").unwrap();
    assert!((ux[ux.len() - 1] - 18.0).abs() < 0.3, "Ux ends at {}", ux[ux.len() - 1]);
}

#[test]
fn a_run_may_start_and_end_with_its_data() {
    // A log that starts at 5.34 s, sampled every 5 ms, replayed as it is.
    let steer = [
        ("driver.steer_mode", Some("\"data\"")),
        ("driver.deltaf_deg", None),
        ("driver.delta0", None),
        ("driver.steertime", None),
        ("driver.t_exp", Some("[5.34, 5.5, 6.0, 7.34]")),
        ("driver.delta_exp", Some("[0.0, 0.02, 0.02, 0.0]")),
        ("simulation.dt", Some("0.005")),
    ];
    let mut edits = steer.to_vec();
    edits.extend([("simulation.t_start", Some("\"data\"")), ("simulation.t_end", Some("\"data\""))]);
    let config = with(&edits).unwrap();
    let sim = config.simulator.simulation();
    assert_eq!((sim.t_start, sim.t_end), (5.34, 7.34));
    assert_eq!(config.resolved["simulation"]["t_start"].as_float(), Some(5.34));
    assert!(config.simulator.warnings().is_empty());
    let mut h = History::new();
    config.simulator.run(&mut h).unwrap();
    let t = h.column("t").unwrap();
    assert_eq!((t[0], t[1], t.len(), t[t.len() - 1]), (5.34, 5.345, 401, 7.34));
    // The steer starts where the data do: 0 at 5.34, 0.02 from 5.5.
    let delta = h.column("delta_lf").unwrap();
    assert_eq!(delta[0], 0.0);
    assert_eq!(delta[32], 0.02);
    // The same numbers given as numbers.
    let mut numbers = steer.to_vec();
    numbers.extend([("simulation.t_start", Some("5.34")), ("simulation.t_end", Some("7.34"))]);
    let mut h2 = History::new();
    with(&numbers).unwrap().simulator.run(&mut h2).unwrap();
    assert_eq!(h.column("r"), h2.column("r"));
    // Past the end of the data: a warning that says for how long the last value is held.
    let mut past = steer.to_vec();
    past.extend([("simulation.t_start", Some("5.34")), ("simulation.t_end", Some("8.0"))]);
    let warnings = with(&past).unwrap().simulator.warnings();
    assert_eq!(warnings.len(), 1, "{warnings:?}");
    assert_contains(&warnings[0], &["simulation.t_end = 8 s is past the end of", "7.34 s", "held for the last 0.66 s"]);
    // "data" needs a table, and only "data" is a word t_start takes.
    assert_contains(
        &err(&[("simulation.t_start", Some("\"data\""))]),
        &["`simulation.t_start`", "steer_mode = \"step\" has no table"],
    );
    assert_contains(&err(&[("simulation.t_end", Some("\"end\""))]), &["`simulation.t_end`", "\"data\"", "\"end\""]);
    assert_contains(
        &err(&[("simulation.t_start", Some("2.0")), ("simulation.t_end", Some("2.0005"))]),
        &["`simulation.t_end` - `simulation.t_start`", "at least one step long"],
    );
}

#[test]
fn a_rolling_body_is_read_with_its_keys_and_records_its_roll() {
    let body = [
        ("simulation.vmodel", Some("\"fourwheel\"")),
        ("simulation.loads", Some("\"transfer_state\"")),
        ("simulation.body", Some("\"roll_static\"")),
        ("vehicle.h", Some("0.55")),
        ("vehicle.d", Some("[1.5, 1.5]")),
        ("vehicle.K_phi", Some("[90000, 50000]")),
        ("vehicle.h_rc", Some("[0.05, 0.1]")),
    ];
    let config = with(&body).unwrap();
    let v = config.simulator.vehicle();
    assert_eq!((v.roll.k_phi, v.roll.h_rc, v.roll.m_s), (Some([90000.0, 50000.0]), Some([0.05, 0.1]), None));
    assert_eq!(config.simulator.simulation().body, vdsim::BodyModel::RollStatic);
    let names: Vec<&str> = config.simulator.layout().columns().iter().map(|c| c.quantity.name.as_str()).collect();
    assert!(["phi", "dFz_f", "dFz_r"].iter().all(|n| names.contains(n)), "{names:?}");
    assert_eq!(config.resolved["simulation"]["body"].as_str(), Some("roll_static"));
    // A body model the reader does not know, and one without its stiffness.
    let mut bad = body.to_vec();
    bad[2] = ("simulation.body", Some("\"rolling\""));
    assert_contains(&err(&bad), &["simulation.body", "rolling", "rigid", "roll_static", "roll"]);
    // The rolling body, with its damping, inertia, roll steer and start.
    let mut dynamic = body.to_vec();
    dynamic[2] = ("simulation.body", Some("\"roll\""));
    dynamic.extend([
        ("vehicle.C_phi", Some("[4000, 3000]")),
        ("vehicle.Ixx", Some("550")),
        ("vehicle.roll_steer", Some("[-0.1, 0.05]")),
        ("initial.phi_deg", Some("1.0")),
    ]);
    let config = with(&dynamic).unwrap();
    let (v, i) = (config.simulator.vehicle(), config.simulator.initial());
    assert_eq!(
        (v.roll.c_phi, v.roll.ixx, v.roll.ixz, v.roll.roll_steer),
        (Some([4000.0, 3000.0]), Some(550.0), 0.0, [-0.1, 0.05])
    );
    assert!((i.phi - 1f64.to_radians()).abs() < 1e-15);
    let states: Vec<&str> = config.simulator.layout().states().iter().map(|s| s.quantity.name.as_str()).collect();
    assert!(states.ends_with(&["phi", "p"]), "{states:?}");
    let mut undamped = dynamic.clone();
    undamped.retain(|(k, _)| *k != "vehicle.C_phi");
    assert_contains(&err(&undamped), &["vehicle.C_phi", "body = \"roll\"", "N m s/rad"]);
    let mut missing = body.to_vec();
    missing[5] = ("vehicle.K_phi", None);
    assert_contains(&err(&missing), &["vehicle.K_phi", "roll_static", "N m/rad"]);
}

#[test]
fn the_drag_is_drag_or_cda_with_the_air_density_not_both() {
    let c = with(&[("vehicle.CdA", Some("0.7")), ("vehicle.rho_air", Some("1.2"))]).unwrap();
    assert!((c.simulator.vehicle().drag - 0.42).abs() < 1e-12);
    let c = with(&[("vehicle.CdA", Some("0.7"))]).unwrap();
    assert!((c.simulator.vehicle().drag - 0.5 * 1.225 * 0.7).abs() < 1e-12);
    let err = with(&[("vehicle.CdA", Some("0.7")), ("vehicle.drag", Some("0.4"))]).unwrap_err().to_string();
    assert!(err.contains("vehicle.drag") && err.contains("vehicle.CdA") && err.contains("not both"), "{err}");
    let err = with(&[("vehicle.CdA", Some("-1.0"))]).unwrap_err().to_string();
    assert!(err.contains("vehicle.CdA") && err.contains(">= 0"), "{err}");
    let err = with(&[("vehicle.CdA", Some("0.7")), ("vehicle.rho_air", Some("0.0"))]).unwrap_err().to_string();
    assert!(err.contains("vehicle.rho_air"), "{err}");
}

#[test]
fn the_lap_limits_read_their_tables_and_refuse_bad_values() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("ggv.csv"), "# v_mps,ax_max_mps2,ay_max_mps2\n0,12,12\n72,12,11\n").unwrap();
    std::fs::write(dir.path().join("drive.csv"), "# v_mps,ax_max_machines_mps2\n0,5.3\n72,1.5\n").unwrap();
    let c = with_base(
        &[
            ("simulation.ggv", Some("\"ggv.csv\"")),
            ("simulation.drive_limit", Some("\"drive.csv\"")),
            ("simulation.gg_exponent", Some("1.0")),
            ("simulation.P_max", Some("2.3e5")),
        ],
        dir.path(),
    )
    .unwrap();
    let car = c.lap_car();
    assert_eq!(car.limits(36.0), (12.0, 11.5));
    assert!((car.drive.at(36.0) - 3.4).abs() < 1e-12 && car.power == Some(2.3e5) && car.exponent == 1.0);
    let err = with(&[("simulation.gg_exponent", Some("3.0"))]).unwrap_err().to_string();
    assert!(err.contains("simulation.gg_exponent") && err.contains("[1, 2]"), "{err}");
    std::fs::write(dir.path().join("bad.csv"), "# v_mps,ax_max_machines_mps2\n0,5.3\n72,-1\n").unwrap();
    let err = with_base(&[("simulation.drive_limit", Some("\"bad.csv\""))], dir.path()).unwrap_err().to_string();
    assert!(
        err.contains("simulation.drive_limit") && err.contains("ax_max_machines_mps2") && err.contains("-1"),
        "{err}"
    );
}
