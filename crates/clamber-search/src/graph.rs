//! The stance graph's vocabulary: transitions, node roles, successors and the reach prefilter.

use clamber_model::{HoldId, NUM_LIMBS, Robot, Stance, Terrain, Vector2};

/// A transition: the 4-hold stance and the limb that is free in the adjacent 3-hold stance. Its feasible
/// set is `F_{stance - limb} ∩ C_stance` (docs/model.md section 5).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct TransitionKey {
    /// The 4-hold stance.
    pub stance: Stance,
    /// The free limb of the 3-hold side.
    pub free_limb: usize,
}

/// How the search arrives at a transition.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Role {
    /// At the 4-hold stance, about to release `free_limb` (the next motion goes through the 3-hold stance).
    Release,
    /// Just grasped with `free_limb` (the previous motion came through the 3-hold stance; the next goes
    /// through the 4-hold stance).
    Grasp,
}

/// A search node: a transition in a role, or the start.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum NodeKey {
    /// The start configuration at the start stance.
    Start,
    /// A transition in a role.
    At(TransitionKey, Role),
}

/// Upper bound on the distance between the hands of limbs `a` and `b`: hip distance plus two reaches.
pub fn hand_distance_bound(robot: &Robot, a: usize, b: usize) -> f64 {
    let d = robot.hip_angles()[a] - robot.hip_angles()[b];
    2.0 * robot.chassis_radius() * (d / 2.0).sin().abs() + 2.0 * robot.max_reach()
}

/// Whether limb `limb` could hold `hold` while the other limbs of `stance` hold theirs: every pairwise hand
/// distance within [`hand_distance_bound`]. A necessary condition (a proof of infeasibility when it fails),
/// used by every planner.
pub fn within_reach(robot: &Robot, terrain: &Terrain, stance: &Stance, limb: usize, hold: Vector2<f64>) -> bool {
    (0..NUM_LIMBS).filter(|&k| k != limb).all(|k| match stance.hold(k).and_then(|h| terrain.hold(h)) {
        Some(h) => (h.pos - hold).norm() <= hand_distance_bound(robot, limb, k),
        None => true,
    })
}

/// Holds limb `limb` may grasp from the 3-hold stance `stance` minus `limb`: not used by any limb of `stance`
/// (so also not the one it releases) and within reach, in terrain order.
pub fn grasp_candidates(robot: &Robot, terrain: &Terrain, stance: Stance, limb: usize) -> std::vec::IntoIter<HoldId> {
    // Every other limb's hold bounds where this hand can be: the intersection of their boxes is all that
    // needs to be looked at, so a wall of a million holds costs what its neighbourhood costs.
    let (mut lo, mut hi) = (Vector2::repeat(f64::NEG_INFINITY), Vector2::repeat(f64::INFINITY));
    for k in (0..NUM_LIMBS).filter(|&k| k != limb) {
        if let Some(h) = stance.hold(k).and_then(|h| terrain.hold(h)) {
            let b = hand_distance_bound(robot, limb, k);
            lo = lo.sup(&(h.pos - Vector2::repeat(b)));
            hi = hi.inf(&(h.pos + Vector2::repeat(b)));
        }
    }
    let near: Vec<HoldId> = terrain
        .holds_in_box(lo, hi)
        .into_iter()
        .filter(|h| !stance.uses(h.id) && within_reach(robot, terrain, &stance, limb, h.pos))
        .map(|h| h.id)
        .collect();
    near.into_iter()
}
