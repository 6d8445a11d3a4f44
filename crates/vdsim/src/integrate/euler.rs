use super::Integrator;
use crate::model::{Fault, Model};

/// Forward Euler: x(k+1) = x(k) + h dx/dt(t_k, x(k)). First order: halving the
/// step halves the error. One model evaluation per step, the one recorded.
#[derive(Clone, Copy, Debug, Default)]
pub struct Euler;

impl Integrator for Euler {
    #[inline]
    fn step<M: Model>(&mut self, _model: &M, _t: f64, h: f64, x: &mut [f64], dxdt: &[f64]) -> Result<(), Fault> {
        for (xi, di) in x.iter_mut().zip(dxdt) {
            *xi += h * di;
        }
        Ok(())
    }
}
