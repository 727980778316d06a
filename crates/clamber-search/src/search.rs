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
use crate::planner::{Motion, MspSettings, MspStats, PlanError, PlanResult, PlanStatus, Planner, TransitionClassifier};
use clamber_model::{Config, NUM_LIMBS, Problem, Stance};
use clamber_prm::{Budget, Exhausted, PrmStatus, StanceSampler, prm};
use clamber_statics::Statics;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::cmp::Reverse;
use std::collections::{BinaryHeap, HashMap};
use std::time::Instant;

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
    preds: Vec<usize>,
    succs: Vec<usize>,
    expanded: bool,
    alive: bool,
}

#[derive(Debug, Clone, Copy, PartialEq)]
struct Ord64(f64);
impl Eq for Ord64 {}
impl PartialOrd for Ord64 {
    fn partial_cmp(&self, o: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(o))
    }
}
impl Ord for Ord64 {
    fn cmp(&self, o: &Self) -> std::cmp::Ordering {
        self.0.total_cmp(&o.0)
    }
}

struct Engine<'a> {
    problem: &'a Problem,
    statics: Statics,
    planner: Planner<'a>,
    settings: &'a MspSettings,
    rng: ChaCha8Rng,
    nodes: Vec<Node>,
    index: HashMap<NodeKey, usize>,
    samples: HashMap<TransitionKey, Sample>,
    probs: HashMap<TransitionKey, f64>,
    motions: HashMap<(usize, usize), Vec<Config>>,
    /// Witnesses drawn per transition (a transition may have several components; see `validate`).
    witnesses: HashMap<TransitionKey, u32>,
    frontier: BinaryHeap<Reverse<(Ord64, u64, usize)>>,
    seq: u64,
    start_config: Config,
    stats: MspStats,
    deadline: Option<Instant>,
}

fn transition_of(key: NodeKey) -> Option<TransitionKey> {
    match key {
        NodeKey::Start => None,
        NodeKey::At(t, _) => Some(t),
    }
}

pub(crate) fn run(
    problem: &Problem,
    planner: Planner<'_>,
    settings: &MspSettings,
    seed: u64,
) -> Result<PlanResult, PlanError> {
    let t_total = Instant::now();
    if problem.start_stance.num_holds() != NUM_LIMBS {
        return Err(PlanError::Problem("the start stance must have 4 holds".into()));
    }
    let statics = Statics::new(problem.robot.clone(), problem.terrain.clone());
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut stats = MspStats::default();
    let deadline = settings.wall_clock().map(|d| t_total + d);
    let empty = |status, stats| Ok(PlanResult { status, motions: Vec::new(), goal_stance: None, stats });
    // The start configuration: given, or sampled in F_start.
    let start_config = match problem.start_config {
        Some(q) => {
            let v = statics.check(&q, problem.start_stance).map_err(|e| PlanError::Problem(e.to_string()))?;
            v.map_err(|f| PlanError::Problem(format!("the start configuration is infeasible: {f}")))?;
            q
        }
        None => {
            let t = Instant::now();
            let checker = statics
                .checker(problem.start_stance, problem.start_stance.limbs())
                .map_err(|e| PlanError::Problem(e.to_string()))?;
            let out = StanceSampler::new(checker).sample(&mut rng, &Budget::count(settings.start_budget));
            stats.time_s.sampling += t.elapsed().as_secs_f64();
            match out.config() {
                Some(q) => *q,
                None => {
                    stats.time_s.total = t_total.elapsed().as_secs_f64();
                    return empty(PlanStatus::NotFound(Exhausted::Count), stats);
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
        index: HashMap::new(),
        samples: HashMap::new(),
        probs: HashMap::new(),
        motions: HashMap::new(),
        witnesses: HashMap::new(),
        frontier: BinaryHeap::new(),
        seq: 0,
        start_config,
        stats,
        deadline,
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
            preds: Vec::new(),
            succs: Vec::new(),
            expanded: false,
            alive: true,
        });
        self.index.insert(key, id);
        id
    }

    fn push(&mut self, id: usize) {
        self.seq += 1;
        let f = self.nodes[id].g + self.heuristic(id);
        self.frontier.push(Reverse((Ord64(f), self.seq, id)));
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

    fn out_of_time(&self) -> bool {
        self.deadline.is_some_and(|d| Instant::now() >= d)
    }

    /// Samples transition `t` with `budget` (cached), preferring the elbow branches of `near` (the
    /// configuration a motion to the witness would start from).
    fn sample(&mut self, t: TransitionKey, budget: u64, near: Option<Config>) -> Sample {
        if let Some(s) = self.samples.get(&t) {
            return *s;
        }
        let t0 = Instant::now();
        let sampler = StanceSampler::transition(&self.statics, t.stance, t.free_limb)
            .map(|s| if let Some(q) = &near { s.prefer_branches_of(q) } else { s });
        let s = match sampler {
            Ok(mut s) => match s.sample(&mut self.rng, &Budget::count(budget)).config() {
                Some(q) => Sample::Feasible(*q),
                None => Sample::Infeasible,
            },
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

    /// The classifier's probability for `t` (cached), or `None` for Basic-MSP.
    fn classify(&mut self, c: &TransitionClassifier, t: TransitionKey) -> f64 {
        if let Some(p) = self.probs.get(&t) {
            return *p;
        }
        let t0 = Instant::now();
        let p = c.probability(&self.problem.terrain, &t);
        self.stats.time_s.classifier += t0.elapsed().as_secs_f64();
        self.stats.transitions_classified += 1;
        if p >= 0.5 {
            self.stats.transitions_predicted_feasible += 1;
        }
        self.probs.insert(t, p);
        p
    }

    /// The cost of entering a new node for transition `t`, or `None` if the planner keeps it out of the graph.
    fn admit(&mut self, t: TransitionKey, near: Option<Config>) -> Option<f64> {
        if let Some(Sample::Infeasible) = self.samples.get(&t) {
            return None;
        }
        match self.planner {
            Planner::Basic => match self.sample(t, self.settings.explore_budget, near) {
                Sample::Feasible(_) => Some(1.0),
                Sample::Infeasible => None,
            },
            Planner::Pruned(c) => (self.samples.contains_key(&t) || self.classify(c, t) >= 0.5).then_some(1.0),
            Planner::Fuzzy(c, posterior) => {
                if matches!(self.samples.get(&t), Some(Sample::Feasible(_))) {
                    return Some(0.0);
                }
                let p = self.classify(c, t);
                Some(-posterior.probability(p, c, self.settings.prior).ln())
            }
        }
    }

    fn successors(&self, key: NodeKey) -> Vec<NodeKey> {
        let robot = &self.problem.robot;
        let terrain = &self.problem.terrain;
        match key {
            NodeKey::Start => (0..NUM_LIMBS)
                .map(|j| NodeKey::At(TransitionKey { stance: self.problem.start_stance, free_limb: j }, Role::Release))
                .collect(),
            NodeKey::At(t, Role::Grasp) => (0..NUM_LIMBS)
                .filter(|&j| j != t.free_limb)
                .map(|j| NodeKey::At(TransitionKey { stance: t.stance, free_limb: j }, Role::Release))
                .collect(),
            NodeKey::At(t, Role::Release) => grasp_candidates(robot, terrain, t.stance, t.free_limb)
                .map(|h| {
                    NodeKey::At(
                        TransitionKey { stance: t.stance.grasp(t.free_limb, h), free_limb: t.free_limb },
                        Role::Grasp,
                    )
                })
                .collect(),
        }
    }

    fn expand(&mut self, n: usize) {
        self.nodes[n].expanded = true;
        self.stats.expansions += 1;
        for key in self.successors(self.nodes[n].key) {
            let m = match self.index.get(&key) {
                Some(&m) => {
                    if !self.nodes[m].alive {
                        continue;
                    }
                    m
                }
                None => {
                    let t = transition_of(key).expect("successors are transitions");
                    let near = self.config_of(n);
                    match self.admit(t, near) {
                        Some(cost) => self.new_node(key, cost),
                        None => continue,
                    }
                }
            };
            if self.nodes[n].succs.contains(&m) {
                continue;
            }
            self.nodes[n].succs.push(m);
            self.nodes[m].preds.push(n);
            let cand = self.nodes[n].g + self.nodes[m].cost;
            if cand < self.nodes[m].g {
                self.nodes[m].g = cand;
                self.nodes[m].pred = Some(n);
                // An unexpanded node only needs its frontier entry; an expanded one passes the decrease on.
                if self.nodes[m].expanded { self.propagate(vec![m]) } else { self.push(m) }
            }
        }
    }

    /// Forward propagation of lowered `g` values from `seeds` (whose `g` and `pred` are already set): expanded
    /// nodes pass the decrease on to their successors; every touched node re-enters the frontier.
    fn propagate(&mut self, seeds: Vec<usize>) {
        let mut heap: BinaryHeap<Reverse<(Ord64, usize)>> =
            seeds.iter().map(|&s| Reverse((Ord64(self.nodes[s].g), s))).collect();
        while let Some(Reverse((Ord64(g), u))) = heap.pop() {
            if g != self.nodes[u].g || !self.nodes[u].alive {
                continue;
            }
            if !self.nodes[u].expanded {
                self.push(u);
                continue;
            }
            for k in 0..self.nodes[u].succs.len() {
                let v = self.nodes[u].succs[k];
                let cand = g + self.nodes[v].cost;
                if self.nodes[v].alive && cand < self.nodes[v].g {
                    self.nodes[v].g = cand;
                    self.nodes[v].pred = Some(u);
                    heap.push(Reverse((Ord64(cand), v)));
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
            for &v in &self.nodes[u].succs {
                if self.nodes[v].pred == Some(u) && !marked[v] {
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
            let best = self.nodes[u]
                .preds
                .iter()
                .filter(|&&p| self.nodes[p].alive && self.nodes[p].g.is_finite())
                .map(|&p| (self.nodes[p].g + self.nodes[u].cost, p))
                .min_by(|a, b| a.0.total_cmp(&b.0));
            if let Some((g, p)) = best {
                self.nodes[u].g = g;
                self.nodes[u].pred = Some(p);
                seeds.push(u);
            }
        }
        self.propagate(seeds);
    }

    /// Removes every node of transition `t` (it has no witness).
    fn remove_transition(&mut self, t: TransitionKey) {
        for role in [Role::Release, Role::Grasp] {
            if let Some(&m) = self.index.get(&NodeKey::At(t, role))
                && self.nodes[m].alive
            {
                self.nodes[m].alive = false;
                self.repair_subtree(m);
            }
        }
    }

    /// Sets the cost of transition `t`'s nodes to 0 (it has a witness) and propagates the decrease.
    fn certain(&mut self, t: TransitionKey) {
        for role in [Role::Release, Role::Grasp] {
            if let Some(&m) = self.index.get(&NodeKey::At(t, role)) {
                let old = self.nodes[m].cost;
                if self.nodes[m].alive && old > 0.0 {
                    self.nodes[m].cost = 0.0;
                    if let Some(p) = self.nodes[m].pred {
                        self.nodes[m].g = self.nodes[p].g;
                        self.propagate(vec![m]);
                    }
                }
            }
        }
    }

    fn remove_edge(&mut self, a: usize, b: usize) {
        self.nodes[a].succs.retain(|&x| x != b);
        self.nodes[b].preds.retain(|&x| x != a);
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
        match self.nodes[b].key {
            NodeKey::At(t, Role::Release) => t.stance,
            NodeKey::At(t, Role::Grasp) => t.stance.release(t.free_limb),
            NodeKey::Start => unreachable!("no edge leads to the start"),
        }
    }

    /// Validates a candidate path: witnesses for its transitions, then one-step motions. `Ok(true)` when the
    /// whole path is planned; `Ok(false)` after a failure (the graph has been repaired).
    fn validate(&mut self, path: &[usize]) -> Result<bool, Exhausted> {
        for k in 1..path.len() {
            let n = path[k];
            let t = transition_of(self.nodes[n].key).expect("transition");
            if !self.samples.contains_key(&t) {
                if self.out_of_time() {
                    return Err(Exhausted::WallClock);
                }
                let near = self.config_of(path[k - 1]);
                match self.sample(t, self.settings.path_budget, near) {
                    Sample::Feasible(_) => self.certain(t),
                    Sample::Infeasible => {
                        self.remove_transition(t);
                        return Ok(false);
                    }
                }
            }
        }
        let prm_settings = self.settings.prm();
        for w in path.windows(2) {
            let (a, b) = (w[0], w[1]);
            loop {
                if self.motions.contains_key(&(a, b)) {
                    break;
                }
                if self.out_of_time() {
                    return Err(Exhausted::WallClock);
                }
                let (qa, qb) = (self.config_of(a).expect("sampled"), self.config_of(b).expect("sampled"));
                let stance = self.motion_stance(b);
                let t0 = Instant::now();
                self.stats.prm_queries += 1;
                let r = prm::plan(&self.statics, stance, &qa, &qb, &prm_settings, &mut self.rng, None);
                self.stats.time_s.planning += t0.elapsed().as_secs_f64();
                if let Ok(r) = &r
                    && r.status == PrmStatus::Found
                {
                    self.motions.insert((a, b), r.path.clone());
                    break;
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
                if let Sample::Infeasible = self.sample(t, budget, Some(qa)) {
                    // No other witness found: keep the transition (it has one), lose only this edge.
                    self.samples.insert(t, Sample::Feasible(qb));
                    self.remove_edge(a, b);
                    return Ok(false);
                }
                // Motions planned to or from the old witness no longer join up.
                let ids: Vec<usize> = [Role::Release, Role::Grasp]
                    .iter()
                    .filter_map(|r| self.index.get(&NodeKey::At(t, *r)).copied())
                    .collect();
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
        while let Some(Reverse((Ord64(f), _, n))) = self.frontier.pop() {
            let node = &self.nodes[n];
            // Entries left behind by repairs carry an outdated key: only the current one counts.
            if !node.alive || node.expanded || !node.g.is_finite() || f != node.g + self.heuristic(n) {
                continue;
            }
            if self.out_of_time() {
                return Err(Exhausted::WallClock);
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
            self.expand(n);
        }
        Err(Exhausted::Count)
    }

    fn assemble(&self, path: &[usize]) -> Vec<Motion> {
        path.windows(2)
            .map(|w| Motion { stance: self.motion_stance(w[1]), waypoints: self.motions[&(w[0], w[1])].clone() })
            .collect()
    }
}
