//! A lower bound on the one-step motions left before a hand grasps the goal hold, from reach geometry alone:
//! Fuzzy-MSP's goal-distance heuristic ([`MspSettings::heuristic_weight`](crate::MspSettings::heuristic_weight)).
//!
//! The bound rests on two necessary conditions of the model (docs/model.md):
//!
//! - **Hand spacing.** In a stance, hands `a` and `b` are at most [`hand_distance_bound`]`(a, b)` apart. So
//!   when limb `l` grasps the goal `G`, every other limb `k` holds a hold within `B(l, k)` of `G`.
//! - **One grasp's reach.** While limb `k` is free, the other three keep their holds, and its hip stays
//!   within `r + d(k, j)` of the hold of each other limb `j` (`r` the limb's reach, `d` the hip spacing). So
//!   between releasing and grasping, the hip moves at most `2 (r + min_j d(k, j))`, and the hand at most
//!   `L(k) = 2 r + 2 (r + min_j d(k, j))`.
//!
//! Each grasp moves one hand. Limb `k` at distance `D` from `G` needs at least `ceil(D / L(k))` grasps to take
//! `G`, and at least `ceil((D - B(l, k)) / L(k))` to come within `B(l, k)` of it. The bound is the least, over
//! the limb `l` that takes the goal, of the sum of these grasps over the four limbs; each grasp is two motions
//! (a release through the 4-hold stance, a grasp through the 3-hold one). It never overestimates, and drops by
//! at most one per motion (consistent), as a unit test checks by breadth-first search on the demo wall.
//!
//! It is far from tight: statics, not kinematics, bound a real climber's grasps. The weight trades the
//! search's optimality for focus.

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
}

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
        Some(GoalBound { goal: goal_pos, goal_id: goal, spacing, grasp_reach })
    }

    /// Grasps needed from `stance` of `terrain` (4 holds, or 3 when `moving` is free), `moving` the limb that
    /// must grasp another hold before anything else (a Release node's).
    fn grasps(&self, terrain: &Terrain, stance: Stance, moving: Option<usize>) -> u32 {
        let mut dist = [0.0; NUM_LIMBS];
        let mut on_goal = [false; NUM_LIMBS];
        for (k, d) in dist.iter_mut().enumerate() {
            let Some(h) = stance.hold(k) else { continue };
            on_goal[k] = h == self.goal_id;
            *d = terrain.hold(h).map_or(0.0, |x| (x.pos - self.goal).norm());
        }
        let mut best = u32::MAX;
        for l in 0..NUM_LIMBS {
            let mut n = 0u32;
            for k in 0..NUM_LIMBS {
                let slack = if k == l { 0.0 } else { self.spacing[l][k] };
                let mut g = ((dist[k] - slack).max(0.0) / self.grasp_reach[k]).ceil() as u32;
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

    /// A lower bound on the motions from node `key` of `problem` (the one the bound was made for) to grasping
    /// the goal.
    pub(crate) fn motions(&self, problem: &Problem, key: NodeKey) -> u32 {
        let terrain = &problem.terrain;
        match key {
            NodeKey::Start => 2 * self.grasps(terrain, problem.start_stance, None),
            NodeKey::At(t, Role::Grasp) if t.stance.hold(t.free_limb) == Some(self.goal_id) => 0,
            NodeKey::At(t, Role::Grasp) => 2 * self.grasps(terrain, t.stance, None),
            NodeKey::At(t, Role::Release) => 2 * self.grasps(terrain, t.stance, Some(t.free_limb)) - 1,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::transition::successors;
    use std::collections::HashMap;

    /// On the demo wall, breadth-first over the successors the engine expands (every transition taken as
    /// feasible), no node's bound exceeds its true motions to the goal, the bound drops by at most one per
    /// motion, and it is not trivial (it is positive away from the goal).
    #[test]
    fn the_goal_bound_is_admissible_and_consistent() {
        let p = Problem::load(format!("{}/../../fixtures/problems/demo.ron", env!("CARGO_MANIFEST_DIR"))).unwrap();
        let bound = GoalBound::new(&p, p.goal_hold).unwrap();
        let m = |k| bound.motions(&p, k);
        // Forward layers from the start, and each node's successors.
        let mut depth: HashMap<NodeKey, u32> = HashMap::from([(NodeKey::Start, 0)]);
        let mut succ: HashMap<NodeKey, Vec<NodeKey>> = HashMap::new();
        let mut layer = vec![NodeKey::Start];
        for d in 1..=10 {
            let mut next = Vec::new();
            for &k in &layer {
                let mut out = Vec::new();
                successors(&p, k, &mut out);
                if let NodeKey::At(t, Role::Release) = k {
                    out.retain(|&n| n != NodeKey::At(t, Role::Grasp));
                }
                for &n in &out {
                    assert!(m(k) <= 1 + m(n), "{k:?} ({}) -> {n:?} ({})", m(k), m(n));
                    if let std::collections::hash_map::Entry::Vacant(e) = depth.entry(n) {
                        e.insert(d);
                        next.push(n);
                    }
                }
                succ.insert(k, out);
            }
            layer = next;
        }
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
    }
}
