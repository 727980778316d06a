//! The stance graph: flat storage for the explored part of the search graph, with shortest paths from the start
//! kept exact under growth, cost decreases and removals.
//!
//! The multi-step planners search a graph too large to build (every transition of every stance the robot could
//! reach), so they grow it: a node's out-edges are made when the node is *expanded*, all at once (and a few
//! later, by [`StanceGraph::add_edge`], when a transition gains a witness of its own for one predecessor). Each node
//! carries its own cost (the price of entering it; an edge costs what its head costs) and a heuristic term that
//! orders the frontier by `g + h`. Shortest-path values `g` and predecessors are maintained incrementally, as the
//! planners learn that a transition has a witness (its cost drops), has none (its nodes go), that a one-step
//! motion is unlikely to be planned (its edge gets a surcharge) or cannot be (its edge goes):
//!
//! - a **decrease** propagates forward from the changed nodes, Dijkstra-like, through expanded nodes; every
//!   unexpanded node it lowers re-enters the frontier;
//! - a **removal** invalidates only the shortest-path subtree below the removed node or edge, re-seeds each
//!   invalidated node from its best surviving predecessor, and propagates from there; an edge's **surcharge**
//!   (an increase of one edge's cost above its head's) is repaired the same way, and so is a node's cost
//!   increase, except that an unexpanded node, with nothing below it, is repaired in place. When a removed or
//!   surcharged edge's head keeps its distance through another predecessor, it only takes that predecessor:
//!   nothing below it changes.
//!
//! The repairs themselves (propagation, subtree repair, the frontier's compaction) are in `repair.rs`.
//!
//! After every operation, each alive node's `g` is its exact distance from the source over the alive nodes and
//! edges made so far (infinite when unreachable), and its predecessor lies on such a shortest path. The tests
//! (`tests/stance_graph.rs`) check this against a from-scratch Dijkstra on random graphs under random edits.
//!
//! Storage is flat: nodes and edges live in two arrays, a node's out-edges are a contiguous range (they are made
//! together) and its in-edges a linked list through the edge array, so growing the graph allocates nothing per
//! node. Frontier ties are broken by insertion order, so the search is deterministic. The graph knows nothing of
//! stances or planners: callers keep their own map from node ids to what the nodes mean.
//!
//! ```
//! use clamber_search::graph::StanceGraph;
//!
//! let mut g = StanceGraph::new();
//! let s = g.add_node(0.0, 0.0);
//! let (a, b) = (g.add_node(1.0, 0.0), g.add_node(5.0, 0.0));
//! g.set_source(s);
//! assert_eq!(g.pop(), Some(s));
//! g.expand(s, [a, b]);
//! assert_eq!(g.pop(), Some(a));
//! g.expand(a, [b]);
//! assert_eq!(g.g(b), 5.0); // directly: 0 + 5; through a: 1 + 5
//! g.lower_costs(&[b], 0.5);
//! assert_eq!(g.g(b), 0.5);
//! g.remove_edge(s, b);
//! assert_eq!((g.g(b), g.pred(b)), (1.5, Some(a)));
//! assert_eq!(g.path_to(b), vec![s, a, b]);
//! ```

mod repair;

use std::cmp::Reverse;
use std::collections::BinaryHeap;

/// A node of a [`StanceGraph`]: an index into its node array, in creation order.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct NodeId(u32);

impl NodeId {
    pub(crate) const fn new(index: u32) -> NodeId {
        NodeId(index)
    }

    /// The node's index (0 for the first node made).
    pub fn index(self) -> usize {
        self.0 as usize
    }
}

/// No edge (or no node).
const NONE: u32 = u32::MAX;

/// Node ids are 32-bit and travel in the low half of a heap key's tie-breaker.
const MAX_NODES: usize = u32::MAX as usize / 2;

#[derive(Debug, Clone, Copy)]
struct Node {
    /// The cost of entering the node.
    cost: f64,
    /// The frontier's heuristic term.
    h: f64,
    g: f64,
    pred: u32,
    /// Out-edges made at expansion: `edges[out.0 .. out.0 + out.1]`.
    out: (u32, u32),
    /// Out-edges added after expansion ([`StanceGraph::add_edge`]): the head of a list through
    /// [`StanceGraph::links`], or [`NONE`].
    added_out: u32,
    /// The most recent in-edge; the others follow through [`Edge::next_in`].
    first_in: u32,
    expanded: bool,
    alive: bool,
}

#[derive(Debug, Clone, Copy)]
struct Edge {
    from: u32,
    to: u32,
    /// The next (older) in-edge of `to`, or [`NONE`].
    next_in: u32,
    alive: bool,
    /// Whether the edge has a surcharge (in [`StanceGraph::surcharges`]); few edges do, so the common edge
    /// costs no lookup and no memory.
    surcharged: bool,
}

/// A cursor over a node's out-edges: the range made at expansion, then the list of those added later.
struct OutEdges {
    made: std::ops::Range<usize>,
    link: u32,
}

impl OutEdges {
    fn next(&mut self, links: &[(u32, u32)]) -> Option<usize> {
        if let Some(e) = self.made.next() {
            return Some(e);
        }
        let &(e, next) = links.get(self.link as usize)?;
        self.link = next;
        Some(e as usize)
    }
}

/// A heap key: a non-negative cost in the high 64 bits (the bits of a non-negative f64 order as the f64 does),
/// a tie-breaker in the low 64. One integer compare per heap step, and 16 bytes per entry.
fn heap_key(cost: f64, low: u64) -> u128 {
    debug_assert!(cost >= 0.0, "costs are non-negative");
    // `+ 0.0` turns -0.0 (from -ln 1) into +0.0, whose bits order correctly.
    (((cost + 0.0).to_bits() as u128) << 64) | low as u128
}

fn heap_cost(key: u128) -> f64 {
    f64::from_bits((key >> 64) as u64)
}

/// A weight on the nodes' heuristic terms, 1 by default.
#[derive(Debug, Clone, Copy, PartialEq)]
struct HeuristicFactor(f64);

impl Default for HeuristicFactor {
    fn default() -> Self {
        HeuristicFactor(1.0)
    }
}

/// The explored search graph with incrementally repaired shortest paths and a frontier; see the
/// [module documentation](self).
#[derive(Debug, Clone, Default)]
pub struct StanceGraph {
    nodes: Vec<Node>,
    edges: Vec<Edge>,
    /// Entries `heap_key(g + h, seq << 32 | id)`: ties broken by insertion order. Entries left behind by
    /// changes carry outdated keys and are skipped by [`pop`](Self::pop).
    frontier: BinaryHeap<Reverse<u128>>,
    seq: u64,
    /// Surcharges by edge index, for the edges flagged `surcharged`.
    surcharges: std::collections::HashMap<u32, f64, foldhash::fast::FixedState>,
    /// Per node, the repair that last marked it (see [`StanceGraph::repair_subtrees`]): a mark costs no
    /// clearing between repairs.
    marks: Vec<u32>,
    repairs: u32,
    /// Scratch of [`compact_frontier`](Self::compact_frontier): per node, its earliest current entry.
    earliest: Vec<u128>,
    /// Scratch of [`repair_subtrees`](Self::repair_subtrees): per node of the subtree, its distance before.
    prior_g: Vec<f64>,
    /// The lists of out-edges added after expansion: (edge, next link or [`NONE`]). Few nodes have any, so the
    /// common node pays one field, not a vector.
    links: Vec<(u32, u32)>,
    /// Nodes and frontier entries the repairs have visited since [`take_work`](Self::take_work) last read them.
    work: u64,
    /// The weight of the heuristic terms ([`set_heuristic_factor`](Self::set_heuristic_factor)).
    h_factor: HeuristicFactor,
    /// Tests compare against a frontier that keeps every entry.
    #[cfg(test)]
    no_compaction: bool,
    /// Tests compare against a propagation that puts every node it reaches through one heap.
    #[cfg(test)]
    one_heap: bool,
}

impl StanceGraph {
    /// An empty graph.
    pub fn new() -> StanceGraph {
        StanceGraph::default()
    }

    /// Makes a node that costs `cost` to enter, with frontier heuristic `h` (both finite and non-negative),
    /// unreachable until an edge or [`set_source`](Self::set_source) reaches it.
    ///
    /// # Panics
    /// When `cost` or `h` is negative or not finite, or past 2^31 nodes (callers bound the graph's size far
    /// below that, see [`size`](Self::size)).
    pub fn add_node(&mut self, cost: f64, h: f64) -> NodeId {
        assert!(cost >= 0.0 && cost.is_finite() && h >= 0.0 && h.is_finite(), "costs are finite and non-negative");
        assert!(self.nodes.len() < MAX_NODES, "at most 2^31 nodes");
        let id = self.nodes.len() as u32;
        self.nodes.push(Node {
            cost,
            h: self.h_factor.0 * h,
            g: f64::INFINITY,
            pred: NONE,
            out: (0, 0),
            added_out: NONE,
            first_in: NONE,
            expanded: false,
            alive: true,
        });
        NodeId(id)
    }

    /// The repairs' work since the last call: the nodes of the subtrees they invalidated, the nodes their
    /// propagations popped or set aside, and the frontier entries their compactions sorted through. A repair's
    /// time grows with these, not with the expansions, and a run that fails near the start can spend most of
    /// its time on them; the engine adds them to the run's effort (`effort.rs`).
    pub fn take_work(&mut self) -> u64 {
        std::mem::take(&mut self.work)
    }

    /// Makes `n` the source: distance 0, on the frontier.
    pub fn set_source(&mut self, n: NodeId) {
        self.nodes[n.index()].g = 0.0;
        self.push(n);
    }

    /// Nodes made (alive or not).
    pub fn num_nodes(&self) -> usize {
        self.nodes.len()
    }

    /// Edges made (alive or not).
    pub fn num_edges(&self) -> usize {
        self.edges.len()
    }

    /// Nodes plus edges made: what the planners' `max_graph` bounds (memory grows with it).
    pub fn size(&self) -> u64 {
        (self.nodes.len() + self.edges.len()) as u64
    }

    /// Whether another node can be made (ids are 32-bit).
    pub fn has_room(&self) -> bool {
        self.nodes.len() < MAX_NODES
    }

    /// The frontier heuristic term of `n`: the one given to [`add_node`](Self::add_node), times the
    /// [`heuristic_factor`](Self::heuristic_factor).
    pub fn h(&self, n: NodeId) -> f64 {
        self.nodes[n.index()].h
    }

    /// The distance of `n` from the source (infinite when unreachable or removed).
    pub fn g(&self, n: NodeId) -> f64 {
        self.nodes[n.index()].g
    }

    /// The cost of entering `n`.
    pub fn cost(&self, n: NodeId) -> f64 {
        self.nodes[n.index()].cost
    }

    /// The predecessor of `n` on its shortest path, if it is reachable and not the source.
    pub fn pred(&self, n: NodeId) -> Option<NodeId> {
        let p = self.nodes[n.index()].pred;
        (p != NONE).then_some(NodeId(p))
    }

    /// Whether `n` has not been removed.
    pub fn is_alive(&self, n: NodeId) -> bool {
        self.nodes[n.index()].alive
    }

    /// Whether `n`'s out-edges have been made.
    pub fn is_expanded(&self, n: NodeId) -> bool {
        self.nodes[n.index()].expanded
    }

    /// The heads of the alive out-edges of `n`, in the order they were made.
    pub fn successors(&self, n: NodeId) -> impl Iterator<Item = NodeId> + '_ {
        let mut out = self.out_edges(n.index());
        std::iter::from_fn(move || out.next(&self.links))
            .filter(|&e| self.edges[e].alive)
            .map(|e| NodeId(self.edges[e].to))
    }

    /// Weights every node's heuristic term by `factor` (positive and finite), the nodes made later included:
    /// a node's term is `factor` times the one given to [`add_node`](Self::add_node). Rebuilds the frontier at
    /// the new keys, in node order, so that it holds each alive, reachable, unexpanded node once. A factor of
    /// 1 restores the terms as given, up to rounding.
    ///
    /// # Panics
    /// When `factor` is not positive and finite.
    pub fn set_heuristic_factor(&mut self, factor: f64) {
        assert!(factor > 0.0 && factor.is_finite(), "a positive, finite factor");
        let change = factor / self.h_factor.0;
        self.h_factor = HeuristicFactor(factor);
        self.frontier.clear();
        for i in 0..self.nodes.len() {
            self.nodes[i].h *= change;
            let node = &self.nodes[i];
            if node.alive && !node.expanded && node.g.is_finite() {
                self.push(NodeId(i as u32));
            }
        }
        self.work += self.nodes.len() as u64;
    }

    /// The factor on the heuristic terms ([`set_heuristic_factor`](Self::set_heuristic_factor); 1 until set).
    pub fn heuristic_factor(&self) -> f64 {
        self.h_factor.0
    }

    /// Puts `n` on the frontier at its current `g + h` (the key is looked up again when it is popped).
    pub fn push(&mut self, n: NodeId) {
        self.seq += 1;
        let node = &self.nodes[n.index()];
        let f = node.g + node.h;
        self.frontier.push(Reverse(heap_key(f, (self.seq << 32) | n.0 as u64)));
    }

    /// Takes the frontier's best node: the lowest `g + h`, the earliest pushed among equals, skipping entries that
    /// changes have outdated and nodes that are removed, expanded or unreachable. `None` when the frontier is
    /// empty. A popped node stays unexpanded until [`expand`](Self::expand); to try it again later, [`push`](Self::push) it.
    pub fn pop(&mut self) -> Option<NodeId> {
        while let Some(Reverse(key)) = self.frontier.pop() {
            let (f, n) = (heap_cost(key), key as u32 as usize);
            let node = &self.nodes[n];
            if node.alive && !node.expanded && node.g.is_finite() && f == node.g + node.h {
                return Some(NodeId(n as u32));
            }
        }
        None
    }

    /// Expands `n`: makes an edge from `n` to each alive node of `to` (distinct, not `n`), relaxes their
    /// distances and passes any decrease on. Removed targets get no edge.
    ///
    /// # Panics
    /// When `n` is already expanded.
    pub fn expand(&mut self, n: NodeId, to: impl IntoIterator<Item = NodeId>) {
        let u = n.index();
        assert!(!self.nodes[u].expanded, "a node is expanded once");
        self.nodes[u].expanded = true;
        self.nodes[u].out = (self.edges.len() as u32, 0);
        for m in to {
            let v = m.index();
            if !self.nodes[v].alive {
                continue;
            }
            let e = self.edges.len() as u32;
            self.edges.push(Edge {
                from: n.0,
                to: m.0,
                next_in: self.nodes[v].first_in,
                alive: true,
                surcharged: false,
            });
            self.nodes[v].first_in = e;
            self.nodes[u].out.1 += 1;
            let cand = self.nodes[u].g + self.nodes[v].cost;
            if cand < self.nodes[v].g {
                self.nodes[v].g = cand;
                self.nodes[v].pred = n.0;
                // An unexpanded node only needs its frontier entry; an expanded one passes the decrease on.
                if self.nodes[v].expanded { self.propagate(vec![v]) } else { self.push(m) }
            }
        }
    }

    /// Adds an edge from `a`, already expanded, to `b`, and relaxes `b`'s distance through it: an edge found
    /// after `a`'s expansion (the planners add one when a transition gets another witness, reachable from `a`,
    /// as a node of its own). Nothing happens when `b` is removed or an alive edge from `a` to `b` exists.
    ///
    /// # Panics
    /// When `a` is not expanded (its out-edges are made by [`expand`](Self::expand)) or `a == b`.
    pub fn add_edge(&mut self, a: NodeId, b: NodeId) {
        let (u, v) = (a.index(), b.index());
        assert!(self.nodes[u].expanded, "edges are added to expanded nodes");
        assert_ne!(u, v, "no loops");
        if !self.nodes[v].alive || self.edge_surcharge(a, b).is_finite() {
            return;
        }
        let e = self.edges.len() as u32;
        self.edges.push(Edge { from: a.0, to: b.0, next_in: self.nodes[v].first_in, alive: true, surcharged: false });
        self.nodes[v].first_in = e;
        self.links.push((e, self.nodes[u].added_out));
        self.nodes[u].added_out = (self.links.len() - 1) as u32;
        let cand = self.nodes[u].g + self.nodes[v].cost;
        if cand < self.nodes[v].g {
            self.nodes[v].g = cand;
            self.nodes[v].pred = a.0;
            if self.nodes[v].expanded { self.propagate(vec![v]) } else { self.push(b) }
        }
    }

    /// Lowers the cost of each alive node of `ns` whose cost is above `cost` to `cost` and propagates the
    /// decreases in one pass, so that a region downstream of several of them is updated once.
    pub fn lower_costs(&mut self, ns: &[NodeId], cost: f64) {
        assert!(cost >= 0.0 && cost.is_finite(), "costs are finite and non-negative");
        let mut seeds = Vec::new();
        for &m in ns {
            let node = &mut self.nodes[m.index()];
            if node.alive && node.cost > cost {
                node.cost = cost;
                seeds.push(m.index());
            }
        }
        // A seed's predecessors may be seeds too: recompute each from all of them, then propagate.
        let mut lowered = Vec::with_capacity(seeds.len());
        for m in seeds {
            if let Some((g, p)) = self.best_pred(m) {
                let cand = g + self.nodes[m].cost;
                if cand < self.nodes[m].g {
                    self.nodes[m].g = cand;
                    self.nodes[m].pred = p as u32;
                    lowered.push(m);
                }
            }
        }
        self.propagate(lowered);
    }

    /// Raises the cost of each alive node of `ns` whose cost is below `cost` to `cost` (finite, non-negative) and
    /// repairs the distances below them in one pass. The planners use it for a transition whose first, short
    /// sampling found no witness (less likely now, but not proved empty, so it stays in the graph), and for a
    /// transition admitted at a lower bound whose classification, asked when it came off the frontier, costs
    /// more.
    ///
    /// # Panics
    /// When `cost` is negative or not finite.
    pub fn raise_costs(&mut self, ns: &[NodeId], cost: f64) {
        assert!(cost >= 0.0 && cost.is_finite(), "costs are finite and non-negative");
        let mut roots = Vec::new();
        for &m in ns {
            let node = &mut self.nodes[m.index()];
            if node.alive && node.cost < cost {
                node.cost = cost;
                // The source's distance is 0 whatever its cost: nothing below it changes.
                if node.pred == NONE && node.g == 0.0 {
                    continue;
                }
                if node.expanded || !node.g.is_finite() {
                    roots.push(m.index());
                } else if let Some((g, p)) = self.best_pred(m.index()) {
                    // Nothing lies below an unexpanded node: its own distance is repaired in place, from the
                    // same predecessors a repair would weigh (a deferred transition's nodes, on the frontier).
                    let node = &mut self.nodes[m.index()];
                    (node.g, node.pred) = (g + cost, p as u32);
                    self.push(m);
                } else {
                    roots.push(m.index());
                }
            }
        }
        if !roots.is_empty() {
            self.repair_subtrees(&roots);
        } else {
            self.compact_frontier();
        }
    }

    /// Removes node `n` (and so every edge into or out of it) and repairs the distances that went through it.
    pub fn remove_node(&mut self, n: NodeId) {
        self.remove_nodes(&[n]);
    }

    /// [`remove_node`](Self::remove_node) for several nodes, with one repair for all of them.
    pub fn remove_nodes(&mut self, ns: &[NodeId]) {
        let mut roots = Vec::new();
        for &n in ns {
            if self.nodes[n.index()].alive {
                self.nodes[n.index()].alive = false;
                roots.push(n.index());
            }
        }
        if !roots.is_empty() {
            self.repair_subtrees(&roots);
        }
    }

    /// Removes the edge from `a` to `b`, if there is one, and repairs the distances that went through it.
    pub fn remove_edge(&mut self, a: NodeId, b: NodeId) {
        let mut out = self.out_edges(a.index());
        while let Some(e) = out.next(&self.links) {
            if self.edges[e].to == b.0 {
                self.edges[e].alive = false;
            }
        }
        if self.nodes[b.index()].pred == a.0 && !self.keeps_distance(b.index()) {
            self.repair_subtrees(&[b.index()]);
        }
    }

    /// Raises the cost of the edge from `a` to `b` to its head's cost plus `extra` (finite, non-negative), if
    /// there is such an edge and its surcharge is below `extra`, and repairs the distances that went through
    /// it. The planners use it for a motion predicted hard to plan: a path through the edge costs more, but
    /// the edge stays, so the search comes back to it if nothing cheaper turns up.
    ///
    /// # Panics
    /// When `extra` is negative or not finite.
    pub fn surcharge_edge(&mut self, a: NodeId, b: NodeId, extra: f64) {
        self.surcharge_edges(&[(a, b, extra)]);
    }

    /// [`surcharge_edge`](Self::surcharge_edge) for several edges, with one repair for all of them (the
    /// edges of one path share most of the graph below them).
    ///
    /// # Panics
    /// When a surcharge is negative or not finite.
    pub fn surcharge_edges(&mut self, edges: &[(NodeId, NodeId, f64)]) {
        let mut roots = Vec::new();
        for &(a, b, extra) in edges {
            assert!(extra >= 0.0 && extra.is_finite(), "surcharges are finite and non-negative");
            let mut raised = false;
            let mut out = self.out_edges(a.index());
            while let Some(e) = out.next(&self.links) {
                if self.edges[e].to == b.0 && self.edges[e].alive && self.surcharge(e) < extra {
                    self.edges[e].surcharged = true;
                    self.surcharges.insert(e as u32, extra);
                    raised = true;
                }
            }
            if raised && self.nodes[b.index()].pred == a.0 {
                roots.push(b.index());
            }
        }
        // Checked once every surcharge of the batch is in place, so that no head keeps its distance through an
        // edge the batch raises.
        roots.retain(|&b| !self.keeps_distance(b));
        if !roots.is_empty() {
            self.repair_subtrees(&roots);
        }
    }

    /// The surcharge of the edge from `a` to `b` (0 when it has none; infinite when there is no alive edge).
    pub fn edge_surcharge(&self, a: NodeId, b: NodeId) -> f64 {
        let mut out = self.out_edges(a.index());
        std::iter::from_fn(|| out.next(&self.links))
            .find(|&e| self.edges[e].to == b.0 && self.edges[e].alive)
            .map_or(f64::INFINITY, |e| self.surcharge(e))
    }

    /// The surcharge of edge `e`.
    fn surcharge(&self, e: usize) -> f64 {
        if self.edges[e].surcharged { self.surcharges[&(e as u32)] } else { 0.0 }
    }

    /// The shortest path from the source to `n`, following predecessors (just `[n]` when `n` has none).
    pub fn path_to(&self, n: NodeId) -> Vec<NodeId> {
        let mut path = vec![n];
        while let Some(p) = self.pred(*path.last().expect("non-empty")) {
            path.push(p);
        }
        path.reverse();
        path
    }

    /// The out-edges of `n` (alive or not), as edge indices: a cursor that borrows nothing, so that loops over
    /// it may change the graph.
    fn out_edges(&self, n: usize) -> OutEdges {
        let (start, len) = self.nodes[n].out;
        OutEdges { made: start as usize..(start + len) as usize, link: self.nodes[n].added_out }
    }
}

#[cfg(test)]
mod tests;
