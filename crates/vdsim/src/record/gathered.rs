//! A row not yet gathered: where each of its values is in the model's
//! signals, so that a sink can take each value straight to where it keeps it
//! ([`Sink::record_gathered`](super::Sink::record_gathered)).

/// Indices into a flat array of values, every one below a known bound: the
/// slot of the signals each column reads, checked once, when built.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Slots {
    slots: Vec<usize>,
    /// Every slot is below this.
    bound: usize,
}

impl Slots {
    /// `slots`, if every one is below `bound` (the length of the values they
    /// index).
    pub fn new(slots: Vec<usize>, bound: usize) -> Option<Self> {
        slots.iter().all(|&s| s < bound).then_some(Slots { slots, bound })
    }

    /// The slots, in column order.
    pub fn as_slice(&self) -> &[usize] {
        &self.slots
    }

    /// Number of slots.
    pub fn len(&self) -> usize {
        self.slots.len()
    }

    /// True if there are none.
    pub fn is_empty(&self) -> bool {
        self.slots.is_empty()
    }

    /// `values[slot]` for each slot, into `out` (as many as both have).
    ///
    /// # Panics
    /// If `values` is shorter than the bound the slots were checked against.
    #[inline(always)]
    pub fn gather(&self, values: &[f64], out: &mut [f64]) {
        assert!(values.len() >= self.bound, "values shorter than the slots' bound");
        let values = &values[..self.bound];
        for (o, &s) in out.iter_mut().zip(&self.slots) {
            *o = values[s];
        }
    }
}

/// One point as the sink's row would hold it, not yet gathered: `t` (s),
/// then `values[slots[i]]` for each of the model's columns i, then the step
/// `h` (s) when the run records its steps.
#[derive(Clone, Copy, Debug)]
pub struct Gathered<'a> {
    t: f64,
    values: &'a [f64],
    slots: &'a Slots,
    h: Option<f64>,
}

impl<'a> Gathered<'a> {
    /// The row `t`, `values[slots[..]]`, `h`.
    ///
    /// # Panics
    /// If `values` is shorter than the bound the slots were checked against.
    #[inline(always)]
    pub fn new(t: f64, values: &'a [f64], slots: &'a Slots, h: Option<f64>) -> Self {
        assert!(values.len() >= slots.bound, "values shorter than the slots' bound");
        Gathered { t, values, slots, h }
    }

    /// Time of the point, s.
    pub fn t(&self) -> f64 {
        self.t
    }

    /// The step that ended at the point, s, for a run that records steps.
    pub fn h(&self) -> Option<f64> {
        self.h
    }

    /// Number of values in the row: `t`, the columns, and `h` if any.
    pub fn width(&self) -> usize {
        1 + self.slots.len() + usize::from(self.h.is_some())
    }

    /// The model's columns' values in order, `t` and `h` not included.
    #[inline(always)]
    pub fn columns(&self) -> impl Iterator<Item = f64> + '_ {
        let values = &self.values[..self.slots.bound];
        self.slots.slots.iter().map(move |&s| values[s])
    }

    /// Writes the whole row into `out[..self.width()]`, and gives that row.
    ///
    /// # Panics
    /// If `out` is shorter than [`Gathered::width`].
    #[inline(always)]
    pub fn write<'o>(&self, out: &'o mut [f64]) -> &'o [f64] {
        let n = self.slots.len();
        let out = &mut out[..self.width()];
        out[0] = self.t;
        self.slots.gather(self.values, &mut out[1..=n]);
        if let Some(h) = self.h {
            out[n + 1] = h;
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn slots_past_their_bound_are_refused() {
        assert!(Slots::new(vec![0, 3], 3).is_none());
        assert!(Slots::new(vec![0, 2], 3).is_some());
    }

    #[test]
    fn a_gathered_row_is_t_the_slots_values_and_h() {
        let values = [10.0, 11.0, 12.0, 13.0];
        let slots = Slots::new(vec![3, 0, 2], 4).unwrap();
        let row = Gathered::new(0.5, &values, &slots, Some(1e-3));
        let mut out = [0.0; 6];
        assert_eq!(row.write(&mut out), [0.5, 13.0, 10.0, 12.0, 1e-3]);
        assert_eq!(out, [0.5, 13.0, 10.0, 12.0, 1e-3, 0.0]);
        assert_eq!(row.width(), 5);
        assert_eq!(row.columns().collect::<Vec<_>>(), [13.0, 10.0, 12.0]);
    }

    #[test]
    #[should_panic(expected = "shorter than the slots' bound")]
    fn values_shorter_than_the_bound_panic() {
        let slots = Slots::new(vec![3], 4).unwrap();
        let _ = Gathered::new(0.0, &[1.0, 2.0], &slots, None);
    }
}
