//! The repair by substitution, which a replanning tries before the detour of the [module
//! documentation](super)'s step 2: where one hold ahead changed, the old plan's stances with another hold in
//! its place (the same hold at its new place where it moved), followed from where the robot stands.

use super::{Path, SUBSTITUTE_RADIUS, SUBSTITUTES, WallChange, follow};
use crate::connect::MotionQuery;
use crate::result::{Motion, MspStats};
use crate::route::seeds::splitmix64;
use crate::settings::MspSettings;
use clamber_model::{HoldId, NUM_LIMBS, Problem, Stance, Terrain};
use clamber_prm::Termination;
use clamber_statics::Statics;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// `stance` with hold `c` where it has `h`.
fn put_in_place(stance: Stance, h: HoldId, c: HoldId) -> Stance {
    Stance(stance.0.map(|x| if x == Some(h) { Some(c) } else { x }))
}

/// The holds the repair by substitution tries in place of `h`, the one hold of `rest[..clean]` that `change`
/// touches, in order: `h` itself where it moved; where it is gone, the nearest holds of the changed wall
/// `terrain` within [`SUBSTITUTE_RADIUS`] of where it was on `original` (at most [`SUBSTITUTES`]), leaving out
/// the holds of the stances that use `h` and any hold that would make a limb grasp the hold it has just
/// released (docs/model.md section 5), along the stances from `start` through `rest` to `goal_stance` with
/// the hold put in place. `None` when `original` does not have `h`.
#[allow(clippy::too_many_arguments)]
fn substitutes(
    terrain: &Terrain,
    original: &Terrain,
    start: Stance,
    rest: &[Motion],
    goal_stance: Stance,
    clean: usize,
    change: &WallChange,
    h: HoldId,
) -> Option<Vec<HoldId>> {
    if !change.removed.contains(&h) {
        return Some(vec![h]);
    }
    let old = original.hold(h)?.pos;
    let used: Vec<HoldId> = rest[..clean]
        .iter()
        .filter(|m| m.stance.uses(h))
        .flat_map(|m| (0..NUM_LIMBS).filter_map(|l| m.stance.hold(l)))
        .collect();
    let regrasps = |c: HoldId| {
        let stances = std::iter::once(start).chain(rest.iter().map(|m| m.stance)).chain(std::iter::once(goal_stance));
        clamber_model::first_regrasp(stances.map(|s| put_in_place(s, h, c))).is_some()
    };
    let mut near: Vec<(f64, HoldId)> = terrain
        .holds()
        .iter()
        .filter(|c| !used.contains(&c.id))
        .map(|c| ((c.pos - old).norm(), c.id))
        .filter(|(d, _)| *d <= SUBSTITUTE_RADIUS)
        .collect();
    near.sort_by(|a, b| a.0.total_cmp(&b.0));
    Some(near.into_iter().map(|(_, id)| id).filter(|&c| !regrasps(c)).take(SUBSTITUTES).collect())
}

/// The repair by substitution: where one hold ahead changed, the old plan's stances with that hold moved
/// (the same hold at its new place) or, for a hold that is gone, with the nearest free holds in its place
/// (up to [`SUBSTITUTES`] within [`SUBSTITUTE_RADIUS`]), followed from where the robot stands
/// with new witnesses and one-step motions until the old motions can be joined. The motions, the index in
/// `rest` of the motion joined, and the hold used.
#[allow(clippy::too_many_arguments)]
pub(super) fn substitute(
    here: &Problem,
    original: &Terrain,
    rest: &[Motion],
    goal_stance: Stance,
    clean: usize,
    change: &WallChange,
    settings: &MspSettings,
    seed: u64,
    stop: &Termination,
    stats: &mut MspStats,
    log: &mut Vec<MotionQuery>,
) -> Option<(Vec<Motion>, usize, HoldId)> {
    let mut touched: Vec<HoldId> =
        rest[..clean].iter().flat_map(|m| m.stance.0).flatten().filter(|h| change.touches(*h)).collect();
    touched.sort_unstable();
    touched.dedup();
    let [h] = touched[..] else { return None };
    let candidates = substitutes(&here.terrain, original, here.start_stance, rest, goal_stance, clean, change, h)?;
    let statics = Statics::new(here.robot.clone(), here.terrain.clone());
    let (start, q0) = (here.start_stance, here.start_config?);
    for (attempt, &c) in candidates.iter().enumerate() {
        if stop.reason().is_some() {
            return None;
        }
        let put = |s: Stance| put_in_place(s, h, c);
        let path = Path {
            rest,
            stances: rest.iter().map(|m| put(m.stance)).collect(),
            goal: put(goal_stance),
            rest_goal: goal_stance,
            join_from: clean,
        };
        let mut rng = ChaCha8Rng::seed_from_u64(splitmix64(seed ^ 0x5355_4253 ^ attempt as u64));
        let budget = settings.path_budget;
        if let Some((tail, joined)) = follow(&statics, &path, 0, q0, budget, settings, &mut rng, stop, stats, log) {
            let mut motions = Vec::with_capacity(tail.len() + 1);
            if tail.first().is_some_and(|m| m.stance != start) {
                motions.push(Motion { stance: start, waypoints: vec![q0] });
            }
            motions.extend(tail);
            return Some((motions, joined, c));
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;
    use clamber_model::{HoldSpec, Vector2};

    fn terrain(holds: &[(u32, f64, f64)]) -> Terrain {
        let holds = holds.iter().map(|&(id, x, y)| HoldSpec { id: HoldId(id), x, y, normal_deg: 90.0 }).collect();
        Terrain::from_spec(&clamber_model::TerrainSpec { incline_deg: 60.0, friction: 0.5, holds }).unwrap()
    }

    fn stance(h: [Option<u32>; NUM_LIMBS]) -> Stance {
        Stance::new(h)
    }

    #[test]
    fn a_substitute_never_makes_a_limb_grasp_the_hold_it_just_released() {
        // Limb 3 releases hold 4, then grasps hold 5, which is gone. Hold 4 is the nearest free hold to where 5
        // was, but taking it there would grasp again the hold just released: the next nearest, 6, comes first.
        let original =
            terrain(&[(0, 0.0, 0.0), (1, 0.3, 0.0), (2, 0.3, -0.3), (4, 0.0, -0.3), (5, 0.05, -0.35), (6, 0.2, -0.5)]);
        let change = WallChange { removed: vec![HoldId(5)], moved: vec![] };
        let wall = change.apply(&original).unwrap();
        let start = stance([Some(0), Some(1), Some(2), Some(4)]);
        let motion = |s: Stance| Motion { stance: s, waypoints: vec![] };
        let rest = [motion(start), motion(start.release(3)), motion(start.grasp(3, HoldId(5)))];
        let goal = start.grasp(3, HoldId(5));
        let subs = substitutes(&wall, &original, start, &rest, goal, rest.len(), &change, HoldId(5)).unwrap();
        assert_eq!(subs, vec![HoldId(6)], "hold 4 would be grasped again right after its release");
        // Where the limb released another hold, the nearest is taken.
        let other = stance([Some(0), Some(1), Some(2), Some(6)]);
        let rest = [motion(other), motion(other.release(3)), motion(other.grasp(3, HoldId(5)))];
        let subs =
            substitutes(&wall, &original, other, &rest, other.grasp(3, HoldId(5)), rest.len(), &change, HoldId(5));
        assert_eq!(subs.unwrap()[0], HoldId(4));
        // A moved hold is tried at its new place.
        let moved = WallChange { removed: vec![], moved: vec![(HoldId(5), Vector2::new(0.1, -0.4))] };
        assert_eq!(
            substitutes(&wall, &original, other, &rest, goal, rest.len(), &moved, HoldId(5)),
            Some(vec![HoldId(5)])
        );
    }
}
