use super::{Integrator, StepCounts, combine, end_of_step};
use crate::model::{Fault, Frozen, Model};

/// The classical fourth-order Runge-Kutta method:
/// k1 = f(t, x), k2 = f(t + h/2, x + h k1/2), k3 = f(t + h/2, x + h k2/2),
/// k4 = f(t + h, x + h k3), x(k+1) = x + h (k1 + 2 k2 + 2 k3 + k4)/6.
/// Stable where |1 + z + z^2/2 + z^3/6 + z^4/24| <= 1, z = h lambda.
#[derive(Clone, Debug)]
pub struct Rk4 {
    xs: Vec<f64>,
    k2: Vec<f64>,
    k3: Vec<f64>,
    k4: Vec<f64>,
}

impl Rk4 {
    /// Work space for `n` states.
    pub fn new(n: usize) -> Self {
        Rk4 { xs: vec![0.0; n], k2: vec![0.0; n], k3: vec![0.0; n], k4: vec![0.0; n] }
    }
}

impl Integrator for Rk4 {
    fn step<M: Model>(
        &mut self,
        f: &Frozen<'_, M>,
        t: f64,
        h: f64,
        x: &mut [f64],
        k1: &[f64],
        counts: &mut StepCounts,
    ) -> Result<(), Fault> {
        combine(&mut self.xs, x, h, &[(0.5, k1)]);
        f.derivatives(t + 0.5 * h, &self.xs, &mut self.k2)?;
        combine(&mut self.xs, x, h, &[(0.5, &self.k2)]);
        f.derivatives(t + 0.5 * h, &self.xs, &mut self.k3)?;
        combine(&mut self.xs, x, h, &[(1.0, &self.k3)]);
        f.derivatives(end_of_step(t, h), &self.xs, &mut self.k4)?;
        counts.evaluations += 3;
        let (k2, k3, k4) = (&self.k2, &self.k3, &self.k4);
        for i in 0..x.len() {
            x[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
        Ok(())
    }
}
