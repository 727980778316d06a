//! The search engine shared by the three planners.
//!
//! One uniform-cost search over an explicit, growing graph. The planners differ in how a new transition enters
//! the graph and what it costs:
//!
//! | planner | a transition met is... | node cost |
//! |---|---|---|
//! | Basic | sampled now (low budget); added only if a witness is found | 1 (breadth-first) |
//! | Pruned | classified; added only if predicted feasible | 1 (breadth-first) |
//! | Fuzzy | classified; always added | `-ln P(T)`; 0 once sampled |
//!
//! When the goal is popped, transitions along its path are sampled (Pruned, Fuzzy: high budget), then the PRM
//! connects consecutive witnesses. A failed transition removes its nodes; a failed PRM query removes its edge.
//! Each change repairs the lowest-cost predecessors incrementally: a cost decrease propagates forward from the
//! changed node; a removal invalidates only the shortest-path subtree below it, which is re-seeded from its
//! surviving predecessors and re-propagated. Ties in the frontier are broken by insertion order, so
//! the search is deterministic.

use crate::graph::{NodeKey, Role, TransitionKey, grasp_candidates};
use crate::planner::{
    Motion, MspSettings, MspStats, PlanError, PlanResult, PlanStatus, Planner, TransitionClassifier,
    TransitionPredictor,
};
use clamber_model::{Config, LimbSet, NUM_LIMBS, Problem, Stance};
use clamber_prm::{Budget, Exhausted, PrmSettings, PrmStatus, Roadmap, StanceSampler, Termination, prm};
use clamber_statics::Statics;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::cmp::Reverse;
use std::collections::BinaryHeap;
use std::time::Instant;

/// The engine's maps, hashed with foldhash's fixed-seed hasher: std's SipHash, built against hash flooding,
/// was about 9% of a Fuzzy-MSP run on paper-3, and these keys are the planner's own.
type HashMap<K, V> = std::collections::HashMap<K, V, foldhash::fast::FixedState>;

/// No edge (or no node).
const NONE: u32 = u32::MAX;

/// What the engine knows of a transition it has met.
#[derive(Debug, Clone, Copy)]
struct Trans {
    /// Node ids of the Release and Grasp roles, or [`NONE`].
    nodes: [u32; 2],
    /// The classifier's probability; NaN until classified.
    prob: f64,
}

impl Trans {
    const NEW: Trans = Trans { nodes: [NONE, NONE], prob: f64::NAN };
}

fn role_index(role: Role) -> usize {
    match role {
        Role::Release => 0,
        Role::Grasp => 1,
    }
}

/// Witnesses drawn per transition before an edge into it is given up.
const MAX_WITNESSES: u32 = 3;

#[derive(Debug, Clone, Copy, PartialEq)]
enum Sample {
    Feasible(Config),
    Infeasible,
}

#[derive(Debug)]
struct Node {
    key: NodeKey,
    cost: f64,
    g: f64,
    pred: Option<usize>,
    /// Out-edges: `edges[out.0 .. out.0 + out.1]`. They are contiguous because a node's successors are all
    /// made when it is expanded.
    out: (u32, u32),
    /// The most recent in-edge; the others follow through [`Edge::next_in`].
    first_in: u32,
    expanded: bool,
    alive: bool,
}

/// An edge of the explored graph (a one-step motion between two nodes). Edges live in one array, so that
/// making a node allocates nothing.
#[derive(Debug, Clone, Copy)]
struct Edge {
    from: u32,
    to: u32,
    /// The next (older) in-edge of `to`, or [`NONE`].
    next_in: u32,
    alive: bool,
}

/// A heap key: a non-negative cost in the high 64 bits (the bits of a non-negative f64 order as the f64
/// does), a tie-breaker in the low 64. One integer compare per heap step, and 16 bytes per entry.
fn heap_key(cost: f64, low: u64) -> u128 {
    debug_assert!(cost >= 0.0, "costs are non-negative");
    // `+ 0.0` turns -0.0 (from -ln 1) into +0.0, whose bits order correctly.
    (((cost + 0.0).to_bits() as u128) << 64) | low as u128
}

fn heap_cost(key: u128) -> f64 {
    f64::from_bits((key >> 64) as u64)
}

struct Engine<'a> {
    problem: &'a Problem,
    statics: Statics,
    planner: Planner<'a>,
    settings: &'a MspSettings,
    rng: ChaCha8Rng,
    nodes: Vec<Node>,
    edges: Vec<Edge>,
    /// Reused by `expand` for the successor keys and ids.
    succ_buf: Vec<NodeKey>,
    id_buf: Vec<u32>,
    /// The successors of Release nodes per 3-hold stance: `succ_ids[start .. start + len]`.
    release_succs: HashMap<Stance, (u32, u32)>,
    succ_ids: Vec<u32>,
    /// Per transition met: its nodes (by role) and its classifier probability. One map, so that meeting a
    /// transition costs one lookup.
    trans: HashMap<TransitionKey, Trans>,
    samples: HashMap<TransitionKey, Sample>,
    motions: HashMap<(usize, usize), Vec<Config>>,
    /// One-step roadmaps per stance, with the milestone attempts spent on them, reused by later queries
    /// through the same stance.
    roadmaps: HashMap<Stance, (Roadmap, u64)>,
    /// Witnesses drawn per transition (a transition may have several components; see `validate`).
    witnesses: HashMap<TransitionKey, u32>,
    /// Entries `heap_key(f, seq << 32 | id)`: ties broken by insertion order.
    frontier: BinaryHeap<Reverse<u128>>,
    seq: u64,
    start_config: Config,
    stats: MspStats,
    /// The run's deadline and cancel flag; seen by the search loop, the sampler and the PRM.
    stop: Termination,
    /// Set once `stop` has fired inside a sampler or PRM call, so that its "not found" is never taken
    /// for infeasibility.
    stopped: Option<Exhausted>,
}

/// The stance a motion into the node `key` goes through.
fn motion_stance(key: NodeKey) -> Stance {
    match key {
        NodeKey::At(t, Role::Release) => t.stance,
        NodeKey::At(t, Role::Grasp) => t.stance.release(t.free_limb),
        NodeKey::Start => unreachable!("no edge leads to the start"),
    }
}

fn transition_of(key: NodeKey) -> Option<TransitionKey> {
    match key {
        NodeKey::Start => None,
        NodeKey::At(t, _) => Some(t),
    }
}

/// Plans `problem` with `planner`, all randomness from `seed`.
pub fn plan(
    problem: &Problem,
    planner: Planner<'_>,
    settings: &MspSettings,
    seed: u64,
) -> Result<PlanResult, PlanError> {
    plan_until(problem, planner, settings, seed, &Termination::never())
}

/// [`plan`] that also stops when `stop` says so: a deadline or a cancel flag raised from another thread.
/// `stop` reaches the search loop, every transition sample and every one-step PRM query, so a cancelled run
/// ends promptly with [`PlanStatus::NotFound`]`(`[`Exhausted::Cancelled`]`)` (`cancelled` in a plan file),
/// and one past its deadline with [`Exhausted::WallClock`]. Nothing an interrupted query did not finish is
/// taken as infeasible.
pub fn plan_until(
    problem: &Problem,
    planner: Planner<'_>,
    settings: &MspSettings,
    seed: u64,
    stop: &Termination,
) -> Result<PlanResult, PlanError> {
    settings.validate()?;
    let t_total = Instant::now();
    if problem.start_stance.num_holds() != NUM_LIMBS {
        return Err(PlanError::StartStance);
    }
    let statics = Statics::new(problem.robot.clone(), problem.terrain.clone());
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut stats = MspStats::default();
    let stop = match settings.wall_clock().and_then(|d| t_total.checked_add(d)) {
        Some(deadline) => stop.clone().or_at(deadline),
        None => stop.clone(),
    };
    let empty = |status, stats| Ok(PlanResult { status, motions: Vec::new(), goal_stance: None, stats });
    // The start configuration: given, or sampled in F_start.
    let start_config = match problem.start_config {
        Some(q) => {
            statics.check(&q, problem.start_stance)?.map_err(PlanError::InfeasibleStart)?;
            q
        }
        None => {
            let t = Instant::now();
            let checker = statics.checker(problem.start_stance, problem.start_stance.limbs())?;
            let out = StanceSampler::new(checker).sample_until(&mut rng, &Budget::count(settings.start_budget), &stop);
            stats.time_s.sampling += t.elapsed().as_secs_f64();
            match out {
                clamber_prm::SampleOutcome::Found { config, .. } => config,
                clamber_prm::SampleOutcome::NotFound { reason, .. } => {
                    stats.time_s.total = t_total.elapsed().as_secs_f64();
                    return empty(PlanStatus::NotFound(reason), stats);
                }
            }
        }
    };
    if problem.start_stance.uses(problem.goal_hold) {
        // A hand is already on the goal hold: the empty plan.
        stats.time_s.total = t_total.elapsed().as_secs_f64();
        return Ok(PlanResult {
            status: PlanStatus::Found,
            motions: Vec::new(),
            goal_stance: Some(problem.start_stance),
            stats,
        });
    }
    let mut e = Engine {
        problem,
        statics,
        planner,
        settings,
        rng,
        nodes: Vec::new(),
        edges: Vec::new(),
        succ_buf: Vec::new(),
        id_buf: Vec::new(),
        release_succs: HashMap::default(),
        succ_ids: Vec::new(),
        trans: HashMap::default(),
        samples: HashMap::default(),
        motions: HashMap::default(),
        roadmaps: HashMap::default(),
        witnesses: HashMap::default(),
        frontier: BinaryHeap::new(),
        seq: 0,
        start_config,
        stats,
        stop,
        stopped: None,
    };
    let start = e.new_node(NodeKey::Start, 0.0);
    e.nodes[start].g = 0.0;
    e.push(start);
    let outcome = e.search();
    let mut stats = e.stats;
    let result = match outcome {
        Ok(path) => {
            let motions = e.assemble(&path);
            stats.path_length = motions.len() as u64;
            let goal_stance = transition_of(e.nodes[*path.last().expect("non-empty")].key).map(|t| t.stance);
            PlanResult { status: PlanStatus::Found, motions, goal_stance, stats }
        }
        Err(reason) => {
            PlanResult { status: PlanStatus::NotFound(reason), motions: Vec::new(), goal_stance: None, stats }
        }
    };
    let mut result = result;
    let t = &mut result.stats.time_s;
    t.total = t_total.elapsed().as_secs_f64();
    t.other = (t.total - t.sampling - t.classifier - t.planning).max(0.0);
    Ok(result)
}

impl<'a> Engine<'a> {
    fn new_node(&mut self, key: NodeKey, cost: f64) -> usize {
        let id = self.nodes.len();
        self.nodes.push(Node {
            key,
            cost,
            g: f64::INFINITY,
            pred: None,
            out: (0, 0),
            first_in: NONE,
            expanded: false,
            alive: true,
        });
        if let NodeKey::At(t, role) = key {
            self.trans.entry(t).or_insert(Trans::NEW).nodes[role_index(role)] = id as u32;
        }
        id
    }

    /// The node of `key`, if it has been made (the start is node 0).
    fn node_of(&self, key: NodeKey) -> Option<usize> {
        match key {
            NodeKey::Start => Some(0),
            NodeKey::At(t, role) => {
                self.trans.get(&t).map(|x| x.nodes[role_index(role)]).filter(|&m| m != NONE).map(|m| m as usize)
            }
        }
    }

    fn push(&mut self, id: usize) {
        self.seq += 1;
        let f = self.nodes[id].g + self.heuristic(id);
        self.frontier.push(Reverse(heap_key(f, (self.seq << 32) | id as u64)));
    }

    /// Fuzzy-MSP's goal-distance term (0 for the breadth-first planners and for weight 0): at least
    /// `ceil(D / B)` more grasps, each entering at least one unsampled transition.
    fn heuristic(&self, id: usize) -> f64 {
        let Planner::Fuzzy(c, posterior) = self.planner else { return 0.0 };
        if self.settings.heuristic_weight == 0.0 {
            return 0.0;
        }
        let (stance, skip) = match self.nodes[id].key {
            NodeKey::Start => (self.problem.start_stance, None),
            NodeKey::At(t, Role::Release) => (t.stance, Some(t.free_limb)),
            NodeKey::At(t, Role::Grasp) => (t.stance, None),
        };
        let Some(goal) = self.problem.terrain.hold(self.problem.goal_hold) else { return 0.0 };
        let d = (0..NUM_LIMBS)
            .filter(|&i| Some(i) != skip)
            .filter_map(|i| stance.hold(i).and_then(|h| self.problem.terrain.hold(h)))
            .map(|h| (h.pos - goal.pos).norm())
            .fold(f64::INFINITY, f64::min);
        let b =
            (0..NUM_LIMBS).map(|k| crate::graph::hand_distance_bound(&self.problem.robot, 0, k)).fold(0.0, f64::max);
        let grasps = (d / b).ceil().max(0.0);
        let step = -posterior.probability(1.0, c, self.settings.prior).ln();
        self.settings.heuristic_weight * step * grasps
    }

    fn is_goal(&self, key: NodeKey) -> bool {
        matches!(key, NodeKey::At(t, Role::Grasp) if t.stance.hold(t.free_limb) == Some(self.problem.goal_hold))
    }

    /// Why the run must stop now (deadline or cancellation), if it must.
    fn stop_reason(&self) -> Option<Exhausted> {
        self.stopped.or_else(|| self.stop.reason())
    }

    /// Samples transition `t` with `budget` (cached). With `near` (the configuration a motion to the witness
    /// would start from, and the limbs that keep their holds in that motion), the first half of the budget
    /// requires those limbs on `near`'s elbow branches and the second half only prefers them. Contact limbs
    /// switch branch only through an exact stretch, so a witness on other branches is often unreachable.
    fn sample(&mut self, t: TransitionKey, budget: u64, near: Option<(Config, LimbSet)>) -> Sample {
        if let Some(s) = self.samples.get(&t) {
            return *s;
        }
        // A stopped run samples nothing more; its callers see `stopped` and end (nothing is recorded).
        if self.stopped.is_some() {
            return Sample::Infeasible;
        }
        let t0 = Instant::now();
        let stop = &self.stop;
        // Ok(None): not found within the count; Err: interrupted by `stop` (which proves nothing).
        let draw =
            |s: &mut StanceSampler, rng: &mut ChaCha8Rng, n: u64| match s.sample_until(rng, &Budget::count(n), stop) {
                clamber_prm::SampleOutcome::Found { config, .. } => Ok(Some(config)),
                clamber_prm::SampleOutcome::NotFound { reason: Exhausted::Count, .. } => Ok(None),
                clamber_prm::SampleOutcome::NotFound { reason, .. } => Err(reason),
            };
        let mut interrupted = None;
        let s = match StanceSampler::transition(&self.statics, t.stance, t.free_limb) {
            Ok(s) => {
                let found = match near {
                    Some((q, kept)) => {
                        let mut s = s.require_branches_of(&q, kept);
                        match draw(&mut s, &mut self.rng, budget / 2) {
                            Ok(None) => {
                                s.relax();
                                draw(&mut s, &mut self.rng, budget - budget / 2)
                            }
                            other => other,
                        }
                    }
                    None => {
                        let mut s = s;
                        draw(&mut s, &mut self.rng, budget)
                    }
                };
                let found = match found {
                    Ok(found) => found,
                    Err(reason) => {
                        interrupted = Some(reason);
                        None
                    }
                };
                if let Some(reason) = interrupted {
                    self.stats.time_s.sampling += t0.elapsed().as_secs_f64();
                    self.stopped = Some(reason);
                    return Sample::Infeasible;
                }
                match found {
                    Some(q) => Sample::Feasible(q),
                    None => Sample::Infeasible,
                }
            }
            Err(_) => Sample::Infeasible,
        };
        self.stats.time_s.sampling += t0.elapsed().as_secs_f64();
        self.stats.transitions_sampled += 1;
        match s {
            Sample::Feasible(_) => self.stats.transitions_sampled_feasible += 1,
            Sample::Infeasible => self.stats.sampling_failures += 1,
        }
        self.samples.insert(t, s);
        s
    }

    /// The classifier's probability for `t`: `known` if it was classified before (the caller records a new
    /// one in `trans`).
    fn classify(&mut self, c: &dyn TransitionPredictor, t: TransitionKey, known: f64) -> f64 {
        if !known.is_nan() {
            return known;
        }
        let t0 = Instant::now();
        // A user's predictor may answer outside [0, 1] or NaN: clamp, and treat NaN as "no information".
        let p = c.probability(&TransitionClassifier::transition(&self.problem.terrain, &t));
        let p = if p.is_nan() { 0.5 } else { p.clamp(0.0, 1.0) };
        self.stats.time_s.classifier += t0.elapsed().as_secs_f64();
        self.stats.transitions_classified += 1;
        if p >= c.threshold() {
            self.stats.transitions_predicted_feasible += 1;
        }
        p
    }

    /// The cost of entering a new node for transition `t`, or `None` if the planner keeps it out of the graph;
    /// with the classifier's probability (`known` if already classified, NaN if not classified).
    fn admit(&mut self, t: TransitionKey, near: Option<(Config, LimbSet)>, known: f64) -> (Option<f64>, f64) {
        let sampled = self.samples.get(&t).copied();
        if let Some(Sample::Infeasible) = sampled {
            return (None, known);
        }
        match self.planner {
            Planner::Basic => match self.sample(t, self.settings.explore_budget, near) {
                Sample::Feasible(_) => (Some(1.0), known),
                Sample::Infeasible => (None, known),
            },
            Planner::Pruned(c) => {
                if sampled.is_some() {
                    return (Some(1.0), known);
                }
                let p = self.classify(c, t, known);
                ((p >= c.threshold()).then_some(1.0), p)
            }
            Planner::Fuzzy(c, posterior) => {
                if sampled.is_some() {
                    return (Some(0.0), known);
                }
                let p = self.classify(c, t, known);
                (Some(-posterior.probability(p, c, self.settings.prior).ln()), p)
            }
        }
    }

    /// Appends the successor keys of `key` to `out`.
    fn successors(&self, key: NodeKey, out: &mut Vec<NodeKey>) {
        let robot = &self.problem.robot;
        let terrain = &self.problem.terrain;
        match key {
            NodeKey::Start => out.extend((0..NUM_LIMBS).map(|j| {
                NodeKey::At(TransitionKey { stance: self.problem.start_stance, free_limb: j }, Role::Release)
            })),
            NodeKey::At(t, Role::Grasp) => out.extend(
                (0..NUM_LIMBS)
                    .filter(|&j| j != t.free_limb)
                    .map(|j| NodeKey::At(TransitionKey { stance: t.stance, free_limb: j }, Role::Release)),
            ),
            // Every hold the 3-hold stance could grasp, the released one included (`expand` skips it).
            NodeKey::At(t, Role::Release) => {
                let r = t.stance.release(t.free_limb);
                out.extend(grasp_candidates(robot, terrain, r, t.free_limb).map(|h| {
                    NodeKey::At(TransitionKey { stance: r.grasp(t.free_limb, h), free_limb: t.free_limb }, Role::Grasp)
                }))
            }
        }
    }

    /// The out-edges of `n` (alive or not), as edge indices.
    fn out_edges(&self, n: usize) -> std::ops::Range<usize> {
        let (start, len) = self.nodes[n].out;
        start as usize..(start + len) as usize
    }

    /// The alive predecessor of `u` with the lowest finite `g`, with that `g`. Ties go to the oldest edge.
    fn best_pred(&self, u: usize) -> Option<(f64, usize)> {
        let mut best: Option<(f64, usize)> = None;
        let mut e = self.nodes[u].first_in;
        while e != NONE {
            let edge = self.edges[e as usize];
            let p = edge.from as usize;
            let g = self.nodes[p].g;
            if edge.alive && self.nodes[p].alive && g.is_finite() && best.is_none_or(|(b, _)| g <= b) {
                best = Some((g, p));
            }
            e = edge.next_in;
        }
        best
    }

    fn expand(&mut self, n: usize) {
        self.nodes[n].expanded = true;
        self.stats.expansions += 1;
        self.nodes[n].out = (self.edges.len() as u32, 0);
        let mut ids = std::mem::take(&mut self.id_buf);
        ids.clear();
        // Release nodes of different 4-hold stances share their 3-hold stance, and so their successors (most
        // Release expansions on paper-3 repeat one): those are resolved to node ids once, for the 3-hold
        // stance, and each Release node skips the one that re-grasps the hold it releases.
        let key = self.nodes[n].key;
        let shared = match key {
            NodeKey::At(t, Role::Release) => Some(t.stance.release(t.free_limb)),
            _ => None,
        };
        if let Some((start, len)) = shared.and_then(|r| self.release_succs.get(&r).copied()) {
            ids.extend_from_slice(&self.succ_ids[start as usize..(start + len) as usize]);
        } else {
            let mut succ = std::mem::take(&mut self.succ_buf);
            succ.clear();
            self.successors(key, &mut succ);
            for &key in &succ {
                let NodeKey::At(t, role) = key else { unreachable!("successors are transitions") };
                let known = self.trans.get(&t).copied();
                let m = match known.map(|x| x.nodes[role_index(role)]) {
                    Some(m) if m != NONE => m as usize,
                    _ => {
                        let near = self.config_of(n).map(|q| (q, motion_stance(key).limbs()));
                        // A transition kept out stays out: its sample and probability are cached.
                        let (cost, p) = self.admit(t, near, known.map_or(f64::NAN, |x| x.prob));
                        if !p.is_nan() {
                            self.trans.entry(t).or_insert(Trans::NEW).prob = p;
                        }
                        match cost {
                            Some(cost) => self.new_node(key, cost),
                            None => continue,
                        }
                    }
                };
                ids.push(m as u32);
            }
            self.succ_buf = succ;
            if let Some(r) = shared {
                let start = self.succ_ids.len() as u32;
                self.succ_ids.extend_from_slice(&ids);
                self.release_succs.insert(r, (start, ids.len() as u32));
            }
        }
        let regrasp = match key {
            NodeKey::At(t, Role::Release) => Some(NodeKey::At(t, Role::Grasp)),
            _ => None,
        };
        for &m in &ids {
            let m = m as usize;
            if !self.nodes[m].alive || Some(self.nodes[m].key) == regrasp {
                continue;
            }
            // Successor keys are distinct, so this is the only edge from n to m.
            let e = self.edges.len() as u32;
            self.edges.push(Edge { from: n as u32, to: m as u32, next_in: self.nodes[m].first_in, alive: true });
            self.nodes[m].first_in = e;
            self.nodes[n].out.1 += 1;
            let cand = self.nodes[n].g + self.nodes[m].cost;
            if cand < self.nodes[m].g {
                self.nodes[m].g = cand;
                self.nodes[m].pred = Some(n);
                // An unexpanded node only needs its frontier entry; an expanded one passes the decrease on.
                if self.nodes[m].expanded { self.propagate(vec![m]) } else { self.push(m) }
            }
        }
        self.id_buf = ids;
    }

    /// Forward propagation of lowered `g` values from `seeds` (whose `g` and `pred` are already set): expanded
    /// nodes pass the decrease on to their successors; every touched node re-enters the frontier.
    fn propagate(&mut self, seeds: Vec<usize>) {
        let mut heap: BinaryHeap<Reverse<u128>> =
            seeds.iter().map(|&s| Reverse(heap_key(self.nodes[s].g, s as u64))).collect();
        while let Some(Reverse(key)) = heap.pop() {
            let (g, u) = (heap_cost(key), key as u32 as usize);
            if g != self.nodes[u].g || !self.nodes[u].alive {
                continue;
            }
            if !self.nodes[u].expanded {
                self.push(u);
                continue;
            }
            for e in self.out_edges(u) {
                let edge = self.edges[e];
                let v = edge.to as usize;
                let cand = g + self.nodes[v].cost;
                if edge.alive && self.nodes[v].alive && cand < self.nodes[v].g {
                    self.nodes[v].g = cand;
                    self.nodes[v].pred = Some(u);
                    heap.push(Reverse(heap_key(cand, v as u64)));
                }
            }
        }
    }

    /// Invalidates the shortest-path subtree rooted at `root` and re-seeds it from surviving predecessors.
    fn repair_subtree(&mut self, root: usize) {
        let mut subtree = vec![root];
        let mut marked = vec![false; self.nodes.len()];
        marked[root] = true;
        let mut k = 0;
        while k < subtree.len() {
            let u = subtree[k];
            for e in self.out_edges(u) {
                let v = self.edges[e].to as usize;
                if self.edges[e].alive && self.nodes[v].pred == Some(u) && !marked[v] {
                    marked[v] = true;
                    subtree.push(v);
                }
            }
            k += 1;
        }
        for &u in &subtree {
            self.nodes[u].g = f64::INFINITY;
            self.nodes[u].pred = None;
        }
        let mut seeds = Vec::new();
        for &u in &subtree {
            if !self.nodes[u].alive {
                continue;
            }
            if let Some((g, p)) = self.best_pred(u) {
                self.nodes[u].g = g + self.nodes[u].cost;
                self.nodes[u].pred = Some(p);
                seeds.push(u);
            }
        }
        self.propagate(seeds);
    }

    /// Removes every node of transition `t` (it has no witness).
    fn remove_transition(&mut self, t: TransitionKey) {
        for role in [Role::Release, Role::Grasp] {
            if let Some(m) = self.node_of(NodeKey::At(t, role))
                && self.nodes[m].alive
            {
                self.nodes[m].alive = false;
                self.repair_subtree(m);
            }
        }
    }

    /// Sets the cost of the nodes of transitions `ts` to 0 (each has a witness) and propagates the decreases in
    /// one pass, so that a region downstream of several of them is updated once, not once per transition.
    fn certain(&mut self, ts: &[TransitionKey]) {
        let mut seeds = Vec::new();
        for &t in ts {
            for role in [Role::Release, Role::Grasp] {
                if let Some(m) = self.node_of(NodeKey::At(t, role))
                    && self.nodes[m].alive
                    && self.nodes[m].cost > 0.0
                {
                    self.nodes[m].cost = 0.0;
                    seeds.push(m);
                }
            }
        }
        // A seed's predecessors may be seeds too: recompute each from all of them, then propagate.
        let mut lowered = Vec::with_capacity(seeds.len());
        for m in seeds {
            if let Some((g, p)) = self.best_pred(m)
                && g < self.nodes[m].g
            {
                self.nodes[m].g = g;
                self.nodes[m].pred = Some(p);
                lowered.push(m);
            }
        }
        self.propagate(lowered);
    }

    fn remove_edge(&mut self, a: usize, b: usize) {
        for e in self.out_edges(a) {
            if self.edges[e].to as usize == b {
                self.edges[e].alive = false;
            }
        }
        if self.nodes[b].pred == Some(a) {
            self.repair_subtree(b);
        }
    }

    fn path_to(&self, goal: usize) -> Vec<usize> {
        let mut path = vec![goal];
        while let Some(p) = self.nodes[*path.last().expect("non-empty")].pred {
            path.push(p);
        }
        path.reverse();
        path
    }

    fn config_of(&self, n: usize) -> Option<Config> {
        match transition_of(self.nodes[n].key) {
            None => Some(self.start_config),
            Some(t) => match self.samples.get(&t) {
                Some(Sample::Feasible(q)) => Some(*q),
                _ => None,
            },
        }
    }

    /// The stance a motion from node `a` to node `b` goes through.
    fn motion_stance(&self, b: usize) -> Stance {
        motion_stance(self.nodes[b].key)
    }

    /// Validates a candidate path: witnesses for its transitions, then one-step motions. `Ok(true)` when the
    /// whole path is planned; `Ok(false)` after a failure (the graph has been repaired).
    fn validate(&mut self, path: &[usize]) -> Result<bool, Exhausted> {
        let mut found = Vec::new();
        for k in 1..path.len() {
            let n = path[k];
            let t = transition_of(self.nodes[n].key).expect("transition");
            if !self.samples.contains_key(&t) {
                if let Some(reason) = self.stop_reason() {
                    self.certain(&found);
                    return Err(reason);
                }
                let near = self.config_of(path[k - 1]).map(|q| (q, motion_stance(self.nodes[n].key).limbs()));
                match self.sample(t, self.settings.path_budget, near) {
                    Sample::Feasible(_) => found.push(t),
                    Sample::Infeasible => {
                        self.certain(&found);
                        if let Some(reason) = self.stopped {
                            return Err(reason);
                        }
                        self.remove_transition(t);
                        return Ok(false);
                    }
                }
            }
        }
        self.certain(&found);
        let prm_settings = self.settings.prm();
        let requery_settings =
            PrmSettings { budget: Budget::count(self.settings.prm_requery_milestones), ..prm_settings };
        for w in path.windows(2) {
            let (a, b) = (w[0], w[1]);
            loop {
                if self.motions.contains_key(&(a, b)) {
                    break;
                }
                if let Some(reason) = self.stop_reason() {
                    return Err(reason);
                }
                let (qa, qb) = (self.config_of(a).expect("sampled"), self.config_of(b).expect("sampled"));
                let stance = self.motion_stance(b);
                let t0 = Instant::now();
                self.stats.prm_queries += 1;
                // One roadmap per stance, kept across queries: a query on a roadmap that has had its full
                // budget only adds `prm_requery_milestones` attempts (its milestones already cover the stance).
                let (rm, attempts) = self.roadmaps.entry(stance).or_insert_with(|| (Roadmap::new(stance), 0));
                let settings = if *attempts >= prm_settings.budget.count { &requery_settings } else { &prm_settings };
                let stop = &self.stop;
                let mut watch = |_: &clamber_prm::Progress| stop.reason().is_none();
                let progress: Option<&mut dyn FnMut(&clamber_prm::Progress) -> bool> =
                    if stop.is_never() { None } else { Some(&mut watch) };
                let r = prm::plan_on(&self.statics, rm, &qa, &qb, settings, &mut self.rng, progress);
                if let Ok(r) = &r {
                    *attempts += r.stats.attempts;
                }
                self.stats.time_s.planning += t0.elapsed().as_secs_f64();
                if let Ok(r) = &r
                    && r.status == PrmStatus::Found
                {
                    self.motions.insert((a, b), r.path.clone());
                    break;
                }
                if let Ok(r) = &r
                    && let PrmStatus::NotFound(Exhausted::Cancelled | Exhausted::WallClock) = r.status
                    && let Some(reason) = self.stop_reason()
                {
                    return Err(reason);
                }
                self.stats.prm_failures += 1;
                // The witness of b may lie in another component of its transition (or on other elbow
                // branches) than the one reachable from a: draw another witness, as the paper's several
                // nodes per transition, before giving up on the edge.
                let t = transition_of(self.nodes[b].key).expect("transition");
                let drawn = self.witnesses.entry(t).or_insert(1);
                if *drawn >= MAX_WITNESSES {
                    self.remove_edge(a, b);
                    return Ok(false);
                }
                *drawn += 1;
                self.samples.remove(&t);
                let budget = match self.planner {
                    Planner::Basic => self.settings.explore_budget,
                    _ => self.settings.path_budget,
                };
                if let Sample::Infeasible = self.sample(t, budget, Some((qa, stance.limbs()))) {
                    if let Some(reason) = self.stopped {
                        return Err(reason);
                    }
                    // No other witness found: keep the transition (it has one), lose only this edge.
                    self.samples.insert(t, Sample::Feasible(qb));
                    self.remove_edge(a, b);
                    return Ok(false);
                }
                // Motions planned to or from the old witness no longer join up.
                let ids: Vec<usize> =
                    [Role::Release, Role::Grasp].iter().filter_map(|r| self.node_of(NodeKey::At(t, *r))).collect();
                self.motions.retain(|(x, y), _| !ids.contains(x) && !ids.contains(y));
                // The earlier motions of this path stay valid unless they touched the transition.
                if path.iter().take_while(|&&n| n != b).any(|n| ids.contains(n) && *n != b) {
                    return Ok(false);
                }
            }
        }
        Ok(true)
    }

    fn search(&mut self) -> Result<Vec<usize>, Exhausted> {
        while let Some(Reverse(key)) = self.frontier.pop() {
            let (f, n) = (heap_cost(key), key as u32 as usize);
            let node = &self.nodes[n];
            // Entries left behind by repairs carry an outdated key: only the current one counts.
            if !node.alive || node.expanded || !node.g.is_finite() || f != node.g + self.heuristic(n) {
                continue;
            }
            if let Some(reason) = self.stop_reason() {
                return Err(reason);
            }
            if self.is_goal(node.key) {
                let path = self.path_to(n);
                if self.validate(&path)? {
                    return Ok(path);
                }
                // The graph changed; the goal may come back with a repaired path.
                if self.nodes[n].alive && self.nodes[n].g.is_finite() {
                    self.push(n);
                }
                continue;
            }
            if self.stats.expansions >= self.settings.max_expansions {
                return Err(Exhausted::Count);
            }
            // Node ids are 32-bit (heap keys); the graph cap bounds memory well before that.
            if (self.nodes.len() + self.edges.len()) as u64 >= self.settings.max_graph
                || self.nodes.len() >= u32::MAX as usize / 2
            {
                return Err(Exhausted::Memory);
            }
            self.expand(n);
        }
        // The frontier is empty: nothing reachable is left to try.
        Err(Exhausted::SearchSpace)
    }

    fn assemble(&self, path: &[usize]) -> Vec<Motion> {
        path.windows(2)
            .map(|w| Motion { stance: self.motion_stance(w[1]), waypoints: self.motions[&(w[0], w[1])].clone() })
            .collect()
    }
}
