//! Expanding a node: its successors by the stance rules (`transition.rs`), each resolved to a node already
//! made or admitted by the planner's policy, through the cache of `successors.rs`.

use crate::engine::Engine;
use crate::graph::NodeId;
use crate::nodes::role_index;
use crate::policy::Policy;
use crate::queries::Sample;
use crate::transition::{NodeKey, Role, successors};

impl<P: Policy> Engine<'_, P> {
    /// The node of successor `key` of `n`: the one already made, or a new one if the policy admits it.
    fn successor_node(&mut self, n: NodeId, key: NodeKey) -> Option<NodeId> {
        let NodeKey::At(t, role) = key else { unreachable!("successors are transitions") };
        let known = self.nodes.transition(&t);
        if let Some(m) = known.and_then(|x| x.nodes[role_index(role)]) {
            return Some(m);
        }
        // A node no path under the goal's cost bound can pass through is never made.
        if self.task.goal.excludes(self.task.problem, key) {
            return None;
        }
        // A transition kept out stays out: its sample and probability are cached.
        let witnessed = match self.queries.sampled(&t) {
            Some(Sample::Infeasible) => return None,
            sampled => sampled.is_some(),
        };
        let near = self.config_of(n).map(|q| (q, key.motion_stance().expect("a transition").limbs()));
        let known = known.and_then(|x| x.prob);
        let admission = self.policy.admit(&mut self.queries, t, near, known, witnessed);
        if let Some(p) = admission.probability {
            self.nodes.set_probability(t, p);
        }
        let id = admission.cost.map(|cost| self.new_node(key, cost));
        if admission.deferred
            && let Some(id) = id
        {
            self.nodes.defer(id);
        }
        id
    }

    /// For a node `n` just off the frontier whose transition was admitted deferred: asks the policy for its
    /// probability and cost now. Returns whether its cost rose (then its nodes are back on the frontier at
    /// their real cost, and `n` must not be used yet).
    pub(crate) fn settle(&mut self, n: NodeId) -> bool {
        if !self.nodes.is_deferred(n) {
            return false;
        }
        let Some(t) = self.nodes.key(n).transition() else { return false };
        let (p, cost) = self.policy.settle(&mut self.queries, t);
        self.nodes.set_probability(t, p);
        if cost <= self.graph.cost(n) {
            return false;
        }
        let ids: Vec<NodeId> = self.nodes.nodes_of(t).collect();
        self.graph.raise_costs(&ids, cost);
        true
    }

    /// Expands `n`: makes its out-edges to every successor that is or becomes a node.
    pub(crate) fn expand(&mut self, n: NodeId) {
        self.queries.stats.count_expansion();
        let mut ids = std::mem::take(&mut self.successors.ids);
        ids.clear();
        let key = self.nodes.key(n);
        let shared = match key {
            NodeKey::At(t, Role::Release) => Some(t.stance.release(t.free_limb)),
            _ => None,
        };
        if let Some((start, len)) = shared.and_then(|r| self.successors.release.get(&r).copied()) {
            ids.extend_from_slice(&self.successors.shared[start as usize..(start + len) as usize]);
        } else {
            let mut succ = std::mem::take(&mut self.successors.keys);
            succ.clear();
            successors(self.task.problem, key, &mut succ);
            ids.extend(succ.iter().filter_map(|&key| self.successor_node(n, key)));
            self.successors.keys = succ;
            if let Some(r) = shared {
                let start = self.successors.shared.len() as u32;
                self.successors.shared.extend_from_slice(&ids);
                self.successors.release.insert(r, (start, ids.len() as u32));
            }
        }
        let regrasp = self.nodes.twin(n);
        self.graph.expand(n, ids.iter().copied().filter(|&m| Some(m) != regrasp));
        self.successors.ids = ids;
    }
}
