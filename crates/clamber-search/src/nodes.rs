//! The node table: what each node of the search graph stands for (the start, or a transition in a role), the
//! nodes of each transition met, and its probability once classified.
//!
//! A transition has up to two nodes of its first witness (Release, Grasp) here; the nodes of its further
//! witnesses are in `components.rs`. A Release node's *twin* is the Grasp node of the same transition: the one
//! its expansion skips, as it re-grasps the hold just released.

use crate::graph::NodeId;
use crate::maps::HashMap;
use crate::transition::{NodeKey, Role, TransitionKey};
use clamber_model::Config;

/// What the table knows of a transition it has met.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct Trans {
    /// The nodes of the Release and Grasp roles, once made.
    pub(crate) nodes: [Option<NodeId>; 2],
    /// The predictor's probability, once classified.
    pub(crate) prob: Option<f64>,
}

/// The index of a role in [`Trans::nodes`].
pub(crate) fn role_index(role: Role) -> usize {
    match role {
        Role::Release => 0,
        Role::Grasp => 1,
    }
}

/// The search's nodes: keys by node index, twins, and the transitions met.
pub(crate) struct NodeTable {
    /// What each graph node means, by node index.
    keys: Vec<NodeKey>,
    /// Per node: for a Release node, the Grasp node of the same transition, if made. An array read instead of a
    /// map lookup per expansion.
    twin: Vec<Option<NodeId>>,
    /// Per node: whether its transition awaits the predictor (an array read per node off the frontier).
    deferred: Vec<bool>,
    /// Per transition met: its nodes (by role) and its probability. One map, so that meeting a transition costs
    /// one lookup.
    trans: HashMap<TransitionKey, Trans>,
    /// The start node's configuration.
    start_config: Config,
}

impl NodeTable {
    /// An empty table for a search from `start_config`.
    pub(crate) fn new(start_config: Config) -> NodeTable {
        NodeTable { keys: Vec::new(), twin: Vec::new(), deferred: Vec::new(), trans: HashMap::default(), start_config }
    }

    /// Records node `id` (just made) as the first witness's node of `key`; `other_releases` are the Release
    /// nodes of the transition's other witnesses, which re-grasp through a new Grasp node too.
    pub(crate) fn insert(&mut self, id: NodeId, key: NodeKey, other_releases: impl Iterator<Item = NodeId>) {
        self.keys.push(key);
        self.twin.push(None);
        self.deferred.push(false);
        if let NodeKey::At(t, role) = key {
            let nodes = &mut self.trans.entry(t).or_default().nodes;
            nodes[role_index(role)] = Some(id);
            if role == Role::Grasp {
                if let Some(release) = nodes[0] {
                    self.twin[release.index()] = Some(id);
                }
                for release in other_releases {
                    self.twin[release.index()] = Some(id);
                }
            }
            if role == Role::Release {
                self.twin[id.index()] = nodes[1];
            }
        }
    }

    /// Records the node just made as a node of another witness of `key`'s transition: a Release node skips
    /// re-grasping its hold, whichever witness the Grasp node has.
    pub(crate) fn insert_component(&mut self, key: NodeKey) {
        let twin = match key {
            NodeKey::At(t, Role::Release) => self.trans.get(&t).and_then(|x| x.nodes[1]),
            _ => None,
        };
        self.keys.push(key);
        self.twin.push(twin);
        self.deferred.push(false);
    }

    /// The node of `key`'s first witness, if it has been made (the start is node 0).
    pub(crate) fn node_of(&self, key: NodeKey) -> Option<NodeId> {
        match key {
            NodeKey::Start => Some(NodeId::new(0)),
            NodeKey::At(t, role) => self.trans.get(&t).and_then(|x| x.nodes[role_index(role)]),
        }
    }

    /// The nodes of transition `t`'s first witness, Release first.
    pub(crate) fn nodes_of(&self, t: TransitionKey) -> impl Iterator<Item = NodeId> + '_ {
        [Role::Release, Role::Grasp].into_iter().filter_map(move |r| self.node_of(NodeKey::At(t, r)))
    }

    /// What the table knows of `t`, if it has met it.
    pub(crate) fn transition(&self, t: &TransitionKey) -> Option<Trans> {
        self.trans.get(t).copied()
    }

    /// Records the predictor's probability for `t`; its nodes are no longer deferred.
    pub(crate) fn set_probability(&mut self, t: TransitionKey, p: f64) {
        let x = self.trans.entry(t).or_default();
        x.prob = Some(p);
        for n in x.nodes.into_iter().flatten() {
            self.deferred[n.index()] = false;
        }
    }

    /// Records that node `n`'s transition was admitted without the predictor asked: `n` costs a lower bound
    /// until it comes off the frontier.
    pub(crate) fn defer(&mut self, n: NodeId) {
        self.deferred[n.index()] = true;
    }

    /// Whether node `n`'s transition awaits the predictor ([`defer`](Self::defer)).
    pub(crate) fn is_deferred(&self, n: NodeId) -> bool {
        self.deferred[n.index()]
    }

    /// What node `n` means.
    pub(crate) fn key(&self, n: NodeId) -> NodeKey {
        self.keys[n.index()]
    }

    /// The node an expansion of `n` skips: a Release node's twin.
    pub(crate) fn twin(&self, n: NodeId) -> Option<NodeId> {
        self.twin[n.index()]
    }

    /// The start's configuration.
    pub(crate) fn start_config(&self) -> Config {
        self.start_config
    }
}
