//! Random valid configurations (issue 12): any vehicle model, tire model,
//! integrator, load model, steer mode and torque mode, with parameters in sane
//! ranges, run for a short time behind the guards. Each either runs or fails
//! cleanly (a [`vdsim::SimError`] or a config error naming a key), never
//! panics.

use proptest::prelude::*;
use std::path::Path;
use vdsim::History;
use vdsim_io::Config;

/// The `[driver]` steer part of a config.
fn steer() -> impl Strategy<Value = String> {
    prop_oneof![
        (-8.0..8.0f64, 0.0..0.3f64)
            .prop_map(|(d, t)| format!("steer_mode = \"step\"\ndeltaf_deg = {d}\nsteertime = {t}")),
        (-20.0..20.0f64).prop_map(|r| format!("steer_mode = \"ramp\"\ndeltaramp_deg = {r}\nsteertime = 0.1")),
        (0.0..6.0f64, 0.1..3.0f64)
            .prop_map(|(a, f)| format!("steer_mode = \"sine\"\namplitude_deg = {a}\nfrequency = {f}")),
        (0.0..6.0f64).prop_map(|a| format!(
            "steer_mode = \"data\"\nt_exp = [0.0, 0.2, 0.4, 2.0]\ndelta_exp_deg = [0.0, {a}, {}, 0.0]",
            -a
        )),
        (1.0..8.0f64).prop_map(|a| format!(
            "steer_mode = \"sine_dwell\"\namplitude_deg = {a}\nfrequency = 0.7\ndwell = 0.5\nsteertime = 0.1"
        )),
        (0.01..0.1f64, 5.0..20.0f64, 0..3usize).prop_map(|(k, x, ff)| format!(
            "steer_mode = \"lanekeeping\"\nk_LK = {k}\nx_LA = {x}\nfeedforward = \"{}\"",
            ["none", "kinematic", "fiala"][ff]
        )),
    ]
}

/// The torque part (only with longitudinal states).
fn torque() -> impl Strategy<Value = String> {
    prop_oneof![
        Just("torque_mode = \"none\"".to_string()),
        (-2000.0..1500.0f64).prop_map(|t| format!("torque_mode = \"constant\"\nT_total = {t}\nfront_share = 0.5")),
        (-3500.0..3500.0f64)
            .prop_map(|t| format!("torque_mode = \"step\"\nTf = [{t}, {t}, {t}, {t}]\ntorquetime = 0.2")),
        (500.0..5000.0f64, 0..3usize).prop_map(|(k, d)| format!(
            "torque_mode = \"speed_control\"\nk_speed = {k}\ndrive = \"{}\"",
            ["fwd", "rwd", "awd"][d]
        )),
    ]
}

prop_compose! {
    fn config()(
        m in 600.0..3000.0f64,
        ca in 3e4..3e5f64,
        izz_per_m in 1.0..3.0f64,
        a in 0.9..1.6f64,
        b in 0.9..1.8f64,
        mu in 0.3..1.4f64,
        slide in 0.5..1.0f64,
        vmodel in 0..2usize,
        tmodel in 0..3usize,
        integrator in 0..4usize,
        transfer in any::<bool>(),
        longitudinal in any::<bool>(),
        speed in 3.0..40.0f64,
        dt_exp in -4.0..-2.3f64,
        t_end in 0.2..1.5f64,
        steer in steer(),
        torque in torque(),
        small_angle in any::<bool>(),
    ) -> String {
        let needs_path = steer.contains("lanekeeping") || torque.contains("speed_control");
        let longitudinal = longitudinal || torque.contains("speed_control");
        let mut text = format!(
            "[vehicle]\nm = {m}\nCa = {ca}\nCx = {}\nIzz = {}\nL = {}\na = {a}\nb = {b}\nmu_peak = {mu}\nmu_slide = {}\n\
             d = [1.5, 1.5]\nRe = 0.31\nJw = 1.2\nh = 0.55\nsteering_ratio = 15.0\n\n[simulation]\nvmodel = \"{}\"\n\
             tmodel = \"{}\"\nintegrator = \"{}\"\nloads = \"{}\"\nlongitudinal = {longitudinal}\nspeed = {speed}\n\
             dt = {}\nt_end = {t_end}\nsmall_angle = {small_angle}\n",
            ca / 4.0,
            izz_per_m * m,
            a + b,
            mu * slide,
            ["bike", "fourwheel"][vmodel],
            ["linear", "fiala", "fiala_coupled"][tmodel],
            ["euler", "heun", "rk4", "dopri5"][integrator],
            if transfer { "transfer" } else { "static" },
            10f64.powf(dt_exp),
        );
        if needs_path {
            text.push_str("\n[path]\nshape = \"circle\"\nradius = 80.0\n");
        }
        text.push_str(&format!("\n[driver]\n{steer}\n"));
        if longitudinal {
            text.push_str(&format!("{torque}\n"));
        }
        text
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    #[test]
    fn every_valid_config_runs_or_fails_cleanly(text in config()) {
        let parsed = Config::parse(&text, "random.toml", Path::new("."), "random");
        match parsed {
            // Some combinations are refused by validation (a frequency the
            // step cannot sample, ...): an error that names a key.
            Err(e) => prop_assert!(e.to_string().contains('`'), "{e}\n{text}"),
            Ok(config) => {
                let mut history = History::new();
                let run = vdsim_analysis::stability::run_checked(&config.simulator, &mut history, false);
                if let Some(e) = run.error {
                    prop_assert!(!e.to_string().is_empty());
                } else {
                    prop_assert!(history.len() > 1, "{text}");
                    prop_assert!(history.columns().iter().all(|q| history.column(&q.name).unwrap().iter().all(|v| v.is_finite())));
                }
            }
        }
    }
}
