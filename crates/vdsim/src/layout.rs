//! [`Layout`]: the one table of a model's quantities, built from what the
//! configuration enables.
//!
//! The table lists the states (name, unit, meaning, and the role each plays:
//! which field of the [`State`] it is, or which controller owns it) and the
//! recorded columns (name, unit, meaning, and the slot of [`Signals`] each is
//! read from). Everything that lists states or columns reads it: the state
//! vector, the history's columns, `vdsim explain`, the trace, the stability
//! checks and the summary. Indices into the state vector are looked up in the
//! table once, when it is built; nothing else knows an offset.
//!
//! Adding a state or a signal is one entry in [`Layout::new`].

use crate::control::Own;
use crate::model::{Block, Fault};
use crate::params::{Driver, Initial, ParamError, Simulation, Vehicle};
use crate::quantity::Quantity;
use crate::signals::{OWN_SLOTS, Signals};
use crate::slot;
use crate::state::{Derivatives, Slip, State};
use crate::tire::relaxation::SlipRates;
use crate::wheel::{PerWheel, Wheel};
use std::ops::Range;

/// What a state is: a field of the vehicle [`State`], or one of a
/// controller's own states.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StateRole {
    /// Lateral velocity Uy, m/s.
    Uy,
    /// Yaw rate r, rad/s.
    R,
    /// Forward velocity Ux, m/s (longitudinal runs).
    Ux,
    /// Spin rate of a wheel, rad/s (longitudinal runs); kept >= 0.
    Omega(Wheel),
    /// East position E, m.
    East,
    /// North position N, m.
    North,
    /// Heading psi, rad.
    Psi,
    /// The steering controller's own state number `i`.
    Steering(usize),
    /// The torque controller's own state number `i`.
    Torque(usize),
    /// Path coordinate s, m (`simulation.path_states`).
    PathS,
    /// Lateral error e, m (`simulation.path_states`).
    PathE,
    /// Heading error dpsi, rad (`simulation.path_states`).
    PathDpsi,
    /// The slip angle a wheel's tire sees, rad (`simulation.relaxation`).
    SlipAngle(Wheel),
    /// The slip ratio a wheel's tire sees (`simulation.relaxation` with
    /// longitudinal states).
    SlipRatio(Wheel),
}

/// One state of the table.
#[derive(Clone, Debug, PartialEq)]
pub struct StateEntry {
    /// Name, unit and meaning.
    pub quantity: Quantity,
    /// What it is.
    pub role: StateRole,
}

/// One recorded column of the table (after `t`).
#[derive(Clone, Debug, PartialEq)]
pub struct Column {
    /// Name, unit and meaning.
    pub quantity: Quantity,
    /// Where its value is in [`Signals::flat`].
    pub slot: usize,
}

/// Positions in the state vector of the vehicle's states, looked up in the
/// table.
#[derive(Clone, Copy, Debug, PartialEq)]
struct StateIndex {
    uy: usize,
    r: usize,
    ux: Option<usize>,
    omega: Option<PerWheel<usize>>,
    east: usize,
    north: usize,
    psi: usize,
    /// s, e, dpsi as states (`simulation.path_states`).
    path: Option<[usize; 3]>,
    /// The lagged slip angles and slip ratios (`simulation.relaxation`).
    slip_angle: Option<PerWheel<usize>>,
    slip_ratio: Option<PerWheel<usize>>,
}

/// Where the controllers' own values are: states in the state vector, and
/// states and signals in [`Signals::own`].
#[derive(Clone, Debug, PartialEq, Default)]
struct OwnLayout {
    steer_x: Range<usize>,
    torque_x: Range<usize>,
    /// In `own`: steering states, steering signals, torque states, torque
    /// signals, one after the other.
    steer_states: Range<usize>,
    steer_signals: Range<usize>,
    torque_states: Range<usize>,
    torque_signals: Range<usize>,
    /// Every own value's slot in `own`, block and name, in slot order.
    names: Vec<(usize, Block, String)>,
}

/// The table of a model's states and recorded columns.
#[derive(Clone, Debug, PartialEq)]
pub struct Layout {
    states: Vec<StateEntry>,
    state_quantities: Vec<Quantity>,
    columns: Vec<Column>,
    column_quantities: Vec<Quantity>,
    slots: crate::Slots,
    index: StateIndex,
    own: OwnLayout,
    /// Slots of [`Signals::flat`] the finite check reads: the vehicle's and
    /// the controllers' (and, with relaxation, every slot).
    used_slots: usize,
    /// Which blocks and quantities `--trace` shows.
    trace_shape: crate::signals::TraceShape,
}

/// The states every model has, then those of longitudinal runs, then the
/// world frame: [Uy, r, (Ux, omega x4), E, N, psi].
fn vehicle_states(simulation: &Simulation) -> Vec<StateEntry> {
    let entry = |role, name: &str, unit, what: &str| StateEntry { quantity: Quantity::new(name, unit, what), role };
    let mut states = vec![
        entry(StateRole::Uy, "Uy", "m/s", "lateral velocity in the body frame, positive left"),
        entry(StateRole::R, "r", "rad/s", "yaw rate, positive counter-clockwise from above"),
    ];
    if simulation.longitudinal {
        states.push(entry(StateRole::Ux, "Ux", "m/s", "forward velocity in the body frame"));
        for (q, w) in Quantity::per_wheel("omega", "rad/s", "wheel spin rate").into_iter().zip(Wheel::ALL) {
            states.push(StateEntry { quantity: q, role: StateRole::Omega(w) });
        }
    }
    states.push(entry(StateRole::East, "E", "m", "east position of the CG in the world frame"));
    states.push(entry(StateRole::North, "N", "m", "north position of the CG in the world frame"));
    states.push(entry(StateRole::Psi, "psi", "rad", "heading, counter-clockwise from the E axis"));
    if simulation.path_states && simulation.path.is_some() {
        states.push(entry(StateRole::PathS, "s", "m", "arc length along the path"));
        states.push(entry(StateRole::PathE, "e", "m", "lateral error from the path, positive left of it"));
        states.push(entry(StateRole::PathDpsi, "dpsi", "rad", "heading error, psi - psi_path"));
    }
    if simulation.relaxation {
        let what = "lagged slip angle, following alpha_kin over sigma_alpha";
        for (q, w) in Quantity::per_wheel("alpha_t", "rad", what).into_iter().zip(Wheel::ALL) {
            states.push(StateEntry { quantity: q, role: StateRole::SlipAngle(w) });
        }
        if simulation.longitudinal {
            let what = "lagged slip ratio, following kappa_kin over sigma_kappa";
            for (q, w) in Quantity::per_wheel("kappa_t", "1", what).into_iter().zip(Wheel::ALL) {
                states.push(StateEntry { quantity: q, role: StateRole::SlipRatio(w) });
            }
        }
    }
    states
}

/// The vehicle's recorded columns: the bicycle issue's first (Uy, r, delta,
/// alpha, Fz, Fy, dUy_dt, dr_dt, Ux, ay, beta), then E, N, psi, then for
/// longitudinal runs omega, kappa, T, Fx per wheel, dUx_dt and ax.
fn vehicle_columns(simulation: &Simulation) -> Vec<Column> {
    let mut cols = Vec::new();
    let scalar = |cols: &mut Vec<Column>, name: &str, unit, what: &str, slot| {
        cols.push(Column { quantity: Quantity::new(name, unit, what), slot });
    };
    let per_wheel = |cols: &mut Vec<Column>, base: &str, unit, what: &str, first: usize| {
        for (q, w) in Quantity::per_wheel(base, unit, what).into_iter().zip(Wheel::ALL) {
            cols.push(Column { quantity: q, slot: first + w.index() });
        }
    };
    scalar(&mut cols, "Uy", "m/s", "lateral velocity in the body frame, positive left", slot!(state.uy));
    scalar(&mut cols, "r", "rad/s", "yaw rate, positive counter-clockwise from above", slot!(state.r));
    per_wheel(&mut cols, "delta", "rad", "road-wheel steer angle", slot!(delta));
    let alpha_meaning = if simulation.relaxation { "slip angle the tire sees (lagged)" } else { "tire slip angle" };
    per_wheel(&mut cols, "alpha", "rad", alpha_meaning, slot!(alpha));
    per_wheel(&mut cols, "Fz", "N", "normal load", slot!(fz));
    per_wheel(&mut cols, "Fy", "N", "lateral tire force in the wheel frame", slot!(fy));
    let ux_meaning = if simulation.longitudinal { "forward velocity (state)" } else { "forward velocity (input)" };
    scalar(&mut cols, "dUy_dt", "m/s^2", "time derivative of Uy", slot!(derivs.duy));
    scalar(&mut cols, "dr_dt", "rad/s^2", "time derivative of r", slot!(derivs.dr));
    scalar(&mut cols, "Ux", "m/s", ux_meaning, slot!(state.ux));
    scalar(&mut cols, "ay", "m/s^2", "lateral acceleration, dUy/dt + r Ux", slot!(ay));
    scalar(&mut cols, "beta", "rad", "sideslip angle at the CG, atan(Uy/max(Ux, v_low))", slot!(beta));
    scalar(&mut cols, "E", "m", "east position of the CG in the world frame", slot!(state.east));
    scalar(&mut cols, "N", "m", "north position of the CG in the world frame", slot!(state.north));
    scalar(&mut cols, "psi", "rad", "heading, counter-clockwise from the E axis", slot!(state.psi));
    if simulation.longitudinal {
        per_wheel(&mut cols, "omega", "rad/s", "wheel spin rate", slot!(state.omega));
        let kappa_meaning =
            if simulation.relaxation { "slip ratio the tire sees (lagged)" } else { "longitudinal slip ratio" };
        per_wheel(&mut cols, "kappa", "1", kappa_meaning, slot!(kappa));
        per_wheel(&mut cols, "T", "N m", "wheel torque, positive driving", slot!(torque));
        per_wheel(&mut cols, "Fx", "N", "longitudinal tire force in the wheel frame", slot!(fx));
        scalar(&mut cols, "dUx_dt", "m/s^2", "time derivative of Ux", slot!(derivs.dux));
        scalar(&mut cols, "ax", "m/s^2", "longitudinal acceleration, dUx/dt - r Uy", slot!(ax));
    } else if simulation.loads.transfers() {
        // The held speed's ax, which the load transfer uses.
        scalar(&mut cols, "ax", "m/s^2", "longitudinal acceleration at the held speed, -r Uy", slot!(ax));
    }
    if simulation.path.is_some() {
        scalar(&mut cols, "s", "m", "arc length of the CG's projection onto the path", slot!(path.s));
        scalar(&mut cols, "e", "m", "lateral error from the path, positive left of it", slot!(path.e));
        scalar(&mut cols, "dpsi", "rad", "heading error, psi - psi_path", slot!(path.dpsi));
        scalar(&mut cols, "K", "1/m", "the path's curvature at s", slot!(path.kappa));
    }
    if simulation.relaxation {
        per_wheel(&mut cols, "alpha_kin", "rad", "kinematic slip angle (the slips block's)", slot!(alpha_kin));
        per_wheel(&mut cols, "alpha_t", "rad", "lagged slip angle (state)", slot!(alpha_t));
        if simulation.longitudinal {
            per_wheel(&mut cols, "kappa_kin", "1", "kinematic slip ratio (the slips block's)", slot!(kappa_kin));
            per_wheel(&mut cols, "kappa_t", "1", "lagged slip ratio (state)", slot!(kappa_t));
        }
    }
    cols
}

/// The controllers' own states (appended to `states`) and the slots of their
/// states and signals in [`Signals::own`] (appended to `columns`).
fn controller_entries(
    driver: &Driver,
    states: &mut Vec<StateEntry>,
    columns: &mut Vec<Column>,
) -> Result<OwnLayout, ParamError> {
    let mut own = OwnLayout::default();
    let mut next = 0;
    let mut take = |list: Vec<Quantity>, block: Block, columns: &mut Vec<Column>, names: &mut Vec<_>| {
        let range = next..next + list.len();
        for (k, q) in list.into_iter().enumerate() {
            names.push((next + k, block, q.name.clone()));
            columns.push(Column { quantity: q, slot: slot!(own) + next + k });
        }
        next = range.end;
        range
    };
    let (steer_states, torque_states) = (driver.steer.states(), driver.torque.states());
    let first = states.len();
    own.steer_x = first..first + steer_states.len();
    own.torque_x = own.steer_x.end..own.steer_x.end + torque_states.len();
    let roles = (0..steer_states.len()).map(StateRole::Steering).chain((0..torque_states.len()).map(StateRole::Torque));
    for (q, role) in steer_states.iter().chain(&torque_states).cloned().zip(roles) {
        states.push(StateEntry { quantity: q, role });
    }
    let mut names = Vec::new();
    own.steer_states = take(steer_states, Block::Integrate, columns, &mut names);
    own.steer_signals = take(driver.steer.signals(), Block::Steering, columns, &mut names);
    own.torque_states = take(torque_states, Block::Integrate, columns, &mut names);
    own.torque_signals = take(driver.torque.signals(), Block::Torques, columns, &mut names);
    if next > OWN_SLOTS {
        return Err(ParamError::Controller(format!(
            "the steering and torque controllers have {next} own states and signals together; at most {OWN_SLOTS} fit"
        )));
    }
    own.names = names;
    Ok(own)
}

impl Layout {
    /// The table of a run of `vehicle` in `simulation` driven by `driver`:
    /// the vehicle's states and columns (the handwheel angle with a steering
    /// ratio), then the controllers' own. Fails if a
    /// controller's quantity repeats a name or they need more than
    /// [`OWN_SLOTS`] values.
    pub fn new(simulation: &Simulation, vehicle: &Vehicle, driver: &Driver) -> Result<Self, ParamError> {
        let mut states = vehicle_states(simulation);
        let mut columns = vehicle_columns(simulation);
        if vehicle.steering_ratio.is_some() {
            let q = Quantity::new("delta_sw", "rad", "handwheel angle, delta_lf times the steering ratio");
            columns.push(Column { quantity: q, slot: slot!(delta_sw) });
        }
        let own = controller_entries(driver, &mut states, &mut columns)?;
        for (i, c) in columns.iter().enumerate() {
            let name = &c.quantity.name;
            if name == "t" || name == "h" || columns[..i].iter().any(|d| &d.quantity.name == name) {
                return Err(ParamError::Controller(format!("a controller's column `{name}` repeats a column name")));
            }
        }
        let find = |role| states.iter().position(|s| s.role == role);
        let required = |role| find(role).expect("every model has Uy, r, E, N and psi");
        let per_wheel =
            |role: fn(Wheel) -> StateRole| find(role(Wheel::Lf)).map(|_| PerWheel::from_fn(|w| required(role(w))));
        let omega = per_wheel(StateRole::Omega);
        let index = StateIndex {
            uy: required(StateRole::Uy),
            r: required(StateRole::R),
            ux: find(StateRole::Ux),
            omega,
            east: required(StateRole::East),
            north: required(StateRole::North),
            psi: required(StateRole::Psi),
            path: match (find(StateRole::PathS), find(StateRole::PathE), find(StateRole::PathDpsi)) {
                (Some(s), Some(e), Some(d)) => Some([s, e, d]),
                _ => None,
            },
            slip_angle: per_wheel(StateRole::SlipAngle),
            slip_ratio: per_wheel(StateRole::SlipRatio),
        };
        let slots = crate::Slots::new(columns.iter().map(|c| c.slot).collect(), crate::signals::SLOTS)
            .expect("every column's slot inside Signals");
        Ok(Layout {
            state_quantities: states.iter().map(|s| s.quantity.clone()).collect(),
            column_quantities: columns.iter().map(|c| c.quantity.clone()).collect(),
            slots,
            states,
            columns,
            index,
            // The relaxation's slips come after the controllers' slots.
            used_slots: if simulation.relaxation { crate::signals::SLOTS } else { slot!(own) + own.names.len() },
            own,
            trace_shape: crate::signals::TraceShape {
                longitudinal: simulation.longitudinal,
                relaxation: simulation.relaxation,
                loads: simulation.loads,
            },
        })
    }

    /// The states, in state-vector order.
    pub fn states(&self) -> &[StateEntry] {
        &self.states
    }

    /// Names and units of the states, in state-vector order.
    pub fn state_quantities(&self) -> &[Quantity] {
        &self.state_quantities
    }

    /// The recorded columns after `t`, in order.
    pub fn columns(&self) -> &[Column] {
        &self.columns
    }

    /// Names and units of the recorded columns after `t`, in order.
    pub fn column_quantities(&self) -> &[Quantity] {
        &self.column_quantities
    }

    /// Number of states.
    pub fn len(&self) -> usize {
        self.states.len()
    }

    /// Always false: every model has states.
    pub fn is_empty(&self) -> bool {
        self.states.is_empty()
    }

    /// The block-facing [`State`] from the state vector `x` and the speed
    /// input `ux_input` (m/s; used when Ux is not a state). A wheel spin below
    /// zero reads as 0 (a braked wheel locks, it does not turn backwards).
    #[inline(always)]
    pub fn state(&self, x: &[f64], ux_input: f64) -> State {
        let ix = &self.index;
        State {
            ux: ix.ux.map_or(ux_input, |i| x[i]),
            uy: x[ix.uy],
            r: x[ix.r],
            omega: ix.omega.map_or(PerWheel::splat(0.0), |o| PerWheel::from_fn(|w| x[o[w]].max(0.0))),
            east: x[ix.east],
            north: x[ix.north],
            psi: x[ix.psi],
        }
    }

    /// The world pose (E, N, psi) in `x` (m, m, rad), read from the state
    /// vector itself.
    #[inline(always)]
    pub fn pose(&self, x: &[f64]) -> (f64, f64, f64) {
        (x[self.index.east], x[self.index.north], x[self.index.psi])
    }

    /// The path coordinates held as states (`simulation.path_states`): s
    /// (m, unwrapped), e (m), dpsi (rad); None when they are projections.
    #[inline(always)]
    pub fn path_states(&self, x: &[f64]) -> Option<[f64; 3]> {
        self.index.path.map(|[s, e, d]| [x[s], x[e], x[d]])
    }

    /// Writes the path coordinates' rates (s', e', dpsi') into `dxdt`, when
    /// they are states.
    #[inline(always)]
    pub fn write_path_rates(&self, rates: (f64, f64, f64), dxdt: &mut [f64]) {
        if let Some([s, e, d]) = self.index.path {
            (dxdt[s], dxdt[e], dxdt[d]) = rates;
        }
    }

    /// The slips the tires see, held as states (`simulation.relaxation`):
    /// alpha_t (rad) and kappa_t per wheel (kappa_t 0 without longitudinal
    /// states); None when the tires see the kinematic slips.
    #[inline(always)]
    pub fn lagged_slips(&self, x: &[f64]) -> Option<Slip> {
        let alpha = self.index.slip_angle?;
        let kappa = self.index.slip_ratio.map_or(PerWheel::splat(0.0), |k| k.map(|_, i| x[i]));
        Some(Slip { alpha: alpha.map(|_, i| x[i]), kappa })
    }

    /// Writes the lagged slips' rates into `dxdt` (`simulation.relaxation`).
    #[inline(always)]
    pub fn write_slip_rates(&self, rates: &SlipRates, dxdt: &mut [f64]) {
        if let Some(a) = self.index.slip_angle {
            for w in Wheel::ALL {
                dxdt[a[w]] = rates.alpha[w];
            }
        }
        if let Some(k) = self.index.slip_ratio {
            for w in Wheel::ALL {
                dxdt[k[w]] = rates.kappa[w];
            }
        }
    }

    /// Sets the lagged slips in `x` to `slip` (a run starts with the tires
    /// at their kinematic slips).
    pub fn set_lagged_slips(&self, slip: &Slip, x: &mut [f64]) {
        if let Some(a) = self.index.slip_angle {
            for w in Wheel::ALL {
                x[a[w]] = slip.alpha[w];
            }
        }
        if let Some(k) = self.index.slip_ratio {
            for w in Wheel::ALL {
                x[k[w]] = slip.kappa[w];
            }
        }
    }

    /// Ux of `state`: its state Ux in a longitudinal run, else `input` (m/s).
    #[inline(always)]
    pub fn ux_input(&self, state: &State, input: f64) -> f64 {
        if self.index.ux.is_some() { state.ux } else { input }
    }

    /// Writes the vehicle's derivatives `d` into `dxdt` (the controllers
    /// write their own states' derivatives).
    #[inline(always)]
    pub fn write_derivatives(&self, d: &Derivatives, dxdt: &mut [f64]) {
        let ix = &self.index;
        dxdt[ix.uy] = d.duy;
        dxdt[ix.r] = d.dr;
        if let Some(i) = ix.ux {
            dxdt[i] = d.dux;
        }
        if let Some(o) = ix.omega {
            for w in Wheel::ALL {
                dxdt[o[w]] = d.domega[w];
            }
        }
        dxdt[ix.east] = d.deast;
        dxdt[ix.north] = d.dnorth;
        dxdt[ix.psi] = d.dpsi;
    }

    /// The controllers' parts of one evaluation: clears the slots of `own`
    /// the controllers use, copies their states from `x` into theirs (to be
    /// recorded) and hands each controller its states, derivatives and
    /// signal slots. Slots no controller uses are left as they are (0 in a
    /// [`Signals::default`], and no evaluation writes them).
    #[inline(always)]
    pub fn controller_parts<'a>(
        &self,
        x: &'a [f64],
        dxdt: &'a mut [f64],
        own: &'a mut [f64; OWN_SLOTS],
    ) -> (Own<'a>, Own<'a>) {
        let o = &self.own;
        if o.names.is_empty() {
            // Controllers without states or signals (most of them): nothing to cut.
            let none = || Own { x: &[], dxdt: &mut [], signals: &mut [] };
            return (none(), none());
        }
        own[..o.names.len()].fill(0.0);
        own[o.steer_states.clone()].copy_from_slice(&x[o.steer_x.clone()]);
        own[o.torque_states.clone()].copy_from_slice(&x[o.torque_x.clone()]);
        let (d_steer, d_torque) = dxdt.split_at_mut(o.torque_x.start);
        let (s_steer, s_torque) = own.split_at_mut(o.torque_states.end);
        let steer = Own {
            x: &x[o.steer_x.clone()],
            dxdt: &mut d_steer[o.steer_x.clone()],
            signals: &mut s_steer[o.steer_signals.clone()],
        };
        let torque = Own {
            x: &x[o.torque_x.clone()],
            dxdt: &mut d_torque[..o.torque_x.len()],
            signals: &mut s_torque[..o.torque_signals.len()],
        };
        (steer, torque)
    }

    /// The initial state vector: `initial`, with Ux defaulting to the speed
    /// at t = 0, the wheels rolling freely at omega = Ux / Re, the pose to the
    /// path's start (or the origin), and each controller's states as it sets
    /// them.
    pub fn initial_state(
        &self,
        initial: &Initial,
        simulation: &Simulation,
        vehicle: &Vehicle,
        driver: &Driver,
        x: &mut [f64],
    ) {
        let ux = initial.ux.unwrap_or_else(|| simulation.speed.value(simulation.t_start, 0.0));
        let rolling = ux.max(0.0) / vehicle.re.unwrap_or(1.0);
        let start = simulation.path.as_ref().map_or((0.0, 0.0, 0.0), |p| p.start());
        let pose = (initial.east.unwrap_or(start.0), initial.north.unwrap_or(start.1), initial.psi.unwrap_or(start.2));
        let coords = simulation
            .path
            .as_ref()
            .map_or_else(Default::default, |p| p.coordinates(pose.0, pose.1, pose.2, p.nearest_global(pose.0, pose.1)));
        for (i, s) in self.states.iter().enumerate() {
            x[i] = match s.role {
                StateRole::Uy => initial.uy,
                StateRole::R => initial.r,
                StateRole::Ux => ux,
                StateRole::Omega(w) => initial.omega.map_or(rolling, |o| o[w]),
                StateRole::East => pose.0,
                StateRole::North => pose.1,
                StateRole::Psi => pose.2,
                StateRole::PathS => coords.s,
                StateRole::PathE => coords.e,
                StateRole::PathDpsi => coords.dpsi,
                StateRole::SlipAngle(_) | StateRole::SlipRatio(_) => 0.0, // then the kinematic slips
                StateRole::Steering(_) | StateRole::Torque(_) => 0.0,
            };
        }
        driver.steer.initial_state(&mut x[self.own.steer_x.clone()]);
        driver.torque.initial_state(&mut x[self.own.torque_x.clone()]);
    }

    /// Keeps `x` admissible after a step: wheel spins and the forward speed
    /// stay >= 0 (the models drive forwards: a braked wheel locks, it does
    /// not turn backwards, and a car braked to rest stays there instead of
    /// creeping back by the integrator's overshoot), and the velocities
    /// (Uy, r, Ux, omega) that have decayed below [`REST`] are snapped to 0,
    /// so that a car at rest is at rest, not at 1e-167 m/s with every later
    /// step on denormal numbers.
    #[inline(always)]
    pub fn project(&self, x: &mut [f64]) {
        let snap = |v: &mut f64| {
            if v.abs() < REST {
                *v = 0.0;
            }
        };
        snap(&mut x[self.index.uy]);
        snap(&mut x[self.index.r]);
        if let Some(u) = self.index.ux {
            x[u] = x[u].max(0.0);
            snap(&mut x[u]);
        }
        if let Some(o) = self.index.omega {
            for w in Wheel::ALL {
                let v = &mut x[o[w]];
                *v = v.max(0.0);
                snap(v);
            }
        }
    }

    /// The wheel spins in `x` as they are (rad/s; the blocks read them
    /// through [`Layout::state`] as max(omega, 0)), or 0 without them.
    pub fn omega(&self, x: &[f64]) -> PerWheel<f64> {
        self.index.omega.map_or(PerWheel::splat(0.0), |o| PerWheel::from_fn(|w| x[o[w]]))
    }

    /// Indices of the states held at a bound at `x`: locked wheels.
    pub fn held_states(&self, x: &[f64]) -> Vec<usize> {
        self.index.omega.map_or(Vec::new(), |o| o.0.into_iter().filter(|&i| x[i] <= 0.0).collect())
    }

    /// Writes the values of [`Layout::columns`] for `signals` into `out`.
    #[inline(always)]
    pub fn write_row(&self, signals: &Signals, out: &mut [f64]) {
        self.slots.gather(signals.flat(), out);
    }

    /// The slot of [`Signals::flat`] each column reads, in column order.
    pub fn column_slots(&self) -> &crate::Slots {
        &self.slots
    }

    /// The `--trace` view of one evaluation: [`Signals::trace`], with each
    /// controller's own states and signals (name, value, unit, from the table)
    /// after its block's line.
    pub fn trace(&self, signals: &Signals) -> String {
        let own = |block: Block| -> Option<String> {
            let parts: Vec<String> = self
                .own
                .names
                .iter()
                .filter(|(k, b, _)| {
                    *b == block || (*b == Block::Integrate && self.own_block_of_state(*k) == Some(block))
                })
                .map(|(k, _, name)| {
                    let unit = self.columns.iter().find(|c| &c.quantity.name == name).map_or("", |c| c.quantity.unit);
                    format!("{name} = {} {unit}", crate::display::readable(signals.own[*k]))
                })
                .collect();
            (!parts.is_empty()).then(|| format!("              own: {}", parts.join(", ")))
        };
        let mut lines: Vec<String> = Vec::new();
        for line in signals.trace(self.trace_shape).lines() {
            lines.push(line.to_string());
            let block = match line.split_whitespace().next() {
                Some("steering") => Block::Steering,
                Some("torques") => Block::Torques,
                _ => continue,
            };
            lines.extend(own(block));
        }
        lines.join("\n")
    }

    /// The controller (its block) owning the own slot `k` that holds a state.
    fn own_block_of_state(&self, k: usize) -> Option<Block> {
        if self.own.steer_states.contains(&k) {
            Some(Block::Steering)
        } else if self.own.torque_states.contains(&k) {
            Some(Block::Torques)
        } else {
            None
        }
    }

    /// The first non-finite value of `signals`, in the order the blocks run
    /// (the controllers' own values with the block that made them).
    #[inline]
    pub fn check(&self, signals: &Signals) -> Result<(), Fault> {
        if signals.all_finite(self.used_slots) { Ok(()) } else { self.first_non_finite(signals) }
    }

    #[cold]
    fn first_non_finite(&self, signals: &Signals) -> Result<(), Fault> {
        for block in [Block::Integrate, Block::Steering, Block::Torques] {
            for (k, _, name) in self.own.names.iter().filter(|(_, b, _)| *b == block) {
                crate::signals::check_scalar(block, name, signals.own[*k])?;
            }
        }
        signals.first_non_finite()
    }
}

/// Velocities (m/s, rad/s) below this magnitude are rest: [`Layout::project`]
/// snaps them to 0. A picometre per second; far below any resolution the
/// models have, far above the denormal range.
pub const REST: f64 = 1e-12;

/// The description (unit, meaning) of a history column named `name` in any
/// configuration of the built-in models and controllers, or `t`.
pub fn known_quantity(name: &str) -> Option<Quantity> {
    if name == "t" {
        return Some(Quantity::new("t", "s", "time"));
    }
    let path = crate::path::Path::straight(1.0).ok().map(std::sync::Arc::new);
    let widest = Simulation { longitudinal: true, path, relaxation: true, ..Simulation::default() };
    let law = crate::Lanekeeping::new(0.05, 10.0, crate::Feedforward::Fiala).with_limits(None, Some(1.0));
    let speed = crate::SpeedControl { k_speed: 1.0, drive: crate::Drive::Rear, brake_front: 0.5 };
    use crate::part::Part;
    let mut controllers = [law.states(), law.signals(), speed.states(), speed.signals()].concat();
    controllers.push(Quantity::new("delta_sw", "rad", "handwheel angle, delta_lf times the steering ratio"));
    vehicle_columns(&widest).into_iter().map(|c| c.quantity).chain(controllers).find(|q| q.name == name)
}

/// The recorded columns of the built-in models, for `simulation` (the
/// controllers' own columns not included).
pub fn vehicle_column_list(simulation: &Simulation) -> Vec<Quantity> {
    vehicle_columns(simulation).into_iter().map(|c| c.quantity).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::steering::StepSteer;

    #[test]
    fn every_column_reads_its_own_field() {
        // Distinct values in every slot, so any misplaced column shows.
        let mut s = Signals {
            state: State {
                ux: 1.0,
                uy: 2.0,
                r: 3.0,
                omega: PerWheel([4.0, 5.0, 6.0, 7.0]),
                east: 8.0,
                north: 9.0,
                psi: 10.0,
            },
            delta: PerWheel([11.0, 12.0, 13.0, 14.0]),
            fy: PerWheel([15.0, 16.0, 17.0, 18.0]),
            ay: 20.0,
            ..Signals::default()
        };
        s.derivs.duy = 19.0;
        let driver = Driver::steering(StepSteer { delta0: 0.0, deltaf: 0.1, steertime: 0.0 });
        for longitudinal in [false, true] {
            let sim = Simulation { longitudinal, ..Simulation::default() };
            let layout = Layout::new(&sim, &Vehicle::handout(), &driver).unwrap();
            let mut row = vec![0.0; layout.columns().len()];
            layout.write_row(&s, &mut row);
            let at = |name: &str| row[layout.columns().iter().position(|c| c.quantity.name == name).unwrap()];
            assert_eq!([at("Ux"), at("Uy"), at("r"), at("E"), at("N"), at("psi")], [1.0, 2.0, 3.0, 8.0, 9.0, 10.0]);
            assert_eq!([at("delta_lf"), at("delta_rr"), at("Fy_lf"), at("Fy_rr")], [11.0, 14.0, 15.0, 18.0]);
            assert_eq!([at("dUy_dt"), at("ay")], [19.0, 20.0]);
            if longitudinal {
                assert_eq!([at("omega_lf"), at("omega_rr")], [4.0, 7.0]);
            }
        }
    }

    #[test]
    fn known_quantities_cover_the_path_and_controller_columns() {
        let unit = |name: &str| known_quantity(name).map(|q| q.unit);
        assert_eq!(
            [unit("e"), unit("K"), unit("delta_FFW"), unit("Ux_target")],
            [Some("m"), Some("1/m"), Some("rad"), Some("m/s")]
        );
        assert_eq!(unit("nonsense"), None);
    }

    #[test]
    fn the_state_vector_round_trips_through_the_table() {
        let driver = Driver::steering(StepSteer { delta0: 0.0, deltaf: 0.1, steertime: 0.0 });
        let sim = Simulation { longitudinal: true, ..Simulation::default() };
        let layout = Layout::new(&sim, &Vehicle::handout(), &driver).unwrap();
        let names: Vec<&str> = layout.state_quantities().iter().map(|q| q.name.as_str()).collect();
        assert_eq!(names, ["Uy", "r", "Ux", "omega_lf", "omega_rf", "omega_lr", "omega_rr", "E", "N", "psi"]);
        let x: Vec<f64> = (1..=10).map(f64::from).collect();
        let s = layout.state(&x, 99.0);
        assert_eq!(
            (s.uy, s.r, s.ux, s.omega.0, s.east, s.north, s.psi),
            (1.0, 2.0, 3.0, [4.0, 5.0, 6.0, 7.0], 8.0, 9.0, 10.0)
        );
        let d = Derivatives {
            dux: 3.0,
            duy: 1.0,
            dr: 2.0,
            domega: PerWheel([4.0, 5.0, 6.0, 7.0]),
            deast: 8.0,
            dnorth: 9.0,
            dpsi: 10.0,
        };
        let mut dxdt = vec![0.0; 10];
        layout.write_derivatives(&d, &mut dxdt);
        assert_eq!(dxdt, x);
    }
}
