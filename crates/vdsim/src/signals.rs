//! [`Signals`]: every intermediate value of one evaluation of the loop, and
//! [`SignalField`], the names the history's columns read them by.

use crate::model::{Block, Fault};
use crate::vehicle_model::{Derivatives, State};
use crate::wheel::{PerWheel, Wheel};

/// Every intermediate value of one evaluation of the loop, at one instant.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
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
    /// Sideslip at the CG beta = atan(Uy/Ux), rad.
    pub beta: f64,
}

/// One recordable value of [`Signals`]: what a history column shows.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SignalField {
    /// Forward velocity Ux, m/s.
    Ux,
    /// Lateral velocity Uy, m/s.
    Uy,
    /// Yaw rate r, rad/s.
    R,
    /// East position, m.
    E,
    /// North position, m.
    N,
    /// Heading, rad.
    Psi,
    /// Spin rate of a wheel, rad/s.
    Omega(Wheel),
    /// Steer angle of a wheel, rad.
    Delta(Wheel),
    /// Torque of a wheel, N m.
    Torque(Wheel),
    /// Slip angle of a wheel, rad.
    Alpha(Wheel),
    /// Slip ratio of a wheel.
    Kappa(Wheel),
    /// Normal load of a wheel, N.
    Fz(Wheel),
    /// Longitudinal force of a wheel, N.
    Fx(Wheel),
    /// Lateral force of a wheel, N.
    Fy(Wheel),
    /// dUx/dt, m/s^2.
    DUx,
    /// dUy/dt, m/s^2.
    DUy,
    /// dr/dt, rad/s^2.
    Dr,
    /// Lateral acceleration, m/s^2.
    Ay,
    /// Longitudinal acceleration, m/s^2.
    Ax,
    /// Sideslip angle, rad.
    Beta,
}

impl SignalField {
    /// Index of this field in [`Signals::slots`].
    pub fn slot(self) -> usize {
        let wheel = |base: usize, w: Wheel| base + w.index();
        match self {
            SignalField::Ux => 0,
            SignalField::Uy => 1,
            SignalField::R => 2,
            SignalField::E => 3,
            SignalField::N => 4,
            SignalField::Psi => 5,
            SignalField::Omega(w) => wheel(6, w),
            SignalField::Delta(w) => wheel(10, w),
            SignalField::Torque(w) => wheel(14, w),
            SignalField::Alpha(w) => wheel(18, w),
            SignalField::Kappa(w) => wheel(22, w),
            SignalField::Fz(w) => wheel(26, w),
            SignalField::Fx(w) => wheel(30, w),
            SignalField::Fy(w) => wheel(34, w),
            SignalField::DUx => 38,
            SignalField::DUy => 39,
            SignalField::Dr => 40,
            SignalField::Ay => 41,
            SignalField::Ax => 42,
            SignalField::Beta => 43,
        }
    }
}

impl Signals {
    /// Number of values in [`Signals::slots`].
    pub const SLOTS: usize = 44;

    /// Every value as a flat array, in the order of [`SignalField::slot`].
    #[inline]
    pub fn slots(&self) -> [f64; Self::SLOTS] {
        let s = &self.state;
        let d = &self.derivs;
        let [o0, o1, o2, o3] = s.omega.0;
        let [d0, d1, d2, d3] = self.delta.0;
        let [t0, t1, t2, t3] = self.torque.0;
        let [a0, a1, a2, a3] = self.alpha.0;
        let [k0, k1, k2, k3] = self.kappa.0;
        let [z0, z1, z2, z3] = self.fz.0;
        let [x0, x1, x2, x3] = self.fx.0;
        let [y0, y1, y2, y3] = self.fy.0;
        #[rustfmt::skip]
        let all = [
            s.ux, s.uy, s.r, s.e, s.n, s.psi,
            o0, o1, o2, o3, d0, d1, d2, d3, t0, t1, t2, t3, a0, a1, a2, a3,
            k0, k1, k2, k3, z0, z1, z2, z3, x0, x1, x2, x3, y0, y1, y2, y3,
            d.dux, d.duy, d.dr, self.ay, self.ax, self.beta,
        ];
        all
    }

    /// The value of `field`.
    pub fn get(&self, field: SignalField) -> f64 {
        self.slots()[field.slot()]
    }

    /// The step's blocks in loop order, each with its inputs and outputs and
    /// their units, one line each (the `--trace` view of one evaluation).
    pub fn trace(&self) -> String {
        let wheels = |v: &PerWheel<f64>| {
            Wheel::ALL.iter().map(|&w| format!("{} {:.6e}", w.name(), v[w])).collect::<Vec<_>>().join(", ")
        };
        let s = &self.state;
        [
            format!(
                "  state       Ux = {:.6e} m/s, Uy = {:.6e} m/s, r = {:.6e} rad/s, omega [rad/s]: {}",
                s.ux,
                s.uy,
                s.r,
                wheels(&s.omega)
            ),
            format!("  steering    (t) -> delta [rad]: {}", wheels(&self.delta)),
            format!("  torques     (t) -> T [N m]: {}", wheels(&self.torque)),
            format!(
                "  slips       (state, delta) -> alpha [rad]: {}; kappa: {}",
                wheels(&self.alpha),
                wheels(&self.kappa)
            ),
            format!("  loads       (previous ax, ay) -> Fz [N]: {}", wheels(&self.fz)),
            format!("  tireforces  (alpha, kappa, Fz) -> Fx [N]: {}; Fy [N]: {}", wheels(&self.fx), wheels(&self.fy)),
            format!(
                "  derivs      (state, Fx, Fy, delta, T) -> dUx/dt = {:.6e} m/s^2, dUy/dt = {:.6e} m/s^2, dr/dt = {:.6e} rad/s^2; ax = {:.6e}, ay = {:.6e} m/s^2, beta = {:.6e} rad",
                self.derivs.dux, self.derivs.duy, self.derivs.dr, self.ax, self.ay, self.beta
            ),
        ]
        .join("\n")
    }

    /// The first non-finite value, checked in the order the blocks run, so the
    /// fault names the block that produced it from finite inputs.
    #[inline]
    pub(crate) fn check(&self) -> Result<(), Fault> {
        // Fast path: x * 0 is 0 for finite x and NaN for NaN or +-inf, so the sum
        // of those products is finite exactly when every value is. Four lanes
        // (one per wheel) keep the additions independent.
        let s = &self.state;
        let d = &self.derivs;
        let mut lanes = [0.0f64; 4];
        for v in
            [&s.omega, &self.delta, &self.torque, &self.alpha, &self.kappa, &self.fz, &self.fx, &self.fy, &d.domega]
        {
            for (lane, x) in lanes.iter_mut().zip(v.0) {
                *lane += x * 0.0;
            }
        }
        let scalars = [s.ux, s.uy, s.r, s.e, s.n, s.psi, d.dux, d.duy, d.dr, d.de, d.dn, self.ay, self.ax, self.beta];
        for chunk in scalars.chunks(4) {
            for (lane, &x) in lanes.iter_mut().zip(chunk) {
                *lane += x * 0.0;
            }
        }
        if (lanes[0] + lanes[1] + lanes[2] + lanes[3]).is_finite() {
            return Ok(());
        }
        self.check_each()
    }

    #[cold]
    fn check_each(&self) -> Result<(), Fault> {
        let s = &self.state;
        for (name, v) in [("Ux", s.ux), ("Uy", s.uy), ("r", s.r), ("E", s.e), ("N", s.n), ("psi", s.psi)] {
            check_scalar(Block::Integrate, name, v)?;
        }
        check_wheels(Block::Integrate, "omega", &s.omega)?;
        check_wheels(Block::Steering, "delta", &self.delta)?;
        check_wheels(Block::Torques, "T", &self.torque)?;
        check_wheels(Block::Slips, "alpha", &self.alpha)?;
        check_wheels(Block::Slips, "kappa", &self.kappa)?;
        check_wheels(Block::Loads, "Fz", &self.fz)?;
        check_wheels(Block::Tireforces, "Fx", &self.fx)?;
        check_wheels(Block::Tireforces, "Fy", &self.fy)?;
        let d = &self.derivs;
        for (name, v) in [("dUx_dt", d.dux), ("dUy_dt", d.duy), ("dr_dt", d.dr), ("dE_dt", d.de), ("dN_dt", d.dn)] {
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

fn check_scalar(block: Block, name: &str, value: f64) -> Result<(), Fault> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(Fault { block, quantity: name.to_string(), wheel: None, value, limit: None })
    }
}
