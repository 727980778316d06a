//! The relays' race: which of Route-MSP's two relays may still give the plan.
//!
//! Route-MSP runs two relays of different segment lengths side by side and keeps the shorter plan
//! ([`RouteSettings::second_segment_length`](crate::RouteSettings::second_segment_length)). Run to their ends,
//! the pair takes as long as the slower one, and on the scaling suite's walls the slower relay's plan was
//! rarely the shorter (docs/performance.md, "The relays' race"). So once a relay has found a plan with effort
//! `E` ([`MspStats::effort`], deterministic), the other counts only if it finds its plan within `ratio * E`:
//! past that it is out of the race, and it stops at its next checkpoint (each segment it tries and each
//! shortening window).
//!
//! The outcome does not depend on which relay finishes first in time, nor on the number of threads: a relay
//! counts exactly when it finds a plan and its whole effort is within `ratio` times the other's finished one,
//! and a relay that does not count reports its work up to its first checkpoint past that limit, whether it
//! noticed there, later, or not at all. (So a plugged-in oracle may be asked more questions than the
//! statistics count: those the losing relay asked between its cut and noticing it.) Its statistics and query
//! log are cut there
//! ([`Racer::reported`]; `settle` in the module above applies it to the relays' results).

use crate::result::MspStats;
use std::sync::atomic::{AtomicU64, Ordering};

/// A relay's finished effort while it has none yet (running, or ended without a plan).
const RUNNING: u64 = u64::MAX;

/// The two relays' finished efforts, shared between their threads.
#[derive(Debug)]
pub(crate) struct Race {
    done: [AtomicU64; 2],
    ratio: f64,
}

impl Race {
    /// A race in which a relay counts within `ratio` (at least 1) times the other's effort.
    pub(crate) fn new(ratio: f64) -> Race {
        Race { done: [AtomicU64::new(RUNNING), AtomicU64::new(RUNNING)], ratio }
    }

    /// Relay `i`'s (0 or 1) view of the race.
    pub(crate) fn racer(&self, i: usize) -> Racer<'_> {
        Racer { race: self, me: i }
    }

    /// Whether `effort` is past the limit that the other relay's finished `other` sets.
    fn past(&self, effort: u64, other: u64) -> bool {
        other != RUNNING && effort as f64 > self.ratio * other as f64
    }
}

/// One relay's side of a [`Race`]: it records its checkpoints and says when it is out.
#[derive(Debug)]
pub(crate) struct Racer<'a> {
    race: &'a Race,
    me: usize,
}

/// A relay's work at one checkpoint: its statistics and how long its query log was.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Checkpoint {
    pub(crate) stats: MspStats,
    pub(crate) log_len: usize,
}

impl Racer<'_> {
    /// Whether a relay at this checkpoint is out of the race: the other has finished with a plan, and this
    /// one's effort is past the limit.
    pub(crate) fn out(&self, at: &Checkpoint) -> bool {
        self.race.past(at.stats.effort, self.race.done[1 - self.me].load(Ordering::Acquire))
    }

    /// Tells the other relay that this one found a plan with `effort`.
    pub(crate) fn finished(&self, effort: u64) {
        self.race.done[self.me].store(effort.min(RUNNING - 1), Ordering::Release);
    }

    /// Whether a relay that ended with `effort` (`None`: without a plan, or out) counts against the other's
    /// finished effort `other` (`None`: no plan).
    pub(crate) fn counts(&self, effort: Option<u64>, other: Option<u64>) -> bool {
        match (effort, other) {
            (None, _) => false,
            (Some(_), None) => true,
            (Some(e), Some(o)) => !self.race.past(e, o),
        }
    }

    /// What a relay that does not count reports against the other's finished effort `other`: its work up to
    /// its first checkpoint past the limit, or all of it (`None`) if no checkpoint passed it.
    pub(crate) fn reported(&self, checkpoints: &[Checkpoint], other: u64) -> Option<Checkpoint> {
        checkpoints.iter().find(|c| self.race.past(c.stats.effort, other)).copied()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn at(effort: u64, log_len: usize) -> Checkpoint {
        Checkpoint { stats: MspStats { effort, ..MspStats::default() }, log_len }
    }

    #[test]
    fn a_relay_is_out_only_once_the_other_has_finished_and_it_is_past_the_limit() {
        let race = Race::new(1.5);
        let (a, b) = (race.racer(0), race.racer(1));
        assert!(!b.out(&at(1_000_000, 0)), "the other is still running");
        a.finished(100);
        assert!(!b.out(&at(150, 0)), "at the limit");
        assert!(b.out(&at(151, 0)), "past it");
        assert!(!a.out(&at(1_000, 0)), "b has not finished");
    }

    #[test]
    fn counting_and_the_reported_checkpoint_do_not_depend_on_who_noticed() {
        let race = Race::new(1.0);
        let b = race.racer(1);
        assert!(b.counts(Some(100), Some(100)), "a tie counts");
        assert!(!b.counts(Some(101), Some(100)));
        assert!(b.counts(Some(5), None), "the other found nothing");
        assert!(!b.counts(None, Some(1)));
        let cps = [at(10, 1), at(60, 2), at(120, 3), at(130, 4)];
        // Whether the relay stopped at 120 (it noticed) or ran on to 130, it reports the checkpoint at 120.
        assert_eq!(b.reported(&cps[..3], 100).map(|c| c.log_len), Some(3));
        assert_eq!(b.reported(&cps, 100).map(|c| c.log_len), Some(3));
        assert!(b.reported(&cps[..2], 100).is_none(), "no checkpoint past the limit: all of it");
    }
}
