//! Whether a wall can be climbed at all, at the model's resolution: the hold reachability graph, and the
//! "no route" diagnosis of a wall where the goal lies outside the start's part of it.
//!
//! Two holds of one stance are never further apart than the robot's span, the largest hand distance of any
//! two limbs (`transition::hand_distance_bound`: hip distance plus two limb reaches; 1.1 m for LEMUR IIb).
//! A limb grasps a new hold only while the other limbs hold theirs, so every hold a climb ever touches is
//! joined to a start hold by a chain of holds at most one span apart. The holds that no such chain reaches
//! cannot be touched by any plan, whatever the budgets: when the goal is among them, [`diagnose`] says so
//! ([`NoRoute`]), and Route-MSP reports it instead of searching. This is a proof from geometry alone (a
//! necessary condition, as the planners' reach prefilter is), never from a budget running out; a wall it
//! passes may still be unclimbable for reasons of statics or collision, which only search can find.

use crate::route::holds::RouteSteps;
use clamber_model::{HoldId, NUM_LIMBS, Problem, Vector2};
use clamber_prm::{Exhausted, Termination};
use serde::{Deserialize, Serialize};
use std::cmp::Reverse;
use std::collections::{BinaryHeap, HashSet};

/// A wall whose goal no chain of holds within the robot's span joins to the start: it cannot be climbed at the
/// model's resolution. Heights are the `y` coordinate along the wall.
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
    /// The band of the wall (from, to; m) that no hold of the reached part bridges: from the highest hold
    /// reached to the lowest hold above it that cannot be reached, if there is one.
    pub gap: Option<(f64, f64)>,
}

impl std::fmt::Display for NoRoute {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "no route: the goal (hold {}, at height {:.2} m) is not joined to the start by holds within the robot's \
             span ({:.2} m) of each other; {} holds can be reached, the highest hold {} at height {:.2} m",
            self.goal.0,
            self.goal_height,
            self.span,
            self.reached.len(),
            self.highest.0,
            self.height
        )?;
        if let Some((lo, hi)) = self.gap {
            write!(f, ", and no hold bridges the gap from {lo:.2} m to {hi:.2} m")?;
        }
        Ok(())
    }
}

/// The [`NoRoute`] diagnosis of `problem`, or `None` when the goal is joined to the start by holds within the
/// robot's span (which does not make the wall climbable: statics and collisions decide that). The search is
/// best-first towards the goal, so on a wall where holds are many it touches few of them before it reaches the
/// goal; on a wall without a route it visits the start's whole part. It asks `stop` before each hold it takes.
pub fn diagnose(problem: &Problem, stop: &Termination) -> Result<Option<NoRoute>, Exhausted> {
    let terrain = &problem.terrain;
    let Some(goal) = terrain.hold(problem.goal_hold).map(|h| h.pos) else { return Ok(None) };
    let span = RouteSteps::of(&problem.robot).stance;
    let far = |p: Vector2<f64>| (p - goal).norm().to_bits();
    let mut seen: HashSet<HoldId> = HashSet::new();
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
            if (n.pos - p).norm() <= span && seen.insert(n.id) {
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
        assert!(d.to_string().contains("from 1.00 m to 2.50 m"), "{d}");
    }

    #[test]
    fn a_band_narrower_than_the_span_is_no_diagnosis() {
        let p = wall(0.25, 4.0, (1.0, 2.0));
        assert_eq!(diagnose(&p, &Termination::never()).unwrap(), None);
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
