//! Budgets: counts that make a run reproducible from its seed, plus an optional wall-clock cap.

use std::time::{Duration, Instant};

/// Why a search stopped without an answer. Never "infeasible": sampling cannot prove emptiness.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Exhausted {
    /// The sample (or milestone) count ran out.
    Count,
    /// The wall-clock cap ran out (results then depend on machine speed).
    WallClock,
    /// A progress callback asked to stop.
    Cancelled,
    /// A memory cap ran out (a multi-step search's node cap), so the search stopped before its other
    /// budgets did.
    Memory,
}

impl std::fmt::Display for Exhausted {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Exhausted::Count => "the sample, milestone or expansion count ran out",
            Exhausted::WallClock => "the time limit ran out",
            Exhausted::Cancelled => "cancelled",
            Exhausted::Memory => "the node cap (memory budget) ran out",
        })
    }
}

/// A sample count plus an optional wall-clock cap.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Budget {
    /// Maximum number of samples (sampler) or milestone attempts (PRM).
    pub count: u64,
    /// Optional wall-clock cap. Without one, a run is a pure function of its inputs and seed.
    pub wall_clock: Option<Duration>,
}

impl Budget {
    /// A count budget with no wall-clock cap.
    pub fn count(count: u64) -> Budget {
        Budget { count, wall_clock: None }
    }
    /// Adds a wall-clock cap.
    pub fn with_wall_clock(mut self, d: Duration) -> Budget {
        self.wall_clock = Some(d);
        self
    }
    pub(crate) fn deadline(&self) -> Deadline {
        Deadline(self.wall_clock.map(|d| Instant::now() + d))
    }
}

/// A point in time after which work stops (or never).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Deadline(Option<Instant>);

impl Deadline {
    pub(crate) fn passed(&self) -> bool {
        self.0.is_some_and(|t| Instant::now() >= t)
    }
}
