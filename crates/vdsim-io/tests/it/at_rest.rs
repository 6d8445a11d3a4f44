//! Physics at rest: any vehicle model, tire model (the Magic Formula of the
//! example `.tir` file with its shifts among them), integrator, load model
//! and relaxation, a car at rest with no input stays at rest to 1e-9 m/s,
//! and its tires give no force.

use proptest::prelude::*;
use std::path::Path;
use vdsim::History;
use vdsim_io::Config;

fn examples() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples")
}

prop_compose! {
    fn parked()(
        m in 800.0..2500.0f64,
        vmodel in 0..2usize,
        tmodel in 0..4usize,
        integrator in 0..4usize,
        transfer in any::<bool>(),
        relaxation in any::<bool>(),
        small_angle in any::<bool>(),
        steer_deg in prop_oneof![Just(0.0), -10.0..10.0f64],
    ) -> String {
        format!(
            "[vehicle]\nm = {m}\nCa = [85000.0, 85000.0, 70000.0, 70000.0]\nCx = 90000.0\nIzz = {}\nL = 2.709\n\
             a = 1.168\nb = 1.541\nmu_peak = 1.05\nmu_slide = 0.9\nd = [1.5, 1.5]\nRe = 0.31\nJw = 1.2\nh = 0.55\n\
             tir = \"tires/sedan-245-40R18.tir\"\nsigma_alpha = 0.4\nsigma_kappa = 0.2\n\n\
             [simulation]\nvmodel = \"{}\"\ntmodel = \"{}\"\nintegrator = \"{}\"\nloads = \"{}\"\n\
             longitudinal = true\nrelaxation = {relaxation}\nsmall_angle = {small_angle}\ndt = 0.0002\nt_end = 2.0\n\n\
             [initial]\nUx = 0.0\n\n[driver]\nsteer_mode = \"step\"\ndeltaf_deg = {steer_deg}\nsteertime = 0.0\n\
             torque_mode = \"none\"\n",
            2.0 * m,
            ["bike", "fourwheel"][vmodel],
            ["linear", "fiala", "fiala_coupled", "pacejka"][tmodel],
            ["euler", "heun", "rk4", "dopri5"][integrator],
            if transfer { "transfer" } else { "static" },
        )
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    #[test]
    fn a_car_at_rest_with_no_input_stays_at_rest(text in parked()) {
        let config = Config::parse(&text, "parked.toml", &examples(), "parked").map_err(|e| TestCaseError::fail(format!("{e}\n{text}")))?;
        let mut history = History::new();
        let run = vdsim_analysis::stability::run_checked(&config.simulator, &mut history, false);
        prop_assert!(run.error.is_none(), "{:?}\n{text}", run.error);
        for name in ["Ux", "Uy", "r", "E", "N", "omega_lf", "omega_rr", "Fx_lf", "Fy_lf", "Fx_rr", "Fy_rr"] {
            let Some(column) = history.column(name) else { continue };
            let worst = column.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            prop_assert!(worst <= 1e-9, "{name} reaches {worst}\n{text}");
        }
    }
}
