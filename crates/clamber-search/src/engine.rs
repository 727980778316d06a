//! The search engine shared by the three planners: the loop that grows the [`StanceGraph`], asks the
//! [`Policy`] how each transition met enters it, and validates candidate paths.
//!
//! When a goal node is popped (the [`SearchGoal`] accepts it), the transitions along its path that have no
//! witness yet are sampled (high budget), then the PRM joins consecutive witnesses. A transition without a
//! witness loses its nodes. The graph repairs its shortest paths after each change, and the search goes on
//! until a goal is popped with a path whose every motion is planned, or a budget or the termination ends it.
//!
//! The engine's parts, each in its own file: the node table (`nodes.rs`), the witness components
//! (`components.rs`), expansion and its successor cache (`successors.rs`), and the oracles (`queries.rs`).

use crate::components::Components;
use crate::goal::SearchGoal;
use crate::graph::{NodeId, StanceGraph};
use crate::maps::HashMap;
use crate::nodes::NodeTable;
use crate::policy::Policy;
use crate::queries::{MotionOutcome, Queries, Staged};
use crate::result::Motion;
use crate::settings::MspSettings;
use crate::successors::SuccessorCache;
use crate::transition::{NodeKey, TransitionKey};
use clamber_model::{Config, Problem, Stance};
use clamber_prm::Exhausted;

/// What a search is for: the problem, its settings and its goal.
#[derive(Clone, Copy)]
pub(crate) struct Task<'a> {
    pub(crate) problem: &'a Problem,
    pub(crate) settings: &'a MspSettings,
    pub(crate) goal: &'a dyn SearchGoal,
}

/// One multi-step search with policy `P`.
pub(crate) struct Engine<'a, P: Policy> {
    pub(crate) task: Task<'a>,
    pub(crate) policy: P,
    pub(crate) queries: Queries<'a>,
    pub(crate) graph: StanceGraph,
    pub(crate) nodes: NodeTable,
    pub(crate) components: Components,
    pub(crate) successors: SuccessorCache,
    /// Planned one-step motions per edge.
    pub(crate) motions: HashMap<(NodeId, NodeId), Vec<Config>>,
}

impl<'a, P: Policy> Engine<'a, P> {
    /// An engine whose graph holds just the start, at `start_config`.
    pub(crate) fn new(task: Task<'a>, policy: P, mut queries: Queries<'a>, start_config: Config) -> Self {
        queries.close_witnesses = policy.close_witnesses();
        queries.split_queries = policy.shrinks_split_queries();
        queries.starting_witnesses = policy.starting_witnesses();
        let mut e = Engine {
            task,
            policy,
            queries,
            graph: StanceGraph::new(),
            nodes: NodeTable::new(start_config),
            components: Components::default(),
            successors: SuccessorCache::default(),
            motions: HashMap::default(),
        };
        let start = e.new_node(NodeKey::Start, 0.0);
        e.graph.set_source(start);
        e
    }

    /// Makes the node of `key`'s first witness at `cost`.
    pub(crate) fn new_node(&mut self, key: NodeKey, cost: f64) -> NodeId {
        let id = self.graph.add_node(cost, self.task.goal.heuristic(self.task.problem, key));
        let releases = match key {
            NodeKey::At(t, _) => Some(self.components.releases(t)),
            NodeKey::Start => None,
        };
        self.nodes.insert(id, key, releases.into_iter().flatten());
        id
    }

    /// The configuration node `n` stands for, once its transition has a witness.
    pub(crate) fn config_of(&self, n: NodeId) -> Option<Config> {
        match self.nodes.key(n).transition() {
            None => Some(self.nodes.start_config()),
            Some(t) => self.components.witness_of(n).or_else(|| self.queries.witness(&t)),
        }
    }

    /// The stance a motion into node `b` goes through.
    pub(crate) fn motion_stance(&self, b: NodeId) -> Stance {
        self.nodes.key(b).motion_stance().expect("no motion leads to the start")
    }

    /// Runs the search: the path to a goal node whose every motion is planned, or why there is none. The graph's
    /// repair work is counted into the run's effort as it goes.
    pub(crate) fn search(&mut self) -> Result<Vec<NodeId>, Exhausted> {
        let result = self.run();
        self.count_graph_work();
        result
    }

    /// Adds the graph's repair work since the last count to the run's statistics.
    fn count_graph_work(&mut self) {
        let units = self.graph.take_work();
        if units > 0 {
            self.queries.stats.count_graph_work(units);
        }
    }

    /// [`search`](Self::search)'s loop.
    fn run(&mut self) -> Result<Vec<NodeId>, Exhausted> {
        let bound = self.task.goal.cost_bound();
        while let Some(n) = self.graph.pop() {
            self.count_graph_work();
            if let Some(reason) = self.queries.stop_reason() {
                return Err(reason);
            }
            if bound.is_some_and(|b| self.graph.g(n) + self.graph.h(n) >= b) {
                // Nothing left below the bound (the heuristic never overestimates).
                return Err(Exhausted::SearchSpace);
            }
            if self.settle(n) {
                // Its transition was predicted less likely than its lower bound assumed: back on the frontier.
                continue;
            }
            if self.task.goal.accepts(self.nodes.key(n)) {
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
            if self.queries.stats.expansions >= self.task.settings.max_expansions
                || self.policy.max_effort().is_some_and(|cap| self.queries.stats.effort >= cap)
            {
                return Err(Exhausted::Count);
            }
            if self.graph.size() >= self.task.settings.max_graph || !self.graph.has_room() {
                return Err(Exhausted::Memory);
            }
            self.expand(n);
            self.maybe_dive();
        }
        // The frontier is empty: nothing reachable is left to try.
        Err(Exhausted::SearchSpace)
    }

    /// Lowers the cost of the nodes of transitions `ts`, which have witnesses now, as the policy says.
    fn witnessed(&mut self, ts: &[TransitionKey]) {
        if let Some(cost) = self.policy.witnessed_cost() {
            let ids: Vec<NodeId> = ts.iter().flat_map(|&t| self.nodes.nodes_of(t)).collect();
            self.graph.lower_costs(&ids, cost);
        }
    }

    /// Starts the policy's dive once the search has made its expansions without reaching a candidate path
    /// (whose validation would have sampled a transition: the search's sampler is asked nothing before). The
    /// graph's heuristic factor tells a dive under way. A goal with a cost bound never dives: its bound test
    /// needs a heuristic that never overestimates.
    fn maybe_dive(&mut self) {
        if let Some(d) = self.policy.dive()
            && self.graph.heuristic_factor() == 1.0
            && self.queries.stats.transitions_sampled + self.queries.stats.witnesses_at_start == 0
            && self.queries.stats.expansions >= d.after
            && self.task.goal.cost_bound().is_none()
        {
            self.graph.set_heuristic_factor(d.weight);
        }
    }

    /// Ends a dive under way at a failed one-step query: the goal's heuristic goes back to its own weight, for
    /// good (the failed path's transitions were sampled, so [`maybe_dive`](Self::maybe_dive) never starts
    /// another).
    fn end_dive(&mut self) {
        if self.graph.heuristic_factor() != 1.0 {
            self.graph.set_heuristic_factor(1.0);
        }
    }

    /// Removes every node of transition `t` (it has no witness).
    fn remove_transition(&mut self, t: TransitionKey) {
        let ids: Vec<NodeId> = self.nodes.nodes_of(t).collect();
        self.graph.remove_nodes(&ids);
    }

    /// Validates a candidate path: witnesses for its transitions, then one-step motions. `Ok(true)` when the
    /// whole path is planned; `Ok(false)` after a failure (the graph has been repaired).
    fn validate(&mut self, path: &[NodeId]) -> Result<bool, Exhausted> {
        let settings = self.task.settings;
        let mut found = Vec::new();
        for k in 1..path.len() {
            let n = path[k];
            let t = self.nodes.key(n).transition().expect("a transition");
            if self.queries.sampled(&t).is_none() {
                if let Some(reason) = self.queries.stop_reason() {
                    self.witnessed(&found);
                    return Err(reason);
                }
                let near = self.config_of(path[k - 1]).map(|q| (q, self.motion_stance(n).limbs()));
                let budget = settings.path_budget;
                let stage = self.policy.first_stage(settings).unwrap_or(budget);
                match self.queries.sample_stage(t, stage, budget, near) {
                    Staged::Feasible(_) => found.push(t),
                    Staged::Doubtful => {
                        self.witnessed(&found);
                        if let Some(reason) = self.queries.stopped {
                            return Err(reason);
                        }
                        let cost = self.policy.doubtful_cost(self.graph.cost(n));
                        let ids: Vec<NodeId> = self.nodes.nodes_of(t).collect();
                        self.graph.raise_costs(&ids, cost);
                        return Ok(false);
                    }
                    Staged::Infeasible => {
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
                    if settings.max_prm_failures.is_some_and(|m| self.queries.failed_budgets >= m as f64) {
                        return Err(Exhausted::Count);
                    }
                    // The witness of b may lie in another component of its transition than the one reachable
                    // from a: the edge gives way to the transition's witness most likely reachable from a
                    // (drawn now if need be), the paper's several nodes per transition.
                    self.end_dive();
                    let budget = self.policy.redraw_budget(settings);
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
        path.last().and_then(|&n| self.nodes.key(n).transition()).map(|t| t.stance)
    }
}
