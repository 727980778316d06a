//! The search's vocabulary: transitions, the roles in which the search meets them, the successor rules and the
//! reach prefilter.
//!
//! A plan alternates 4-hold and 3-hold stances. The search does not walk stances but *transitions*
//! ([`TransitionKey`]: a 4-hold stance and the limb that is free in the adjacent 3-hold stance), each met in one
//! of two [`Role`]s: about to release that limb, or having just grasped with it. A search node ([`NodeKey`]) is a
//! transition in a role, or the start; [`successors`] says which nodes one one-step motion leads to.

use clamber_model::{HoldId, NUM_LIMBS, Problem, Robot, Stance, Terrain, Vector2};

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

impl NodeKey {
    /// The transition of the node (`None` for the start).
    pub fn transition(self) -> Option<TransitionKey> {
        match self {
            NodeKey::Start => None,
            NodeKey::At(t, _) => Some(t),
        }
    }

    /// The stance a one-step motion *into* this node goes through: the 4-hold stance for a Release node, the
    /// 3-hold one for a Grasp node. `None` for the start, which no motion enters.
    pub fn motion_stance(self) -> Option<Stance> {
        match self {
            NodeKey::At(t, Role::Release) => Some(t.stance),
            NodeKey::At(t, Role::Grasp) => Some(t.stance.release(t.free_limb)),
            NodeKey::Start => None,
        }
    }

    /// Whether this node grasps `goal`: the free limb has just taken it.
    pub fn grasps(self, goal: HoldId) -> bool {
        matches!(self, NodeKey::At(t, Role::Grasp) if t.stance.hold(t.free_limb) == Some(goal))
    }
}

/// Appends to `out` the nodes one one-step motion leads to from `key`:
///
/// - from the start, releasing any limb of the start stance;
/// - from a Grasp node, releasing any limb other than the one that just grasped (a motion through the 4-hold
///   stance);
/// - from a Release node, grasping with the free limb any hold within reach that the 3-hold stance does not
///   use (a motion through the 3-hold stance); this includes re-grasping the hold just released, which the
///   planners skip for the Release node that released it.
pub fn successors(problem: &Problem, key: NodeKey, out: &mut Vec<NodeKey>) {
    match key {
        NodeKey::Start => out.extend(
            (0..NUM_LIMBS)
                .map(|j| NodeKey::At(TransitionKey { stance: problem.start_stance, free_limb: j }, Role::Release)),
        ),
        NodeKey::At(t, Role::Grasp) => out.extend(
            (0..NUM_LIMBS)
                .filter(|&j| j != t.free_limb)
                .map(|j| NodeKey::At(TransitionKey { stance: t.stance, free_limb: j }, Role::Release)),
        ),
        NodeKey::At(t, Role::Release) => {
            let r = t.stance.release(t.free_limb);
            each_grasp_candidate(&problem.robot, &problem.terrain, r, t.free_limb, |h| {
                out.push(NodeKey::At(
                    TransitionKey { stance: r.grasp(t.free_limb, h), free_limb: t.free_limb },
                    Role::Grasp,
                ))
            })
        }
    }
}

/// Upper bound on the distance between the hands of limbs `a` and `b`: hip distance plus two reaches.
pub fn hand_distance_bound(robot: &Robot, a: usize, b: usize) -> f64 {
    robot.hip_chord(a, b) + 2.0 * robot.max_reach()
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
    let mut near = Vec::new();
    each_grasp_candidate(robot, terrain, stance, limb, |h| near.push(h));
    near.into_iter()
}

thread_local! {
    /// The hold indices of [`each_grasp_candidate`]'s box, kept per thread: the search asks once per node it
    /// expands, and a fresh vector each time was 4% of the instructions of a paper-3 run (docs/performance.md).
    static NEAR: std::cell::RefCell<Vec<u32>> = const { std::cell::RefCell::new(Vec::new()) };
}

/// Calls `f` on each of [`grasp_candidates`], in the same order, without allocating.
fn each_grasp_candidate(robot: &Robot, terrain: &Terrain, stance: Stance, limb: usize, mut f: impl FnMut(HoldId)) {
    // Every other limb's hold bounds where this hand can be: the intersection of their boxes is all that
    // needs to be looked at, so a wall of a million holds costs what its neighbourhood costs. The same holds
    // and bounds then decide `within_reach` for each hold in the box.
    let (mut lo, mut hi) = (Vector2::repeat(f64::NEG_INFINITY), Vector2::repeat(f64::INFINITY));
    let mut others = [(Vector2::zeros(), 0.0); NUM_LIMBS - 1];
    let mut n = 0;
    for k in (0..NUM_LIMBS).filter(|&k| k != limb) {
        if let Some(h) = stance.hold(k).and_then(|h| terrain.hold(h)) {
            let b = hand_distance_bound(robot, limb, k);
            lo = lo.sup(&(h.pos - Vector2::repeat(b)));
            hi = hi.inf(&(h.pos + Vector2::repeat(b)));
            others[n] = (h.pos, b);
            n += 1;
        }
    }
    let others = &others[..n];
    NEAR.with_borrow_mut(|near| {
        terrain.hold_indices_in_box(lo, hi, near);
        for &i in near.iter() {
            let h = &terrain.holds()[i as usize];
            if !stance.uses(h.id) && others.iter().all(|&(pos, b)| (pos - h.pos).norm() <= b) {
                f(h.id);
            }
        }
    });
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The grasp candidates as their definition reads: every hold of the wall, in terrain order, that the
    /// 3-hold stance does not use and that passes `within_reach`.
    fn scan(p: &Problem, stance: Stance, limb: usize) -> Vec<HoldId> {
        let (robot, terrain) = (&p.robot, &p.terrain);
        let ok = |h: &&clamber_model::Hold| !stance.uses(h.id) && within_reach(robot, terrain, &stance, limb, h.pos);
        terrain.holds().iter().filter(ok).map(|h| h.id).collect()
    }

    /// Breadth-first over the successor rules on two fixtures, checking every Release node's grasps against
    /// the scan: the box query and the reach test on the other limbs' holds, taken once per call, must give
    /// the same holds in the same order as testing every hold.
    #[test]
    fn grasp_candidates_match_a_scan_of_the_wall() {
        for name in ["paper-3", "wall-3m"] {
            let path = format!("{}/../../fixtures/problems/{name}.ron", env!("CARGO_MANIFEST_DIR"));
            let p = Problem::load(path).unwrap();
            let mut seen = std::collections::HashSet::from([NodeKey::Start]);
            let mut layer = vec![NodeKey::Start];
            let (mut checked, mut nonempty) = (0, 0);
            for _ in 0..5 {
                let mut next = Vec::new();
                for &k in &layer {
                    let mut out = Vec::new();
                    successors(&p, k, &mut out);
                    if let NodeKey::At(t, Role::Release) = k {
                        let r = t.stance.release(t.free_limb);
                        let want = scan(&p, r, t.free_limb);
                        assert_eq!(grasp_candidates(&p.robot, &p.terrain, r, t.free_limb).collect::<Vec<_>>(), want);
                        let grasped: Vec<HoldId> = out
                            .iter()
                            .map(|n| n.transition().and_then(|t| t.stance.hold(t.free_limb)).expect("a grasp"))
                            .collect();
                        assert_eq!(grasped, want, "{name}: successors of {k:?}");
                        checked += 1;
                        nonempty += usize::from(!want.is_empty());
                    }
                    next.extend(out.into_iter().filter(|n| seen.insert(*n)));
                }
                layer = next;
            }
            assert!(checked > 50 && nonempty > checked / 2, "{name}: {checked} Release nodes, {nonempty} with grasps");
        }
    }
}
