//! Whether a wall can be climbed at all, at the model's resolution: the hold reachability closure, and the
//! "no route" diagnosis of a wall where the goal lies outside the start's part of it.
//!
//! A limb grasps a new hold only from a 3-hold stance: the three other limbs hold three distinct holds, each no
//! further from the new one than that pair of hands can be apart (`transition::hand_distance_bound`: hip
//! distance plus two limb reaches; for LEMUR IIb 1.10 m for the opposite limb and 1.01 m for the two adjacent
//! ones). So a hold can be grasped only if three holds a climb reached before support it, at those distances
//! ([`support_reach`]). The closure of that rule from the start holds is every hold a plan could ever touch,
//! whatever the budgets: when the goal is outside it, [`diagnose`] says so ([`NoRoute`]), and Route-MSP reports
//! it instead of searching. This is a proof from geometry alone (a necessary condition, as the planners' reach
//! prefilter is), never from a budget running out; a wall it passes may still be unclimbable for reasons of
//! statics or collision, which only search can find.

use crate::transition::hand_distance_bound;
use clamber_model::{HoldId, NUM_LIMBS, Problem, Vector2};
use clamber_prm::{Exhausted, Termination};
use serde::{Deserialize, Serialize};
use std::cmp::Reverse;
use std::collections::{BinaryHeap, HashMap, HashSet};

/// A wall whose goal cannot be grasped from any hold a climb from the start can reach: it cannot be climbed at
/// the model's resolution. Heights are the `y` coordinate along the wall.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct NoRoute {
    /// The robot's span (m): the largest distance between two holds of one stance.
    pub span: f64,
    /// Every hold a climb from the start could touch (the start's part of the reachability graph), in the order
    /// they were reached.
    pub reached: Vec<HoldId>,
    /// The highest of them.
    pub highest: HoldId,
    /// Its height (m).
    pub height: f64,
    /// The goal hold.
    pub goal: HoldId,
    /// The goal's height (m).
    pub goal_height: f64,
    /// The band of the wall (from, to; m) above the reached part: from the highest hold reached to the lowest
    /// hold above it that cannot be reached, if there is one.
    pub gap: Option<(f64, f64)>,
}

impl std::fmt::Display for NoRoute {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "no route: the goal (hold {}, at height {:.2} m) cannot be grasped from the holds the start reaches \
             (a grasp needs three held holds within the robot's span of {:.2} m); {} holds can be reached, the \
             highest hold {} at height {:.2} m",
            self.goal.0,
            self.goal_height,
            self.span,
            self.reached.len(),
            self.highest.0,
            self.height
        )?;
        if let Some((lo, hi)) = self.gap {
            write!(f, "; the next hold above is at {hi:.2} m (a gap from {lo:.2} m)")?;
        }
        Ok(())
    }
}

/// The reach a grasp needs from the holds already held: a limb grasps a new hold from a 3-hold stance, so the
/// three other limbs hold three distinct holds, each within that limb pair's hand distance bound
/// (`transition::hand_distance_bound`). Sorted from the largest: `[span, second, third]`, each the largest over
/// the grasping limbs, so that a hold with fewer than three holds within `span`, two within `second` or one
/// within `third` can be grasped by no limb (for LEMUR IIb: 1.10, 1.01 and 1.01 m).
pub fn support_reach(robot: &clamber_model::Robot) -> [f64; 3] {
    let mut out = [0.0f64; 3];
    for l in 0..NUM_LIMBS {
        let mut b: Vec<f64> = (0..NUM_LIMBS).filter(|&k| k != l).map(|k| hand_distance_bound(robot, l, k)).collect();
        b.sort_by(|x, y| y.total_cmp(x));
        for (o, v) in out.iter_mut().zip(b) {
            *o = o.max(v);
        }
    }
    out
}

/// The [`NoRoute`] diagnosis of `problem`, or `None` when the goal can be grasped from the holds the start
/// reaches (which does not make the wall climbable: statics and collisions decide that). A hold is reached
/// when it is a start hold, or when reached holds support a grasp of it: three within the robot's span, two of
/// them within the second and one within the third of [`support_reach`]. The closure grows best-first towards
/// the goal, so on a wall where holds are many it touches few of them before it reaches the goal; on a wall
/// without a route it visits the start's whole part. It asks `stop` before each hold it takes.
pub fn diagnose(problem: &Problem, stop: &Termination) -> Result<Option<NoRoute>, Exhausted> {
    let terrain = &problem.terrain;
    let Some(goal) = terrain.hold(problem.goal_hold).map(|h| h.pos) else { return Ok(None) };
    let reach = support_reach(&problem.robot);
    let span = reach[0];
    let far = |p: Vector2<f64>| (p - goal).norm().to_bits();
    // Holds known reachable (queued or taken), and for the others how many reached holds lie within each reach.
    let mut seen: HashSet<HoldId> = HashSet::new();
    let mut support: HashMap<HoldId, [u8; 3]> = HashMap::new();
    let mut reached = Vec::new();
    let mut heap = BinaryHeap::new();
    for h in (0..NUM_LIMBS).filter_map(|i| problem.start_stance.hold(i)).filter_map(|h| terrain.hold(h)) {
        if seen.insert(h.id) {
            heap.push(Reverse((far(h.pos), h.id)));
        }
    }
    while let Some(Reverse((_, id))) = heap.pop() {
        if id == problem.goal_hold {
            return Ok(None);
        }
        if let Some(why) = stop.reason() {
            return Err(why);
        }
        reached.push(id);
        let p = terrain.hold(id).expect("a hold of the terrain").pos;
        let r = Vector2::repeat(span);
        for n in terrain.holds_in_box(p - r, p + r) {
            let d = (n.pos - p).norm();
            if d > span || seen.contains(&n.id) {
                continue;
            }
            let c = support.entry(n.id).or_default();
            for (k, &b) in reach.iter().enumerate() {
                if d <= b {
                    c[k] = c[k].saturating_add(1);
                }
            }
            if c[0] >= 3 && c[1] >= 2 && c[2] >= 1 {
                seen.insert(n.id);
                heap.push(Reverse((far(n.pos), n.id)));
            }
        }
    }
    let height = |id: HoldId| terrain.hold(id).map_or(f64::NEG_INFINITY, |h| h.pos.y);
    let Some(&highest) = reached.iter().max_by(|a, b| height(**a).total_cmp(&height(**b))) else { return Ok(None) };
    let top = height(highest);
    let above = terrain
        .holds()
        .iter()
        .filter(|h| h.pos.y > top && !seen.contains(&h.id))
        .map(|h| h.pos.y)
        .fold(f64::INFINITY, f64::min);
    Ok(Some(NoRoute {
        span,
        reached,
        highest,
        height: top,
        goal: problem.goal_hold,
        goal_height: goal.y,
        gap: above.is_finite().then_some((top, above)),
    }))
}

#[cfg(test)]
mod tests {
    use super::*;
    use clamber_model::{HoldSpec, Robot, Stance, Terrain, TerrainSpec};

    /// A column of holds every `step` metres from y = 0 to `top`, two wide, skipping the band `gap`.
    fn wall(step: f64, top: f64, gap: (f64, f64)) -> Problem {
        let mut holds = Vec::new();
        let mut y = 0.0;
        while y <= top + 1e-9 {
            if !(y > gap.0 && y < gap.1) {
                for x in [-0.3, 0.3] {
                    holds.push(HoldSpec { id: HoldId(holds.len() as u32), x, y, normal_deg: 90.0 });
                }
            }
            y += step;
        }
        let goal = HoldId(holds.len() as u32 - 1);
        let terrain = Terrain::from_spec(&TerrainSpec { incline_deg: 60.0, friction: 0.5, holds }).unwrap();
        Problem {
            name: "gap".into(),
            robot: Robot::lemur2b(),
            terrain,
            start_stance: Stance::new([Some(2), Some(3), Some(1), Some(0)]),
            start_config: None,
            goal_hold: goal,
        }
    }

    #[test]
    fn a_band_wider_than_the_span_is_diagnosed_with_the_highest_hold_and_the_gap() {
        let p = wall(0.25, 4.0, (1.0, 2.5));
        let d = diagnose(&p, &Termination::never()).unwrap().expect("no route");
        assert!((d.span - 1.1).abs() < 1e-9, "{}", d.span);
        assert!((d.height - 1.0).abs() < 1e-9, "{}", d.height);
        assert_eq!(d.gap, Some((1.0, 2.5)));
        assert_eq!(d.reached.len(), 10, "y = 0, 0.25, .., 1.0 on both sides");
        assert!(d.to_string().starts_with("no route: "), "{d}");
        assert!(d.to_string().contains("the next hold above is at 2.50 m (a gap from 1.00 m)"), "{d}");
    }

    #[test]
    fn a_band_the_robot_spans_is_no_diagnosis() {
        let p = wall(0.25, 4.0, (1.0, 1.75));
        assert_eq!(diagnose(&p, &Termination::never()).unwrap(), None);
    }

    /// A band of 1 m is within the span of two holds, but a grasp above it has one hold within 1.1 m, not the
    /// three a 3-hold stance holds: no limb can take it.
    #[test]
    fn a_hold_without_three_supports_cannot_be_grasped() {
        let p = wall(0.25, 4.0, (1.0, 2.0));
        let d = diagnose(&p, &Termination::never()).unwrap().expect("no route");
        assert_eq!(d.gap, Some((1.0, 2.0)));
        assert_eq!(support_reach(&p.robot).map(|r| (r * 1000.0).round() / 1000.0), [1.1, 1.012, 1.012]);
    }

    #[test]
    fn the_shipped_walls_have_a_route() {
        let fixture = |p: &str| format!("{}/../../fixtures/problems/{p}.ron", env!("CARGO_MANIFEST_DIR"));
        for name in ["paper-1", "paper-4", "wall-3m", "wall-12m"] {
            let p = Problem::load(fixture(name)).unwrap();
            assert_eq!(diagnose(&p, &Termination::never()).unwrap(), None, "{name}");
        }
    }
}
