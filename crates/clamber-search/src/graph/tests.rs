//! The frontier's compaction, which only the graph's own fields show.

use super::*;

/// Many repairs of a wide graph leave outdated frontier entries behind; compaction bounds them and pops the
/// same nodes in the same order as a frontier that kept them all.
#[test]
fn compaction_bounds_the_frontier_and_keeps_its_order() {
    let mut g = StanceGraph::new();
    let s = g.add_node(0.0, 0.0);
    let hubs: Vec<NodeId> = (0..3).map(|_| g.add_node(1.0, 0.0)).collect();
    let leaves: Vec<NodeId> = (0..400).map(|i| g.add_node(1.0 + (i % 7) as f64, 0.0)).collect();
    g.set_source(s);
    assert_eq!(g.pop(), Some(s));
    g.expand(s, hubs.iter().copied());
    for &h in &hubs {
        assert_eq!(g.pop(), Some(h));
        g.expand(h, leaves.iter().copied());
    }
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
    let order =
        |mut x: StanceGraph| std::iter::from_fn(move || x.pop().inspect(|&n| x.expand(n, []))).collect::<Vec<_>>();
    assert_eq!(order(g), order(reference));
}
