//! The search engine shared by the three planners: the loop that grows the [`StanceGraph`], asks the
//! [`Policy`] how each transition met enters it, and validates candidate paths.
//!
//! When the goal is popped, the transitions along its path that have no witness yet are sampled (high budget),
//! then the PRM joins consecutive witnesses. A transition without a witness loses its nodes. The graph repairs
//! its shortest paths after each change, and the search goes on until the goal is popped with a path whose
//! every motion is planned, or a budget or the termination ends it.
//!
//! **Components.** A transition may have several components (elbow-branch combinations, connected regions),
//! and a witness in one of them is often unreachable from a predecessor whose configuration lies in another:
//! a contact limb changes elbow branch only through an exact stretch. So a transition keeps up to
//! `MAX_COMPONENTS` witnesses beyond its first, each with nodes of its own, reached by edges from the
//! predecessors they were found for. A one-step query that fails looks for the transition's witness that is
//! most likely reachable from the motion's start (or draws one on that start's elbow branches) and links it
//! as the edge's new target; the failed edge goes, the other witnesses and their planned motions stay. With
//! connectability prediction on, a motion predicted hard (`connect.rs`) first gets the same look, at the low
//! budget, before any PRM time is spent on it: a path can route through the component that connects.

use crate::connect::HARD_MOTION;
use crate::graph::{NodeId, StanceGraph};
use crate::planner::{Motion, MspSettings};
use crate::policy::Policy;
use crate::queries::{HashMap, MotionOutcome, Queries, Sample};
use crate::transition::{NodeKey, Role, TransitionKey, successors};
use clamber_model::{Config, HoldId, Problem, Stance};
use clamber_prm::Exhausted;

/// No node for a role yet.
const NONE: u32 = u32::MAX;

/// Witnesses kept per transition beyond its first (each a component with nodes of its own).
const MAX_COMPONENTS: usize = 3;

/// A witness of a transition beyond its first, with its nodes by role (or [`NONE`]).
#[derive(Debug, Clone, Copy)]
struct Component {
    config: Config,
    nodes: [u32; 2],
}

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
    /// Grasping into exactly this 4-hold stance (a window of a plan being shortened, `shorten.rs`) along a
    /// path cheaper than `cost_below`: the search ends once the frontier's best `g + h` reaches it.
    Stance {
        /// The stance to grasp into.
        stance: Stance,
        /// The hold the last grasp must take, if any (the plan's goal hold, when the window ends the plan: a
        /// plan ends where a hand takes the goal).
        grasping: Option<HoldId>,
        /// The cost a path must stay under.
        cost_below: f64,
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
            Goal::Stance { stance, grasping, .. } => match key {
                NodeKey::At(t, Role::Grasp) => t.stance == stance && grasping.is_none_or(|h| key.grasps(h)),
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
    /// The witnesses of transitions beyond their first (`Queries` keeps that one); see the module docs.
    components: HashMap<TransitionKey, Vec<Component>>,
    /// The witness of each node of such a component, by node index.
    component_witness: HashMap<u32, Config>,
    /// Edges `(a, b)` made or looked at by [`link_component`](Self::link_component): a predecessor is linked
    /// to a node at most once, and looks for another component for an edge at most once.
    linked: HashMap<(u32, u32), ()>,
    /// Edges for which [`link_switched_chain`](Self::link_switched_chain) has been tried.
    flipped: HashMap<(u32, u32), ()>,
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
            components: HashMap::default(),
            component_witness: HashMap::default(),
            linked: HashMap::default(),
            flipped: HashMap::default(),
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
            // The Release nodes of the transition's other components re-grasp through this node too.
            if role == Role::Grasp && !self.components.is_empty() {
                for c in self.components.get(&t).into_iter().flatten() {
                    if c.nodes[0] != NONE {
                        self.twin[c.nodes[0] as usize] = id.index() as u32;
                    }
                }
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

    /// The nodes of transition `t`'s first witness, Release first (those of its other components are made
    /// witnessed, and outlive no witness).
    fn nodes_of(&self, t: TransitionKey) -> impl Iterator<Item = NodeId> + '_ {
        [Role::Release, Role::Grasp].into_iter().filter_map(move |r| self.node_of(NodeKey::At(t, r)))
    }

    /// Which of its transition's witnesses node `n` stands for: 0 for the first, `c + 1` for component `c`.
    fn component_of(&self, n: NodeId, t: TransitionKey, role: Role) -> usize {
        if self.component_witness.contains_key(&(n.index() as u32)) {
            let r = role_index(role);
            let cs = &self.components[&t];
            1 + cs.iter().position(|c| c.nodes[r] == n.index() as u32).expect("a component node is listed")
        } else {
            0
        }
    }

    /// The node of witness `c` of `t` (0 the first, `c + 1` component `c`) in `role`, made at `cost` if it is
    /// not there yet.
    fn witness_node(&mut self, t: TransitionKey, role: Role, c: usize, cost: f64) -> NodeId {
        let key = NodeKey::At(t, role);
        if c == 0 {
            return self.node_of(key).unwrap_or_else(|| self.new_node(key, cost));
        }
        let r = role_index(role);
        let comp = self.components[&t][c - 1];
        if comp.nodes[r] != NONE {
            return NodeId::new(comp.nodes[r]);
        }
        let id = self.graph.add_node(cost, self.policy.heuristic(self.problem, key));
        self.keys.push(key);
        // A Release node skips re-grasping its hold, whichever witness the Grasp node has.
        let twin = match role {
            Role::Release => self.trans.get(&t).map_or(NONE, |x| x.nodes[1]),
            Role::Grasp => NONE,
        };
        self.twin.push(twin);
        self.components.get_mut(&t).expect("listed")[c - 1].nodes[r] = id.index() as u32;
        self.component_witness.insert(id.index() as u32, comp.config);
        id
    }

    fn key(&self, n: NodeId) -> NodeKey {
        self.keys[n.index()]
    }

    fn config_of(&self, n: NodeId) -> Option<Config> {
        match self.key(n).transition() {
            None => Some(self.start_config),
            Some(t) => {
                if !self.component_witness.is_empty()
                    && let Some(q) = self.component_witness.get(&(n.index() as u32))
                {
                    return Some(*q);
                }
                self.queries.witness(&t)
            }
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
            if let Goal::Stance { cost_below, .. } = self.goal
                && self.graph.g(n) + self.graph.h(n) >= cost_below
            {
                // Nothing left below the bound (the heuristic never overestimates).
                return Err(Exhausted::SearchSpace);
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
        if self.link_easier_components(path) || self.surcharge_hard_motions(path) {
            return Ok(false);
        }
        for w in path.windows(2) {
            let (a, b) = (w[0], w[1]);
            if self.motions.contains_key(&(a, b)) {
                continue;
            }
            if let Some(reason) = self.queries.stop_reason() {
                return Err(reason);
            }
            let (qa, qb) = (self.config_of(a).expect("sampled"), self.config_of(b).expect("sampled"));
            let stance = self.motion_stance(b);
            match self.queries.plan_motion(stance, &qa, &qb) {
                MotionOutcome::Found(waypoints) => {
                    self.motions.insert((a, b), waypoints);
                }
                MotionOutcome::Stopped(reason) => return Err(reason),
                MotionOutcome::Failed => {
                    if self.settings.max_prm_failures.is_some_and(|m| self.queries.failed_budgets >= m as f64) {
                        return Err(Exhausted::Count);
                    }
                    // The witness of b may lie in another component of its transition than the one reachable
                    // from a: the edge gives way to the transition's witness most likely reachable from a
                    // (drawn now if need be), the paper's several nodes per transition.
                    let budget = self.policy.redraw_budget(self.settings);
                    self.link_component(a, b, &qa, stance, budget, false);
                    if let Some(reason) = self.queries.stopped {
                        return Err(reason);
                    }
                    self.graph.remove_edge(a, b);
                    return Ok(false);
                }
            }
        }
        Ok(true)
    }

    /// Links `a` to a node of another witness of `b`'s transition, the one a motion from `a` (at `qa`,
    /// through `stance`) is most likely to reach: one of the transition's witnesses, or one drawn now on
    /// `qa`'s elbow branches with `budget` samples when none is left to try and the transition has fewer than
    /// `MAX_COMPONENTS` components. With `easy`, only a witness whose motion is not predicted hard will do.
    /// Each edge looks once; returns the node linked.
    fn link_component(
        &mut self,
        a: NodeId,
        b: NodeId,
        qa: &Config,
        stance: Stance,
        budget: u64,
        easy: bool,
    ) -> Option<NodeId> {
        let NodeKey::At(t, role) = self.key(b) else { return None };
        let (ai, r) = (a.index() as u32, role_index(role));
        if self.linked.insert((ai, b.index() as u32), ()).is_some() {
            return None;
        }
        let own = self.component_of(b, t, role);
        let node_of_witness = |e: &Self, c: usize| -> u32 {
            if c == 0 { e.trans.get(&t).map_or(NONE, |x| x.nodes[r]) } else { e.components[&t][c - 1].nodes[r] }
        };
        let mut witnesses: Vec<(usize, Config)> = self.queries.witness(&t).map(|q| (0, q)).into_iter().collect();
        witnesses.extend(self.components.get(&t).into_iter().flatten().enumerate().map(|(c, x)| (c + 1, x.config)));
        let mut best: Option<(f64, usize)> = None;
        for &(c, q) in &witnesses {
            let m = node_of_witness(self, c);
            if c == own || (m != NONE && self.linked.contains_key(&(ai, m))) {
                continue;
            }
            let p = self.queries.connectability(stance, qa, &q);
            if (!easy || p >= HARD_MOTION) && best.is_none_or(|(bp, _)| p > bp) {
                best = Some((p, c));
            }
        }
        let c = match best {
            Some((_, c)) => c,
            None => {
                if self.components.get(&t).map_or(0, Vec::len) >= MAX_COMPONENTS {
                    return None;
                }
                let q = self.queries.sample_component(t, budget, qa, stance.limbs())?;
                let list = self.components.entry(t).or_default();
                list.push(Component { config: q, nodes: [NONE; 2] });
                let c = list.len();
                // A witness that looks no easier stays listed, for other predecessors.
                if easy && self.queries.connectability(stance, qa, &q) < HARD_MOTION {
                    return None;
                }
                c
            }
        };
        let m = self.witness_node(t, role, c, self.graph.cost(b));
        self.linked.insert((ai, m.index() as u32), ());
        self.graph.add_edge(a, m);
        Some(m)
    }

    /// Before `path`'s motions are planned: the first unplanned one predicted hard whose head's transition has
    /// (or yields, at the low budget) a witness that a motion from its tail is not predicted hard to reach
    /// gets that witness as a node linked from its tail, and its own edge the hard motion's surcharge, so that
    /// the search weighs the easy way first. Returns whether one was linked (the search should look again).
    fn link_easier_components(&mut self, path: &[NodeId]) -> bool {
        if !self.policy.links_components() {
            return false;
        }
        for (k, w) in path.windows(2).enumerate() {
            let (a, b) = (w[0], w[1]);
            if self.motions.contains_key(&(a, b)) || self.linked.contains_key(&(a.index() as u32, b.index() as u32)) {
                continue;
            }
            let (Some(qa), Some(qb)) = (self.config_of(a), self.config_of(b)) else { continue };
            let stance = self.motion_stance(b);
            let p = self.queries.connectability(stance, &qa, &qb);
            if p >= HARD_MOTION {
                continue;
            }
            let linked = self.link_component(a, b, &qa, stance, self.settings.explore_budget, true).is_some()
                || (self.queries.stopped.is_none() && self.link_switched_chain(path, k, &qa, &qb, stance));
            if linked {
                if self.graph.edge_surcharge(a, b) < -p.max(1e-9).ln() {
                    self.graph.surcharge_edge(a, b, -p.max(1e-9).ln());
                }
                return true;
            }
            if self.queries.stopped.is_some() {
                return false;
            }
        }
        false
    }

    /// For the motion `path[k] -> path[k + 1]` (from `qa` to `qb` through `stance`), whose ends put contact
    /// limbs on different elbow branches and whose head has no witness on the tail's branches: a contact limb
    /// changes branch only through an exact stretch, but a free limb changes it in the air. So the path's
    /// nodes from where each such limb last grasped its hold up to `path[k]` get witnesses with that limb on
    /// `qb`'s branch (the others on the branches before them), at the low budget, each as a node of its own
    /// in a chain from the node before the first, ending in an edge to `path[k + 1]`. Returns whether the
    /// chain was made (all its witnesses found, each transition with room for another component); each edge
    /// tries once.
    fn link_switched_chain(&mut self, path: &[NodeId], k: usize, qa: &Config, qb: &Config, stance: Stance) -> bool {
        let (a, b) = (path[k], path[k + 1]);
        if self.flipped.insert((a.index() as u32, b.index() as u32), ()).is_some() {
            return false;
        }
        let switches = clamber_prm::StanceSpace::branch_switches(stance, qa, qb);
        if switches.is_empty() {
            return false;
        }
        // Where each switching limb last grasped: the Grasp node whose transition freed it, at or before k.
        let mut grasped = [usize::MAX; clamber_model::NUM_LIMBS];
        for l in switches.iter() {
            let at =
                (1..=k).rev().find(|&i| matches!(self.key(path[i]), NodeKey::At(t, Role::Grasp) if t.free_limb == l));
            match at {
                Some(i) => grasped[l] = i,
                // Held since the start: no free moment to switch in.
                None => return false,
            }
        }
        let Some(first) = switches.iter().map(|l| grasped[l]).min() else { return false };
        let mut prev = self.config_of(path[first - 1]).expect("sampled");
        let mut chain = Vec::with_capacity(k + 1 - first);
        for (i, &n) in path.iter().enumerate().take(k + 1).skip(first) {
            let NodeKey::At(t, _) = self.key(n) else { return false };
            if self.components.get(&t).map_or(0, Vec::len) + chain.iter().filter(|&&(u, _)| u == t).count()
                >= MAX_COMPONENTS
            {
                return false;
            }
            let mut want = prev;
            let mut limbs = self.motion_stance(n).limbs();
            for l in switches.iter().filter(|&l| grasped[l] <= i) {
                want.set_limb(l, qb.hip(l), qb.elbow(l));
                if grasped[l] == i {
                    limbs = limbs.with(l);
                }
            }
            let Some(q) = self.queries.sample_component(t, self.settings.explore_budget, &want, limbs) else {
                return false;
            };
            chain.push((t, q));
            prev = q;
        }
        let mut tail = path[first - 1];
        for (&n, (t, q)) in path[first..=k].iter().zip(chain) {
            let NodeKey::At(_, role) = self.key(n) else { unreachable!("a transition") };
            let list = self.components.entry(t).or_default();
            list.push(Component { config: q, nodes: [NONE; 2] });
            let c = list.len();
            let m = self.witness_node(t, role, c, self.graph.cost(n));
            self.linked.insert((tail.index() as u32, m.index() as u32), ());
            self.graph.add_edge(tail, m);
            // Its own out-edges first, so that the chain's next edge can be added.
            self.expand(m);
            tail = m;
        }
        self.linked.insert((tail.index() as u32, b.index() as u32), ());
        self.graph.add_edge(tail, b);
        true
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
