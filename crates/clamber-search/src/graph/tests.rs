//! The frontier's compaction, which only the graph's own fields show.

use super::*;

/// A wide graph: the source, `hubs` of equal cost all expanded, and 400 leaves hanging from every hub.
fn hubs_and_leaves(hubs: usize) -> (StanceGraph, NodeId, Vec<NodeId>) {
    let mut g = StanceGraph::new();
    let s = g.add_node(0.0, 0.0);
    let hubs: Vec<NodeId> = (0..hubs).map(|_| g.add_node(1.0, 0.0)).collect();
    let leaves: Vec<NodeId> = (0..400).map(|i| g.add_node(1.0 + (i % 7) as f64, 0.0)).collect();
    g.set_source(s);
    assert_eq!(g.pop(), Some(s));
    g.expand(s, hubs.iter().copied());
    for &h in &hubs {
        assert_eq!(g.pop(), Some(h));
        g.expand(h, leaves.iter().copied());
    }
    (g, s, leaves)
}

/// The order in which `x` pops its nodes, expanding each.
fn pop_order(mut x: StanceGraph) -> Vec<NodeId> {
    std::iter::from_fn(move || x.pop().inspect(|&n| x.expand(n, []))).collect()
}

/// Many repairs of a wide graph leave outdated frontier entries behind; compaction bounds them and pops the
/// same nodes in the same order as a frontier that kept them all.
#[test]
fn compaction_bounds_the_frontier_and_keeps_its_order() {
    let (mut g, s, leaves) = hubs_and_leaves(3);
    // Each surcharge of the edge into the hub that leaves hang from re-pushes every leaf.
    let mut reference = g.clone();
    reference.no_compaction = true;
    for round in 0..40 {
        let extra = 0.25 * f64::from(round + 1);
        let h = g.pred(leaves[0]).expect("reachable");
        g.surcharge_edge(s, h, extra);
        reference.surcharge_edges(&[(s, h, extra)]);
    }
    assert!(g.frontier.len() <= 4 * g.num_nodes() + 1024, "{} entries", g.frontier.len());
    assert!(reference.frontier.len() > 2 * g.frontier.len(), "compaction ran");
    assert_eq!(pop_order(g), pop_order(reference));
}

/// A repair that brings the leaves back to the same distance (through another hub) pushes none of them
/// again: their entries are still current.
#[test]
fn a_repair_to_the_same_distance_pushes_nothing() {
    let (mut g, _, leaves) = hubs_and_leaves(40);
    let entries = g.frontier.len();
    let before = g.clone();
    for _ in 0..39 {
        let h = g.pred(leaves[0]).expect("reachable");
        g.remove_node(h);
        assert_eq!(g.g(leaves[3]), 5.0, "the same distance through another hub");
        assert_eq!(g.frontier.len(), entries);
    }
    let order = pop_order(g);
    assert_eq!(order.len(), leaves.len());
    assert_eq!(order, pop_order(before));
}

/// Current duplicates (a node pushed again at the same distance) are cut to one per node by compaction, the
/// earliest, so the frontier stays bounded and pops in the same order.
#[test]
fn compaction_keeps_one_current_entry_per_node() {
    let (mut g, _, leaves) = hubs_and_leaves(3);
    for _ in 0..10 {
        for &l in &leaves {
            g.push(l);
        }
    }
    let mut reference = g.clone();
    reference.no_compaction = true;
    assert!(g.frontier.len() > 4 * g.num_nodes() + 1024, "{}", g.frontier.len());
    g.compact_frontier();
    assert_eq!(g.frontier.len(), leaves.len());
    let (a, b) = (pop_order(g), pop_order(reference));
    assert_eq!(a.len(), leaves.len());
    assert_eq!(a, b);
}
