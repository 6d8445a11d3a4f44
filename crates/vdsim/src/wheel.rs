//! The four wheels, in the handout's order `lf = 1, rf = 2, lr = 3, rr = 4`, and
//! [`PerWheel`], an array of one value per wheel indexed by [`Wheel`].
//!
//! Every model carries four wheels, even the bicycle model, whose axle force is
//! the sum of its two wheels. A loop over all wheels reads like the handout's
//! `for wheel=lf:rr`:
//!
//! ```
//! use vdsim::{PerWheel, Wheel};
//! let ca = PerWheel([180000.0, 180000.0, 216000.0, 216000.0]); // N/rad
//! let alpha = PerWheel::splat(0.01); // rad
//! let mut fy = PerWheel::splat(0.0);
//! for wheel in Wheel::ALL {
//!     fy[wheel] = -ca[wheel] * alpha[wheel]; // N
//! }
//! assert_eq!(fy[Wheel::Lr], -2160.0);
//! ```

use std::ops::{Index, IndexMut};
use zerocopy::{FromBytes, Immutable, IntoBytes, KnownLayout};

/// One wheel of the vehicle: left front, right front, left rear, right rear.
///
/// The discriminant is the zero-based index into a [`PerWheel`]; the handout's
/// one-based number is [`Wheel::number`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Wheel {
    /// Left front, handout number 1.
    Lf = 0,
    /// Right front, handout number 2.
    Rf = 1,
    /// Left rear, handout number 3.
    Lr = 2,
    /// Right rear, handout number 4.
    Rr = 3,
}

/// An axle: the front wheels (lf, rf) or the rear wheels (lr, rr).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Axle {
    /// lf and rf.
    Front,
    /// lr and rr.
    Rear,
}

impl Wheel {
    /// All four wheels in the handout's order: lf, rf, lr, rr.
    pub const ALL: [Wheel; 4] = [Wheel::Lf, Wheel::Rf, Wheel::Lr, Wheel::Rr];

    /// Zero-based index into a [`PerWheel`] (lf = 0 ... rr = 3).
    pub const fn index(self) -> usize {
        self as usize
    }

    /// The handout's one-based wheel number (lf = 1 ... rr = 4).
    pub const fn number(self) -> usize {
        self as usize + 1
    }

    /// The handout's abbreviation, used as column suffix: `lf`, `rf`, `lr`, `rr`.
    pub const fn name(self) -> &'static str {
        match self {
            Wheel::Lf => "lf",
            Wheel::Rf => "rf",
            Wheel::Lr => "lr",
            Wheel::Rr => "rr",
        }
    }

    /// The axle this wheel is on.
    pub const fn axle(self) -> Axle {
        match self {
            Wheel::Lf | Wheel::Rf => Axle::Front,
            Wheel::Lr | Wheel::Rr => Axle::Rear,
        }
    }

    /// The wheel on the other side of the same axle (lf <-> rf, lr <-> rr).
    pub const fn mirror(self) -> Wheel {
        match self {
            Wheel::Lf => Wheel::Rf,
            Wheel::Rf => Wheel::Lf,
            Wheel::Lr => Wheel::Rr,
            Wheel::Rr => Wheel::Lr,
        }
    }
}

impl Axle {
    /// The two wheels of this axle, left then right.
    pub const fn wheels(self) -> [Wheel; 2] {
        match self {
            Axle::Front => [Wheel::Lf, Wheel::Rf],
            Axle::Rear => [Wheel::Lr, Wheel::Rr],
        }
    }
}

/// One value per wheel, `[lf, rf, lr, rr]`, indexed by [`Wheel`].
///
/// The unit is that of the quantity it holds (rad for steer and slip angles,
/// N for forces, N m for torques).
#[repr(transparent)]
#[derive(Clone, Copy, Debug, PartialEq, Default, IntoBytes, FromBytes, Immutable, KnownLayout)]
pub struct PerWheel<T>(pub [T; 4]);

impl<T: Copy> PerWheel<T> {
    /// The same value on all four wheels.
    pub const fn splat(value: T) -> Self {
        PerWheel([value; 4])
    }

    /// Builds the array by calling `f` for each wheel in order lf, rf, lr, rr.
    pub fn from_fn(mut f: impl FnMut(Wheel) -> T) -> Self {
        PerWheel(Wheel::ALL.map(&mut f))
    }

    /// Applies `f` to each wheel's value.
    pub fn map<U: Copy>(self, mut f: impl FnMut(Wheel, T) -> U) -> PerWheel<U> {
        PerWheel::from_fn(|w| f(w, self[w]))
    }

    /// Applies `f` to each wheel's value, computing it once per axle when the
    /// left and right values are equal (as the two wheels of a bicycle-model axle
    /// always are). The result is the same as [`PerWheel::map`] for any pure `f`.
    #[inline]
    pub fn map_per_axle<U: Copy>(self, mut f: impl FnMut(Wheel, T) -> U) -> PerWheel<U>
    where
        T: PartialEq,
    {
        let mut out = [f(Wheel::Lf, self[Wheel::Lf]); 4];
        for axle in [Axle::Front, Axle::Rear] {
            let [l, r] = axle.wheels();
            if axle == Axle::Rear {
                out[l as usize] = f(l, self[l]);
            }
            out[r as usize] = if self[r] == self[l] { out[l as usize] } else { f(r, self[r]) };
        }
        PerWheel(out)
    }

    /// Pairs of (wheel, value) in order lf, rf, lr, rr.
    pub fn iter(&self) -> impl Iterator<Item = (Wheel, T)> + '_ {
        Wheel::ALL.into_iter().map(move |w| (w, self[w]))
    }
}

impl PerWheel<f64> {
    /// Sum of the values of the two wheels of `axle`, e.g. the axle force of the
    /// bicycle model, `Fyf = Fy_lf + Fy_rf` (same unit as the values).
    pub fn axle_sum(&self, axle: Axle) -> f64 {
        let [l, r] = axle.wheels();
        self[l] + self[r]
    }

    /// The first wheel, in order lf, rf, lr, rr, whose value is NaN or infinite.
    pub fn first_non_finite(&self) -> Option<Wheel> {
        Wheel::ALL.into_iter().find(|&w| !self[w].is_finite())
    }

    /// The values with left and right swapped on each axle (lf <-> rf, lr <-> rr).
    pub fn mirrored(&self) -> Self {
        PerWheel::from_fn(|w| self[w.mirror()])
    }
}

impl<T> Index<Wheel> for PerWheel<T> {
    type Output = T;
    #[inline]
    fn index(&self, wheel: Wheel) -> &T {
        &self.0[wheel as usize]
    }
}

impl<T> IndexMut<Wheel> for PerWheel<T> {
    #[inline]
    fn index_mut(&mut self, wheel: Wheel) -> &mut T {
        &mut self.0[wheel as usize]
    }
}

impl<T> From<[T; 4]> for PerWheel<T> {
    fn from(values: [T; 4]) -> Self {
        PerWheel(values)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn order_and_numbers_follow_the_handout() {
        let names: Vec<_> = Wheel::ALL.iter().map(|w| (w.name(), w.number())).collect();
        assert_eq!(names, [("lf", 1), ("rf", 2), ("lr", 3), ("rr", 4)]);
    }

    #[test]
    fn axle_sum_and_mirror() {
        let v = PerWheel([1.0, 2.0, 3.0, 4.0]);
        assert_eq!(v.axle_sum(Axle::Front), 3.0);
        assert_eq!(v.axle_sum(Axle::Rear), 7.0);
        assert_eq!(v.mirrored(), PerWheel([2.0, 1.0, 4.0, 3.0]));
    }

    #[test]
    fn map_per_axle_equals_map() {
        let calls = std::cell::Cell::new(0);
        let f = |w: Wheel, x: f64| {
            calls.set(calls.get() + 1);
            x * 10.0 + w.number() as f64 * 0.0
        };
        for v in [PerWheel([1.0, 1.0, 2.0, 2.0]), PerWheel([1.0, 3.0, 2.0, 4.0])] {
            assert_eq!(v.map_per_axle(f), v.map(f));
        }
        calls.set(0);
        let _ = PerWheel([1.0, 1.0, 2.0, 2.0]).map_per_axle(f);
        assert_eq!(calls.get(), 2);
    }

    #[test]
    fn first_non_finite_in_wheel_order() {
        let v = PerWheel([1.0, f64::NAN, f64::INFINITY, 0.0]);
        assert_eq!(v.first_non_finite(), Some(Wheel::Rf));
        assert_eq!(PerWheel::splat(0.0).first_non_finite(), None);
    }
}
