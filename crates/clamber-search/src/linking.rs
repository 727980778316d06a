//! How the engine finds and links a transition's further witnesses (`components.rs` says what they are and
//! why): a failed or hard motion's edge gives way to the witness most likely reachable from its tail, or to a
//! chain of witnesses whose free limbs switch elbow branch in the air.

use crate::components::MAX_COMPONENTS;
use crate::connect::HARD_MOTION;
use crate::engine::Engine;
use crate::graph::NodeId;
use crate::nodes::role_index;
use crate::policy::Policy;
use crate::transition::{NodeKey, Role, TransitionKey};
use clamber_model::{Config, NUM_LIMBS, Stance};

impl<P: Policy> Engine<'_, P> {
    /// Which of its transition's witnesses node `n` stands for: 0 for the first, `c + 1` for component `c`.
    fn component_of(&self, n: NodeId, t: TransitionKey, role: Role) -> usize {
        if self.components.witness.contains_key(&n) {
            let r = role_index(role);
            let cs = &self.components.lists[&t];
            1 + cs.iter().position(|c| c.nodes[r] == Some(n)).expect("a component node is listed")
        } else {
            0
        }
    }

    /// The node of witness `c` of `t` (0 the first, `c + 1` component `c`) in `role`, made at `cost` if it is
    /// not there yet.
    fn witness_node(&mut self, t: TransitionKey, role: Role, c: usize, cost: f64) -> NodeId {
        let key = NodeKey::At(t, role);
        if c == 0 {
            return self.nodes.node_of(key).unwrap_or_else(|| self.new_node(key, cost));
        }
        let r = role_index(role);
        let comp = self.components.lists[&t][c - 1];
        if let Some(m) = comp.nodes[r] {
            return m;
        }
        let id = self.graph.add_node(cost, self.task.goal.heuristic(self.task.problem, key));
        self.nodes.insert_component(key);
        self.components.lists.get_mut(&t).expect("listed")[c - 1].nodes[r] = Some(id);
        self.components.witness.insert(id, comp.config);
        id
    }

    /// Links `a` to a node of another witness of `b`'s transition, the one a motion from `a` (at `qa`,
    /// through `stance`) is most likely to reach: one of the transition's witnesses, or one drawn now on
    /// `qa`'s elbow branches with `budget` samples when none is left to try and the transition has fewer than
    /// [`MAX_COMPONENTS`] components. With `easy`, only a witness whose motion is not predicted hard will do.
    /// Each edge looks once; returns the node linked.
    pub(crate) fn link_component(
        &mut self,
        a: NodeId,
        b: NodeId,
        qa: &Config,
        stance: Stance,
        budget: u64,
        easy: bool,
    ) -> Option<NodeId> {
        let NodeKey::At(t, role) = self.nodes.key(b) else { return None };
        let r = role_index(role);
        if !self.components.linked.insert((a, b)) {
            return None;
        }
        let own = self.component_of(b, t, role);
        let node_of_witness = |e: &Self, c: usize| -> Option<NodeId> {
            if c == 0 {
                e.nodes.transition(&t).and_then(|x| x.nodes[r])
            } else {
                e.components.lists[&t][c - 1].nodes[r]
            }
        };
        let mut witnesses: Vec<(usize, Config)> = self.queries.witness(&t).map(|q| (0, q)).into_iter().collect();
        let others = self.components.lists.get(&t).into_iter().flatten();
        witnesses.extend(others.enumerate().map(|(c, x)| (c + 1, x.config)));
        let mut best: Option<(f64, usize)> = None;
        for &(c, q) in &witnesses {
            let m = node_of_witness(self, c);
            if c == own || m.is_some_and(|m| self.components.linked.contains(&(a, m))) {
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
                if self.components.count(&t) >= MAX_COMPONENTS {
                    return None;
                }
                let q = self.queries.sample_component(t, budget, qa, stance.limbs())?;
                let c = self.components.push(t, q);
                // A witness that looks no easier stays listed, for other predecessors.
                if easy && self.queries.connectability(stance, qa, &q) < HARD_MOTION {
                    return None;
                }
                c
            }
        };
        let m = self.witness_node(t, role, c, self.graph.cost(b));
        self.components.linked.insert((a, m));
        self.graph.add_edge(a, m);
        Some(m)
    }

    /// Before `path`'s motions are planned: the first unplanned one predicted hard whose head's transition has
    /// (or yields, at the low budget) a witness that a motion from its tail is not predicted hard to reach
    /// gets that witness as a node linked from its tail, and its own edge the hard motion's surcharge, so that
    /// the search weighs the easy way first. Returns whether one was linked (the search should look again).
    pub(crate) fn link_easier_components(&mut self, path: &[NodeId]) -> bool {
        if !self.policy.links_components() {
            return false;
        }
        for (k, w) in path.windows(2).enumerate() {
            let (a, b) = (w[0], w[1]);
            if self.motions.contains_key(&(a, b)) || self.components.is_linked(a, b) {
                continue;
            }
            let (Some(qa), Some(qb)) = (self.config_of(a), self.config_of(b)) else { continue };
            let stance = self.motion_stance(b);
            let p = self.queries.connectability(stance, &qa, &qb);
            if p >= HARD_MOTION {
                continue;
            }
            let linked = self.link_component(a, b, &qa, stance, self.task.settings.explore_budget, true).is_some()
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
        if !self.components.flipped.insert((a, b)) {
            return false;
        }
        let switches = clamber_prm::StanceSpace::branch_switches(stance, qa, qb);
        if switches.is_empty() {
            return false;
        }
        // Where each switching limb last grasped: the Grasp node whose transition freed it, at or before k.
        let mut grasped = [usize::MAX; NUM_LIMBS];
        for l in switches.iter() {
            let at = (1..=k)
                .rev()
                .find(|&i| matches!(self.nodes.key(path[i]), NodeKey::At(t, Role::Grasp) if t.free_limb == l));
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
            let NodeKey::At(t, _) = self.nodes.key(n) else { return false };
            if self.components.count(&t) + chain.iter().filter(|&&(u, _)| u == t).count() >= MAX_COMPONENTS {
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
            let budget = self.task.settings.explore_budget;
            let Some(q) = self.queries.sample_component(t, budget, &want, limbs) else {
                return false;
            };
            chain.push((t, q));
            prev = q;
        }
        let mut tail = path[first - 1];
        for (&n, (t, q)) in path[first..=k].iter().zip(chain) {
            let NodeKey::At(_, role) = self.nodes.key(n) else { unreachable!("a transition") };
            let c = self.components.push(t, q);
            let m = self.witness_node(t, role, c, self.graph.cost(n));
            self.components.linked.insert((tail, m));
            self.graph.add_edge(tail, m);
            // Its own out-edges first, so that the chain's next edge can be added.
            self.expand(m);
            tail = m;
        }
        self.components.linked.insert((tail, b));
        self.graph.add_edge(tail, b);
        true
    }
}
