//! The frontier's compaction and the propagation's order, which only the graph's own fields show.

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

/// The frontier's entries (key and insertion order) and every node's distance and predecessor.
fn state(x: &StanceGraph) -> (Vec<u128>, Vec<(u64, u32)>) {
    let mut f: Vec<u128> = x.frontier.iter().map(|r| r.0).collect();
    f.sort_unstable();
    (f, x.nodes.iter().map(|n| (n.g.to_bits(), n.pred)).collect())
}

/// Random growth and edits of a graph with many edges that add nothing to the distance (witnessed
/// transitions cost 0) and heads made before their tails: the propagation that sets most leaves aside gives
/// the frontier the same entries, in the same insertion order, as one heap through which every node passes,
/// after every operation. Pushing the leaves set aside in order of distance alone (not where the heap would
/// have popped them) fails this.
#[test]
fn leaves_set_aside_reach_the_frontier_in_the_one_heap_order() {
    let mut seed = 0x9e37_79b9_7f4a_7c15_u64;
    let mut next = move |n: u64| {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        seed % n
    };
    let mut compared = 0;
    for _ in 0..20 {
        let mut g = StanceGraph::new();
        let s = g.add_node(0.0, 0.0);
        g.set_source(s);
        let mut reference = g.clone();
        reference.one_heap = true;
        for _ in 0..300 {
            let op = next(10);
            if op < 6 {
                // Expand the frontier's best node to a few new nodes and a few old ones.
                let (Some(n), Some(m)) = (g.pop(), reference.pop()) else { break };
                assert_eq!(n, m);
                let mut to = Vec::new();
                for _ in 0..1 + next(4) {
                    let cost = if next(3) == 0 { 0.0 } else { next(4) as f64 * 0.5 };
                    let h = next(3) as f64 * 0.25;
                    let a = g.add_node(cost, h);
                    assert_eq!(a, reference.add_node(cost, h));
                    to.push(a);
                }
                for _ in 0..next(4) {
                    let old = NodeId(next(g.num_nodes() as u64) as u32);
                    if old != n && !to.contains(&old) {
                        to.push(old);
                    }
                }
                g.expand(n, to.iter().copied());
                reference.expand(n, to.iter().copied());
            } else if g.num_nodes() > 1 {
                let k = NodeId(1 + next(g.num_nodes() as u64 - 1) as u32);
                match op {
                    6 => {
                        g.lower_costs(&[k], 0.0);
                        reference.lower_costs(&[k], 0.0);
                    }
                    7 => {
                        g.raise_costs(&[k], 1.5);
                        reference.raise_costs(&[k], 1.5);
                    }
                    8 => {
                        g.remove_node(k);
                        reference.remove_node(k);
                    }
                    _ => {
                        if let Some(p) = g.pred(k) {
                            g.surcharge_edge(p, k, 0.75);
                            reference.surcharge_edge(p, k, 0.75);
                        }
                    }
                }
            }
            assert_eq!(state(&g), state(&reference));
            compared += 1;
        }
        assert_eq!(pop_order(g), pop_order(reference));
    }
    assert!(compared > 2_000, "{compared}");
}

/// A repair reports its work once: at least the nodes of the subtree it invalidated, and nothing for the
/// expansions that only relax new edges.
#[test]
fn repairs_report_their_work_once() {
    let (mut g, s, leaves) = hubs_and_leaves(1);
    assert_eq!(g.take_work(), 0, "expansions are not repairs");
    let h = g.pred(leaves[0]).expect("reachable");
    g.surcharge_edge(s, h, 1.0);
    let work = g.take_work();
    assert!(work > leaves.len() as u64, "a repair below the only hub visited {work} nodes");
    assert_eq!(g.take_work(), 0, "read once");
}

/// Weighting the heuristic re-keys the frontier: it then pops the reachable unexpanded nodes by `g + w h`, each
/// once; a node made later is weighted too; and a factor of 1 restores the order by `g + h`.
#[test]
fn a_weighted_heuristic_reorders_the_frontier() {
    let mut g = StanceGraph::new();
    let s = g.add_node(0.0, 0.0);
    // (cost, h): by g + h the order is a, b, c; by g + 3 h it is c, b, a.
    let (a, b, c) = (g.add_node(1.0, 1.0), g.add_node(2.0, 0.4), g.add_node(3.0, 0.0));
    g.set_source(s);
    assert_eq!(g.pop(), Some(s));
    g.expand(s, [a, b, c]);
    assert_eq!(g.heuristic_factor(), 1.0);
    let mut weighted = g.clone();
    weighted.set_heuristic_factor(3.0);
    assert_eq!(weighted.h(b), 0.4 * 3.0);
    assert_eq!(weighted.frontier.len(), 3, "one entry per node, the outdated ones dropped");
    assert_eq!(pop_order(g.clone()), vec![a, b, c]);
    assert_eq!(pop_order(weighted.clone()), vec![c, b, a]);
    // A node made now is weighted as well: h 0.5 is 1.5, after a (g + 3 h = 4) and before nothing else.
    let d = weighted.add_node(2.0, 0.5);
    assert_eq!(weighted.h(d), 1.5);
    weighted.add_edge(s, d);
    assert_eq!(pop_order(weighted.clone()), vec![c, b, d, a]);
    // Back to the terms as given: the order by g + h.
    weighted.set_heuristic_factor(1.0);
    assert_eq!(weighted.heuristic_factor(), 1.0);
    assert_eq!(pop_order(weighted), vec![a, b, d, c]);
}
