//! The recorder the driver loops share: what a run records of each point
//! (thinned by `simulation.record_every` and `simulation.record`), and
//! [`RunStats`], what the run did.

use super::{OutputMode, SimError};
use crate::integrate::StepCounts;
use crate::model::{Fault, Model};
use crate::quantity::Quantity;
use crate::record::{Gathered, Sink};
use std::time::Instant;

/// What a run did.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RunStats {
    /// Accepted steps (breakpoint substeps included).
    pub steps: usize,
    /// Rejected step attempts (adaptive method).
    pub rejected: usize,
    /// Events located (adaptive method): a wheel's lock or release, where a
    /// step ended and the method restarted ([`crate::Model::events`]).
    pub events: usize,
    /// Points handed to the sink.
    pub points: usize,
    /// Model evaluations, all of them: the integrator's stages and those made
    /// to record the signals at output points.
    pub evaluations: usize,
    /// Wall-clock time of the step loop alone (no setup, no output), s.
    pub loop_seconds: f64,
}

/// The columns a sink gets: `t`, the model's, and `h` for steps output.
pub fn output_columns<M: Model>(model: &M, mode: OutputMode) -> Vec<Quantity> {
    let mut s = vec![Quantity::new("t", "s", "time")];
    match model.recording().columns {
        Some(chosen) => s.extend(chosen.iter().map(|&i| model.columns()[i].clone())),
        None => s.extend(model.columns().iter().cloned()),
    }
    if mode == OutputMode::Steps {
        s.push(Quantity::new("h", "s", "the step that ended at this point"));
    }
    s
}

/// Buffers and bookkeeping shared by the drivers.
pub(super) struct Recorder<'a, M: Model, S: Sink> {
    model: &'a M,
    sink: &'a mut S,
    /// Every column of one point (t, the model's columns, h).
    row: Vec<f64>,
    mode: OutputMode,
    pub(super) stats: RunStats,
    start: Instant,
    /// Fewer points or columns than computed: what is kept, and the
    /// statistics over every point.
    thinned: Option<Thinned>,
}

/// The recorder's state when it records fewer points or columns than the run
/// computes.
struct Thinned {
    every: usize,
    /// Positions in `row` of the recorded columns (t first, h last in steps
    /// mode).
    keep: Vec<usize>,
    /// The recorded columns' values of the current point.
    out: Vec<f64>,
    /// Points computed so far.
    computed: usize,
    /// Whether the last computed point was recorded.
    last_recorded: bool,
    running: crate::record::RunningStats,
}

impl<'a, M: Model, S: Sink> Recorder<'a, M, S> {
    /// Announces the columns and about `points` points to `sink`; starts the
    /// clock of the step loop.
    pub(super) fn begin(model: &'a M, sink: &'a mut S, mode: OutputMode, points: usize) -> Self {
        let recording = model.recording();
        let n = model.columns().len();
        let width = n + 1 + usize::from(mode == OutputMode::Steps);
        let thinned = (!recording.is_all()).then(|| {
            let mut keep = vec![0];
            match &recording.columns {
                Some(chosen) => keep.extend(chosen.iter().map(|&i| i + 1)),
                None => keep.extend(1..=n),
            }
            if mode == OutputMode::Steps {
                keep.push(n + 1);
            }
            Thinned {
                every: recording.every.max(1),
                out: vec![0.0; keep.len()],
                keep,
                computed: 0,
                last_recorded: true,
                running: Default::default(),
            }
        });
        let every = thinned.as_ref().map_or(1, |t| t.every);
        sink.begin(&output_columns(model, mode), if every == 1 { points } else { points.div_ceil(every) + 1 });
        Recorder {
            model,
            sink,
            row: vec![0.0; width],
            mode,
            stats: RunStats::default(),
            start: Instant::now(),
            thinned,
        }
    }

    #[inline(always)]
    pub(super) fn record(&mut self, t: f64, signals: &M::Signals, h: f64) {
        if self.thinned.is_none() {
            if let Some((values, slots)) = self.model.column_slots(signals) {
                let h = (self.mode == OutputMode::Steps).then_some(h);
                self.sink.record_gathered(&Gathered::new(t, values, slots, h), &mut self.row);
                self.stats.points += 1;
                return;
            }
        }
        let n = self.model.columns().len();
        self.row[0] = t;
        self.model.signal_values(signals, &mut self.row[1..=n]);
        if self.mode == OutputMode::Steps {
            self.row[n + 1] = h;
        }
        match &mut self.thinned {
            None => {
                self.sink.record(&self.row);
                self.stats.points += 1;
            }
            Some(thin) => {
                for (o, &i) in thin.out.iter_mut().zip(&thin.keep) {
                    *o = self.row[i];
                }
                thin.running.add(t, &thin.out[1..]);
                thin.last_recorded = thin.computed % thin.every == 0;
                if thin.last_recorded {
                    self.sink.record(&thin.out);
                    self.stats.points += 1;
                }
                thin.computed += 1;
            }
        }
    }

    pub(super) fn fail(&mut self, t: f64, fault: Fault, counts: &StepCounts) -> SimError {
        self.stop(counts, |stats| SimError::Wayward { t, fault, stats })
    }

    /// Ends the run with the error `make` builds from what the run did.
    pub(super) fn stop(&mut self, counts: &StepCounts, make: impl FnOnce(RunStats) -> SimError) -> SimError {
        self.finish(counts);
        make(self.stats)
    }

    /// Counts, the clock, and the sink's end: the last computed point if
    /// thinning skipped it, the statistics over every point, `finish`.
    pub(super) fn finish(&mut self, counts: &StepCounts) {
        self.stats.steps = counts.accepted;
        self.stats.rejected = counts.rejected;
        self.stats.events = counts.events;
        self.stats.evaluations += counts.evaluations;
        self.stats.loop_seconds = self.start.elapsed().as_secs_f64();
        if let Some(thin) = &mut self.thinned {
            if !thin.last_recorded && thin.computed > 0 {
                self.sink.record(&thin.out);
                self.stats.points += 1;
                thin.last_recorded = true;
            }
            self.sink.every_point_stats(thin.running.stats());
        }
        self.sink.finish();
    }
}
