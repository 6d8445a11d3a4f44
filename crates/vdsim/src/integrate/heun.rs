use super::{Integrator, StepCounts, combine, end_of_step};
use crate::model::{Fault, Frozen, Model};

/// Heun's method (the explicit trapezoid rule), second order:
/// k1 = f(t, x), k2 = f(t + h, x + h k1), x(k+1) = x + h (k1 + k2)/2.
/// Stable where |1 + z + z^2/2| <= 1, z = h lambda.
#[derive(Clone, Debug)]
pub struct Heun {
    x1: Vec<f64>,
    k2: Vec<f64>,
}

impl Heun {
    /// Work space for `n` states.
    pub fn new(n: usize) -> Self {
        Heun { x1: vec![0.0; n], k2: vec![0.0; n] }
    }
}

impl Integrator for Heun {
    fn step<M: Model>(
        &mut self,
        f: &Frozen<'_, M>,
        t: f64,
        h: f64,
        x: &mut [f64],
        k1: &[f64],
        counts: &mut StepCounts,
    ) -> Result<(), Fault> {
        combine(&mut self.x1, x, h, &[(1.0, k1)]);
        f.derivatives(end_of_step(t, h), &self.x1, &mut self.k2)?;
        counts.evaluations += 1;
        let k2 = &self.k2;
        for i in 0..x.len() {
            x[i] += h * 0.5 * (k1[i] + k2[i]);
        }
        Ok(())
    }
}
