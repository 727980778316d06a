//! The search engine shared by the three planners: the loop that grows the [`StanceGraph`], asks the
//! [`Policy`] how each transition met enters it, and validates candidate paths.
//!
//! When the goal is popped, the transitions along its path that have no witness yet are sampled (high budget),
//! then the PRM joins consecutive witnesses. A transition without a witness loses its nodes; a failed
//! one-step query first draws another witness of the transition it leads into (a transition may have
//! several components, or witnesses on other elbow branches, and only some connect), and after
//! `MAX_WITNESSES` loses its edge. The graph repairs its shortest paths after each change, and the search goes
//! on until the goal is popped with a path whose every motion is planned, or a budget or the termination ends it.

use crate::graph::{NodeId, StanceGraph};
use crate::planner::{Motion, MspSettings};
use crate::policy::Policy;
use crate::queries::{HashMap, MotionOutcome, Queries, Sample};
use crate::transition::{NodeKey, Role, TransitionKey, successors};
use clamber_model::{Config, HoldId, Problem, Stance};
use clamber_prm::Exhausted;

/// No node for a role yet.
const NONE: u32 = u32::MAX;

/// What the engine knows of a transition it has met.
#[derive(Debug, Clone, Copy)]
struct Trans {
    /// Node ids of the Release and Grasp roles, or [`NONE`].
    nodes: [u32; 2],
    /// The predictor's probability; NaN until classified.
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

/// What ends a search: a Grasp node that takes the problem's goal hold, or (Route-MSP's segments) one whose
/// 4-hold stance has come far enough along the route.
#[derive(Clone, Copy)]
pub(crate) enum Goal<'a> {
    /// Grasping this hold.
    Hold(HoldId),
    /// A stance whose holds' mean route distance (`dist`, holds absent: infinitely far) is at most `target`, or
    /// grasping the problem's goal hold `goal` on the way (a plan ends when a hand takes the goal).
    Progress {
        /// Each hold's distance to the goal along the route.
        dist: &'a HashMap<HoldId, f64>,
        /// The mean distance to reach.
        target: f64,
        /// The problem's goal hold.
        goal: HoldId,
    },
}

impl Goal<'_> {
    /// Whether reaching `key` ends the search.
    pub(crate) fn accepts(&self, key: NodeKey) -> bool {
        match *self {
            Goal::Hold(h) => key.grasps(h),
            Goal::Progress { dist, target, goal } => match key {
                NodeKey::At(t, Role::Grasp) => key.grasps(goal) || mean_route_distance(&t.stance, dist) <= target,
                _ => false,
            },
        }
    }
}

/// The mean route distance of a stance's holds (infinite when one is off the route).
pub(crate) fn mean_route_distance(stance: &Stance, dist: &HashMap<HoldId, f64>) -> f64 {
    let mut sum = 0.0;
    let mut n = 0;
    for h in (0..clamber_model::NUM_LIMBS).filter_map(|i| stance.hold(i)) {
        match dist.get(&h) {
            Some(d) => sum += d,
            None => return f64::INFINITY,
        }
        n += 1;
    }
    if n == 0 { f64::INFINITY } else { sum / n as f64 }
}

/// One multi-step search with policy `P`.
pub(crate) struct Engine<'a, P: Policy> {
    problem: &'a Problem,
    goal: Goal<'a>,
    policy: P,
    settings: &'a MspSettings,
    pub(crate) queries: Queries<'a>,
    graph: StanceGraph,
    /// What each graph node means, by node index.
    keys: Vec<NodeKey>,
    /// Per node: for a Release node, the Grasp node of the same transition (the one an expansion skips, as it
    /// re-grasps the hold just released), or [`NONE`]. An array read instead of a map lookup per expansion.
    twin: Vec<u32>,
    /// Per transition met: its nodes (by role) and its probability. One map, so that meeting a transition costs
    /// one lookup.
    trans: HashMap<TransitionKey, Trans>,
    /// Reused by `expand` for the successor keys and ids.
    succ_buf: Vec<NodeKey>,
    id_buf: Vec<NodeId>,
    /// The successors of Release nodes per 3-hold stance: `succ_ids[start .. start + len]`.
    release_succs: HashMap<Stance, (u32, u32)>,
    succ_ids: Vec<NodeId>,
    /// Planned one-step motions per edge.
    motions: HashMap<(NodeId, NodeId), Vec<Config>>,
    start_config: Config,
}

impl<'a, P: Policy> Engine<'a, P> {
    /// An engine whose graph holds just the start, at `start_config`.
    pub(crate) fn new(
        problem: &'a Problem,
        goal: Goal<'a>,
        policy: P,
        settings: &'a MspSettings,
        queries: Queries<'a>,
        start_config: Config,
    ) -> Self {
        let mut e = Engine {
            problem,
            goal,
            policy,
            settings,
            queries,
            graph: StanceGraph::new(),
            keys: Vec::new(),
            twin: Vec::new(),
            trans: HashMap::default(),
            succ_buf: Vec::new(),
            id_buf: Vec::new(),
            release_succs: HashMap::default(),
            succ_ids: Vec::new(),
            motions: HashMap::default(),
            start_config,
        };
        let start = e.new_node(NodeKey::Start, 0.0);
        e.graph.set_source(start);
        e
    }

    fn new_node(&mut self, key: NodeKey, cost: f64) -> NodeId {
        let id = self.graph.add_node(cost, self.policy.heuristic(self.problem, key));
        self.keys.push(key);
        self.twin.push(NONE);
        if let NodeKey::At(t, role) = key {
            let nodes = &mut self.trans.entry(t).or_insert(Trans::NEW).nodes;
            nodes[role_index(role)] = id.index() as u32;
            if role == Role::Grasp && nodes[0] != NONE {
                self.twin[nodes[0] as usize] = id.index() as u32;
            }
            if role == Role::Release {
                self.twin[id.index()] = nodes[1];
            }
        }
        id
    }

    /// The node of `key`, if it has been made (the start is node 0).
    fn node_of(&self, key: NodeKey) -> Option<NodeId> {
        match key {
            NodeKey::Start => Some(NodeId::new(0)),
            NodeKey::At(t, role) => {
                self.trans.get(&t).map(|x| x.nodes[role_index(role)]).filter(|&m| m != NONE).map(NodeId::new)
            }
        }
    }

    /// The nodes of transition `t`, Release first.
    fn nodes_of(&self, t: TransitionKey) -> impl Iterator<Item = NodeId> + '_ {
        [Role::Release, Role::Grasp].into_iter().filter_map(move |r| self.node_of(NodeKey::At(t, r)))
    }

    fn key(&self, n: NodeId) -> NodeKey {
        self.keys[n.index()]
    }

    fn config_of(&self, n: NodeId) -> Option<Config> {
        match self.key(n).transition() {
            None => Some(self.start_config),
            Some(t) => self.queries.witness(&t),
        }
    }

    /// The stance a motion into node `b` goes through.
    fn motion_stance(&self, b: NodeId) -> Stance {
        self.key(b).motion_stance().expect("no motion leads to the start")
    }

    /// Runs the search: the path to a goal node whose every motion is planned, or why there is none.
    pub(crate) fn search(&mut self) -> Result<Vec<NodeId>, Exhausted> {
        while let Some(n) = self.graph.pop() {
            if let Some(reason) = self.queries.stop_reason() {
                return Err(reason);
            }
            if self.goal.accepts(self.key(n)) {
                let path = self.graph.path_to(n);
                if self.validate(&path)? {
                    return Ok(path);
                }
                // The graph changed; the goal may come back with a repaired path.
                if self.graph.is_alive(n) && self.graph.g(n).is_finite() {
                    self.graph.push(n);
                }
                continue;
            }
            if self.queries.stats.expansions >= self.settings.max_expansions {
                return Err(Exhausted::Count);
            }
            if self.graph.size() >= self.settings.max_graph || !self.graph.has_room() {
                return Err(Exhausted::Memory);
            }
            self.expand(n);
        }
        // The frontier is empty: nothing reachable is left to try.
        Err(Exhausted::SearchSpace)
    }

    /// The node of successor `key` of `n`: the one already made, or a new one if the policy admits it.
    fn successor_node(&mut self, n: NodeId, key: NodeKey) -> Option<NodeId> {
        let NodeKey::At(t, role) = key else { unreachable!("successors are transitions") };
        let known = self.trans.get(&t).copied();
        if let Some(m) = known.map(|x| x.nodes[role_index(role)]).filter(|&m| m != NONE) {
            return Some(NodeId::new(m));
        }
        // A transition kept out stays out: its sample and probability are cached.
        let witnessed = match self.queries.sampled(&t) {
            Some(Sample::Infeasible) => return None,
            sampled => sampled.is_some(),
        };
        let near = self.config_of(n).map(|q| (q, key.motion_stance().expect("a transition").limbs()));
        let known = known.map_or(f64::NAN, |x| x.prob);
        let (cost, p) = self.policy.admit(&mut self.queries, t, near, known, witnessed);
        if !p.is_nan() {
            self.trans.entry(t).or_insert(Trans::NEW).prob = p;
        }
        cost.map(|cost| self.new_node(key, cost))
    }

    fn expand(&mut self, n: NodeId) {
        self.queries.stats.expansions += 1;
        let mut ids = std::mem::take(&mut self.id_buf);
        ids.clear();
        // Release nodes of different 4-hold stances share their 3-hold stance, and so their successors (most
        // Release expansions on paper-3 repeat one): those are resolved to node ids once, for the 3-hold
        // stance, and each Release node skips the one that re-grasps the hold it releases.
        let key = self.key(n);
        let shared = match key {
            NodeKey::At(t, Role::Release) => Some(t.stance.release(t.free_limb)),
            _ => None,
        };
        if let Some((start, len)) = shared.and_then(|r| self.release_succs.get(&r).copied()) {
            ids.extend_from_slice(&self.succ_ids[start as usize..(start + len) as usize]);
        } else {
            let mut succ = std::mem::take(&mut self.succ_buf);
            succ.clear();
            successors(self.problem, key, &mut succ);
            ids.extend(succ.iter().filter_map(|&key| self.successor_node(n, key)));
            self.succ_buf = succ;
            if let Some(r) = shared {
                let start = self.succ_ids.len() as u32;
                self.succ_ids.extend_from_slice(&ids);
                self.release_succs.insert(r, (start, ids.len() as u32));
            }
        }
        // Only a Release node has a twin; NONE matches no node.
        let regrasp = NodeId::new(self.twin[n.index()]);
        self.graph.expand(n, ids.iter().copied().filter(|&m| m != regrasp));
        self.id_buf = ids;
    }

    /// Lowers the cost of the nodes of transitions `ts`, which have witnesses now, as the policy says.
    fn witnessed(&mut self, ts: &[TransitionKey]) {
        if let Some(cost) = self.policy.witnessed_cost() {
            let ids: Vec<NodeId> = ts.iter().flat_map(|&t| self.nodes_of(t)).collect();
            self.graph.lower_costs(&ids, cost);
        }
    }

    /// Removes every node of transition `t` (it has no witness).
    fn remove_transition(&mut self, t: TransitionKey) {
        let ids: Vec<NodeId> = self.nodes_of(t).collect();
        self.graph.remove_nodes(&ids);
    }

    /// Validates a candidate path: witnesses for its transitions, then one-step motions. `Ok(true)` when the
    /// whole path is planned; `Ok(false)` after a failure (the graph has been repaired).
    fn validate(&mut self, path: &[NodeId]) -> Result<bool, Exhausted> {
        let mut found = Vec::new();
        for k in 1..path.len() {
            let n = path[k];
            let t = self.key(n).transition().expect("a transition");
            if self.queries.sampled(&t).is_none() {
                if let Some(reason) = self.queries.stop_reason() {
                    self.witnessed(&found);
                    return Err(reason);
                }
                let near = self.config_of(path[k - 1]).map(|q| (q, self.motion_stance(n).limbs()));
                match self.queries.sample(t, self.settings.path_budget, near) {
                    Sample::Feasible(_) => found.push(t),
                    Sample::Infeasible => {
                        self.witnessed(&found);
                        if let Some(reason) = self.queries.stopped {
                            return Err(reason);
                        }
                        self.remove_transition(t);
                        return Ok(false);
                    }
                }
            }
        }
        self.witnessed(&found);
        if self.surcharge_hard_motions(path) {
            return Ok(false);
        }
        for w in path.windows(2) {
            let (a, b) = (w[0], w[1]);
            while !self.motions.contains_key(&(a, b)) {
                if let Some(reason) = self.queries.stop_reason() {
                    return Err(reason);
                }
                let (qa, qb) = (self.config_of(a).expect("sampled"), self.config_of(b).expect("sampled"));
                let stance = self.motion_stance(b);
                match self.queries.plan_motion(stance, &qa, &qb) {
                    MotionOutcome::Found(waypoints) => {
                        self.motions.insert((a, b), waypoints);
                        break;
                    }
                    MotionOutcome::Stopped(reason) => return Err(reason),
                    MotionOutcome::Failed => {
                        if self.settings.max_prm_failures.is_some_and(|m| self.queries.failed_budgets >= m as f64) {
                            return Err(Exhausted::Count);
                        }
                    }
                }
                // The witness of b may lie in another component of its transition (or on other elbow
                // branches) than the one reachable from a: draw another witness, as the paper's several
                // nodes per transition, before giving up on the edge.
                let t = self.key(b).transition().expect("a transition");
                if !self.queries.redraw(t) {
                    self.graph.remove_edge(a, b);
                    return Ok(false);
                }
                let budget = self.policy.redraw_budget(self.settings);
                if let Sample::Infeasible = self.queries.sample(t, budget, Some((qa, stance.limbs()))) {
                    if let Some(reason) = self.queries.stopped {
                        return Err(reason);
                    }
                    // No other witness found: keep the transition (it has one), lose only this edge.
                    self.queries.keep_witness(t, qb);
                    self.graph.remove_edge(a, b);
                    return Ok(false);
                }
                // Motions planned to or from the old witness no longer join up.
                let ids: Vec<NodeId> = self.nodes_of(t).collect();
                self.motions.retain(|(x, y), _| !ids.contains(x) && !ids.contains(y));
                // The earlier motions of this path stay valid unless they touched the transition; a new witness
                // whose motions look hard is first weighed against other paths.
                if path.iter().take_while(|&&n| n != b).any(|n| ids.contains(n) && *n != b)
                    || self.surcharge_hard_motions(path)
                {
                    return Ok(false);
                }
            }
        }
        Ok(true)
    }

    /// Surcharges the edges of `path`'s unplanned motions that the policy finds hard (`connect.rs`), unless
    /// they carry that surcharge already. Returns whether one was raised: then the path's cost has risen and
    /// the search should look again before any of its motions is planned.
    fn surcharge_hard_motions(&mut self, path: &[NodeId]) -> bool {
        let mut raised = Vec::new();
        for w in path.windows(2) {
            let (a, b) = (w[0], w[1]);
            if self.motions.contains_key(&(a, b)) {
                continue;
            }
            let (Some(qa), Some(qb)) = (self.config_of(a), self.config_of(b)) else { continue };
            let p = self.queries.connectability(self.motion_stance(b), &qa, &qb);
            if let Some(extra) = self.policy.motion_surcharge(p)
                && self.graph.edge_surcharge(a, b) < extra
            {
                raised.push((a, b, extra));
            }
        }
        self.graph.surcharge_edges(&raised);
        !raised.is_empty()
    }

    /// The motions along a validated path.
    pub(crate) fn assemble(&self, path: &[NodeId]) -> Vec<Motion> {
        path.windows(2)
            .map(|w| Motion { stance: self.motion_stance(w[1]), waypoints: self.motions[&(w[0], w[1])].clone() })
            .collect()
    }

    /// The 4-hold stance reached at the end of `path`.
    pub(crate) fn goal_stance(&self, path: &[NodeId]) -> Option<Stance> {
        path.last().and_then(|&n| self.key(n).transition()).map(|t| t.stance)
    }
}
