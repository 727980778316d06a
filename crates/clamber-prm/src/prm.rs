//! The one-step PRM planner: a path inside one stance's feasible space between two configurations.
//!
//! A query-driven PRM: the roadmap starts from the two query configurations, milestones are sampled
//! uniformly in `F_s` by [`StanceSampler`], and each new milestone is connected to its nearest neighbours
//! (k-d tree, same branch combination) in other roadmap components by the discretised straight-line local
//! planner. Plain (eager) edge checking was chosen over lazy PRM because a 3-to-5-D stance space gives short
//! edges and the checks are cheap (about a microsecond each); a lazy roadmap would mostly re-check the same
//! edges. Once start and goal share a component, the shortest roadmap path (Dijkstra) is shortcut and
//! discretised into waypoints that each pass the feasibility check and each step of which meets docs/model.md
//! section 6's bounds.

use crate::budget::{Budget, Exhausted};
use crate::sampler::{SampleOutcome, StanceSampler};
use crate::space::{Point, StanceSpace};
use clamber_model::{Config, Stance};
use clamber_statics::{Failure, FailureCounts, Statics, StaticsError};
use kiddo::MutableKdTree;
use kiddo::dist::SquaredEuclidean;
use rand::{Rng, RngExt};
use std::cmp::Reverse;
use std::collections::BinaryHeap;
use std::num::NonZeroUsize;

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

/// Nearest-neighbour index over the stance's coordinates: 3-D at a 4-hold stance (the free-limb coordinates
/// are all zero there, and k-d trees cannot split buckets of equal values), 5-D at a 3-hold stance. Points kiddo
/// refuses (more than a bucket of identical coordinates) fall back to a linear scan.
enum Index {
    Three(MutableKdTree<f64, 3>),
    Five(MutableKdTree<f64, 5>),
}

impl Index {
    fn add(&mut self, e: &[f64; 5], item: u32, overflow: &mut Vec<u32>) {
        let ok = match self {
            Index::Three(t) => t.add(&[e[0], e[1], e[2]], item).is_ok(),
            Index::Five(t) => t.add(e, item).is_ok(),
        };
        if !ok {
            overflow.push(item);
        }
    }

    fn nearest(&self, e: &[f64; 5], k: NonZeroUsize) -> Vec<u32> {
        match self {
            Index::Three(t) => t
                .query(&[e[0], e[1], e[2]])
                .nearest_n::<SquaredEuclidean<f64>>(k)
                .execute()
                .into_iter()
                .map(|n| n.item)
                .collect(),
            Index::Five(t) => {
                t.query(e).nearest_n::<SquaredEuclidean<f64>>(k).execute().into_iter().map(|n| n.item).collect()
            }
        }
    }
}

/// The roadmap of one stance: milestones (each feasible at the stance with all its holds as support), the
/// validated local paths between them, and their connected components.
///
/// [`plan`] builds a fresh one per query. A caller that plans several motions through the same stance (a
/// multi-step planner trying other witnesses of a transition) can keep one per stance and pass it to
/// [`plan_on`]: every milestone stays valid for any query at that stance, so a later query starts from
/// everything earlier ones built, and often connects at once.
pub struct Roadmap {
    stance: Stance,
    points: Vec<Point>,
    adj: Vec<Vec<(usize, f64)>>,
    parent: Vec<usize>,
    tree: Index,
    overflow: Vec<u32>,
    /// Query endpoints already in the roadmap (a multi-step planner queries from the same witness again).
    endpoints: Vec<(Config, usize)>,
}

impl std::fmt::Debug for Roadmap {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Roadmap").field("stance", &self.stance).field("milestones", &self.points.len()).finish()
    }
}

impl Roadmap {
    /// An empty roadmap for `stance`.
    pub fn new(stance: Stance) -> Roadmap {
        let tree = if stance.num_holds() == clamber_model::NUM_LIMBS {
            Index::Three(MutableKdTree::default())
        } else {
            Index::Five(MutableKdTree::default())
        };
        Roadmap {
            stance,
            points: Vec::new(),
            adj: Vec::new(),
            parent: Vec::new(),
            tree,
            overflow: Vec::new(),
            endpoints: Vec::new(),
        }
    }

    /// The stance.
    pub fn stance(&self) -> Stance {
        self.stance
    }

    /// Milestones so far (query endpoints included).
    pub fn len(&self) -> usize {
        self.points.len()
    }

    /// Whether the roadmap has no milestones.
    pub fn is_empty(&self) -> bool {
        self.points.is_empty()
    }

    /// The milestone of query endpoint `q`, added (and connected) if it is new.
    fn endpoint(&mut self, space: &StanceSpace, q: &Config, neighbours: usize, stats: &mut PrmStats) -> usize {
        if let Some(&(_, i)) = self.endpoints.iter().find(|(c, _)| c == q) {
            return i;
        }
        let i = self.add(space, space.point(q), neighbours, stats);
        self.endpoints.push((*q, i));
        i
    }

    /// Adds milestone `p` and connects it to its nearest compatible neighbours in other components.
    fn add(&mut self, space: &StanceSpace, p: Point, neighbours: usize, stats: &mut PrmStats) -> usize {
        // Neighbours on incompatible branches are skipped, so ask for more than needed.
        let k = NonZeroUsize::new(3 * neighbours + 1).expect("non-zero");
        let i = self.points.len();
        let e = space.embed(&p);
        self.points.push(p);
        self.adj.push(Vec::new());
        self.parent.push(i);
        self.tree.add(&e, i as u32, &mut self.overflow);
        let mut near = self.tree.nearest(&e, k);
        if !self.overflow.is_empty() {
            near.extend(self.overflow.iter().copied());
            near.sort_by(|&a, &b| {
                dist(&e, &space.embed(&self.points[a as usize]))
                    .total_cmp(&dist(&e, &space.embed(&self.points[b as usize])))
            });
            near.dedup();
        }
        let mut tried = 0;
        for n in near {
            let j = n as usize;
            if j == i || StanceSpace::segment_key(&self.points[j], &p).is_none() {
                continue;
            }
            tried += 1;
            if tried > neighbours {
                break;
            }
            if self.find(i) == self.find(j) {
                continue;
            }
            stats.edges_tested += 1;
            if space.local_path(&self.points[j], &self.points[i], &mut stats.checks).is_some() {
                stats.edges_valid += 1;
                let w = dist(&e, &space.embed(&self.points[j]));
                self.adj[i].push((j, w));
                self.adj[j].push((i, w));
                self.union(i, j);
            }
        }
        i
    }

    fn find(&mut self, mut i: usize) -> usize {
        while self.parent[i] != i {
            self.parent[i] = self.parent[self.parent[i]];
            i = self.parent[i];
        }
        i
    }
    fn union(&mut self, a: usize, b: usize) {
        let (ra, rb) = (self.find(a), self.find(b));
        if ra != rb {
            self.parent[ra.max(rb)] = ra.min(rb);
        }
    }
}

fn dist(a: &[f64; 5], b: &[f64; 5]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y).powi(2)).sum::<f64>().sqrt()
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
    let stance = rm.stance;
    if stance.num_holds() < 3 {
        return Err(PrmError::Stance(stance));
    }
    let checker = statics.checker(stance, stance.limbs())?;
    for (which, q) in [("start", start), ("goal", goal)] {
        checker.check(q).map_err(|failure| PrmError::Endpoint { which, failure })?;
    }
    let space = StanceSpace::new(checker.clone());
    let mut sampler = StanceSampler::new(checker);
    let mut stats = PrmStats::default();
    let deadline = settings.budget.deadline();
    let s = rm.endpoint(&space, start, settings.neighbours, &mut stats);
    let g = rm.endpoint(&space, goal, settings.neighbours, &mut stats);
    if s == g {
        return Ok(PrmResult { status: PrmStatus::Found, path: vec![*start, *goal], stats });
    }
    let milestone_budget = Budget::count(settings.samples_per_milestone);
    loop {
        if rm.find(s) == rm.find(g) {
            let path = extract(&space, rm, s, g, settings, rng, &mut stats);
            stats.checks.merge(&sampler.counts);
            return Ok(PrmResult { status: PrmStatus::Found, path, stats });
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
        // Some attempts sample stretch points, where a contact limb can switch elbow branch; more of them
        // when start and goal are on different branches.
        let cross = rm.points[s].key != rm.points[g].key;
        let stretch_share = if cross { 0.4 } else { 0.1 };
        let milestone = if rng.random::<f64>() < stretch_share {
            let limbs = sampler.contact_limbs();
            let limb = limbs[rng.random_range(0..limbs.len())];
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
            rm.add(&space, space.point(&config), settings.neighbours, &mut stats);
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

/// Dijkstra on the roadmap, random shortcuts, then discretisation into waypoints.
fn extract<R: Rng + ?Sized>(
    space: &StanceSpace,
    rm: &mut Roadmap,
    s: usize,
    g: usize,
    settings: &PrmSettings,
    rng: &mut R,
    stats: &mut PrmStats,
) -> Vec<Config> {
    let n = rm.points.len();
    let mut best = vec![f64::INFINITY; n];
    let mut prev = vec![usize::MAX; n];
    let mut heap = BinaryHeap::new();
    best[s] = 0.0;
    heap.push(Reverse((OrdF64(0.0), s)));
    while let Some(Reverse((OrdF64(d), u))) = heap.pop() {
        if u == g {
            break;
        }
        if d > best[u] {
            continue;
        }
        for &(v, w) in &rm.adj[u] {
            let nd = d + w;
            if nd < best[v] {
                best[v] = nd;
                prev[v] = u;
                heap.push(Reverse((OrdF64(nd), v)));
            }
        }
    }
    let mut nodes = vec![g];
    while *nodes.last().expect("non-empty") != s {
        nodes.push(prev[*nodes.last().expect("non-empty")]);
    }
    nodes.reverse();
    let mut pts: Vec<Point> = nodes.iter().map(|&i| rm.points[i]).collect();
    for _ in 0..settings.shortcut_attempts {
        if pts.len() < 3 {
            break;
        }
        let i = rng.random_range(0..pts.len() - 2);
        let j = rng.random_range(i + 2..pts.len());
        stats.edges_tested += 1;
        if space.local_path(&pts[i], &pts[j], &mut stats.checks).is_some() {
            stats.edges_valid += 1;
            pts.drain(i + 1..j);
        }
    }
    let mut path = vec![pts[0].config];
    for w in pts.windows(2) {
        let seg = space.local_path(&w[0], &w[1], &mut stats.checks).expect("roadmap edges were validated");
        path.extend(seg);
    }
    path
}

#[derive(Debug, Clone, Copy, PartialEq)]
struct OrdF64(f64);
impl Eq for OrdF64 {}
impl PartialOrd for OrdF64 {
    fn partial_cmp(&self, o: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(o))
    }
}
impl Ord for OrdF64 {
    fn cmp(&self, o: &Self) -> std::cmp::Ordering {
        self.0.total_cmp(&o.0)
    }
}
