//! The stance graph's repairs: how shortest paths are restored after a cost decrease (forward propagation)
//! and after a removal or an increase (the invalidated subtrees re-seeded from their surviving predecessors),
//! and the frontier's compaction. The operations that call them are in `mod.rs`.

use super::{NONE, NodeId, StanceGraph, heap_cost, heap_key};
use std::cmp::Reverse;
use std::collections::BinaryHeap;

impl StanceGraph {
    /// The alive predecessor of `u` with the lowest finite `g` plus its edge's surcharge, with that sum. Ties
    /// go to the oldest edge.
    pub(super) fn best_pred(&self, u: usize) -> Option<(f64, usize)> {
        let mut best: Option<(f64, usize)> = None;
        let mut e = self.nodes[u].first_in;
        while e != NONE {
            let edge = self.edges[e as usize];
            let p = edge.from as usize;
            let g = self.nodes[p].g + self.surcharge(e as usize);
            if edge.alive && self.nodes[p].alive && g.is_finite() && best.is_none_or(|(b, _)| g <= b) {
                best = Some((g, p));
            }
            e = edge.next_in;
        }
        best
    }

    /// Whether `b`, whose shortest-path edge has just lost its edge or gained a surcharge, keeps its distance
    /// through another predecessor. If so it takes that predecessor, and nothing needs repairing: every
    /// distance below `b` stands, and so does the frontier. Under the binary posterior paths often tie: on a
    /// 1.5 m wall whose searches fail near the start, 45% of the surcharged edges' heads kept their distance
    /// so, each of which had cost a repair of a subtree of about 30,000 nodes (docs/performance.md, "Repairs
    /// that change nothing"). A predecessor below `b` (as close as `b` when witnessed transitions cost 0)
    /// would close a cycle: then the subtree is repaired.
    pub(super) fn keeps_distance(&mut self, b: usize) -> bool {
        let Some((g, p)) = self.best_pred(b) else { return false };
        if g + self.nodes[b].cost != self.nodes[b].g {
            return false;
        }
        let mut u = p;
        while u != b {
            match self.nodes[u].pred {
                NONE => {
                    self.nodes[b].pred = p as u32;
                    return true;
                }
                q => u = q as usize,
            }
        }
        false
    }

    /// Forward propagation of lowered `g` values from `seeds` (whose `g` and `pred` are already set): expanded
    /// nodes pass the decrease on to their successors; every touched unexpanded node re-enters the frontier.
    pub(super) fn propagate(&mut self, seeds: Vec<usize>) {
        self.propagate_from(seeds, None);
    }

    /// [`propagate`](Self::propagate); with `repair`'s stamp, a node of the repaired subtree that comes back
    /// unexpanded at the distance it had before the repair is not pushed again: its frontier entry is
    /// still current.
    ///
    /// Expanded nodes pass a decrease on; unexpanded ones (the graph's leaves, most of a repaired subtree) are
    /// only pushed onto the frontier, and the order of those pushes is the frontier's tie-break. The heap
    /// below holds the expanded nodes and the leaves reached by an edge that adds nothing to the distance
    /// (a witnessed transition costs 0); every other leaf is set aside and its push is placed, at the end, just
    /// before the first of the heap's pops whose key exceeds the leaf's (distance, then id). That is where one
    /// heap holding every leaf would have popped it: such a leaf is reached from a node of smaller distance, so
    /// it is in the heap before any pop at its distance, and it is popped once every key below its own is.
    /// The frontier gets the same entries in the same order as from that one heap, with no heap operation for
    /// most leaves (docs/performance.md, "The repairs' leaves").
    fn propagate_from(&mut self, seeds: Vec<usize>, repair: Option<u32>) {
        #[cfg(test)]
        if self.one_heap {
            return self.propagate_through_one_heap(seeds, repair);
        }
        let mut heap: BinaryHeap<Reverse<u128>> = BinaryHeap::new();
        // Leaves set aside (their final distance is read at the end).
        let mut aside: Vec<usize> = Vec::new();
        // The heap's pops in order: key, and whether the node is a leaf (pushed onto the frontier then).
        let mut pops: Vec<(u128, bool)> = Vec::new();
        for s in seeds {
            // A seed is in the heap from the start, before any pop: setting an unexpanded one aside is exact.
            if self.nodes[s].expanded {
                heap.push(Reverse(heap_key(self.nodes[s].g, s as u64)));
            } else {
                aside.push(s);
            }
        }
        while let Some(Reverse(key)) = heap.pop() {
            let (g, u) = (heap_cost(key), key as u32 as usize);
            if g != self.nodes[u].g || !self.nodes[u].alive {
                continue;
            }
            if !self.nodes[u].expanded {
                pops.push((key, true));
                continue;
            }
            pops.push((key, false));
            self.relax_out_edges(u, g, |v, cand, expanded| {
                if expanded || cand == g {
                    heap.push(Reverse(heap_key(cand, v as u64)));
                } else {
                    aside.push(v);
                }
            });
        }
        // The leaves set aside, each once at its final distance, in key order; a leaf the heap popped (its
        // distance lowered again by an edge that adds nothing) is pushed where the heap popped it.
        let mut keys: Vec<u128> = aside.iter().map(|&v| heap_key(self.nodes[v].g, v as u64)).collect();
        keys.sort_unstable();
        keys.dedup();
        if pops.iter().any(|&(_, leaf)| leaf) {
            let mut popped: Vec<u128> = pops.iter().filter(|p| p.1).map(|p| p.0).collect();
            popped.sort_unstable();
            keys.retain(|k| popped.binary_search(k).is_err());
        }
        self.work += (pops.len() + aside.len()) as u64;
        let mut next = 0;
        for (key, leaf) in pops {
            while next < keys.len() && keys[next] < key {
                self.push_leaf(keys[next], repair);
                next += 1;
            }
            if leaf {
                self.push_leaf(key, repair);
            }
        }
        for &key in &keys[next..] {
            self.push_leaf(key, repair);
        }
    }

    /// The propagation [`propagate_from`](Self::propagate_from) stands for: every node it reaches goes through
    /// one heap, and a leaf is pushed onto the frontier when the heap pops it. The tests compare the two.
    #[cfg(test)]
    fn propagate_through_one_heap(&mut self, seeds: Vec<usize>, repair: Option<u32>) {
        let mut heap: BinaryHeap<Reverse<u128>> =
            seeds.iter().map(|&s| Reverse(heap_key(self.nodes[s].g, s as u64))).collect();
        while let Some(Reverse(key)) = heap.pop() {
            let (g, u) = (heap_cost(key), key as u32 as usize);
            if g != self.nodes[u].g || !self.nodes[u].alive {
                continue;
            }
            if !self.nodes[u].expanded {
                self.push_leaf(key, repair);
                continue;
            }
            self.relax_out_edges(u, g, |v, cand, _| heap.push(Reverse(heap_key(cand, v as u64))));
        }
    }

    /// Relaxes the alive out-edges of expanded node `u`, at distance `g`: each head the edge brings closer takes
    /// the new distance and `u` as predecessor, and is told to `lowered` (head, distance, whether expanded).
    fn relax_out_edges(&mut self, u: usize, g: f64, mut lowered: impl FnMut(usize, f64, bool)) {
        let mut out = self.out_edges(u);
        while let Some(e) = out.next(&self.links) {
            let edge = self.edges[e];
            let v = edge.to as usize;
            let cand = g + self.nodes[v].cost + self.surcharge(e);
            if edge.alive && self.nodes[v].alive && cand < self.nodes[v].g {
                self.nodes[v].g = cand;
                self.nodes[v].pred = u as u32;
                lowered(v, cand, self.nodes[v].expanded);
            }
        }
    }

    /// Pushes the leaf of `key` onto the frontier, unless it is removed or (within `repair`) back at the
    /// distance it had before.
    fn push_leaf(&mut self, key: u128, repair: Option<u32>) {
        let u = key as u32 as usize;
        if !self.nodes[u].alive {
            return;
        }
        let g = self.nodes[u].g;
        let unchanged = repair.is_some_and(|stamp| self.marks[u] == stamp && self.prior_g[u] == g);
        if !unchanged {
            self.push(NodeId(u as u32));
        }
    }

    /// Invalidates the shortest-path subtrees rooted at `roots` and re-seeds them from surviving predecessors.
    pub(super) fn repair_subtrees(&mut self, roots: &[usize]) {
        let stamp = self.fresh_stamp();
        let mut subtree = Vec::with_capacity(roots.len());
        for &r in roots {
            if self.marks[r] != stamp {
                self.marks[r] = stamp;
                subtree.push(r);
            }
        }
        let mut k = 0;
        while k < subtree.len() {
            let u = subtree[k];
            let mut out = self.out_edges(u);
            while let Some(e) = out.next(&self.links) {
                let v = self.edges[e].to as usize;
                if self.edges[e].alive && self.nodes[v].pred == u as u32 && self.marks[v] != stamp {
                    self.marks[v] = stamp;
                    subtree.push(v);
                }
            }
            k += 1;
        }
        self.work += subtree.len() as u64;
        self.prior_g.resize(self.nodes.len(), f64::INFINITY);
        for &u in &subtree {
            self.prior_g[u] = self.nodes[u].g;
            self.nodes[u].g = f64::INFINITY;
            self.nodes[u].pred = NONE;
        }
        let mut seeds = Vec::new();
        for &u in &subtree {
            if !self.nodes[u].alive {
                continue;
            }
            if let Some((g, p)) = self.best_pred(u) {
                let g = g + self.nodes[u].cost;
                self.nodes[u].g = g;
                self.nodes[u].pred = p as u32;
                // An unexpanded node back at its old distance has nothing to pass on and a current frontier
                // entry: propagation would pop it and do nothing (most of a wide subtree's nodes).
                if self.nodes[u].expanded || g != self.prior_g[u] {
                    seeds.push(u);
                }
            }
        }
        self.propagate_from(seeds, Some(stamp));
        self.compact_frontier();
    }

    /// A mark no node carries yet (see [`repair_subtrees`](Self::repair_subtrees)), with `marks` sized to the
    /// nodes: a mark costs no clearing between uses.
    fn fresh_stamp(&mut self) -> u32 {
        self.marks.resize(self.nodes.len(), 0);
        self.repairs = self.repairs.wrapping_add(1);
        if self.repairs == 0 {
            // After 2^32 stamps: clear the marks once and start again.
            self.marks.fill(0);
            self.repairs = 1;
        }
        self.repairs
    }

    /// Drops the frontier's outdated entries (left by repairs, which push every node they touch again) when
    /// the frontier holds more than four entries per node: bounds its memory. Of a node's entries that are
    /// still current (several, when repairs brought its `g` back to the same value), only the earliest
    /// pushed stays: it is the one `pop` takes first, and `pop` takes a node once before it is expanded or
    /// pushed again. Without that, a wall whose witnesses kept failing near the start kept 1.5 million
    /// current entries for 322,000 nodes and compacted after nearly every repair (docs/performance.md, "The
    /// frontier's duplicates").
    pub(super) fn compact_frontier(&mut self) {
        #[cfg(test)]
        if self.no_compaction {
            return;
        }
        if self.frontier.len() <= 4 * self.nodes.len() + 1024 {
            return;
        }
        let stamp = self.fresh_stamp();
        let mut entries = std::mem::take(&mut self.frontier).into_vec();
        self.work += entries.len() as u64;
        let current = |nodes: &[super::Node], key: u128| {
            let (f, n) = (heap_cost(key), key as u32 as usize);
            let node = &nodes[n];
            node.alive && !node.expanded && node.g.is_finite() && f == node.g + node.h
        };
        // Each node's earliest current entry: its lowest key (the same `f`, the lowest sequence number).
        let mut earliest = std::mem::take(&mut self.earliest);
        earliest.resize(self.nodes.len(), 0);
        for &Reverse(key) in &entries {
            let n = key as u32 as usize;
            if current(&self.nodes, key) && (self.marks[n] != stamp || key < earliest[n]) {
                self.marks[n] = stamp;
                earliest[n] = key;
            }
        }
        entries.retain(|&Reverse(key)| {
            let n = key as u32 as usize;
            self.marks[n] == stamp && earliest[n] == key
        });
        self.earliest = earliest;
        self.frontier = BinaryHeap::from(entries);
    }
}
