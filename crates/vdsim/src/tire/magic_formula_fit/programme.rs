//! [`TestProgramme`]: a tyre test programme's synthetic rig data from a
//! known formula (what the fit's tests and the example data are made of).

use super::*;

/// A tyre test programme as a rig runs it: at each load a pure lateral
/// sweep, a pure longitudinal sweep and a longitudinal sweep at each of the
/// combined slip angles, each of `points` points evenly spaced, with
/// Gaussian noise of standard deviation `noise` times the sweep's peak
/// |force| added to every measured force (a fixed-seed xorshift generator,
/// so a programme gives the same data every time).
#[derive(Clone, Debug, PartialEq)]
pub struct TestProgramme {
    /// The loads, N.
    pub loads: Vec<f64>,
    /// Lateral sweeps from -alpha_max to alpha_max, rad.
    pub alpha_max: f64,
    /// Longitudinal sweeps from -kappa_max to kappa_max.
    pub kappa_max: f64,
    /// The slip angles of the combined sweeps, rad.
    pub combined_alphas: Vec<f64>,
    /// Points per sweep.
    pub points: usize,
    /// Noise as a fraction of each sweep's peak force.
    pub noise: f64,
    /// The generator's seed.
    pub seed: u64,
}

impl TestProgramme {
    /// Loads 0.5, 0.8, 1.1 and 1.4 times FNOMIN, alpha to 15 deg, kappa to
    /// 0.4, combined at -8, -4, -2, 2, 4 and 8 deg, 101 points a sweep,
    /// noise 0.5% of the peak.
    pub fn standard(fnomin: f64) -> Self {
        TestProgramme {
            loads: [0.5, 0.8, 1.1, 1.4].iter().map(|f| f * fnomin).collect(),
            alpha_max: 15f64.to_radians(),
            kappa_max: 0.4,
            combined_alphas: [-8.0, -4.0, -2.0, 2.0, 4.0, 8.0].iter().map(|a: &f64| a.to_radians()).collect(),
            points: 101,
            noise: 0.005,
            seed: 7,
        }
    }

    /// The programme's data from `mf`: rows sweep by sweep (ISO-W, SI).
    pub fn run(&self, mf: &MagicFormula) -> TireTestData {
        let mut state = self.seed.max(1);
        let mut gauss = move || {
            let mut uniform = || {
                state ^= state << 13;
                state ^= state >> 7;
                state ^= state << 17;
                (state >> 11) as f64 / (1u64 << 53) as f64
            };
            let (u1, u2) = (uniform().max(1e-300), uniform());
            (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
        };
        let mut data = TireTestData { fx: Some(Vec::new()), fy: Some(Vec::new()), ..TireTestData::default() };
        let span = |max: f64, i: usize| -max + 2.0 * max * i as f64 / (self.points - 1) as f64;
        for &fz in &self.loads {
            let mut sweeps: Vec<Vec<(f64, f64)>> =
                vec![(0..self.points).map(|i| (span(self.alpha_max, i), 0.0)).collect()];
            sweeps.push((0..self.points).map(|i| (0.0, span(self.kappa_max, i))).collect());
            for &a in &self.combined_alphas {
                sweeps.push((0..self.points).map(|i| (a, span(self.kappa_max, i))).collect());
            }
            for sweep in sweeps {
                let forces: Vec<(f64, f64)> = sweep.iter().map(|&(a, k)| mf.forces(a, k, fz)).collect();
                let peak = forces.iter().fold(0.0f64, |m, f| m.max(f.0.abs()).max(f.1.abs()));
                for (&(a, k), &(fx, fy)) in sweep.iter().zip(&forces) {
                    data.fz.push(fz);
                    data.alpha.push(a);
                    data.kappa.push(k);
                    let (nx, ny) = (gauss(), gauss());
                    data.fx.as_mut().expect("set").push(fx + self.noise * peak * nx);
                    data.fy.as_mut().expect("set").push(fy + self.noise * peak * ny);
                }
            }
        }
        data
    }
}
