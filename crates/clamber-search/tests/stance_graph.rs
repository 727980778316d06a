//! The stance graph's incremental shortest paths against a from-scratch Dijkstra, on random graphs under random
//! edits: growth (nodes, expansions, edges added later), cost decreases and rises, edge surcharges, node and edge removals. After every operation each alive
//! node's distance must equal Dijkstra's over the alive nodes and edges, its predecessor must lie on a shortest
//! path, and the frontier must hold exactly the reachable unexpanded nodes, in `g + h` order.
//!
//! Costs are small integers, so every sum is exact and equality is the right comparison.

use clamber_search::graph::{NodeId, StanceGraph};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::collections::BTreeSet;

/// The same graph kept plainly: what has been made, with alive flags.
#[derive(Default)]
struct Reference {
    cost: Vec<f64>,
    h: Vec<f64>,
    alive: Vec<bool>,
    expanded: Vec<bool>,
    /// (from, to, alive)
    edges: Vec<(usize, usize, bool)>,
    /// Each edge's surcharge.
    extra: Vec<f64>,
    source: Option<usize>,
}

impl Reference {
    fn dijkstra(&self) -> Vec<f64> {
        let n = self.cost.len();
        let mut d = vec![f64::INFINITY; n];
        let mut done = vec![false; n];
        let Some(s) = self.source.filter(|&s| self.alive[s]) else { return d };
        d[s] = 0.0;
        loop {
            let u = (0..n).filter(|&u| !done[u] && d[u].is_finite()).min_by(|&a, &b| d[a].total_cmp(&d[b]));
            let Some(u) = u else { break };
            done[u] = true;
            for (&(a, b, alive), &x) in self.edges.iter().zip(&self.extra) {
                if a == u && alive && self.alive[b] && d[u] + self.cost[b] + x < d[b] {
                    d[b] = d[u] + self.cost[b] + x;
                }
            }
        }
        d
    }
}

fn check(g: &StanceGraph, r: &Reference, ids: &[NodeId], context: &str) {
    let d = r.dijkstra();
    for (i, &n) in ids.iter().enumerate() {
        if !r.alive[i] {
            assert!(!g.is_alive(n), "{context}: node {i} was removed");
            continue;
        }
        assert_eq!(g.g(n), d[i], "{context}: distance of node {i}");
        match g.pred(n) {
            None => assert!(d[i].is_infinite() || Some(i) == r.source, "{context}: node {i} has no predecessor"),
            Some(p) => {
                let p = p.index();
                assert!(r.alive[p], "{context}: node {i}'s predecessor {p} is removed");
                let e = r.edges.iter().position(|&(a, b, alive)| a == p && b == i && alive);
                let Some(e) = e else { panic!("{context}: node {i}'s predecessor {p} has no alive edge to it") };
                assert_eq!(g.edge_surcharge(ids[p], n), r.extra[e], "{context}: surcharge of {p} -> {i}");
                assert_eq!(
                    g.g(ids[p]) + r.cost[i] + r.extra[e],
                    d[i],
                    "{context}: node {i}'s predecessor {p} is on a shortest path"
                );
            }
        }
        if d[i].is_finite() {
            let path = g.path_to(n);
            assert_eq!(path.first().map(|p| p.index()), r.source, "{context}: node {i}'s path starts at the source");
        }
    }
    // The frontier: exactly the alive, unexpanded, reachable nodes, popped in non-decreasing g + h.
    let mut frontier = g.clone();
    let mut popped = BTreeSet::new();
    let mut last = f64::NEG_INFINITY;
    while let Some(n) = frontier.pop() {
        let f = frontier.g(n) + r.h[n.index()];
        assert!(f >= last, "{context}: frontier order");
        last = f;
        popped.insert(n.index());
        // Popping does not expand; mark it so that it is not offered again.
        frontier.expand(n, []);
    }
    let expected: BTreeSet<usize> =
        (0..ids.len()).filter(|&i| r.alive[i] && !r.expanded[i] && d[i].is_finite()).collect();
    assert_eq!(popped, expected, "{context}: the frontier");
}

fn random_run(seed: u64, ops: usize) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut g = StanceGraph::new();
    let mut r = Reference::default();
    let mut ids = Vec::new();
    let add = |g: &mut StanceGraph, r: &mut Reference, ids: &mut Vec<NodeId>, rng: &mut ChaCha8Rng| {
        let (cost, h) = (rng.random_range(0..6) as f64, rng.random_range(0..3) as f64);
        ids.push(g.add_node(cost, h));
        r.cost.push(cost);
        r.h.push(h);
        r.alive.push(true);
        r.expanded.push(false);
    };
    add(&mut g, &mut r, &mut ids, &mut rng);
    g.set_source(ids[0]);
    r.source = Some(0);
    for _ in 0..rng.random_range(3..12) {
        add(&mut g, &mut r, &mut ids, &mut rng);
    }
    for op in 0..ops {
        let n = ids.len();
        let what = rng.random_range(0..100);
        let context;
        if what < 25 {
            add(&mut g, &mut r, &mut ids, &mut rng);
            context = format!("seed {seed}, op {op}: add node {n}");
        } else if what < 60 {
            // Expand an unexpanded node, preferring the frontier's best as the planners do.
            let u = if rng.random_bool(0.7) {
                match g.clone().pop() {
                    Some(u) => u.index(),
                    None => continue,
                }
            } else {
                let open: Vec<usize> = (0..n).filter(|&i| !r.expanded[i]).collect();
                if open.is_empty() {
                    continue;
                }
                open[rng.random_range(0..open.len())]
            };
            if r.expanded[u] {
                continue;
            }
            let mut targets: Vec<usize> = (0..n).filter(|&v| v != u && rng.random_bool(0.3)).collect();
            // Distinct, in a random order.
            for k in (1..targets.len()).rev() {
                targets.swap(k, rng.random_range(0..=k));
            }
            g.expand(ids[u], targets.iter().map(|&v| ids[v]));
            r.expanded[u] = true;
            for &v in &targets {
                if r.alive[v] {
                    r.edges.push((u, v, true));
                    r.extra.push(0.0);
                }
            }
            context = format!("seed {seed}, op {op}: expand {u} -> {targets:?}");
        } else if what < 70 {
            // A transition's first sampling failed: its nodes cost more, and stay.
            let picked: Vec<usize> = (0..n).filter(|_| rng.random_bool(0.2)).collect();
            let cost = rng.random_range(2..8) as f64;
            g.raise_costs(&picked.iter().map(|&v| ids[v]).collect::<Vec<_>>(), cost);
            for &v in &picked {
                if r.alive[v] && r.cost[v] < cost {
                    r.cost[v] = cost;
                }
            }
            context = format!("seed {seed}, op {op}: raise {picked:?} to {cost}");
        } else if what < 75 {
            let picked: Vec<usize> = (0..n).filter(|_| rng.random_bool(0.2)).collect();
            let cost = rng.random_range(0..3) as f64;
            g.lower_costs(&picked.iter().map(|&v| ids[v]).collect::<Vec<_>>(), cost);
            for &v in &picked {
                if r.alive[v] && r.cost[v] > cost {
                    r.cost[v] = cost;
                }
            }
            context = format!("seed {seed}, op {op}: lower {picked:?} to {cost}");
        } else if what < 82 {
            let alive: Vec<usize> = (0..r.edges.len()).filter(|&e| r.edges[e].2).collect();
            if alive.is_empty() {
                continue;
            }
            // One edge, or several at once (a repeated edge keeps its largest surcharge).
            let mut batch = Vec::new();
            for _ in 0..rng.random_range(1..4) {
                let e = alive[rng.random_range(0..alive.len())];
                let (a, b, _) = r.edges[e];
                let extra = rng.random_range(0..5) as f64;
                batch.push((ids[a], ids[b], extra));
                // Surcharges only rise.
                r.extra[e] = r.extra[e].max(extra);
            }
            g.surcharge_edges(&batch);
            context = format!("seed {seed}, op {op}: surcharge edges {batch:?}");
        } else if what < 86 {
            // An edge added after its tail's expansion (a transition's new witness node, reachable from it).
            let open: Vec<usize> = (0..n).filter(|&u| r.expanded[u] && r.alive[u]).collect();
            if open.is_empty() {
                continue;
            }
            let (a, b) = (open[rng.random_range(0..open.len())], rng.random_range(0..n));
            if a == b {
                continue;
            }
            g.add_edge(ids[a], ids[b]);
            if r.alive[b] && !r.edges.iter().any(|&(x, y, alive)| x == a && y == b && alive) {
                r.edges.push((a, b, true));
                r.extra.push(0.0);
            }
            context = format!("seed {seed}, op {op}: add edge {a} -> {b}");
        } else if what < 92 {
            // One node, or several at once.
            let vs: Vec<usize> = (0..rng.random_range(1..4)).map(|_| rng.random_range(0..n)).collect();
            g.remove_nodes(&vs.iter().map(|&v| ids[v]).collect::<Vec<_>>());
            for &v in &vs {
                r.alive[v] = false;
            }
            context = format!("seed {seed}, op {op}: remove nodes {vs:?}");
        } else {
            let alive: Vec<usize> = (0..r.edges.len()).filter(|&e| r.edges[e].2).collect();
            if alive.is_empty() {
                continue;
            }
            let e = alive[rng.random_range(0..alive.len())];
            let (a, b, _) = r.edges[e];
            g.remove_edge(ids[a], ids[b]);
            r.edges[e].2 = false;
            context = format!("seed {seed}, op {op}: remove edge {a} -> {b}");
        }
        check(&g, &r, &ids, &context);
    }
}

#[test]
fn incremental_shortest_paths_match_dijkstra_under_random_edits() {
    for seed in 0..400 {
        random_run(seed, 120);
    }
}

#[test]
fn ties_pop_in_insertion_order() {
    let mut g = StanceGraph::new();
    let s = g.add_node(0.0, 0.0);
    g.set_source(s);
    assert_eq!(g.pop(), Some(s));
    let kids: Vec<NodeId> = (0..5).map(|_| g.add_node(1.0, 0.0)).collect();
    // Expanded in reverse: the last-made node is relaxed, and pushed, first.
    g.expand(s, kids.iter().rev().copied());
    let order: Vec<NodeId> = std::iter::from_fn(|| g.pop()).collect();
    assert_eq!(order, kids.iter().rev().copied().collect::<Vec<_>>());
}

#[test]
fn a_removed_node_gets_no_edges_and_a_popped_node_can_come_back() {
    let mut g = StanceGraph::new();
    let s = g.add_node(0.0, 0.0);
    let (a, b) = (g.add_node(1.0, 0.0), g.add_node(1.0, 0.0));
    g.set_source(s);
    g.remove_node(b);
    assert_eq!(g.pop(), Some(s));
    g.expand(s, [a, b]);
    assert_eq!(g.num_edges(), 1);
    assert_eq!(g.successors(s).collect::<Vec<_>>(), vec![a]);
    assert_eq!(g.pop(), Some(a));
    assert_eq!(g.pop(), None);
    g.push(a);
    assert_eq!(g.pop(), Some(a));
}
