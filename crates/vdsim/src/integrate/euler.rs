use super::{Integrator, StepCounts};
use crate::model::{Fault, Frozen, Model};

/// Forward Euler: x(k+1) = x(k) + h f(t_k, x(k)). First order: halving the
/// step halves the error. Stable for an eigenvalue lambda where
/// |1 + h lambda| <= 1. One evaluation per step, the one recorded.
#[derive(Clone, Copy, Debug, Default)]
pub struct Euler;

impl Integrator for Euler {
    #[inline]
    fn step<M: Model>(
        &mut self,
        _f: &Frozen<'_, M>,
        _t: f64,
        h: f64,
        x: &mut [f64],
        dxdt: &[f64],
        _counts: &mut StepCounts,
    ) -> Result<(), Fault> {
        for (xi, di) in x.iter_mut().zip(dxdt) {
            *xi += h * di;
        }
        Ok(())
    }
}
