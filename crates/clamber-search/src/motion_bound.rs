//! Lower bounds on the one-step motions left, from reach geometry alone: the searches' heuristics.
//!
//! - [`GoalBound`]: to grasping the goal hold. It orders Route-MSP's searches for the goal (and Fuzzy-MSP's with
//!   [`MspSettings::heuristic_weight`](crate::MspSettings::heuristic_weight) above 0).
//! - [`motions_to`]: to grasping into a given 4-hold stance. It orders the shortening windows (`shorten.rs`).
//!
//! Both never overestimate and drop by at most one per motion (consistent), as the unit tests check by
//! breadth-first search on the demo wall (and, for the goal bound, on paper-3).
//!
//! **The goal bound** rests on two necessary conditions of the model (docs/model.md):
//!
//! - **Hand spacing.** In a stance, hands `a` and `b` are at most [`hand_distance_bound`]`(a, b)` apart. So
//!   when limb `l` grasps the goal `G`, every other limb `k` holds a hold within `B(l, k)` of `G`.
//! - **One grasp's reach.** While limb `k` is free, the other three keep their holds, and its hip stays
//!   within `r + d(k, j)` of the hold of each other limb `j` (`r` the limb's reach, `d` the hip spacing). So
//!   between releasing and grasping, the hip moves at most `2 (r + min_j d(k, j))`, and the hand at most
//!   `L(k) = 2 r + 2 (r + min_j d(k, j))`.
//!
//! Each grasp moves one hand. Limb `k` at distance `D` from `G` needs at least `ceil(D / L(k))` grasps to take
//! `G`, and at least `ceil((D - B(l, k)) / L(k))` to come within `B(l, k)` of it. The per-limb count is the
//! least, over the limb `l` that takes the goal, of the sum of these grasps over the four limbs; each grasp is
//! two motions (a release through the 4-hold stance, a grasp through the 3-hold one).
//!
//! That count lets every hand travel on its own, and a hand can move 2 m in one grasp, so it says 8 motions
//! where paper-3 needs 20. But the hands travel together: each new hold lies within `B` of the other three.
//! **The leapfrog count** keeps only that, in distances to the goal: with `d_k` limb `k`'s distance from `G`
//! and `B` the largest `B(l, k)`, a grasp by limb `k` leaves `d_k >= max_{j != k} d_j - B` (the triangle
//! inequality), and the goal is taken when that bound reaches 0. The fewest grasps under this rule alone are
//! found greedily: always move the hand furthest from the goal as close as the rule allows (moving another
//! hand lands no closer and leaves the furthest where it was, so the greedy state is closer hand for hand, and
//! a closer state never needs more grasps). A Release node's limb moves first. Every real climb is a climb
//! under the rule, so the count never overestimates, and it drops by at most one grasp per grasp. The bound
//! is the larger of the two counts: the leapfrog count is 10 motions at paper-3's start, the
//! breadth-first depth over the successor rules 12 (`relaxed_depths` below), and paper-3's Route-MSP search
//! expands 14,695 nodes instead of 23,359 at weight 1 (docs/performance.md, "A goal bound that keeps the hands
//! together").
//!
//! It is still far from tight: statics, not kinematics, bound a real climber's grasps. A weight above 1 trades
//! the search's optimality for focus; Route-MSP's goal searches take that trade only once a search has gone long
//! without a candidate path (`Dive` in `policy.rs`).

use crate::transition::{NodeKey, Role, hand_distance_bound};
use clamber_model::{HoldId, NUM_LIMBS, Problem, Stance, Terrain, Vector2};

/// The motion bound of the [module documentation](self), for one problem's goal hold.
#[derive(Debug, Clone)]
pub(crate) struct GoalBound {
    goal: Vector2<f64>,
    goal_id: HoldId,
    /// `B(l, k)`: hand spacing bounds.
    spacing: [[f64; NUM_LIMBS]; NUM_LIMBS],
    /// `L(k)`: how far one grasp moves hand `k` at most.
    grasp_reach: [f64; NUM_LIMBS],
    /// `B`, the largest of the hand spacing bounds: the leapfrog count's spacing.
    leapfrog: f64,
    /// Per hold, as [`table`](Self::table) (the same terrains): its distance to the goal.
    distances: Option<Vec<f64>>,
    /// Per hold of a terrain that numbers its holds 0, 1, 2... in order (as generated and loaded terrains
    /// do), its grasp counts `[k][l]` ([`GoalBound::column`] for each limb `k`): a node's bound is then
    /// sixteen table reads instead of four distances and sixteen divisions. `None` for other numberings and
    /// for terrains of more than [`TABLE_HOLDS`] holds, which compute the counts per node.
    table: Option<Vec<Counts>>,
}

/// The most grasps the leapfrog count works out ([`GoalBound::leapfrog_grasps`]).
const MAX_LEAPFROG: u32 = 1024;

/// A hold's grasp counts for limb `k` holding it when limb `l` is to take the goal, `[k][l]`.
type Counts = [[u16; NUM_LIMBS]; NUM_LIMBS];

/// The most holds for which [`GoalBound`] keeps a table (32 bytes a hold: 3.2 MB at most).
const TABLE_HOLDS: usize = 100_000;

impl GoalBound {
    /// The bound towards `goal`, or `None` if the terrain has no such hold.
    pub(crate) fn new(problem: &Problem, goal: HoldId) -> Option<GoalBound> {
        let robot = &problem.robot;
        let goal_pos = problem.terrain.hold(goal)?.pos;
        let r = robot.max_reach();
        let spacing = std::array::from_fn(|l| std::array::from_fn(|k| hand_distance_bound(robot, l, k)));
        let grasp_reach = std::array::from_fn(|k| {
            let hip = (0..NUM_LIMBS)
                .filter(|&j| j != k)
                .map(|j| hand_distance_bound(robot, k, j) - 2.0 * r)
                .fold(f64::INFINITY, f64::min);
            2.0 * r + 2.0 * (r + hip)
        });
        let leapfrog = spacing
            .iter()
            .enumerate()
            .flat_map(|(l, row)| row.iter().enumerate().filter(move |&(k, _)| k != l))
            .fold(0.0f64, |b, (_, &x)| b.max(x));
        let mut bound =
            GoalBound { goal: goal_pos, goal_id: goal, spacing, grasp_reach, leapfrog, distances: None, table: None };
        let holds = problem.terrain.holds();
        if holds.len() <= TABLE_HOLDS && holds.iter().enumerate().all(|(i, h)| h.id.0 as usize == i) {
            // A count past u16 (a wall of more than 100 km) leaves the table out: the bound computes them.
            let counts = |d: f64| -> Option<Counts> {
                let mut c = [[0; NUM_LIMBS]; NUM_LIMBS];
                for (k, column) in c.iter_mut().enumerate() {
                    for (slot, g) in column.iter_mut().zip(bound.column(d, k)) {
                        *slot = u16::try_from(g).ok()?;
                    }
                }
                Some(c)
            };
            let distances: Vec<f64> = holds.iter().map(|h| (h.pos - goal_pos).norm()).collect();
            bound.table = distances.iter().map(|&d| counts(d)).collect();
            bound.distances = bound.table.is_some().then_some(distances);
        }
        Some(bound)
    }

    /// The grasps limb `k` holding a hold at distance `d` from the goal needs, for each limb `l` that is to
    /// take the goal: `ceil(d / L(k))` for `l = k`, `ceil((d - B(l, k)) / L(k))` otherwise.
    fn column(&self, d: f64, k: usize) -> [u32; NUM_LIMBS] {
        std::array::from_fn(|l| {
            let slack = if k == l { 0.0 } else { self.spacing[l][k] };
            ceil_count((d - slack).max(0.0) / self.grasp_reach[k])
        })
    }

    /// Grasps needed from `stance` of `terrain` (4 holds, or 3 when `moving` is free), `moving` the limb that
    /// must grasp another hold before anything else (a Release node's).
    fn grasps(&self, terrain: &Terrain, stance: Stance, moving: Option<usize>) -> u32 {
        // Each limb's counts: from the table, or computed from its hold's distance (no hold, or a hold the
        // terrain does not have: distance 0, no grasp).
        let mut counts = [[0u32; NUM_LIMBS]; NUM_LIMBS];
        let mut on_goal = [false; NUM_LIMBS];
        for k in 0..NUM_LIMBS {
            let Some(h) = stance.hold(k) else { continue };
            on_goal[k] = h == self.goal_id;
            let column: [u32; NUM_LIMBS] = match &self.table {
                Some(t) => t.get(h.0 as usize).map_or([0; NUM_LIMBS], |c| c[k].map(u32::from)),
                None => self.column(terrain.hold(h).map_or(0.0, |x| (x.pos - self.goal).norm()), k),
            };
            for (row, &g) in counts.iter_mut().zip(&column) {
                row[k] = g;
            }
        }
        let mut best = u32::MAX;
        for (l, row) in counts.iter().enumerate() {
            let mut n = 0u32;
            for (k, &count) in row.iter().enumerate() {
                let mut g = count;
                if k == l && !on_goal[k] {
                    g = g.max(1);
                }
                if Some(k) == moving && g == 0 {
                    // It must let go first: another hold within range (one grasp), or, for the goal itself,
                    // away and back (two).
                    g = if k == l { 2 } else { 1 };
                }
                n += g;
            }
            best = best.min(n);
        }
        best
    }

    /// The [module documentation](self)'s leapfrog count of grasps from `stance` of `terrain`, `moving` the
    /// limb that must grasp first; 0 (no information) when a limb has no hold the terrain knows, or holds the
    /// goal.
    fn leapfrog_grasps(&self, terrain: &Terrain, stance: Stance, moving: Option<usize>) -> u32 {
        let mut d = [0.0f64; NUM_LIMBS];
        for (k, slot) in d.iter_mut().enumerate() {
            let Some(h) = stance.hold(k) else { return 0 };
            if h == self.goal_id {
                return 0;
            }
            *slot = match &self.distances {
                Some(ds) => match ds.get(h.0 as usize) {
                    Some(&x) => x,
                    None => return 0,
                },
                None => match terrain.hold(h) {
                    Some(x) => (x.pos - self.goal).norm(),
                    None => return 0,
                },
            };
        }
        // Each grasp of the furthest hand lowers the sum of the distances by at least `b` or takes the goal, so
        // the count is at most `sum / b + 2`. A count past `MAX_LEAPFROG` (hundreds of metres) gives no
        // information rather than a long loop per node.
        let b = self.leapfrog;
        if !(b > 0.0 && d.iter().sum::<f64>() / b < f64::from(MAX_LEAPFROG)) {
            return 0;
        }
        // One grasp by limb `k`: as close as the others allow; whether it takes the goal.
        let grasp = |d: &mut [f64; NUM_LIMBS], k: usize| -> bool {
            let others = (0..NUM_LIMBS).filter(|&j| j != k).fold(0.0f64, |m, j| m.max(d[j]));
            d[k] = (others - b).max(0.0);
            d[k] == 0.0
        };
        let mut grasps = 0;
        if let Some(k) = moving {
            grasps += 1;
            if grasp(&mut d, k) {
                return grasps;
            }
        }
        loop {
            let mut k = 0;
            for j in 1..NUM_LIMBS {
                if d[j] > d[k] {
                    k = j;
                }
            }
            grasps += 1;
            if grasp(&mut d, k) {
                return grasps;
            }
        }
    }

    /// A lower bound on the motions from node `key` of `problem` (the one the bound was made for) to grasping
    /// the goal: the larger of the per-limb and the leapfrog counts.
    pub(crate) fn motions(&self, problem: &Problem, key: NodeKey) -> u32 {
        let terrain = &problem.terrain;
        let grasps = |s: Stance, moving| self.grasps(terrain, s, moving).max(self.leapfrog_grasps(terrain, s, moving));
        match key {
            NodeKey::Start => 2 * grasps(problem.start_stance, None),
            NodeKey::At(t, Role::Grasp) if t.stance.hold(t.free_limb) == Some(self.goal_id) => 0,
            NodeKey::At(t, Role::Grasp) => 2 * grasps(t.stance, None),
            NodeKey::At(t, Role::Release) => 2 * grasps(t.stance, Some(t.free_limb)) - 1,
        }
    }
}

/// `x.ceil() as u32` for a finite `x >= 0`, without the call to `ceil` that the baseline x86-64 target makes
/// (it has no rounding instruction): the goal bound took sixteen per node made, and on paper-3 the calls were
/// nearly a quarter of the bound's instructions (`valgrind --tool=callgrind`).
fn ceil_count(x: f64) -> u32 {
    let whole = x as u32;
    whole + u32::from(x > f64::from(whole))
}

/// A lower bound on the motions from node `key` (`start`: the start's stance) to grasping into 4-hold stance
/// `target`: each limb whose hold differs must be released and must grasp (two motions); a Release node has
/// made the first of its limb's two, or, when that limb's hold is already the target's, must grasp elsewhere
/// first and come back (its own grasp plus two).
pub(crate) fn motions_to(target: Stance, start: Stance, key: NodeKey) -> u32 {
    let differ = |s: Stance| limbs_off(s, target);
    match key {
        NodeKey::Start => 2 * differ(start),
        NodeKey::At(t, Role::Grasp) => 2 * differ(t.stance),
        NodeKey::At(t, Role::Release) => {
            let d = differ(t.stance);
            if t.stance.hold(t.free_limb) != target.hold(t.free_limb) { 2 * d - 1 } else { 2 * d + 3 }
        }
    }
}

/// A lower bound on the motions from the start node (at stance `start`) to node `key`: each limb whose hold
/// differs from the start's was released and has grasped (two motions), and a Release node has made the
/// motion to its release too. With [`motions_to`] it bounds every path through `key` from below.
pub(crate) fn motions_from(start: Stance, key: NodeKey) -> u32 {
    match key {
        NodeKey::Start => 0,
        NodeKey::At(t, Role::Grasp) => 2 * limbs_off(t.stance, start),
        NodeKey::At(t, Role::Release) => 2 * limbs_off(t.stance, start) + 1,
    }
}

/// The limbs of `s` whose hold is not the one they have in `other`.
fn limbs_off(s: Stance, other: Stance) -> u32 {
    (0..NUM_LIMBS).filter(|&l| s.hold(l) != other.hold(l)).count() as u32
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::transition::successors;
    use std::collections::HashMap;

    type Layers = (HashMap<NodeKey, u32>, HashMap<NodeKey, Vec<NodeKey>>);

    /// Breadth-first from the start over the successors the engine expands (the successor rules without a
    /// Release node's re-grasp of its hold; every transition taken as feasible), `layers` motions deep: each
    /// node's depth, and the successors of each node expanded.
    fn explore(p: &Problem, layers: u32) -> Layers {
        let mut depth: HashMap<NodeKey, u32> = HashMap::from([(NodeKey::Start, 0)]);
        let mut succ: HashMap<NodeKey, Vec<NodeKey>> = HashMap::new();
        let mut layer = vec![NodeKey::Start];
        for d in 1..=layers {
            let mut next = Vec::new();
            for &k in &layer {
                let mut out = Vec::new();
                successors(p, k, &mut out);
                if let NodeKey::At(t, Role::Release) = k {
                    out.retain(|&n| n != NodeKey::At(t, Role::Grasp));
                }
                for &n in &out {
                    if let std::collections::hash_map::Entry::Vacant(e) = depth.entry(n) {
                        e.insert(d);
                        next.push(n);
                    }
                }
                succ.insert(k, out);
            }
            layer = next;
        }
        (depth, succ)
    }

    fn demo() -> Problem {
        Problem::load(format!("{}/../../fixtures/problems/demo.ron", env!("CARGO_MANIFEST_DIR"))).unwrap()
    }

    /// Over every explored edge the goal bound drops by at most one motion, and it is 0 at goal nodes.
    fn assert_consistent(p: &Problem, bound: &GoalBound, succ: &HashMap<NodeKey, Vec<NodeKey>>) {
        let m = |k| bound.motions(p, k);
        for (&k, out) in succ {
            for &n in out {
                assert!(m(k) <= 1 + m(n), "{k:?} ({}) -> {n:?} ({})", m(k), m(n));
                if n.grasps(p.goal_hold) {
                    assert_eq!(m(n), 0, "{n:?} grasps the goal");
                }
            }
        }
    }

    /// The per-hold tables (counts and distances) give what the computation gives, node for node.
    fn assert_tables_match(p: &Problem, bound: &GoalBound, nodes: impl Iterator<Item = NodeKey>) {
        assert!(bound.table.is_some() && bound.distances.is_some(), "the fixture numbers its holds in order");
        let computed = GoalBound { table: None, distances: None, ..bound.clone() };
        for k in nodes {
            assert_eq!(bound.motions(p, k), computed.motions(p, k), "{k:?}");
        }
    }

    /// On the demo wall no node's goal bound exceeds its true motions to the goal, the bound drops by at most
    /// one per motion, and it is not trivial (it is positive away from the goal).
    #[test]
    fn the_goal_bound_is_admissible_and_consistent() {
        let p = demo();
        let bound = GoalBound::new(&p, p.goal_hold).unwrap();
        let m = |k| bound.motions(&p, k);
        let (depth, succ) = explore(&p, 10);
        assert_consistent(&p, &bound, &succ);
        // Backward: true motions to the goal within the explored layers (goal nodes 0).
        let mut togo: HashMap<NodeKey, u32> = depth.keys().filter(|k| k.grasps(p.goal_hold)).map(|&k| (k, 0)).collect();
        assert!(!togo.is_empty(), "the demo's goal is within ten motions");
        loop {
            let mut changed = false;
            for (k, out) in &succ {
                if let Some(best) = out.iter().filter_map(|n| togo.get(n)).min().map(|d| d + 1)
                    && togo.get(k).is_none_or(|&d| best < d)
                {
                    togo.insert(*k, best);
                    changed = true;
                }
            }
            if !changed {
                break;
            }
        }
        for (k, &d) in &togo {
            assert!(m(*k) <= d, "{k:?}: bound {} above {d} motions", m(*k));
        }
        assert!(m(NodeKey::Start) >= 2, "the start is {} motions from the goal by the bound", m(NodeKey::Start));
        assert_tables_match(&p, &bound, depth.keys().copied());
    }

    /// On paper-3, where the hands must travel together, the leapfrog count decides the bound on about half of
    /// the nodes of the first eight motions (33,904 of 70,129; the test asks for a third). Over those nodes'
    /// successors the bound never drops by more than one per motion, and goal nodes are 0, so it never
    /// overestimates. The start's bound is 10 motions (the per-limb count's 8; the breadth-first depth over
    /// the successor rules is 12, `relaxed_depths`).
    #[test]
    fn the_leapfrog_count_is_consistent_where_it_decides() {
        let p = Problem::load(format!("{}/../../fixtures/problems/paper-3.ron", env!("CARGO_MANIFEST_DIR"))).unwrap();
        let bound = GoalBound::new(&p, p.goal_hold).unwrap();
        let m = |k| bound.motions(&p, k);
        let (depth, succ) = explore(&p, 8);
        assert_consistent(&p, &bound, &succ);
        let stance_of = |k: NodeKey| match k {
            NodeKey::At(t, role) => (t.stance, (role == Role::Release).then_some(t.free_limb)),
            NodeKey::Start => (p.start_stance, None),
        };
        let decides = depth
            .keys()
            .filter(|&&k| {
                let (s, moving) = stance_of(k);
                bound.leapfrog_grasps(&p.terrain, s, moving) > bound.grasps(&p.terrain, s, moving)
            })
            .count();
        assert!(3 * decides > depth.len(), "the leapfrog count decides {decides} of {} nodes", depth.len());
        assert_eq!((m(NodeKey::Start), 2 * bound.grasps(&p.terrain, p.start_stance, None)), (10, 8));
        assert_tables_match(&p, &bound, depth.keys().copied());
    }

    /// A measurement, not a check (`cargo test --release -p clamber-search --lib relaxed_depths -- --ignored
    /// --nocapture`): the motions from the start to grasping the goal on paper-1..4 when every transition the
    /// successor rules allow is taken as feasible (breadth-first, the re-grasp of a released hold included),
    /// against the goal bound at the start. The relaxation is what any bound from reach geometry alone can know.
    #[test]
    #[ignore]
    fn relaxed_depths() {
        for name in ["paper-1", "paper-2", "paper-3", "paper-4"] {
            let p =
                Problem::load(format!("{}/../../fixtures/problems/{name}.ron", env!("CARGO_MANIFEST_DIR"))).unwrap();
            let t0 = std::time::Instant::now();
            let mut seen: HashMap<NodeKey, u32> = HashMap::from([(NodeKey::Start, 0)]);
            let (mut layer, mut depth, mut found, mut out) = (vec![NodeKey::Start], 0, None, Vec::new());
            while !layer.is_empty() && found.is_none() {
                depth += 1;
                let mut next = Vec::new();
                for &k in &layer {
                    out.clear();
                    successors(&p, k, &mut out);
                    for &n in &out {
                        if let std::collections::hash_map::Entry::Vacant(e) = seen.entry(n) {
                            e.insert(depth);
                            next.push(n);
                            found = found.or(n.grasps(p.goal_hold).then_some(depth));
                        }
                    }
                }
                layer = next;
            }
            let bound = GoalBound::new(&p, p.goal_hold).unwrap().motions(&p, NodeKey::Start);
            println!("{name}: {found:?} motions relaxed, bound {bound}, {} nodes in {:?}", seen.len(), t0.elapsed());
        }
    }

    /// The integer ceiling agrees with `f64::ceil` on whole numbers, just above and below them, and fractions.
    #[test]
    fn the_integer_ceiling_is_the_ceiling() {
        for x in [0.0, 1e-300, 0.5, 1.0, 1.0 + f64::EPSILON, 2.0 - f64::EPSILON, 2.0, 3.7, 41.0, 1e6 + 0.25] {
            assert_eq!(ceil_count(x), x.ceil() as u32, "{x}");
        }
    }

    /// On the demo wall the start reaches each stance of the first six motions in at least `motions_to`'s
    /// motions, and the bound drops by at most one per motion.
    #[test]
    fn the_stance_bound_is_admissible_and_consistent() {
        let p = demo();
        let (depth, succ) = explore(&p, 6);
        let targets: Vec<Stance> = depth
            .keys()
            .filter_map(|k| match k {
                NodeKey::At(t, Role::Grasp) => Some(t.stance),
                _ => None,
            })
            .collect();
        assert!(targets.len() > 10, "the demo's first six motions reach {} stances", targets.len());
        for &target in &targets {
            // Distance in motions from the start to the target, by the breadth-first layers.
            let reached = depth.iter().filter(|(k, _)| matches!(k, NodeKey::At(t, Role::Grasp) if t.stance == target));
            let exact = reached.map(|(_, &d)| d).min().unwrap();
            assert!(motions_to(target, p.start_stance, NodeKey::Start) <= exact, "start to {target}");
            for (&k, out) in succ.iter().take(300) {
                let h = motions_to(target, p.start_stance, k);
                for &m in out {
                    assert!(h <= 1 + motions_to(target, p.start_stance, m), "{k:?} -> {m:?} towards {target}");
                }
            }
        }
    }

    /// On the demo wall no node of the first eight motions is fewer motions from the start than `motions_from`
    /// says, the bound grows by at most one per motion, and it is exact somewhere past the start.
    #[test]
    fn the_bound_from_the_start_is_admissible_and_consistent() {
        let p = demo();
        let (depth, succ) = explore(&p, 8);
        let from = |k| motions_from(p.start_stance, k);
        for (&k, &d) in &depth {
            assert!(from(k) <= d, "{k:?}: {} from the start by the bound, {d} by breadth-first search", from(k));
        }
        for (&k, out) in &succ {
            for &n in out {
                assert!(from(n) <= from(k) + 1, "{k:?} ({}) -> {n:?} ({})", from(k), from(n));
            }
        }
        let tight = depth.iter().filter(|&(&k, &d)| d >= 4 && from(k) == d).count();
        assert!(tight > 10, "the bound is exact at {tight} nodes four or more motions out");
    }
}
