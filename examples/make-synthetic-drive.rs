//! Makes `examples/synthetic-drive.mat`, the log of `synthetic-drive.toml`:
//!
//! ```sh
//! cargo run --release -p vdsim-io --example make-synthetic-drive
//! ```
//!
//! It runs `synthetic-drive-source.toml` (the car with its true cornering
//! stiffnesses), samples every 10 ms the road-wheel steer, the speed, the
//! yaw rate and the lateral acceleration, adds to the two measured channels
//! noise that is correlated in time (AR(1), lag-1 correlation 0.99 at
//! 10 ms, as a logger's drift and the model's own errors are: standard
//! deviations 0.003 rad/s and 0.08 m/s^2) from a fixed seed, and writes a
//! compressed Level 5 MAT-file with one vector per channel, as the course's
//! logs are. Not copied data: run it again and the file is the same.

use std::path::Path;

fn main() {
    let examples = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples");
    let config = vdsim_io::Config::load(&examples.join("synthetic-drive-source.toml")).expect("the source config");
    let mut history = vdsim::History::new();
    config.simulator.run(&mut history).expect("the source run");
    let column = |name: &str| history.column(name).unwrap_or_else(|| panic!("no column {name}"));
    let (t, delta, ux, r, ay) = (column("t"), column("delta_lf"), column("Ux"), column("r"), column("ay"));
    // Every other 5 ms row: 10 ms samples.
    let every = |v: &[f64]| v.iter().step_by(2).copied().collect::<Vec<f64>>();
    let (t, delta, ux) = (every(t), every(delta), every(ux));
    let mut noise = Ar1::new(0.99, 0x5eed_1e55_c0ff_ee00);
    let r: Vec<f64> = every(r).into_iter().map(|v| v + 0.003 * noise.next()).collect();
    let ay: Vec<f64> = every(ay).into_iter().map(|v| v + 0.08 * noise.next_second()).collect();
    let out = examples.join("synthetic-drive.mat");
    let columns: [(&str, &[f64]); 5] =
        [("time_s", &t), ("deltaRoadwheels_rad", &delta), ("vx_mps", &ux), ("r_radps", &r), ("ay_mps2", &ay)];
    vdsim_io::table_mat::write_mat_columns(&out, &columns, true).expect("the MAT-file");
    println!("wrote {} ({} samples)", out.display(), t.len());
}

/// Two independent AR(1) series of unit variance: x_k = rho x_{k-1} +
/// sqrt(1 - rho^2) e_k with e standard normal (a xorshift generator, Box-Muller).
struct Ar1 {
    rho: f64,
    state: u64,
    x: [f64; 2],
}

impl Ar1 {
    fn new(rho: f64, seed: u64) -> Self {
        Ar1 { rho, state: seed, x: [0.0; 2] }
    }

    fn gauss(&mut self) -> f64 {
        let mut uniform = || {
            self.state ^= self.state << 13;
            self.state ^= self.state >> 7;
            self.state ^= self.state << 17;
            (self.state >> 11) as f64 / (1u64 << 53) as f64
        };
        let (u1, u2) = (uniform().max(1e-300), uniform());
        (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
    }

    fn step(&mut self, k: usize) -> f64 {
        let e = self.gauss();
        self.x[k] = self.rho * self.x[k] + (1.0 - self.rho * self.rho).sqrt() * e;
        self.x[k]
    }

    /// The next value of the first series.
    fn next(&mut self) -> f64 {
        self.step(0)
    }

    /// The next value of the second series.
    fn next_second(&mut self) -> f64 {
        self.step(1)
    }
}
