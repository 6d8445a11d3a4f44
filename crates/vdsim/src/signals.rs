//! [`Signals`]: every intermediate value of one evaluation of the loop, and
//! their flat view, which the model's [`Layout`](crate::Layout) reads the
//! history's columns from.

use crate::model::{Block, Fault};
use crate::path::PathCoords;
use crate::state::{BodyRoll, Derivatives, State};
use crate::wheel::{PerWheel, Wheel};
use zerocopy::{FromBytes, Immutable, IntoBytes, KnownLayout};

/// Slots for the values of the driver's controllers (their own states and
/// signals), [`Signals::own`].
pub const OWN_SLOTS: usize = 16;

/// Every intermediate value of one evaluation of the loop, at one instant.
///
/// `#[repr(C)]` and made of `f64` only: [`Signals::flat`] reads it as one
/// array, and a field's slot there is its `offset_of!` in `f64`s
/// ([`slot!`](crate::slot)).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Default, IntoBytes, FromBytes, Immutable, KnownLayout)]
pub struct Signals {
    /// The state the blocks read.
    pub state: State,
    /// Steer angle per wheel, rad.
    pub delta: PerWheel<f64>,
    /// Wheel torque per wheel, N m.
    pub torque: PerWheel<f64>,
    /// Slip angle per wheel, rad.
    pub alpha: PerWheel<f64>,
    /// Slip ratio per wheel, dimensionless.
    pub kappa: PerWheel<f64>,
    /// Normal load per wheel, N.
    pub fz: PerWheel<f64>,
    /// Longitudinal tire force per wheel (wheel frame), N.
    pub fx: PerWheel<f64>,
    /// Lateral tire force per wheel (wheel frame), N.
    pub fy: PerWheel<f64>,
    /// State derivatives.
    pub derivs: Derivatives,
    /// Lateral acceleration ay = dUy/dt + r Ux, m/s^2.
    pub ay: f64,
    /// Longitudinal acceleration ax = dUx/dt - r Uy, m/s^2.
    pub ax: f64,
    /// Sideslip at the CG beta = atan(Uy / max(|Ux|, v_low)), rad.
    pub beta: f64,
    /// Handwheel angle delta_lf times `vehicle.steering_ratio`, rad (0
    /// without a steering ratio).
    pub delta_sw: f64,
    /// Path coordinates (runs with a path; 0 otherwise).
    pub path: PathCoords,
    /// The sprung body's roll (`simulation.body = "roll_static"`; 0
    /// otherwise), the `loads` block's.
    pub body: BodyRoll,
    /// The controllers' own states and signals, in the units the
    /// [`Layout`](crate::Layout) lists for them (unused slots 0).
    pub own: [f64; OWN_SLOTS],
    // Last: without relaxation these repeat `alpha` and `kappa`, and the
    // finite check of each evaluation stops before them.
    /// Kinematic slip angle per wheel, rad, the `slips` block's (equal to
    /// `alpha` without `simulation.relaxation`).
    pub alpha_kin: PerWheel<f64>,
    /// Kinematic slip ratio per wheel, the `slips` block's (equal to
    /// `kappa` without `simulation.relaxation`).
    pub kappa_kin: PerWheel<f64>,
    /// Lagged slip angle per wheel (a state with `simulation.relaxation`;
    /// else the kinematic one), rad.
    pub alpha_t: PerWheel<f64>,
    /// Lagged slip ratio per wheel (a state with `simulation.relaxation`
    /// and longitudinal states; else the kinematic one).
    pub kappa_t: PerWheel<f64>,
}

/// Number of `f64` slots in [`Signals::flat`].
pub const SLOTS: usize = std::mem::size_of::<Signals>() / std::mem::size_of::<f64>();

// Signals is f64s only, with no padding: the flat view covers it exactly.
const _: () = assert!(SLOTS * std::mem::size_of::<f64>() == std::mem::size_of::<Signals>());
const _: () = assert!(std::mem::align_of::<Signals>() == std::mem::align_of::<f64>());

/// The slot of a field of [`Signals`] in [`Signals::flat`]: its offset in
/// `f64`s, computed by the compiler. `slot!(delta.0[1])` is not allowed by
/// `offset_of!`; per-wheel fields take the wheel's index:
/// `slot!(delta) + w.index()`.
#[macro_export]
macro_rules! slot {
    ($($field:tt).+) => {
        ::std::mem::offset_of!($crate::Signals, $($field).+) / ::std::mem::size_of::<f64>()
    };
}

/// Which quantities a model has, for [`Signals::trace`].
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct TraceShape {
    /// Ux, the wheel spins, torques, slip ratios and Fx are states and signals
    /// (`simulation.longitudinal`).
    pub longitudinal: bool,
    /// The tires' slips lag (`simulation.relaxation`).
    pub relaxation: bool,
    /// How the loads block finds Fz (`simulation.loads`), which sets what
    /// its line says it reads.
    pub loads: crate::loads::LoadModel,
}

use crate::display::readable;

/// A per-wheel value for the trace: `lf 1.2, rf ...`.
fn wheels(v: &PerWheel<f64>) -> String {
    Wheel::ALL.iter().map(|&w| format!("{} {}", w.name(), readable(v[w]))).collect::<Vec<_>>().join(", ")
}

impl Signals {
    /// Every value as one flat array of [`SLOTS`] numbers, in field order.
    #[inline(always)]
    pub fn flat(&self) -> &[f64; SLOTS] {
        // Signals is #[repr(C)] and made of f64s only: zerocopy checks, at
        // compile time, that it has no padding and the size and alignment
        // of [f64; SLOTS].
        zerocopy::transmute_ref!(self)
    }

    /// The step's blocks in loop order, each with its inputs and outputs and
    /// their units, one line each (the `--trace` view of one evaluation),
    /// numbers in [`readable`](crate::display::readable) form. Only the
    /// quantities the model has: with `shape.longitudinal` the wheel spins,
    /// torques, slip ratios, Fx and dUx/dt (a lateral model has none, and
    /// the torques block does not run); with `shape.relaxation`, the slips
    /// block's kinematic slips and the relaxation block's lagged ones.
    pub fn trace(&self, shape: TraceShape) -> String {
        let TraceShape { longitudinal, relaxation: _, loads } = shape;
        let mut lines = vec![self.trace_state(longitudinal)];
        lines.push(format!("  steering    (t, state) -> delta [rad]: {}", wheels(&self.delta)));
        if longitudinal {
            lines.push(format!("  torques     (t, state) -> T [N m]: {}", wheels(&self.torque)));
        }
        lines.extend(
            self.trace_slips(shape, &format!("  loads       ({}) -> Fz [N]: {}", loads.inputs(), wheels(&self.fz))),
        );
        let slip_in = if longitudinal { "alpha, kappa, Fz" } else { "alpha, Fz" };
        let fx = if longitudinal { format!("Fx [N]: {}; ", wheels(&self.fx)) } else { String::new() };
        lines.push(format!("  tireforces  ({slip_in}) -> {fx}Fy [N]: {}", wheels(&self.fy)));
        lines.push(self.trace_derivs(longitudinal));
        lines.join("\n")
    }

    /// The trace's state line.
    fn trace_state(&self, longitudinal: bool) -> String {
        let s = &self.state;
        let (uy, r) = (readable(s.uy), readable(s.r));
        if longitudinal {
            format!(
                "  state       Ux = {} m/s, Uy = {uy} m/s, r = {r} rad/s, omega [rad/s]: {}",
                readable(s.ux),
                wheels(&s.omega)
            )
        } else {
            format!("  state       Uy = {uy} m/s, r = {r} rad/s (Ux = {} m/s, an input)", readable(s.ux))
        }
    }

    /// The trace's slips line, `loads` (the loads line) and, with
    /// relaxation, the relaxation line.
    fn trace_slips(&self, shape: TraceShape, loads: &str) -> Vec<String> {
        let TraceShape { longitudinal, relaxation, .. } = shape;
        let kappa = |k: &PerWheel<f64>, name: &str| {
            if longitudinal { format!("; {name}: {}", wheels(k)) } else { String::new() }
        };
        let mut lines = Vec::new();
        if relaxation {
            lines.push(format!(
                "  slips       (state, delta) -> alpha_kin [rad]: {}{}",
                wheels(&self.alpha_kin),
                kappa(&self.kappa_kin, "kappa_kin")
            ));
        } else {
            lines.push(format!(
                "  slips       (state, delta) -> alpha [rad]: {}{}",
                wheels(&self.alpha),
                kappa(&self.kappa, "kappa")
            ));
        }
        lines.push(loads.to_string());
        if relaxation {
            lines.push(format!(
                "  relaxation  (alpha_kin{}, Fz; states alpha_t [rad]: {}{}) -> alpha [rad]: {}{}",
                if longitudinal { ", kappa_kin" } else { "" },
                wheels(&self.alpha_t),
                kappa(&self.kappa_t, "kappa_t"),
                wheels(&self.alpha),
                kappa(&self.kappa, "kappa")
            ));
        }
        lines
    }

    /// The trace's derivs line.
    fn trace_derivs(&self, longitudinal: bool) -> String {
        let d = &self.derivs;
        let (duy, dr, ay, beta) = (readable(d.duy), readable(d.dr), readable(self.ay), readable(self.beta));
        if longitudinal {
            format!(
                "  derivs      (state, Fx, Fy, delta, T) -> dUx/dt = {} m/s^2, dUy/dt = {duy} m/s^2, dr/dt = {dr} rad/s^2; ax = {} m/s^2, ay = {ay} m/s^2, beta = {beta} rad",
                readable(d.dux),
                readable(self.ax)
            )
        } else {
            format!(
                "  derivs      (state, Fy, delta) -> dUy/dt = {duy} m/s^2, dr/dt = {dr} rad/s^2; ay = {ay} m/s^2, beta = {beta} rad"
            )
        }
    }

    /// Whether the first `used` slots of [`Signals::flat`] are all finite.
    ///
    /// Their sum is finite only if every value is (a NaN or an infinity
    /// makes any sum that contains it NaN or infinite), so a finite sum
    /// answers at one addition per value, in four independent lanes (no
    /// dependency chain; it vectorises). Finite values can still add up to
    /// an overflow, so a sum that is not finite is checked value by value.
    #[inline]
    pub(crate) fn all_finite(&self, used: usize) -> bool {
        let values = &self.flat()[..used];
        let mut lanes = [0.0f64; 4];
        let chunks = values.chunks_exact(4);
        let rest: f64 = chunks.remainder().iter().sum();
        for c in chunks {
            for (lane, &x) in lanes.iter_mut().zip(c) {
                *lane += x;
            }
        }
        (lanes[0] + lanes[1] + lanes[2] + lanes[3] + rest).is_finite() || values.iter().all(|x| x.is_finite())
    }

    /// The first non-finite value of the vehicle's blocks, checked in the
    /// order the blocks run, so the fault names the block that produced it
    /// from finite inputs. (The controllers' own values are checked by the
    /// [`Layout`](crate::Layout), which knows their names.)
    #[cold]
    pub(crate) fn first_non_finite(&self) -> Result<(), Fault> {
        let s = &self.state;
        let world = [("Ux", s.ux), ("Uy", s.uy), ("r", s.r), ("E", s.east), ("N", s.north), ("psi", s.psi)];
        for (name, v) in world {
            check_scalar(Block::Integrate, name, v)?;
        }
        check_wheels(Block::Integrate, "omega", &s.omega)?;
        check_wheels(Block::Integrate, "alpha_t", &self.alpha_t)?;
        check_wheels(Block::Integrate, "kappa_t", &self.kappa_t)?;
        let p = &self.path;
        for (name, v) in [("s", p.s), ("e", p.e), ("dpsi", p.dpsi), ("K", p.kappa)] {
            check_scalar(Block::Path, name, v)?;
        }
        check_wheels(Block::Steering, "delta", &self.delta)?;
        check_wheels(Block::Torques, "T", &self.torque)?;
        check_wheels(Block::Slips, "alpha_kin", &self.alpha_kin)?;
        check_wheels(Block::Slips, "kappa_kin", &self.kappa_kin)?;
        check_scalar(Block::Loads, "phi", self.body.phi)?;
        check_scalar(Block::Loads, "dFz_f", self.body.transfer[0])?;
        check_scalar(Block::Loads, "dFz_r", self.body.transfer[1])?;
        check_wheels(Block::Loads, "Fz", &self.fz)?;
        check_wheels(Block::Relaxation, "alpha", &self.alpha)?;
        check_wheels(Block::Relaxation, "kappa", &self.kappa)?;
        check_wheels(Block::Tireforces, "Fx", &self.fx)?;
        check_wheels(Block::Tireforces, "Fy", &self.fy)?;
        let d = &self.derivs;
        let rates = [("dUx_dt", d.dux), ("dUy_dt", d.duy), ("dr_dt", d.dr), ("dE_dt", d.deast), ("dN_dt", d.dnorth)];
        for (name, v) in rates {
            check_scalar(Block::Derivs, name, v)?;
        }
        check_wheels(Block::Derivs, "domega_dt", &d.domega)?;
        check_scalar(Block::Derivs, "ay", self.ay)?;
        check_scalar(Block::Derivs, "ax", self.ax)?;
        check_scalar(Block::Derivs, "beta", self.beta)
    }
}

/// The first non-finite per-wheel value of a block's output.
fn check_wheels(block: Block, base: &str, values: &PerWheel<f64>) -> Result<(), Fault> {
    match values.first_non_finite() {
        None => Ok(()),
        Some(w) => Err(Fault {
            block,
            quantity: format!("{base}_{}", w.name()),
            wheel: Some(w),
            value: values[w],
            limit: None,
        }),
    }
}

/// A fault if `value` is not finite.
pub(crate) fn check_scalar(block: Block, name: &str, value: f64) -> Result<(), Fault> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(Fault { block, quantity: name.to_string(), wheel: None, value, limit: None })
    }
}

#[cfg(test)]
mod tests {
    use super::{SLOTS, Signals};
    use proptest::prelude::*;

    /// A Signals whose flat slots are `values` (the rest 0).
    fn with_slots(values: &[(usize, f64)]) -> Signals {
        let mut flat = [0.0; SLOTS];
        for &(i, v) in values {
            flat[i] = v;
        }
        zerocopy::transmute!(flat)
    }

    #[test]
    fn finite_values_whose_sum_overflows_are_finite() {
        let s = with_slots(&[(0, f64::MAX), (4, f64::MAX), (9, f64::MAX), (13, -f64::MAX)]);
        assert!(s.all_finite(SLOTS));
    }

    #[test]
    fn an_infinity_and_its_opposite_are_caught() {
        let s = with_slots(&[(1, f64::INFINITY), (2, f64::NEG_INFINITY)]);
        assert!(!s.all_finite(SLOTS));
    }

    proptest! {
        #[test]
        fn one_non_finite_value_in_the_used_slots_is_caught_and_none_beyond(
            at in 0..SLOTS,
            bad in prop::sample::select(vec![f64::NAN, f64::INFINITY, f64::NEG_INFINITY]),
            used in 0..=SLOTS,
            fill in prop::collection::vec(-1e300f64..1e300, SLOTS),
        ) {
            let mut values: Vec<(usize, f64)> = fill.into_iter().enumerate().collect();
            values[at].1 = bad;
            prop_assert_eq!(with_slots(&values).all_finite(used), at >= used);
        }
    }
}
