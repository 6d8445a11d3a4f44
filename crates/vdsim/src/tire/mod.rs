//! Tire models (`simulation.tmodel`): the lateral force of one wheel from its
//! slip angle and normal load. One file per model.
//!
//! Sign convention of the handout: a positive slip angle gives a negative
//! lateral force, `Fy = -Ca alpha` at small slip.

pub mod fiala;
pub mod fiala_coupled;
pub mod linear;

/// `simulation.tmodel`: the tire model.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TireModel {
    /// `"linear"`: Fy = -Ca alpha.
    Linear,
    /// `"fiala"` (also `"fialalat"`, `"fiala_lat"`): the Fiala brush model
    /// with peak and sliding friction; combined slip when slip ratios exist.
    Fiala,
    /// `"fiala_coupled"`: lateral Fiala derated by the friction circle for the
    /// longitudinal force the slip ratio demands.
    FialaCoupled,
}

impl TireModel {
    /// Accepted names for `simulation.tmodel` (the handout's spellings
    /// included), with the model each selects.
    pub const CHOICES: [(&'static str, TireModel); 5] = [
        ("linear", TireModel::Linear),
        ("fiala", TireModel::Fiala),
        ("fialalat", TireModel::Fiala),
        ("fiala_lat", TireModel::Fiala),
        ("fiala_coupled", TireModel::FialaCoupled),
    ];

    /// The model named `name` (case-insensitive), if there is one.
    pub fn from_name(name: &str) -> Option<Self> {
        crate::quantity::by_name(&Self::CHOICES, name)
    }

    /// The model's canonical name.
    pub fn name(self) -> &'static str {
        match self {
            TireModel::Linear => "linear",
            TireModel::Fiala => "fiala",
            TireModel::FialaCoupled => "fiala_coupled",
        }
    }

    /// Longitudinal and lateral force of one wheel, `(Fx, Fy)` in N, from its
    /// slip angle `alpha` (rad), slip ratio `kappa` (dimensionless) and normal
    /// load `fz` (N). With kappa = 0 every model gives Fx = 0 and exactly its
    /// lateral force.
    #[inline]
    pub fn forces(self, p: &TireParams, alpha: f64, kappa: f64, fz: f64) -> (f64, f64) {
        match self {
            TireModel::Linear => (linear::longitudinal_force(p.cx, kappa), linear::lateral_force(p.ca, alpha)),
            TireModel::Fiala => fiala::combined(p, alpha, kappa, fz),
            TireModel::FialaCoupled => fiala_coupled::forces(p, alpha, kappa, fz),
        }
    }

    /// Lateral force of one wheel, N, from its parameters and slip angle `alpha`
    /// (rad) and normal load `fz` (N).
    #[inline]
    pub fn lateral_force(self, p: &TireParams, alpha: f64, fz: f64) -> f64 {
        match self {
            TireModel::Linear => linear::lateral_force(p.ca, alpha),
            TireModel::Fiala | TireModel::FialaCoupled => fiala::lateral_force(p.ca, p.mu_peak, p.mu_slide, alpha, fz),
        }
    }
}

/// One wheel's tire parameters, taken from the `vehicle` structure.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TireParams {
    /// Cornering stiffness, N/rad.
    pub ca: f64,
    /// Longitudinal slip stiffness, N per unit slip ratio.
    pub cx: f64,
    /// Peak friction coefficient, dimensionless.
    pub mu_peak: f64,
    /// Sliding friction coefficient, dimensionless.
    pub mu_slide: f64,
}
