//! The witness components: a transition's witnesses beyond its first, each with nodes of its own.
//!
//! A transition may have several components (elbow-branch combinations, connected regions), and a witness in
//! one of them is often unreachable from a predecessor whose configuration lies in another: a contact limb
//! changes elbow branch only through an exact stretch. So a transition keeps up to [`MAX_COMPONENTS`]
//! witnesses beyond its first, each with nodes of its own, reached by edges from the predecessors they were
//! found for. A one-step query that fails looks for the transition's witness that is most likely reachable
//! from the motion's start (or draws one on that start's elbow branches) and links it as the edge's new
//! target; the failed edge goes, the other witnesses and their planned motions stay. With connectability
//! prediction on, a motion predicted hard (`connect.rs`) first gets the same look, at the low budget, before any
//! PRM time is spent on it: a path can route through the component that connects.

//!
//! This file holds what the components are; how the engine finds and links them is in `linking.rs`.

use crate::graph::NodeId;
use crate::maps::{HashMap, HashSet};
use crate::transition::TransitionKey;
use clamber_model::Config;

/// Witnesses kept per transition beyond its first (each a component with nodes of its own).
pub(crate) const MAX_COMPONENTS: usize = 3;

/// A witness of a transition beyond its first, with its nodes by role.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Component {
    pub(crate) config: Config,
    pub(crate) nodes: [Option<NodeId>; 2],
}

/// The components of the transitions met, and which edges have looked for one.
#[derive(Default)]
pub(crate) struct Components {
    /// The witnesses of transitions beyond their first (`Queries` keeps that one).
    pub(crate) lists: HashMap<TransitionKey, Vec<Component>>,
    /// The witness of each node of such a component.
    pub(crate) witness: HashMap<NodeId, Config>,
    /// Edges `(a, b)` made or looked at by `Engine::link_component` (`linking.rs`): a predecessor is linked to a node at
    /// most once, and looks for another component for an edge at most once.
    pub(crate) linked: HashSet<(NodeId, NodeId)>,
    /// Edges for which `Engine::link_switched_chain` has been tried.
    pub(crate) flipped: HashSet<(NodeId, NodeId)>,
}

impl Components {
    /// The Release nodes of `t`'s components (they re-grasp through the transition's Grasp node).
    pub(crate) fn releases(&self, t: TransitionKey) -> impl Iterator<Item = NodeId> + '_ {
        let list = if self.lists.is_empty() { None } else { self.lists.get(&t) };
        list.into_iter().flatten().filter_map(|c| c.nodes[0])
    }

    /// The witness node `n` stands for, if it is a component's.
    pub(crate) fn witness_of(&self, n: NodeId) -> Option<Config> {
        if self.witness.is_empty() { None } else { self.witness.get(&n).copied() }
    }

    /// Whether edge `(a, b)` was made or looked at by a link.
    pub(crate) fn is_linked(&self, a: NodeId, b: NodeId) -> bool {
        self.linked.contains(&(a, b))
    }

    pub(crate) fn count(&self, t: &TransitionKey) -> usize {
        self.lists.get(t).map_or(0, Vec::len)
    }

    /// Adds a witness of `t`; returns its component number (`c + 1` for the `c`-th).
    pub(crate) fn push(&mut self, t: TransitionKey, config: Config) -> usize {
        let list = self.lists.entry(t).or_default();
        list.push(Component { config, nodes: [None; 2] });
        list.len()
    }
}
