//! The one-step PRM planner: a path inside one stance's feasible space between two configurations.
//!
//! A query-driven lazy PRM: the roadmap starts from the two query configurations, milestones are sampled
//! uniformly in `F_s` by [`StanceSampler`] on the elbow branches start and goal share (plus stretch points
//! where a limb must switch branch), and each new milestone gets unchecked edges to its nearest neighbours
//! on compatible branches (k-d tree). Whenever the roadmap joins start and goal, the edges of the shortest
//! roadmap path between them (A*, `roadmap.rs`) are checked by the discretised straight-line local planner; an
//! invalid one is dropped and the next shortest path is tried. The path found is shortcut and discretised
//! into waypoints that each pass the feasibility check and each step of which meets docs/model.md section
//! 6's bounds.
//!
//! Edges used to be checked as they were made. Measured on a Fuzzy-MSP run of paper-2 (callgrind), checking
//! edges was 63% of all instructions and 76% went to local paths; most of them were never on a path.

use crate::budget::{Budget, Exhausted};
use crate::roadmap::EdgeState;
pub use crate::roadmap::Roadmap;
use crate::sampler::{SampleOutcome, StanceSampler};
use crate::space::{Point, StanceSpace};
use clamber_model::{Config, LimbSet, Stance};
use clamber_statics::{Failure, FailureCounts, Statics, StaticsError};
use rand::{Rng, RngExt};

/// The share of milestone attempts that sample stretch points when start and goal lie on different elbow
/// branches of some contact limb.
const STRETCH_SHARE: f64 = 0.4;

/// PRM settings. Build with `PrmSettings::default()` and adjust; [`PrmSettings::validate`] checks them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PrmSettings {
    /// Milestone attempts (each draws up to `samples_per_milestone` samples) plus an optional wall clock.
    pub budget: Budget,
    /// Samples the milestone sampler may draw per attempt.
    pub samples_per_milestone: u64,
    /// Neighbours each milestone tries to connect to.
    pub neighbours: usize,
    /// Random shortcut attempts on the found path.
    pub shortcut_attempts: usize,
}

impl Default for PrmSettings {
    fn default() -> Self {
        PrmSettings { budget: Budget::count(200), samples_per_milestone: 200, neighbours: 10, shortcut_attempts: 40 }
    }
}

impl PrmSettings {
    /// Checks the settings: positive counts.
    pub fn validate(&self) -> Result<(), PrmError> {
        if self.samples_per_milestone == 0 {
            return Err(PrmError::Settings("samples_per_milestone must be positive".into()));
        }
        if self.neighbours == 0 {
            return Err(PrmError::Settings("neighbours must be positive".into()));
        }
        Ok(())
    }
}

/// Why a PRM query could not be run (as opposed to running and finding nothing).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PrmError {
    /// The stance could not be set up.
    #[error(transparent)]
    Statics(#[from] StaticsError),
    /// The stance has fewer than 3 holds.
    #[error("stance {0} has fewer than 3 holds")]
    Stance(Stance),
    /// The start or goal configuration is not feasible at the stance.
    #[error("the {which} configuration is not feasible at the stance: {failure}")]
    Endpoint {
        /// `"start"` or `"goal"`.
        which: &'static str,
        /// The failed test.
        failure: Failure,
    },
    /// Invalid settings.
    #[error("invalid PRM settings: {0}")]
    Settings(String),
}

/// How a query ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PrmStatus {
    /// A path was found.
    Found,
    /// No path within the budget (or cancelled): says nothing about whether one exists.
    NotFound(Exhausted),
}

/// Counters of a query.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct PrmStats {
    /// Milestone attempts made.
    pub attempts: u64,
    /// Milestones added.
    pub milestones: u64,
    /// Samples drawn by the milestone sampler.
    pub samples: u64,
    /// Local paths tested.
    pub edges_tested: u64,
    /// Local paths found valid.
    pub edges_valid: u64,
    /// Feasibility checks (milestones and local paths).
    pub checks: FailureCounts,
}

/// Progress reported to the callback after every milestone attempt.
#[derive(Debug, Clone, Copy)]
pub struct Progress {
    /// Attempts so far.
    pub attempts: u64,
    /// Budgeted attempts.
    pub budget: u64,
    /// Milestones so far.
    pub milestones: u64,
}

/// The result of a query.
#[derive(Debug, Clone, PartialEq)]
pub struct PrmResult {
    /// How it ended.
    pub status: PrmStatus,
    /// Waypoints from start to goal (both included) when found; empty otherwise.
    pub path: Vec<Config>,
    /// Counters.
    pub stats: PrmStats,
}

/// Plans a one-step motion through `stance` (support: all its holds) from `start` to `goal`, on a fresh
/// roadmap.
///
/// Deterministic for a given seed when `settings.budget` has no wall clock. The callback, if any, is called
/// after every milestone attempt; returning `false` cancels the query.
pub fn plan<R: Rng + ?Sized>(
    statics: &Statics,
    stance: Stance,
    start: &Config,
    goal: &Config,
    settings: &PrmSettings,
    rng: &mut R,
    progress: Option<&mut dyn FnMut(&Progress) -> bool>,
) -> Result<PrmResult, PrmError> {
    plan_on(statics, &mut Roadmap::new(stance), start, goal, settings, rng, progress)
}

/// [`plan`] on an existing roadmap of the stance, which keeps the query's endpoints and milestones:
/// `settings.budget` bounds the milestone attempts of this query, not the roadmap's size.
pub fn plan_on<R: Rng + ?Sized>(
    statics: &Statics,
    rm: &mut Roadmap,
    start: &Config,
    goal: &Config,
    settings: &PrmSettings,
    rng: &mut R,
    mut progress: Option<&mut dyn FnMut(&Progress) -> bool>,
) -> Result<PrmResult, PrmError> {
    settings.validate()?;
    let stance = rm.stance();
    if stance.num_holds() < 3 {
        return Err(PrmError::Stance(stance));
    }
    let checker = statics.checker(stance, stance.limbs())?;
    for (which, q) in [("start", start), ("goal", goal)] {
        checker.check(q).map_err(|failure| PrmError::Endpoint { which, failure })?;
    }
    let space = StanceSpace::new(checker.clone());
    let mut stats = PrmStats::default();
    let deadline = settings.budget.deadline();
    let s = rm.endpoint(&space, start, settings.neighbours);
    let g = rm.endpoint(&space, goal, settings.neighbours);
    if s == g {
        return Ok(PrmResult { status: PrmStatus::Found, path: vec![*start, *goal], stats });
    }
    // A path keeps each contact limb on its elbow branch except through a stretch point, so the milestones
    // this query can use lie on the branches start and goal share: the sampler draws only those (a milestone
    // on other branches could never join them), and stretch points only for the limbs that must switch.
    let switching = StanceSpace::switching_limbs(&rm.points[s], &rm.points[g]);
    let keep = LimbSet(stance.limbs().0 & !switching);
    let mut sampler = StanceSampler::new(checker).fix_branches_of(start, keep);
    let switch_limbs: Vec<usize> = stance.limbs().iter().filter(|l| switching & (1 << l) != 0).collect();
    let milestone_budget = Budget::count(settings.samples_per_milestone);
    loop {
        // Lazy evaluation: while the roadmap joins s and g, check the edges of its shortest path between them.
        while let Some(path) = rm.shortest_path(s, g) {
            if let Some(segments) = check_path(&space, rm, s, &path, &mut stats) {
                let path = extract(&space, rm, s, &path, segments, settings, rng, &mut stats);
                stats.checks.merge(&sampler.counts);
                return Ok(PrmResult { status: PrmStatus::Found, path, stats });
            }
        }
        let exhausted = if stats.attempts >= settings.budget.count {
            Some(Exhausted::Count)
        } else if deadline.passed() {
            Some(Exhausted::WallClock)
        } else {
            None
        };
        if let Some(reason) = exhausted {
            stats.checks.merge(&sampler.counts);
            return Ok(PrmResult { status: PrmStatus::NotFound(reason), path: Vec::new(), stats });
        }
        stats.attempts += 1;
        // When a limb must switch elbow branch, some attempts sample stretch points of such a limb, the only
        // places where it can.
        let milestone = if !switch_limbs.is_empty() && rng.random::<f64>() < STRETCH_SHARE {
            let limb = switch_limbs[rng.random_range(0..switch_limbs.len())];
            let mut found = None;
            for _ in 0..settings.samples_per_milestone {
                stats.samples += 1;
                if let Some(q) = sampler.try_stretched(rng, limb) {
                    found = Some(q);
                    break;
                }
            }
            found
        } else {
            let outcome = sampler.sample(rng, &milestone_budget);
            stats.samples += outcome.samples();
            match outcome {
                SampleOutcome::Found { config, .. } => Some(config),
                SampleOutcome::NotFound { .. } => None,
            }
        };
        if let Some(config) = milestone {
            stats.milestones += 1;
            rm.add_config(&space, &config, settings.neighbours);
        }
        if let Some(cb) = progress.as_mut() {
            let p = Progress { attempts: stats.attempts, budget: settings.budget.count, milestones: stats.milestones };
            if !cb(&p) {
                stats.checks.merge(&sampler.counts);
                return Ok(PrmResult { status: PrmStatus::NotFound(Exhausted::Cancelled), path: Vec::new(), stats });
            }
        }
    }
}

/// Checks `path` (from `s`): returns the waypoints of every edge, in path order, when all are valid; `None`
/// at the first invalid one, which it marks so.
///
/// The edges not checked yet go first, in path order: a path that fails at a new edge costs only its new
/// edges, not the discretisation of the edges earlier queries found valid. Those are discretised again (in
/// the direction this path takes them) only once every new edge has passed, for the waypoints.
fn check_path(
    space: &StanceSpace,
    rm: &mut Roadmap,
    s: usize,
    path: &[(usize, u32)],
    stats: &mut PrmStats,
) -> Option<Vec<Vec<Config>>> {
    let mut segments: Vec<Option<Vec<Config>>> = Vec::with_capacity(path.len());
    let mut u = s;
    for &(v, id) in path {
        if rm.edges[id as usize].state == EdgeState::Unknown {
            stats.edges_tested += 1;
            let seg = space.local_path(&rm.points[u], &rm.points[v], &mut stats.checks);
            if seg.is_none() {
                rm.invalidate(id);
                return None;
            }
            stats.edges_valid += 1;
            rm.edges[id as usize].state = EdgeState::Valid;
            segments.push(seg);
        } else {
            segments.push(None);
        }
        u = v;
    }
    let mut u = s;
    let mut out = Vec::with_capacity(path.len());
    for (&(v, id), seg) in path.iter().zip(segments) {
        match seg.or_else(|| space.local_path(&rm.points[u], &rm.points[v], &mut stats.checks)) {
            Some(seg) => out.push(seg),
            None => {
                rm.invalidate(id);
                return None;
            }
        }
        u = v;
    }
    Some(out)
}

/// Random shortcuts of the checked path, then its waypoints (the checked segments are reused).
#[allow(clippy::too_many_arguments)]
fn extract<R: Rng + ?Sized>(
    space: &StanceSpace,
    rm: &Roadmap,
    s: usize,
    path: &[(usize, u32)],
    segments: Vec<Vec<Config>>,
    settings: &PrmSettings,
    rng: &mut R,
    stats: &mut PrmStats,
) -> Vec<Config> {
    // Milestones of the path and the waypoints after each (the segment from the previous one).
    let mut pts: Vec<Point> = std::iter::once(rm.points[s]).chain(path.iter().map(|&(v, _)| rm.points[v])).collect();
    let mut segs: Vec<Vec<Config>> = std::iter::once(Vec::new()).chain(segments).collect();
    for _ in 0..settings.shortcut_attempts {
        if pts.len() < 3 {
            break;
        }
        let i = rng.random_range(0..pts.len() - 2);
        let j = rng.random_range(i + 2..pts.len());
        stats.edges_tested += 1;
        if let Some(seg) = space.local_path(&pts[i], &pts[j], &mut stats.checks) {
            stats.edges_valid += 1;
            pts.drain(i + 1..j);
            segs.drain(i + 1..j);
            segs[i + 1] = seg;
        }
    }
    let mut out = vec![pts[0].config];
    for seg in segs.into_iter().skip(1) {
        out.extend(seg);
    }
    out
}
