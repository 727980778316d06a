//! The roadmap of one stance: milestones, lazy edges, their connectivity and the shortest path between two
//! milestones, as the one-step PRM ([`crate::prm`]) builds and searches it.

use crate::space::{Point, StanceSpace};
use clamber_model::{Config, Stance};
use kiddo::MutableKdTree;
use kiddo::dist::SquaredEuclidean;
use std::cmp::Reverse;
use std::collections::BinaryHeap;
use std::num::NonZeroUsize;

/// Nearest-neighbour index over the stance's coordinates: 3-D at a 4-hold stance (the free-limb coordinates
/// are all zero there, and k-d trees cannot split buckets of equal values), 5-D at a 3-hold stance. Points kiddo
/// refuses (more than a bucket of identical coordinates) fall back to a linear scan.
enum Index {
    Three(MutableKdTree<f64, 3>),
    Five(MutableKdTree<f64, 5>),
}

impl Index {
    fn add(&mut self, e: &[f64; 5], item: u32, overflow: &mut Vec<u32>) {
        let ok = match self {
            Index::Three(t) => t.add(&[e[0], e[1], e[2]], item).is_ok(),
            Index::Five(t) => t.add(e, item).is_ok(),
        };
        if !ok {
            overflow.push(item);
        }
    }

    fn nearest(&self, e: &[f64; 5], k: NonZeroUsize) -> Vec<u32> {
        match self {
            Index::Three(t) => t
                .query(&[e[0], e[1], e[2]])
                .nearest_n::<SquaredEuclidean<f64>>(k)
                .execute()
                .into_iter()
                .map(|n| n.item)
                .collect(),
            Index::Five(t) => {
                t.query(e).nearest_n::<SquaredEuclidean<f64>>(k).execute().into_iter().map(|n| n.item).collect()
            }
        }
    }
}

/// What is known of a roadmap edge's local path.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum EdgeState {
    /// Not checked yet (lazy).
    Unknown,
    /// Every waypoint feasible.
    Valid,
    /// Some waypoint infeasible (or the step bounds could not be met).
    Invalid,
}

/// A roadmap edge: its two milestones, its length and what is known of its local path.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Edge {
    ends: [u32; 2],
    /// Length in the embedding (the roadmap's distance).
    length: f64,
    pub(crate) state: EdgeState,
}

/// The shortest-path search's buffers, kept with the roadmap so that a query's searches allocate nothing but
/// the path they return.
#[derive(Default)]
struct Scratch {
    best: Vec<f64>,
    prev: Vec<(u32, u32)>,
    /// (estimated total, length so far, milestone).
    heap: BinaryHeap<Reverse<(OrdF64, OrdF64, u32)>>,
}

/// The roadmap of one stance: milestones (each feasible at the stance with all its holds as support) and the
/// straight-line edges between near neighbours on compatible elbow branches.
///
/// Edges are **lazy** (Bohlin and Kavraki's Lazy PRM): an edge is made unchecked, and its local path is
/// checked only when it lies on the shortest roadmap path between the query's endpoints. An edge found
/// invalid is dropped and the next shortest path is tried. Most edges of a roadmap are never on such a path,
/// and a query whose endpoints the roadmap cannot join (other elbow branches, another component) checks no
/// edge at all, where checking every edge as it was made cost about two thirds of a query's time.
///
/// [`plan`](crate::prm::plan) builds a fresh one per query. A caller that plans several motions through the
/// same stance (a multi-step planner trying other witnesses of a transition) can keep one per stance and pass
/// it to [`plan_on`](crate::prm::plan_on): every milestone and every edge checked stays valid for any query at
/// that stance, so a later query starts from everything earlier ones built, and often connects at once.
pub struct Roadmap {
    stance: Stance,
    pub(crate) points: Vec<Point>,
    /// Each milestone's embedding ([`StanceSpace::embed`]), in which edge lengths are measured.
    emb: Vec<[f64; 5]>,
    /// Edge ids per milestone.
    adj: Vec<Vec<u32>>,
    pub(crate) edges: Vec<Edge>,
    /// Union-find over the edges: those not known invalid when `stale` is false; when an edge has been found
    /// invalid since it was built (`stale`), it may join milestones that are no longer joined, never the
    /// reverse. It is rebuilt only when the shortest-path search finds it wrong.
    parent: Vec<usize>,
    stale: bool,
    tree: Index,
    overflow: Vec<u32>,
    /// Query endpoints already in the roadmap (a multi-step planner queries from the same witness again).
    endpoints: Vec<(Config, usize)>,
    scratch: Scratch,
}

impl std::fmt::Debug for Roadmap {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Roadmap").field("stance", &self.stance).field("milestones", &self.points.len()).finish()
    }
}

impl Roadmap {
    /// An empty roadmap for `stance`.
    pub fn new(stance: Stance) -> Roadmap {
        let tree = if stance.num_holds() == clamber_model::NUM_LIMBS {
            Index::Three(MutableKdTree::default())
        } else {
            Index::Five(MutableKdTree::default())
        };
        Roadmap {
            stance,
            points: Vec::new(),
            emb: Vec::new(),
            adj: Vec::new(),
            edges: Vec::new(),
            parent: Vec::new(),
            stale: false,
            tree,
            overflow: Vec::new(),
            endpoints: Vec::new(),
            scratch: Scratch::default(),
        }
    }

    /// The stance.
    pub fn stance(&self) -> Stance {
        self.stance
    }

    /// Milestones so far (query endpoints included).
    pub fn len(&self) -> usize {
        self.points.len()
    }

    /// Whether the roadmap has no milestones.
    pub fn is_empty(&self) -> bool {
        self.points.is_empty()
    }

    /// Edges made so far, checked or not (those found invalid included).
    pub fn num_edges(&self) -> usize {
        self.edges.len()
    }

    /// The milestone of query endpoint `q`, added if it is new.
    pub(crate) fn endpoint(&mut self, space: &StanceSpace, q: &Config, neighbours: usize) -> usize {
        if let Some(&(_, i)) = self.endpoints.iter().find(|(c, _)| c == q) {
            return i;
        }
        let i = self.add_config(space, q, neighbours);
        self.endpoints.push((*q, i));
        i
    }

    /// Adds configuration `q` as a milestone ([`add`](Self::add)).
    pub(crate) fn add_config(&mut self, space: &StanceSpace, q: &Config, neighbours: usize) -> usize {
        let p = space.point(q);
        let e = space.embed(&p);
        self.add(p, e, neighbours)
    }

    /// Adds milestone `p`, embedded at `e`, with unchecked edges to its `neighbours` nearest milestones on
    /// compatible branches.
    fn add(&mut self, p: Point, e: [f64; 5], neighbours: usize) -> usize {
        // Neighbours on incompatible branches are skipped, so ask for more than needed.
        let k = NonZeroUsize::new(3 * neighbours + 1).expect("non-zero");
        let i = self.points.len();
        self.points.push(p);
        self.emb.push(e);
        self.adj.push(Vec::new());
        self.parent.push(i);
        self.tree.add(&e, i as u32, &mut self.overflow);
        let mut near = self.tree.nearest(&e, k);
        if !self.overflow.is_empty() {
            near.extend(self.overflow.iter().copied());
            near.sort_by(|&a, &b| dist(&e, &self.emb[a as usize]).total_cmp(&dist(&e, &self.emb[b as usize])));
            near.dedup();
        }
        let mut made = 0;
        for n in near {
            let j = n as usize;
            if j == i || StanceSpace::segment_key(&self.points[j], &p).is_none() {
                continue;
            }
            made += 1;
            if made > neighbours {
                break;
            }
            let id = self.edges.len() as u32;
            let length = dist(&e, &self.emb[j]);
            self.edges.push(Edge { ends: [i as u32, j as u32], length, state: EdgeState::Unknown });
            self.adj[i].push(id);
            self.adj[j].push(id);
            self.union(i, j);
        }
        i
    }

    /// Marks edge `id` invalid: it is dropped from every later path.
    pub(crate) fn invalidate(&mut self, id: u32) {
        self.edges[id as usize].state = EdgeState::Invalid;
        self.stale = true;
    }

    fn find(&mut self, mut i: usize) -> usize {
        while self.parent[i] != i {
            self.parent[i] = self.parent[self.parent[i]];
            i = self.parent[i];
        }
        i
    }

    fn union(&mut self, a: usize, b: usize) {
        let (ra, rb) = (self.find(a), self.find(b));
        if ra != rb {
            self.parent[ra.max(rb)] = ra.min(rb);
        }
    }

    /// Rebuilds the union-find from the edges not known invalid.
    fn rebuild_components(&mut self) {
        for (i, p) in self.parent.iter_mut().enumerate() {
            *p = i;
        }
        for k in 0..self.edges.len() {
            let e = self.edges[k];
            if e.state != EdgeState::Invalid {
                self.union(e.ends[0] as usize, e.ends[1] as usize);
            }
        }
        self.stale = false;
    }

    /// The shortest path from `s` to `g` over the edges not known invalid, as (milestone, edge into it) pairs
    /// after `s`; `None` when the roadmap does not join them.
    ///
    /// The union-find answers "not joined" at once. When it says "joined" the search runs, and when an edge
    /// found invalid since the union-find was built has cut the two apart the search finds nothing and the
    /// union-find is rebuilt: a roadmap rebuilds it only when a query needs it, not after every invalid edge.
    pub(crate) fn shortest_path(&mut self, s: usize, g: usize) -> Option<Vec<(usize, u32)>> {
        if self.find(s) != self.find(g) {
            return None;
        }
        let path = self.search(s, g);
        if path.is_none() {
            debug_assert!(self.stale, "a fresh union-find joins only milestones a path joins");
            self.rebuild_components();
        }
        path
    }

    /// A* from `s` to `g`, guided by the embedding distance to `g`. Every edge's length is the embedding
    /// distance of its ends, so that distance never overestimates what is left, and the first time `g` comes
    /// off the heap its path is a shortest one (the estimate is shrunk by a part in 10^12 so that rounding
    /// cannot make it overestimate).
    fn search(&mut self, s: usize, g: usize) -> Option<Vec<(usize, u32)>> {
        const SHRINK: f64 = 1.0 - 1e-12;
        let n = self.points.len();
        let Scratch { best, prev, heap } = &mut self.scratch;
        best.clear();
        best.resize(n, f64::INFINITY);
        prev.clear();
        prev.resize(n, (u32::MAX, u32::MAX));
        heap.clear();
        let goal = self.emb[g];
        let h = |v: usize| SHRINK * dist(&self.emb[v], &goal);
        best[s] = 0.0;
        heap.push(Reverse((OrdF64(h(s)), OrdF64(0.0), s as u32)));
        while let Some(Reverse((_, OrdF64(d), u))) = heap.pop() {
            let u = u as usize;
            if u == g {
                break;
            }
            if d > best[u] {
                continue;
            }
            for &id in &self.adj[u] {
                let e = self.edges[id as usize];
                if e.state == EdgeState::Invalid {
                    continue;
                }
                let v = (e.ends[0] as usize) ^ (e.ends[1] as usize) ^ u;
                let nd = d + e.length;
                if nd < best[v] {
                    best[v] = nd;
                    prev[v] = (u as u32, id);
                    heap.push(Reverse((OrdF64(nd + h(v)), OrdF64(nd), v as u32)));
                }
            }
        }
        if !best[g].is_finite() {
            return None;
        }
        let mut path = Vec::new();
        let mut v = g;
        while v != s {
            let (u, id) = prev[v];
            path.push((v, id));
            v = u as usize;
        }
        path.reverse();
        Some(path)
    }
}

fn dist(a: &[f64; 5], b: &[f64; 5]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y).powi(2)).sum::<f64>().sqrt()
}

#[derive(Debug, Clone, Copy, PartialEq)]
struct OrdF64(f64);
impl Eq for OrdF64 {}
impl PartialOrd for OrdF64 {
    fn partial_cmp(&self, o: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(o))
    }
}
impl Ord for OrdF64 {
    fn cmp(&self, o: &Self) -> std::cmp::Ordering {
        self.0.total_cmp(&o.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{RngExt, SeedableRng};

    fn point(c: [f64; 5]) -> Point {
        Point { coords: c, key: 0, stretched: 0, config: Config::new(c[0], c[1], c[2], [[0.0; 2]; 4]) }
    }

    /// A plain Dijkstra over the edges not known invalid, without the union-find: the length of a shortest
    /// path from `s` to `g`.
    fn reference(rm: &Roadmap, s: usize, g: usize) -> Option<f64> {
        let n = rm.points.len();
        let (mut best, mut done) = (vec![f64::INFINITY; n], vec![false; n]);
        best[s] = 0.0;
        while let Some(u) =
            (0..n).filter(|&u| !done[u] && best[u].is_finite()).min_by(|&a, &b| best[a].total_cmp(&best[b]))
        {
            done[u] = true;
            for e in rm.edges.iter().filter(|e| e.state != EdgeState::Invalid && e.ends.contains(&(u as u32))) {
                let v = (e.ends[0] ^ e.ends[1]) as usize ^ u;
                best[v] = best[v].min(best[u] + e.length);
            }
        }
        best[g].is_finite().then_some(best[g])
    }

    /// The A*, with a union-find rebuilt only when it is found wrong, answers as a plain Dijkstra does while
    /// edges are invalidated one by one (each one on the last path found, as a failed local path is) and
    /// milestones keep arriving.
    #[test]
    fn shortest_paths_match_a_plain_dijkstra_as_edges_fail() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        let (mut found, mut cut) = (0, 0);
        for _ in 0..10 {
            let mut rm = Roadmap::new(Stance::new([Some(0), Some(1), Some(2), None]));
            for step in 0..400 {
                if step % 4 == 0 {
                    let c: [f64; 5] = std::array::from_fn(|_| rng.random::<f64>());
                    rm.add(point(c), c, 3);
                }
                let n = rm.len();
                if n < 2 {
                    continue;
                }
                let (s, g) = (rng.random_range(0..n), rng.random_range(0..n));
                if s == g {
                    continue;
                }
                let got = rm.shortest_path(s, g);
                match (&got, reference(&rm, s, g)) {
                    (None, None) => cut += 1,
                    (Some(path), Some(want)) => {
                        found += 1;
                        let mut u = s;
                        let mut length = 0.0;
                        for &(v, id) in path {
                            let e = rm.edges[id as usize];
                            assert_ne!(e.state, EdgeState::Invalid, "the path uses an invalid edge");
                            assert!(e.ends.contains(&(u as u32)) && e.ends.contains(&(v as u32)), "a broken path");
                            length += e.length;
                            u = v;
                        }
                        assert_eq!(u, g, "the path ends at {u}, not {g}");
                        assert!((length - want).abs() <= 1e-9 * want.max(1.0), "length {length}, shortest {want}");
                    }
                    (got, want) => panic!("path {got:?}, shortest {want:?}"),
                }
                if let Some(path) = got {
                    let (_, id) = path[rng.random_range(0..path.len())];
                    rm.invalidate(id);
                }
            }
        }
        assert!(found > 500 && cut > 500, "both outcomes tested: {found} paths, {cut} cut apart");
    }
}
