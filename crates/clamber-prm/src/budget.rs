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
    /// A multi-step search ran out of places to look: every transition it could reach was tried with its
    /// budgets and none led to the goal. Still not a proof of infeasibility (the budgets are finite), but
    /// more time per query, not a longer search, is what could change the answer.
    SearchSpace,
}

impl std::fmt::Display for Exhausted {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Exhausted::Count => "the sample, milestone or expansion count ran out",
            Exhausted::WallClock => "the time limit ran out",
            Exhausted::Cancelled => "cancelled",
            Exhausted::Memory => "the node cap (memory budget) ran out",
            Exhausted::SearchSpace => {
                "the search space was exhausted: every reachable transition was tried within its budgets"
            }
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

/// When work must stop regardless of its counts: a deadline, a cancel flag that another thread may raise, or
/// both (like OMPL's combined termination conditions). Cheap to clone and to test; [`Termination::never`]
/// (the default) never stops anything, so a run without one stays a pure function of its inputs and seed.
///
/// ```
/// use clamber_prm::{Exhausted, Termination};
/// use std::sync::{Arc, atomic::{AtomicBool, Ordering}};
/// let flag = Arc::new(AtomicBool::new(false));
/// let stop = Termination::after(std::time::Duration::from_secs(60)).or_cancel(flag.clone());
/// assert_eq!(stop.reason(), None);
/// flag.store(true, Ordering::Relaxed);
/// assert_eq!(stop.reason(), Some(Exhausted::Cancelled));
/// ```
#[derive(Debug, Clone, Default)]
pub struct Termination {
    deadline: Option<Instant>,
    /// The cancel flags, any of which stops the work (shared, so that a clone costs one reference count).
    cancel: Option<std::sync::Arc<[std::sync::Arc<std::sync::atomic::AtomicBool>]>>,
    /// Where the run publishes how far it has climbed, if anyone watches.
    progress: Option<std::sync::Arc<ClimbProgress>>,
}

/// How far a run has climbed so far: the height of its best partial climb and its motions, and the round it
/// is in. The planner writes it (Route-MSP, as its climbs get higher); any thread may read it while the run
/// goes on: a spinner, a notebook's callback. Give it to a run with [`Termination::with_progress`].
///
/// ```
/// use clamber_prm::{ClimbProgress, Termination};
/// let progress = std::sync::Arc::new(ClimbProgress::default());
/// let stop = Termination::never().with_progress(progress.clone());
/// stop.progress().unwrap().record(1.5, 12);
/// stop.progress().unwrap().record(0.5, 4); // lower: kept as it was
/// assert_eq!(progress.height(), Some(1.5));
/// assert_eq!(progress.motions(), 12);
/// ```
#[derive(Debug, Default)]
pub struct ClimbProgress {
    /// The height's bits, 0 while none is recorded (with `recorded`).
    height: std::sync::atomic::AtomicU64,
    recorded: std::sync::atomic::AtomicBool,
    motions: std::sync::atomic::AtomicU64,
    round: std::sync::atomic::AtomicU64,
}

impl ClimbProgress {
    /// Records a climb of `motions` to `height` (m), if it is higher than the best so far.
    pub fn record(&self, height: f64, motions: usize) {
        use std::sync::atomic::Ordering::SeqCst;
        // Writers are a run's own threads; a lost race between two of them only delays a report.
        if self.height().is_none_or(|h| height > h) {
            self.height.store(height.to_bits(), SeqCst);
            self.motions.store(motions as u64, SeqCst);
            self.recorded.store(true, SeqCst);
        }
    }
    /// The best climb's height (m), once there is one.
    pub fn height(&self) -> Option<f64> {
        use std::sync::atomic::Ordering::SeqCst;
        self.recorded.load(SeqCst).then(|| f64::from_bits(self.height.load(SeqCst)))
    }
    /// The best climb's motions.
    pub fn motions(&self) -> u64 {
        self.motions.load(std::sync::atomic::Ordering::SeqCst)
    }
    /// Records the round the run is in (Route-MSP's rounds of grown budgets; 0 is the first).
    pub fn set_round(&self, round: u64) {
        self.round.store(round, std::sync::atomic::Ordering::SeqCst);
    }
    /// The round the run is in.
    pub fn round(&self) -> u64 {
        self.round.load(std::sync::atomic::Ordering::SeqCst)
    }
}

impl Termination {
    /// Never stops.
    pub fn never() -> Termination {
        Termination::default()
    }
    /// Stops at `deadline`.
    pub fn at(deadline: Instant) -> Termination {
        Termination { deadline: Some(deadline), cancel: None, progress: None }
    }
    /// Stops `d` from now (a `d` too large to represent never stops).
    pub fn after(d: Duration) -> Termination {
        Termination { deadline: Instant::now().checked_add(d), cancel: None, progress: None }
    }
    /// Also stops at `deadline` (the earlier of the two deadlines counts).
    pub fn or_at(mut self, deadline: Instant) -> Termination {
        self.deadline = Some(self.deadline.map_or(deadline, |d| d.min(deadline)));
        self
    }
    /// Also stops once `flag` is true (set it from any thread: a UI, a signal handler, a supervisor).
    /// The flags given before stay: any of them stops the work.
    ///
    /// ```
    /// use clamber_prm::{Exhausted, Termination};
    /// use std::sync::{Arc, atomic::{AtomicBool, Ordering}};
    /// let (user, supervisor) = (Arc::new(AtomicBool::new(false)), Arc::new(AtomicBool::new(false)));
    /// let stop = Termination::never().or_cancel(user.clone()).or_cancel(supervisor.clone());
    /// user.store(true, Ordering::Relaxed);
    /// assert_eq!(stop.reason(), Some(Exhausted::Cancelled));
    /// ```
    pub fn or_cancel(mut self, flag: std::sync::Arc<std::sync::atomic::AtomicBool>) -> Termination {
        let mut flags: Vec<_> = self.cancel.as_deref().unwrap_or_default().to_vec();
        flags.push(flag);
        self.cancel = Some(flags.into());
        self
    }
    /// Why work must stop now, if it must: [`Exhausted::Cancelled`] once the flag is raised, else
    /// [`Exhausted::WallClock`] once the deadline has passed.
    pub fn reason(&self) -> Option<Exhausted> {
        if self.cancel.as_deref().is_some_and(|c| c.iter().any(|c| c.load(std::sync::atomic::Ordering::Relaxed))) {
            return Some(Exhausted::Cancelled);
        }
        if self.deadline.is_some_and(|d| Instant::now() >= d) {
            return Some(Exhausted::WallClock);
        }
        None
    }
    /// Also publishes the run's progress to `progress` (see [`ClimbProgress`]); it does not stop anything.
    pub fn with_progress(mut self, progress: std::sync::Arc<ClimbProgress>) -> Termination {
        self.progress = Some(progress);
        self
    }
    /// Where the run publishes its progress, if anyone watches.
    pub fn progress(&self) -> Option<&ClimbProgress> {
        self.progress.as_deref()
    }
    /// The deadline, if there is one (the earliest given).
    pub fn deadline(&self) -> Option<Instant> {
        self.deadline
    }
    /// Whether this can ever stop anything.
    pub fn is_never(&self) -> bool {
        self.deadline.is_none() && self.cancel.is_none()
    }
}
